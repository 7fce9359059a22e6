// The residuals of the `pose` refinement (refine.h) as Ceres cost functions with analytic Jacobians.
//
// Every residual is the Eq. 26 noise of one measured pose against its prediction T_p:
//   D = T_p^-1 T_m,  r = [log(R_D) / sigma_r; t_D / sigma_t].
// Pose blocks are 7 doubles [qx, qy, qz, qw, tx, ty, tz] on ceres_pose::PoseManifold. Derivatives are taken
// for a perturbation of each block R -> exp(w) R, t -> t + dt (w on the parent axes), then chained through
// the products that form T_p:
//   T = A B:  d(T) = [I 0; -[R_A t_B]_x I] d(A)   and   d(T) = [R_A 0; 0 R_A] d(B)
//   T = A^-1: d(T) = [-R_A^T 0; -R_A^T [t_A]_x -R_A^T] d(A)
//   r:        dr/dw_p = [-J_l^-1(log R_D) R_p^T / sigma_r; R_p^T [t_m - t_p]_x / sigma_t],
//             dr/dt_p = [0; -R_p^T / sigma_t]
// with J_l the left Jacobian of SO(3). Ceres multiplies the Jacobian it is given (over the 7 stored
// numbers) by the manifold's PlusJacobian P (7 x 6, orthonormal columns, the quaternion tangent d turning
// by 2 d); handing it J_tangent * diag(2, 2, 2, 1, 1, 1) * P^T therefore yields exactly J_tangent.
#pragma once

#include <ceres/cost_function.h>

#include <Eigen/Geometry>

#include "handeye_ata/core/se3.h"
#include "handeye_ata/core/types.h"

namespace handeye_ata {
namespace pose_costs {

/// A measured pose against one unknown pose block (robot poses; the stereo extrinsic's prior).
ceres::CostFunction* measuredPose(const Eigen::Isometry3d& measured, double sigma_r, double sigma_t);

/// Left camera: measured camera_T_target against parent_T_camera^-1 * parent_T_anchor * anchor_T_target,
/// blocks (parent_T_camera, anchor_T_target, base_T_effector); parent_T_anchor = base_T_effector^-1 for
/// eye_in_hand and base_T_effector for eye_on_base.
ceres::CostFunction* leftCamera(Setup setup, const Eigen::Isometry3d& measured, double sigma_r, double sigma_t);

/// Right camera: measured camera_right_T_target against left_T_right^-1 * (the left prediction), blocks
/// (parent_T_camera, anchor_T_target, base_T_effector, left_T_right).
ceres::CostFunction* rightCamera(Setup setup, const Eigen::Isometry3d& measured, double sigma_r, double sigma_t);

/// The inverse of leftJacobianSO3 (se3.h).
Eigen::Matrix3d inverseLeftJacobianSO3(const Eigen::Vector3d& rotation_vector);

}  // namespace pose_costs
}  // namespace handeye_ata
