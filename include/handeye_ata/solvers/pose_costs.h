// The residuals of the errors-in-variables refinements (refine.h) as Ceres cost functions with analytic
// Jacobians.
//
// A pose residual is the Eq. 26 noise of one measured pose against its prediction T_p, whitened:
//   D = T_p^-1 T_m,  e = [log(R_D); t_D],  r = diag(s_r, s_r, s_r, s_t, s_t, s_t) L e
// with L the square-root information of the pose's own covariance (L^T L = C^-1; the identity without one)
// and s_r, s_t the current 1 / sigma of its noise groups (read through pointers, so that the variance
// components can change them between solves). A corner residual is r = s_px (project(T_p X) - u_measured).
// Pose blocks are 7 doubles [qx, qy, qz, qw, tx, ty, tz] on ceres_pose::PoseManifold. Derivatives are taken
// for a perturbation of each block R -> exp(w) R, t -> t + dt (w on the parent axes), then chained through
// the products that form T_p:
//   T = A B:  d(T) = [I 0; -[R_A t_B]_x I] d(A)   and   d(T) = [R_A 0; 0 R_A] d(B)
//   T = A^-1: d(T) = [-R_A^T 0; -R_A^T [t_A]_x -R_A^T] d(A)
//   e:        de/dw_p = [-J_l^-1(log R_D) R_p^T; R_p^T [t_m - t_p]_x],  de/dt_p = [0; -R_p^T]
//   p = T X:  dp/dw = -[R X]_x,  dp/dt = I
// with J_l the left Jacobian of SO(3). Ceres multiplies the Jacobian it is given (over the 7 stored
// numbers) by the manifold's PlusJacobian P (7 x 6, orthonormal columns, the quaternion tangent d turning
// by 2 d); handing it J_tangent * diag(2, 2, 2, 1, 1, 1) * P^T therefore yields exactly J_tangent.
#pragma once

#include <ceres/cost_function.h>

#include <Eigen/Geometry>
#include <vector>

#include "handeye_ata/core/noise.h"
#include "handeye_ata/core/se3.h"
#include "handeye_ata/core/types.h"

namespace handeye_ata {
namespace pose_costs {

/// A cost whose Jacobians are also available on the tangent spaces [w; dt] of its pose blocks (what the
/// variance components and the covariance work on), with the noise group of each residual row.
class TangentCost : public ceres::CostFunction {
 public:
  static constexpr int kMaxRows = 6;
  /// residuals, and for every non-null jacobians[k] the row-major (rows x 6) derivative on block k's tangent.
  virtual bool evaluateTangent(double const* const* parameters, double* residuals, double** jacobians) const = 0;
  virtual NoiseGroup rowGroup(int row) const = 0;
  bool Evaluate(double const* const* parameters, double* residuals, double** jacobians) const final;
};

/// How a pose residual is whitened: r = diag(s_r x3, s_t x3) * sqrt_information * e.
struct Whitening {
  Matrix6d sqrt_information = Matrix6d::Identity();
  const double* scale_rotation = nullptr;     // 1 / sigma, rad^-1 (or the covariance's factor)
  const double* scale_translation = nullptr;  // 1 / sigma, m^-1
  NoiseGroup group_rotation = NoiseGroup::RobotRotation;
  NoiseGroup group_translation = NoiseGroup::RobotTranslation;
};

/// The whitening of a pose by its own covariance C, all six rows in one group with one scale factor.
Whitening covarianceWhitening(const Matrix6d& covariance, const double* scale, NoiseGroup group);

/// A measured pose against one unknown pose block (robot poses; the stereo extrinsic's prior).
TangentCost* measuredPose(const Eigen::Isometry3d& measured, const Whitening& whitening);

/// Left camera: measured camera_T_target against parent_T_camera^-1 * parent_T_anchor * anchor_T_target,
/// blocks (parent_T_camera, anchor_T_target, base_T_effector); parent_T_anchor = base_T_effector^-1 for
/// eye_in_hand and base_T_effector for eye_on_base.
TangentCost* leftCamera(Setup setup, const Eigen::Isometry3d& measured, const Whitening& whitening);

/// Right camera: measured camera_right_T_target against left_T_right^-1 * (the left prediction), blocks
/// (parent_T_camera, anchor_T_target, base_T_effector, left_T_right).
TangentCost* rightCamera(Setup setup, const Eigen::Isometry3d& measured, const Whitening& whitening);

/// The predicted camera_T_target of one sample and its derivatives on the tangents of the blocks it is
/// formed from (H = parent_T_camera, F = anchor_T_target, B = base_T_effector, E = left_T_right).
struct Prediction {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  Matrix6d dH = Matrix6d::Zero(), dF = Matrix6d::Zero(), dB = Matrix6d::Zero(), dE = Matrix6d::Zero();
};
/// Left camera (E null) or right camera (through *E).
Prediction predictCamera(Setup setup, const Eigen::Isometry3d& H, const Eigen::Isometry3d& F,
                         const Eigen::Isometry3d& B, const Eigen::Isometry3d* E);

/// One detected corner against the projection of its target point through a sample's prediction, which
/// `prediction` points to (kept up to date by the refinement before every evaluation). Blocks (H, F, B) or
/// (H, F, B, E) for the right camera; 2 rows in NoiseGroup::Pixel, scaled by *scale (1 / sigma_px). The camera
/// model and the prediction must outlive the cost.
TangentCost* corner(const CameraModel& camera, const Eigen::Vector3d& target_point, const Eigen::Vector2d& measured,
                    const Prediction* prediction, bool right, const double* scale);

/// The inverse of leftJacobianSO3 (se3.h).
Eigen::Matrix3d inverseLeftJacobianSO3(const Eigen::Vector3d& rotation_vector);

/// Block value [qx, qy, qz, qw, tx, ty, tz] -> isometry (the quaternion normalised).
Eigen::Isometry3d poseOfBlock(const double* block);

}  // namespace pose_costs
}  // namespace handeye_ata
