// The residuals of the errors-in-variables refinements (refine.h) as Ceres cost functions with analytic
// Jacobians.
//
// A pose residual is the Eq. 26 noise of one measured pose against its prediction T_p, whitened:
//   D = T_p^-1 T_m,  e = [log(R_D); t_D],  r = diag(s_r, s_r, s_r, s_t, s_t, s_t) L e
// with L the square-root information of the pose's own covariance (L^T L = C^-1; the identity without one)
// and s_r, s_t the current 1 / sigma of its noise groups (read through pointers, so that the variance
// components can change them between solves). In general r = diag(s_1 ... s_6) L e with a scale and a noise
// group per row: a plain camera pose's rows are in PnP's terms (pnpWhitening), L = diag(I, R_m) turning the
// translation part onto the camera's axes, with its own group for the target's normal and the optical axis. A corner
// residual is r = s_px (project(T_p X) - u_measured). Pose blocks are 7 doubles [qx, qy, qz, qw, tx, ty, tz] on
// ceres_pose::PoseManifold. Derivatives are taken for a perturbation of each block R -> exp(w) R, t -> t + dt (w on the
// parent axes), then chained through the products that form T_p:
//   T = A B:  d(T) = [I 0; -[R_A t_B]_x I] d(A)   and   d(T) = [R_A 0; 0 R_A] d(B)
//   T = A^-1: d(T) = [-R_A^T 0; -R_A^T [t_A]_x -R_A^T] d(A)
//   e:        de/dw_p = [-J_l^-1(log R_D) R_p^T; R_p^T [t_m - t_p]_x],  de/dt_p = [0; -R_p^T]
//   p = T X:  dp/dw = -[R X]_x,  dp/dt = I
// with J_l the left Jacobian of SO(3). Ceres multiplies the Jacobian it is given (over the 7 stored
// numbers) by the manifold's PlusJacobian P (7 x 6, orthonormal columns, the quaternion tangent d turning
// by 2 d); handing it J_tangent * diag(2, 2, 2, 1, 1, 1) * P^T therefore yields exactly J_tangent.
// A block that is not a pose (the camera model's numbers, 2 doubles each) is Euclidean: its tangent is itself.
#pragma once

#include <ceres/cost_function.h>

#include <Eigen/Geometry>
#include <array>
#include <vector>

#include "handeye_ata/core/noise.h"
#include "handeye_ata/core/projection.h"
#include "handeye_ata/core/se3.h"
#include "handeye_ata/core/types.h"

namespace handeye_ata {
namespace pose_costs {

/// A cost whose Jacobians are also available on the tangent spaces [w; dt] of its pose blocks (what the
/// variance components and the covariance work on), with the noise group of each residual row.
class TangentCost : public ceres::CostFunction {
 public:
  static constexpr int kMaxRows = 6;
  static constexpr int kMaxBlocks = 8;
  /// residuals, and for every non-null jacobians[k] the row-major (rows x 6) derivative on block k's tangent
  /// (rows x its size for a block that is not a pose).
  virtual bool evaluateTangent(double const* const* parameters, double* residuals, double** jacobians) const = 0;
  virtual NoiseGroup rowGroup(int row) const = 0;
  bool Evaluate(double const* const* parameters, double* residuals, double** jacobians) const final;
};

/// How a pose residual is whitened: r = diag(scale[0] ... scale[5]) * sqrt_information * e, row k in group[k].
struct Whitening {
  Matrix6d sqrt_information = Matrix6d::Identity();
  std::array<const double*, 6> scale{};  // 1 / sigma per row: rad^-1, m^-1 (or the covariance's factor)
  std::array<NoiseGroup, 6> group{};
};

/// Rows 0-2 scaled by *scale_rotation in `rotation`, rows 3-5 by *scale_translation in `translation`.
Whitening uniformWhitening(const double* scale_rotation, NoiseGroup rotation, const double* scale_translation,
                           NoiseGroup translation);

/// The whitening of a pose by its own covariance C, all six rows in one group with one scale factor.
Whitening covarianceWhitening(const Matrix6d& covariance, const double* scale, NoiseGroup group);

/// A plain camera pose in PnP's terms, for its measured camera_T_target: rows 0-1 the rotation about the target's
/// in-plane axes (CameraRotation), row 2 about its normal (CameraRotationNormal), rows 3-4 the translation across
/// the camera's optical axis (CameraTranslation), row 5 along it (CameraTranslationAxial). The translation part
/// is turned onto the camera's axes by the measured rotation (R_m R_p^T dt = dt to first order in the noise).
/// `scale_of_group` points to 1 / sigma of every group, indexed by NoiseGroup.
Whitening pnpWhitening(const Eigen::Isometry3d& measured, const double* scale_of_group);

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

/// The row group of a prior with a fixed sigma (the camera model's): weighted as it is, in no noise group.
constexpr NoiseGroup kFixedPrior = static_cast<NoiseGroup>(-1);

/// The camera model a corner projects with: the numbers of the camera file (projection.h) where fixed, and its
/// estimated blocks, each of 2 doubles, in this order: focal (fx, fy), principal point (cx, cy), radial (k1, k2).
enum ModelBlock { kFocal = 0, kPrincipalPoint = 1, kRadial = 2 };
constexpr int kModelBlocks = 3;
struct CornerModel {
  Intrinsics fixed;
  std::array<bool, kModelBlocks> estimated = {false, false, false};  // each an extra parameter block, in order
};

/// A corner whose camera model has estimated blocks: blocks (H, F, B[, E]) then one per estimated block.
TangentCost* corner(const CornerModel& model, const Eigen::Vector3d& target_point, const Eigen::Vector2d& measured,
                    const Prediction* prediction, bool right, const double* scale);

/// (value - prior) / sigma on one 2-double block, in kFixedPrior rows.
TangentCost* blockPrior(const Eigen::Vector2d& prior, const Eigen::Vector2d& sigma);

/// The 2 numbers of a model block from intrinsics, and back.
Eigen::Vector2d modelBlockOf(const Intrinsics& intrinsics, ModelBlock block);
void setModelBlock(ModelBlock block, const double* value, Intrinsics* intrinsics);

/// The inverse of leftJacobianSO3 (se3.h).
Eigen::Matrix3d inverseLeftJacobianSO3(const Eigen::Vector3d& rotation_vector);

/// Block value [qx, qy, qz, qw, tx, ty, tz] -> isometry (the quaternion normalised).
Eigen::Isometry3d poseOfBlock(const double* block);

}  // namespace pose_costs
}  // namespace handeye_ata
