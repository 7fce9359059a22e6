#include "handeye_ata/solvers/park.h"

#include <Eigen/SVD>

#include "handeye_ata/core/error.h"
#include "handeye_ata/core/se3.h"
#include "handeye_ata/solvers/common.h"

namespace handeye_ata {

SolverOutput solvePark(const std::vector<Motion>& motions, const SolverOptions& /*options*/) {
  requireMotions(motions, "park");
  // alpha = R_X beta for every motion (the first rows of Eq. 13). With M^T = U S V^T,
  // (M^T M)^(-1/2) M^T = U V^T, so the SVD gives Park's formula without forming the inverse square root,
  // and it stays defined with only two independent axes (rank-2 M), where the formula is singular.
  Eigen::Matrix3d Mt = Eigen::Matrix3d::Zero();
  for (const auto& m : motions) {
    Mt += logSO3(m.A.linear()) * logSO3(m.B.linear()).transpose();
  }
  Eigen::JacobiSVD<Eigen::Matrix3d> svd(Mt, Eigen::ComputeFullU | Eigen::ComputeFullV);
  const Eigen::Vector3d s = svd.singularValues();
  if (!(s(1) > 1e-12 * s(0))) {
    throw HandEyeError("park: the motions' rotation axes are all parallel");
  }
  Eigen::Matrix3d D = Eigen::Matrix3d::Identity();
  D(2, 2) = (svd.matrixU() * svd.matrixV().transpose()).determinant() < 0.0 ? -1.0 : 1.0;

  SolverOutput out;
  out.camera_T_parent.linear() = svd.matrixU() * D * svd.matrixV().transpose();
  out.camera_T_parent.translation() = solveTranslation(motions, out.camera_T_parent.linear());  // Eq. 6
  return out;
}

}  // namespace handeye_ata
