#include "handeye_ata/solvers/ceres_pose.h"

#include <ceres/covariance.h>

namespace handeye_ata {
namespace ceres_pose {

std::optional<Matrix6d> blockCovariance(ceres::Problem& problem, double* block, double scale) {
  ceres::Covariance::Options options;
  options.algorithm_type = ceres::SPARSE_QR;
  ceres::Covariance covariance(options);
  const std::vector<std::pair<const double*, const double*>> blocks = {{block, block}};
  if (!covariance.Compute(blocks, &problem)) return std::nullopt;
  Matrix6d tangent;
  if (!covariance.GetCovarianceMatrixInTangentSpace({block}, tangent.data())) return std::nullopt;
  // EigenQuaternionManifold's tangent d moves q to [cos|d|, sin|d| d/|d|] * q: a rotation by 2|d| about d
  // on the parent axes; the translation tangent is the translation itself.
  Vector6d jacobian;
  jacobian << 2.0, 2.0, 2.0, 1.0, 1.0, 1.0;
  return Matrix6d(scale * jacobian.asDiagonal() * tangent * jacobian.asDiagonal());
}

}  // namespace ceres_pose
}  // namespace handeye_ata
