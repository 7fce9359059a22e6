#include "handeye_ata/solvers/common.h"

#include <Eigen/Eigenvalues>
#include <cmath>
#include <string>

#include "handeye_ata/core/error.h"
#include "handeye_ata/core/se3.h"

namespace handeye_ata {

Eigen::Vector4d quaternionWXYZ(const Eigen::Matrix3d& R) {
  const Eigen::Quaterniond q = canonicalQuaternion(R);
  return Eigen::Vector4d(q.w(), q.x(), q.y(), q.z());
}

Eigen::Matrix4d quaternionConstraint(const Eigen::Vector4d& a, const Eigen::Vector4d& b) {
  // Eq. 8: [a0 - b0, -(a - b)^T; a - b, [a + b]_x + (a0 - b0) I3]
  const double d0 = a(0) - b(0);
  const Eigen::Vector3d dv = a.tail<3>() - b.tail<3>();
  const Eigen::Vector3d sv = a.tail<3>() + b.tail<3>();
  Eigen::Matrix4d K;
  K(0, 0) = d0;
  K.block<1, 3>(0, 1) = -dv.transpose();
  K.block<3, 1>(1, 0) = dv;
  K.block<3, 3>(1, 1) = skew(sv) + d0 * Eigen::Matrix3d::Identity();
  return K;
}

Eigen::Matrix3d rotationFromNullVector(const Eigen::Matrix4d& MtM) {
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix4d> eig(MtM);
  const Eigen::Vector4d x = eig.eigenvectors().col(0);  // eigenvalues ascending
  return Eigen::Quaterniond(x(0), x(1), x(2), x(3)).normalized().toRotationMatrix();
}

Eigen::Vector3d solveTranslation(const std::vector<Motion>& motions, const Eigen::Matrix3d& R_X) {
  // Normal equations of the stacked Eq. 6 rows; 3x3, well conditioned when rotation axes differ.
  Eigen::Matrix3d N = Eigen::Matrix3d::Zero();
  Eigen::Vector3d r = Eigen::Vector3d::Zero();
  for (const auto& m : motions) {
    const Eigen::Matrix3d C = m.A.linear() - Eigen::Matrix3d::Identity();
    const Eigen::Vector3d d = R_X * m.B.translation() - m.A.translation();
    N += C.transpose() * C;
    r += C.transpose() * d;
  }
  return N.ldlt().solve(r);
}

double motionLengthScale(const std::vector<Motion>& motions) {
  double sum = 0.0;
  for (const auto& m : motions) sum += m.A.translation().squaredNorm() + m.B.translation().squaredNorm();
  const double scale = motions.empty() ? 0.0 : std::sqrt(sum / (2.0 * motions.size()));
  return scale > 0.0 && std::isfinite(scale) ? scale : 1.0;
}

void requireMotions(const std::vector<Motion>& motions, const char* method) {
  if (motions.size() < 2) {
    throw HandEyeError(std::string(method) + " needs at least 2 motions with rotation, got " +
                       std::to_string(motions.size()));
  }
}

}  // namespace handeye_ata

namespace handeye_ata {

Eigen::Vector4d quaternionProduct(const Eigen::Vector4d& a, const Eigen::Vector4d& b) {
  Eigen::Vector4d r;
  r(0) = a(0) * b(0) - a.tail<3>().dot(b.tail<3>());
  r.tail<3>() = a(0) * b.tail<3>() + b(0) * a.tail<3>() + a.tail<3>().cross(b.tail<3>());
  return r;
}

Eigen::Vector4d dualPart(const Eigen::Isometry3d& T, const Eigen::Vector4d& q) {
  const Eigen::Vector4d t(0.0, T.translation().x(), T.translation().y(), T.translation().z());
  return 0.5 * quaternionProduct(t, q);
}

Eigen::Vector3d translationFromDual(const Eigen::Vector4d& q, const Eigen::Vector4d& q_dual) {
  const Eigen::Vector4d q_conj(q(0), -q(1), -q(2), -q(3));
  return 2.0 * quaternionProduct(q_dual, q_conj).tail<3>();
}

}  // namespace handeye_ata
