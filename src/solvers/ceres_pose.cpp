#include "handeye_ata/solvers/ceres_pose.h"

#include <ceres/covariance.h>

namespace handeye_ata {
namespace ceres_pose {

std::optional<Eigen::MatrixXd> jointCovariance(ceres::Problem& problem, const std::vector<double*>& blocks,
                                               double scale) {
  ceres::Covariance::Options options;
  options.algorithm_type = ceres::SPARSE_QR;
  ceres::Covariance covariance(options);
  std::vector<std::pair<const double*, const double*>> pairs;
  for (size_t a = 0; a < blocks.size(); ++a)
    for (size_t b = a; b < blocks.size(); ++b) pairs.emplace_back(blocks[a], blocks[b]);
  if (!covariance.Compute(pairs, &problem)) return std::nullopt;
  const int n = 6 * static_cast<int>(blocks.size());
  // Ceres writes the joint matrix row-major; it is symmetric, so the column-major buffer reads the same.
  Eigen::MatrixXd tangent(n, n);
  const std::vector<const double*> cblocks(blocks.begin(), blocks.end());
  if (!covariance.GetCovarianceMatrixInTangentSpace(cblocks, tangent.data())) return std::nullopt;
  // EigenQuaternionManifold's tangent d moves q to [cos|d|, sin|d| d/|d|] * q: a rotation by 2|d| about d
  // on the parent axes; the translation tangent is the translation itself.
  Eigen::VectorXd jacobian(n);
  for (int k = 0; k < n; ++k) jacobian(k) = (k % 6) < 3 ? 2.0 : 1.0;
  return Eigen::MatrixXd(scale * jacobian.asDiagonal() * tangent * jacobian.asDiagonal());
}

std::optional<Matrix6d> blockCovariance(ceres::Problem& problem, double* block, double scale) {
  const auto joint = jointCovariance(problem, {block}, scale);
  if (!joint) return std::nullopt;
  return Matrix6d(*joint);
}

ceres::LossFunction* makeLoss(RobustLoss loss, double scale, int size) {
  const double a = scale * std::sqrt(static_cast<double>(size));
  switch (loss) {
    case RobustLoss::None: return nullptr;
    case RobustLoss::Huber: return new ceres::HuberLoss(a);
    case RobustLoss::Cauchy: return new ceres::CauchyLoss(a);
  }
  return nullptr;
}

}  // namespace ceres_pose
}  // namespace handeye_ata
