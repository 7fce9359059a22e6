// Pose arithmetic on Ceres parameter blocks, templated for automatic differentiation.
// A pose block is 7 doubles [qx, qy, qz, qw, tx, ty, tz] (Eigen's quaternion storage order), on the
// manifold PoseManifold = unit quaternion x R^3.
#pragma once

#include <ceres/loss_function.h>
#include <ceres/manifold.h>
#include <ceres/problem.h>
#include <ceres/product_manifold.h>

#include <Eigen/Geometry>
#include <array>
#include <cmath>
#include <optional>
#include <vector>

#include "handeye_ata/core/se3.h"
#include "handeye_ata/solvers/refine.h"

namespace handeye_ata {
namespace ceres_pose {

using PoseManifold = ceres::ProductManifold<ceres::EigenQuaternionManifold, ceres::EuclideanManifold<3>>;
using Block = std::array<double, 7>;

inline Block toBlock(const Eigen::Isometry3d& T) {
  const Eigen::Quaterniond q(T.linear());
  return {q.x(), q.y(), q.z(), q.w(), T.translation().x(), T.translation().y(), T.translation().z()};
}

inline Eigen::Isometry3d fromBlock(const Block& b) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::Quaterniond(b[3], b[0], b[1], b[2]).normalized().toRotationMatrix();
  T.translation() = Eigen::Vector3d(b[4], b[5], b[6]);
  return T;
}

template <typename T>
struct Pose {
  Eigen::Quaternion<T> q;
  Eigen::Matrix<T, 3, 1> t;

  static Pose fromParameters(const T* p) {
    Pose pose;
    pose.q = Eigen::Quaternion<T>(p[3], p[0], p[1], p[2]);
    pose.t = Eigen::Matrix<T, 3, 1>(p[4], p[5], p[6]);
    return pose;
  }
  static Pose fromIsometry(const Eigen::Isometry3d& iso) {
    Pose pose;
    pose.q = Eigen::Quaterniond(iso.linear()).template cast<T>();
    pose.t = iso.translation().template cast<T>();
    return pose;
  }
  Pose operator*(const Pose& o) const { return Pose{q * o.q, q * o.t + t}; }
  Pose inverse() const {
    const Eigen::Quaternion<T> qi = q.conjugate();
    return Pose{qi, -(qi * t)};
  }
};

/// Rotation vector of a unit quaternion, smooth at the identity (where the derivative is 2 / w).
template <typename T>
Eigen::Matrix<T, 3, 1> rotationVector(const Eigen::Quaternion<T>& q) {
  T w = q.w();
  Eigen::Matrix<T, 3, 1> v = q.vec();
  if (w < T(0)) {
    w = -w;
    v = -v;
  }
  using std::atan2;
  using std::sqrt;
  const T s2 = v.squaredNorm();
  if (s2 > T(1e-24)) {
    const T s = sqrt(s2);
    return v * (T(2) * atan2(s, w) / s);
  }
  return v * (T(2) / w);
}

/// The 6 residuals [rotvec / sigma_r; translation / sigma_t] of T_true^-1 T_measured (Eq. 26 model).
template <typename T>
void poseResidual(const Pose<T>& truth, const Pose<T>& measured, T sigma_r, T sigma_t, T* residual) {
  const Pose<T> d = truth.inverse() * measured;
  const Eigen::Matrix<T, 3, 1> r = rotationVector(d.q);
  for (int k = 0; k < 3; ++k) {
    residual[k] = r[k] / sigma_r;
    residual[3 + k] = d.t[k] / sigma_t;
  }
}

/// Covariance of one pose block of a solved problem as [rotation vector (rad); translation], both on the
/// block frame's parent axes, multiplied by `scale`; unset when Ceres finds it rank deficient.
std::optional<Matrix6d> blockCovariance(ceres::Problem& problem, double* block, double scale);

/// Joint covariance of several pose blocks (6 rows and columns per block, in the order given), same
/// convention as blockCovariance.
std::optional<Eigen::MatrixXd> jointCovariance(ceres::Problem& problem, const std::vector<double*>& blocks,
                                               double scale);

/// The loss of RefineOptions for a block of `size` residuals (nullptr for none): Ceres applies it to the
/// squared norm, so the switch point is scale * sqrt(size).
ceres::LossFunction* makeLoss(RobustLoss loss, double scale, int size);

}  // namespace ceres_pose
}  // namespace handeye_ata
