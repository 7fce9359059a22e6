#include "handeye_ata/solvers/idq.h"

#include <Eigen/Eigenvalues>

#include "handeye_ata/solvers/common.h"

namespace handeye_ata {

SolverOutput solveIdq(const std::vector<Motion>& motions, const SolverOptions& /*options*/) {
  requireMotions(motions, "idq");
  // Real part:  L q = 0 (Eq. 9). Dual part:  L q' + L' q = 0, from a x = x b expanded in epsilon.
  Eigen::Matrix4d LtL = Eigen::Matrix4d::Zero();
  Eigen::Matrix4d LtLd = Eigen::Matrix4d::Zero();
  for (const auto& m : motions) {
    const Eigen::Vector4d a = quaternionWXYZ(m.A.linear());
    const Eigen::Vector4d b = quaternionWXYZ(m.B.linear());
    const Eigen::Matrix4d L = quaternionConstraint(a, b);                                 // Eq. 8
    const Eigen::Matrix4d Ld = quaternionConstraint(dualPart(m.A, a), dualPart(m.B, b));  // Eq. 8, dual parts
    LtL += L.transpose() * L;
    LtLd += L.transpose() * Ld;
  }
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix4d> eig(LtL);
  const Eigen::Vector4d q = eig.eigenvectors().col(0);
  // Least squares for q' restricted to the complement of q (the unit dual quaternion condition q.q' = 0),
  // the minimum-norm solution of the normal equations.
  const Eigen::Vector4d rhs = -LtLd * q;
  Eigen::Vector4d q_dual = Eigen::Vector4d::Zero();
  for (int k = 1; k < 4; ++k) {
    const Eigen::Vector4d e = eig.eigenvectors().col(k);
    q_dual += e * (e.dot(rhs) / eig.eigenvalues()(k));
  }

  SolverOutput out;
  out.camera_T_parent.linear() = Eigen::Quaterniond(q(0), q(1), q(2), q(3)).normalized().toRotationMatrix();
  out.camera_T_parent.translation() = translationFromDual(q, q_dual);
  return out;
}

}  // namespace handeye_ata
