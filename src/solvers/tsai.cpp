#include "handeye_ata/solvers/tsai.h"

#include <cmath>

#include "handeye_ata/core/se3.h"
#include "handeye_ata/solvers/common.h"

namespace handeye_ata {

namespace {
// Modified Rodrigues vector 2 sin(theta / 2) n of a rotation.
Eigen::Vector3d modifiedRodrigues(const Eigen::Matrix3d& R) {
  const Eigen::Vector3d w = logSO3(R);
  const double theta = w.norm();
  if (theta < 1e-15) return w;
  return 2.0 * std::sin(0.5 * theta) * w / theta;
}
}  // namespace

SolverOutput solveTsai(const std::vector<Motion>& motions, const SolverOptions& /*options*/) {
  requireMotions(motions, "tsai");
  // R_A = R_X R_B R_X^T maps the axis of B onto the axis of A, so with the Gibbs vector
  // g = tan(theta_X / 2) n_X:  P_A - P_B = g x (P_A + P_B), i.e. [P_A + P_B]_x g = P_B - P_A.
  Eigen::Matrix3d N = Eigen::Matrix3d::Zero();
  Eigen::Vector3d r = Eigen::Vector3d::Zero();
  for (const auto& m : motions) {
    const Eigen::Vector3d pa = modifiedRodrigues(m.A.linear());
    const Eigen::Vector3d pb = modifiedRodrigues(m.B.linear());
    const Eigen::Matrix3d S = skew(pa + pb);
    N += S.transpose() * S;
    r += S.transpose() * (pb - pa);
  }
  const Eigen::Vector3d g = N.ldlt().solve(r);
  const double gn = g.norm();
  const Eigen::Vector3d w = gn < 1e-15 ? Eigen::Vector3d(2.0 * g) : Eigen::Vector3d(2.0 * std::atan(gn) * g / gn);

  SolverOutput out;
  out.camera_T_parent.linear() = expSO3(w);
  out.camera_T_parent.translation() = solveTranslation(motions, out.camera_T_parent.linear());  // Eq. 6
  return out;
}

}  // namespace handeye_ata
