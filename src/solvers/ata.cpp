#include "handeye_ata/solvers/ata.h"

#include <cmath>

#include "handeye_ata/core/se3.h"
#include "handeye_ata/solvers/common.h"

namespace handeye_ata {

namespace {

Eigen::Vector4d pure(const Eigen::Vector3d& v) { return Eigen::Vector4d(0.0, v.x(), v.y(), v.z()); }

}  // namespace

SolverOutput solveAta(const std::vector<Motion>& motions, const SolverOptions& options) {
  requireMotions(motions, "ata");
  // Everything an iteration needs is a fixed function of sums over the motions, computed once here, so an
  // iteration costs the same for 10 or 10000 motions:
  //  - Eq. 9:  K^T K summed, constant.
  //  - Eq. 16: K(u, v_B) with u = v_A - [t_X]_x w_A = v_A + [w_A]_x t_X is affine in t_X, because Eq. 8's
  //            matrix is linear in its two quaternions: K16(t) = G0 + sum_k t_k G_k, G0 = K(v_A, v_B),
  //            G_k = K(w_A x e_k, 0). Its normal matrix is a quadratic in t_X with coefficients
  //            S00 = sum G0^T G0, S0k = sum G0^T G_k, Skl = sum G_k^T G_l.
  //  - Eq. 17: sum [w_A]_x^T [w_A]_x is constant, and the right-hand side sum [w_A]_x^T (R v_B - v_A) is
  //            linear in the entries of R: sum_ij R_ij c_ij - d with c_ij = sum [w_A]_x^T e_i v_B,j.
  Eigen::Matrix4d KtK = Eigen::Matrix4d::Zero(), S00 = Eigen::Matrix4d::Zero();
  Eigen::Matrix4d S0[3], S[3][3];
  for (int k = 0; k < 3; ++k) {
    S0[k].setZero();
    for (int l = 0; l < 3; ++l) S[k][l].setZero();
  }
  Eigen::Matrix3d N17 = Eigen::Matrix3d::Zero();
  Eigen::Vector3d d17 = Eigen::Vector3d::Zero();
  Eigen::Matrix<double, 3, 9> C17 = Eigen::Matrix<double, 3, 9>::Zero();  // column 3 i + j holds c_ij
  for (const auto& m : motions) {
    const Eigen::Matrix4d K8 = quaternionConstraint(quaternionWXYZ(m.A.linear()), quaternionWXYZ(m.B.linear()));  // Eq. 8
    KtK += K8.transpose() * K8;
    const Vector6d xa = logSE3(m.A), xb = logSE3(m.B);
    const Eigen::Vector3d w_A = xa.head<3>(), v_A = xa.tail<3>(), v_B = xb.tail<3>();
    const Eigen::Matrix4d G0 = quaternionConstraint(pure(v_A), pure(v_B));
    Eigen::Matrix4d G[3];
    for (int k = 0; k < 3; ++k) G[k] = quaternionConstraint(pure(w_A.cross(Eigen::Vector3d::Unit(k))), Eigen::Vector4d::Zero());
    S00 += G0.transpose() * G0;
    for (int k = 0; k < 3; ++k) {
      S0[k] += G0.transpose() * G[k];
      for (int l = 0; l < 3; ++l) S[k][l] += G[k].transpose() * G[l];
    }
    const Eigen::Matrix3d Wt = skew(w_A).transpose();
    N17 += Wt * skew(w_A);
    d17 += Wt * v_A;
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) C17.col(3 * i + j) += Wt.col(i) * v_B(j);
  }
  const auto N17_ldlt = N17.ldlt();
  const double scale = motionLengthScale(motions);
  const double w_length_scale = options.ata_twist_weight / scale;  // AtaWeighting::LengthScale

  Eigen::Isometry3d X = options.initial_camera_T_parent.value_or(Eigen::Isometry3d::Identity());
  SolverOutput out;
  out.converged = false;
  int stable = 0;
  for (int it = 1; it <= options.ata_max_iterations; ++it) {
    // Rotation step: Eq. 9 stacked with Eq. 16 at the current translation.
    const Eigen::Vector3d t = X.translation();
    Eigen::Matrix4d M16 = S00;
    for (int k = 0; k < 3; ++k) {
      M16 += t(k) * (S0[k] + S0[k].transpose());
      for (int l = 0; l < 3; ++l) M16 += t(k) * t(l) * S[k][l];
    }
    // Weight of the Eq. 16 block (see ata.h): the ratio of the two blocks' residual levels at the current
    // estimate. When either is exactly zero (noise-free data) any weight gives the same answer.
    const Eigen::Vector4d x = quaternionWXYZ(X.linear());
    double w2 = w_length_scale * w_length_scale;
    if (options.ata_weighting == AtaWeighting::Residual) {
      const double e8 = x.dot(KtK * x), e16 = x.dot(M16 * x);
      if (e16 > 0.0 && e8 > 0.0) w2 = options.ata_twist_weight * options.ata_twist_weight * e8 / e16;
    }
    const Eigen::Matrix3d R = rotationFromNullVector(KtK + w2 * M16);

    // Translation step: Eq. 17, [w_A]_x t_X = R_X v_B - v_A, in least squares.
    const Eigen::Matrix<double, 9, 1> r = Eigen::Map<const Eigen::Matrix<double, 9, 1>>(
        Eigen::Matrix3d(R.transpose()).data());  // R_ij at index 3 i + j
    const Eigen::Vector3d tX = N17_ldlt.solve(C17 * r - d17);

    const double d_rot = rotationAngle(R * X.linear().transpose());
    const double d_trans = (tX - X.translation()).norm() / scale;
    X.linear() = R;
    X.translation() = tX;
    out.iterations = it;

    stable = (d_rot < options.ata_tolerance && d_trans < options.ata_tolerance) ? stable + 1 : 0;
    if (stable >= options.ata_stable_iterations) {
      out.converged = true;
      break;
    }
  }
  out.camera_T_parent = X;
  return out;
}

}  // namespace handeye_ata
