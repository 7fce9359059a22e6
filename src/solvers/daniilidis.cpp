#include "handeye_ata/solvers/daniilidis.h"

#include <Eigen/Eigenvalues>
#include <cmath>

#include "handeye_ata/core/error.h"
#include "handeye_ata/core/se3.h"
#include "handeye_ata/solvers/common.h"

namespace handeye_ata {

namespace {
using Vector8d = Eigen::Matrix<double, 8, 1>;
using Matrix8d = Eigen::Matrix<double, 8, 8>;
}  // namespace

SolverOutput solveDaniilidis(const std::vector<Motion>& motions, const SolverOptions& /*options*/) {
  requireMotions(motions, "daniilidis");
  // Per motion, the vector rows of a x = x b and of its dual part (the scalar rows vanish by the screw
  // congruence theorem), over x = (q, q'):
  //   [a - b,    [a + b]_x,    0,     0        ]
  //   [a' - b',  [a' + b']_x,  a - b, [a + b]_x]
  Matrix8d TtT = Matrix8d::Zero();
  for (const auto& m : motions) {
    const Eigen::Vector4d a = quaternionWXYZ(m.A.linear());
    const Eigen::Vector4d b = quaternionWXYZ(m.B.linear());
    const Eigen::Vector4d ad = dualPart(m.A, a);
    const Eigen::Vector4d bd = dualPart(m.B, b);
    Eigen::Matrix<double, 6, 8> S = Eigen::Matrix<double, 6, 8>::Zero();
    S.block<3, 1>(0, 0) = a.tail<3>() - b.tail<3>();
    S.block<3, 3>(0, 1) = skew(a.tail<3>() + b.tail<3>());
    S.block<3, 1>(3, 0) = ad.tail<3>() - bd.tail<3>();
    S.block<3, 3>(3, 1) = skew(ad.tail<3>() + bd.tail<3>());
    S.block<3, 1>(3, 4) = a.tail<3>() - b.tail<3>();
    S.block<3, 3>(3, 5) = skew(a.tail<3>() + b.tail<3>());
    TtT += S.transpose() * S;
  }
  Eigen::SelfAdjointEigenSolver<Matrix8d> eig(TtT);
  const Vector8d v1 = eig.eigenvectors().col(0);
  const Vector8d v2 = eig.eigenvectors().col(1);
  const Eigen::Vector4d u1 = v1.head<4>(), w1 = v1.tail<4>();
  const Eigen::Vector4d u2 = v2.head<4>(), w2 = v2.tail<4>();

  // x = l1 v1 + l2 v2 with q.q' = 0 and |q| = 1. The first is quadratic in s = l1 / l2 (or its inverse,
  // whichever keeps the leading coefficient away from zero).
  const double c11 = u1.dot(w1), c12 = u1.dot(w2) + u2.dot(w1), c22 = u2.dot(w2);
  const bool in_s = std::abs(c11) >= std::abs(c22);
  const double qa = in_s ? c11 : c22, qb = c12, qc = in_s ? c22 : c11;
  if (std::abs(qa) < 1e-300) throw HandEyeError("daniilidis: degenerate null space (parallel rotation axes?)");
  const double disc = std::sqrt(std::max(0.0, qb * qb - 4.0 * qa * qc));
  double best_norm = -1.0;
  Vector8d best = Vector8d::Zero();
  for (const double root : {(-qb + disc) / (2.0 * qa), (-qb - disc) / (2.0 * qa)}) {
    const Vector8d x = in_s ? Vector8d(root * v1 + v2) : Vector8d(v1 + root * v2);
    const double n2 = x.head<4>().squaredNorm();
    if (n2 > best_norm) {
      best_norm = n2;
      best = x / std::sqrt(n2);
    }
  }
  const Eigen::Vector4d q = best.head<4>();
  const Eigen::Vector4d q_dual = best.tail<4>();

  SolverOutput out;
  out.camera_T_parent.linear() = Eigen::Quaterniond(q(0), q(1), q(2), q(3)).normalized().toRotationMatrix();
  out.camera_T_parent.translation() = translationFromDual(q, q_dual);
  return out;
}

}  // namespace handeye_ata
