#include "handeye_ata/solvers/ceres_pose.h"

#include <ceres/covariance.h>

#include <cstdlib>

#include "handeye_ata/solvers/refine.h"

namespace handeye_ata {
namespace ceres_pose {

std::optional<Eigen::MatrixXd> marginalCovariance(ceres::Problem& problem, const std::vector<double*>& kept,
                                                  double scale) {
  ceres::Covariance::Options options;
  options.algorithm_type = ceres::SPARSE_QR;  // the robot pose blocks make J large but block-sparse
  ceres::Covariance covariance(options);
  std::vector<std::pair<const double*, const double*>> pairs;
  for (size_t i = 0; i < kept.size(); ++i)
    for (size_t j = i; j < kept.size(); ++j) pairs.emplace_back(kept[i], kept[j]);
  if (!covariance.Compute(pairs, &problem)) return std::nullopt;
  const int n = 6 * static_cast<int>(kept.size());
  Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> tangent(n, n);
  const std::vector<const double*> blocks(kept.begin(), kept.end());
  if (!covariance.GetCovarianceMatrixInTangentSpace(blocks, tangent.data())) return std::nullopt;
  // EigenQuaternionManifold's tangent d turns q by 2|d| about d on the parent axes; the translation tangent
  // is the translation itself.
  Eigen::VectorXd jacobian(n);
  for (int i = 0; i < n; ++i) jacobian(i) = (i % 6) < 3 ? 2.0 : 1.0;
  return Eigen::MatrixXd(scale * jacobian.asDiagonal() * tangent * jacobian.asDiagonal());
}

bool solveRefinement(ceres::Problem& problem, ceres::Solver::Options options, int max_iterations, RefineOutput* out) {
  options.max_num_iterations = max_iterations;
  options.function_tolerance = 1e-14;
  options.gradient_tolerance = 1e-14;
  options.parameter_tolerance = 1e-14;
  ceres::Solver::Summary summary;
  ceres::Solve(options, &problem, &summary);
  out->initial_cost = summary.initial_cost;
  out->final_cost = summary.final_cost;
  out->iterations = static_cast<int>(summary.iterations.size()) - 1;
  out->converged = summary.termination_type == ceres::CONVERGENCE;
  out->report = std::getenv("HANDEYE_CERES_FULL_REPORT") ? summary.FullReport() : summary.BriefReport();
  const int dof = summary.num_residuals_reduced - summary.num_effective_parameters_reduced;
  out->reduced_chi2 = dof > 0 ? 2.0 * summary.final_cost / dof : 0.0;
  return dof > 0;
}

ceres::LossFunction* makeLoss(RobustLoss loss, double scale, int size) {
  const double a = scale * std::sqrt(static_cast<double>(size));
  switch (loss) {
    case RobustLoss::None:
      return nullptr;
    case RobustLoss::Huber:
      return new ceres::HuberLoss(a);
    case RobustLoss::Cauchy:
      return new ceres::CauchyLoss(a);
  }
  return nullptr;
}

}  // namespace ceres_pose
}  // namespace handeye_ata
