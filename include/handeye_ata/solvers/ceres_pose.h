// Pose arithmetic on Ceres parameter blocks, templated for automatic differentiation.
// A pose block is 7 doubles [qx, qy, qz, qw, tx, ty, tz] (Eigen's quaternion storage order), on the
// manifold PoseManifold = unit quaternion x R^3.
#pragma once

#include <ceres/loss_function.h>
#include <ceres/manifold.h>
#include <ceres/problem.h>
#include <ceres/product_manifold.h>
#include <ceres/solver.h>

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

/// Joint covariance of the `kept` pose blocks of a solved problem, every other block marginalised, from
/// ceres::Covariance (Gauss-Newton at the solution, tangent space, robust loss applied). 6 rows and columns
/// per kept block, [rotation vector (rad); translation] on the block frame's parent axes, multiplied by
/// `scale`; unset when Ceres finds the problem rank deficient there.
std::optional<Eigen::MatrixXd> marginalCovariance(ceres::Problem& problem, const std::vector<double*>& kept,
                                                  double scale);

}  // namespace ceres_pose

struct RefineOutput;

namespace ceres_pose {

/// Solves a refinement problem with the settings both refinements share (tolerances 1e-14 so that exact
/// data stays exact, the iteration cap) on top of `options` (linear solver, ordering), and fills the
/// summary fields of `out`: costs, iterations, convergence, report (Ceres' full report when the
/// environment has HANDEYE_CERES_FULL_REPORT) and the reduced chi-square 2 cost / (residuals - parameters).
/// Returns whether there are more residuals than parameters, i.e. whether a covariance is defined.
bool solveRefinement(ceres::Problem& problem, ceres::Solver::Options options, int max_iterations, RefineOutput* out);

/// The loss of RefineOptions for a block of `size` residuals (nullptr for none): Ceres applies it to the
/// squared norm, so the switch point is scale * sqrt(size).
ceres::LossFunction* makeLoss(RobustLoss loss, double scale, int size);

}  // namespace ceres_pose
}  // namespace handeye_ata
