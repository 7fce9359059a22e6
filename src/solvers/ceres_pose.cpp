#include "handeye_ata/solvers/ceres_pose.h"

#include <ceres/crs_matrix.h>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>

namespace handeye_ata {
namespace ceres_pose {

std::optional<Eigen::MatrixXd> marginalCovariance(ceres::Problem& problem, const std::vector<double*>& eliminated,
                                                  const std::vector<double*>& kept, double scale) {
  ceres::Problem::EvaluateOptions eo;
  eo.parameter_blocks = eliminated;
  eo.parameter_blocks.insert(eo.parameter_blocks.end(), kept.begin(), kept.end());
  ceres::CRSMatrix J;
  if (!problem.Evaluate(eo, nullptr, nullptr, nullptr, &J)) return std::nullopt;
  const int nr = 6 * static_cast<int>(eliminated.size()), nk = 6 * static_cast<int>(kept.size());
  if (J.num_cols != nr + nk) return std::nullopt;
  std::vector<Matrix6d> A(eliminated.size(), Matrix6d::Zero());
  Eigen::MatrixXd B = Eigen::MatrixXd::Zero(nr, nk), C = Eigen::MatrixXd::Zero(nk, nk);
  Vector6d a;
  Eigen::VectorXd k(nk);
  for (int row = 0; row < J.num_rows; ++row) {
    // Each residual touches at most one eliminated block.
    int block = -1;
    a.setZero();
    k.setZero();
    for (int e = J.rows[row]; e < J.rows[row + 1]; ++e) {
      const int col = J.cols[e];
      if (col < nr) {
        block = col / 6;
        a(col % 6) = J.values[e];
      } else {
        k(col - nr) = J.values[e];
      }
    }
    C.selfadjointView<Eigen::Lower>().rankUpdate(k);
    if (block >= 0) {
      A[block] += a * a.transpose();
      B.middleRows<6>(6 * block) += a * k.transpose();
    }
  }
  Eigen::MatrixXd S = C.selfadjointView<Eigen::Lower>();
  for (size_t i = 0; i < eliminated.size(); ++i) {
    const Eigen::LDLT<Matrix6d> ldlt(A[i]);
    if (ldlt.info() != Eigen::Success || !(ldlt.vectorD().minCoeff() > 0.0)) return std::nullopt;
    const auto Bi = B.middleRows<6>(6 * i);
    S.noalias() -= Bi.transpose() * ldlt.solve(Bi);
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(S);
  const Eigen::VectorXd l = eig.eigenvalues();
  if (!(l.minCoeff() > 1e-14 * l.maxCoeff())) return std::nullopt;
  const Eigen::MatrixXd tangent = eig.eigenvectors() * l.cwiseInverse().asDiagonal() * eig.eigenvectors().transpose();
  Eigen::VectorXd jacobian(nk);
  // EigenQuaternionManifold's tangent d turns q by 2|d| about d on the parent axes; the translation tangent
  // is the translation itself.
  for (int i = 0; i < nk; ++i) jacobian(i) = (i % 6) < 3 ? 2.0 : 1.0;
  return Eigen::MatrixXd(scale * jacobian.asDiagonal() * tangent * jacobian.asDiagonal());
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
