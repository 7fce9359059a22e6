#include "handeye_ata/solvers/ata.h"

#include <array>
#include <cmath>

#include "handeye_ata/core/se3.h"
#include "handeye_ata/solvers/common.h"

namespace handeye_ata {

namespace {

Eigen::Vector4d pure(const Eigen::Vector3d& v) { return Eigen::Vector4d(0.0, v.x(), v.y(), v.z()); }

// The canonical unit quaternion [w, x, y, z] (w >= 0) of a motion's rotation and its twist [omega; v]
// (Eqs. 33-36), from one quaternion: the log is read off it and V^-1 is applied in closed form.
struct Terms {
  Eigen::Vector4d q;
  Eigen::Vector3d w, v;
};

Terms terms(const Eigen::Isometry3d& T) {
  Terms out;
  out.q = quaternionWXYZ(T.linear());
  const Eigen::Vector3d u = out.q.tail<3>();
  const double s = u.norm();
  const double theta = 2.0 * std::atan2(s, out.q(0));
  out.w = s < 1e-15 ? Eigen::Vector3d(2.0 * u) : Eigen::Vector3d(u * (theta / s));
  // V^-1 = I - W/2 + c W^2,  c = (1 - theta sin(theta) / (2 (1 - cos(theta)))) / theta^2.
  double c;
  if (theta < 1e-4) {
    const double t2 = theta * theta;
    c = 1.0 / 12.0 + t2 / 720.0;
  } else {
    c = (1.0 - theta * std::sin(theta) / (2.0 * (1.0 - std::cos(theta)))) / (theta * theta);
  }
  const Eigen::Vector3d t = T.translation();
  const Eigen::Vector3d wt = out.w.cross(t);
  out.v = t - 0.5 * wt + c * out.w.cross(wt);
  return out;
}

// Eq. 8's matrix is linear in its two quaternions: K(a, b) = sum_m c_m E_m over c = [a; b].
std::array<Eigen::Matrix4d, 8> eq8Basis() {
  std::array<Eigen::Matrix4d, 8> E;
  for (int m = 0; m < 8; ++m) {
    Eigen::Matrix<double, 8, 1> c = Eigen::Matrix<double, 8, 1>::Zero();
    c(m) = 1.0;
    E[m] = quaternionConstraint(c.head<4>(), c.tail<4>());
  }
  return E;
}

// Sums of the outer products of the motions' coefficient vectors c = [q_A; q_B] (Eq. 9) and
// y = [v_A; v_B; w_A] (Eqs. 16-17): every matrix an iteration needs is linear in them (see solveAta).
struct MotionMoments {
  Eigen::Matrix<double, 8, 8> Cc = Eigen::Matrix<double, 8, 8>::Zero();
  Eigen::Matrix<double, 9, 9> Y = Eigen::Matrix<double, 9, 9>::Zero();
};

MotionMoments motionMoments(const std::vector<Motion>& motions) {
  MotionMoments out;
  const Eigen::Isometry3d* previous_B = nullptr;
  Terms tb{Eigen::Vector4d::Zero(), Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()};
  for (const auto& m : motions) {
    const Terms ta = terms(m.A);
    // The stereo motion sets repeat each robot motion four times in a row (motions.h).
    if (!previous_B || !(previous_B->matrix() == m.B.matrix())) tb = terms(m.B);
    previous_B = &m.B;
    Eigen::Matrix<double, 8, 1> c;
    c << ta.q, tb.q;
    Eigen::Matrix<double, 9, 1> y;
    y << ta.v, tb.v, ta.w;
    out.Cc.selfadjointView<Eigen::Lower>().rankUpdate(c);
    out.Y.selfadjointView<Eigen::Lower>().rankUpdate(y);
  }
  out.Cc = out.Cc.selfadjointView<Eigen::Lower>();
  out.Y = out.Y.selfadjointView<Eigen::Lower>();
  return out;
}

// The rotation step's matrices: Eq. 9's constant normal matrix KtK, and the coefficients of Eq. 16's normal
// matrix as a quadratic in t_X (M16(t) = S00 + sum_k t_k (S0_k + S0_k^T) + sum_kl t_k t_l S_kl).
struct RotationSystem {
  Eigen::Matrix4d KtK = Eigen::Matrix4d::Zero();
  Eigen::Matrix4d S00 = Eigen::Matrix4d::Zero();
  Eigen::Matrix4d S0[3], S[3][3];

  Eigen::Matrix4d eq16At(const Eigen::Vector3d& t) const {
    Eigen::Matrix4d M16 = S00;
    for (int k = 0; k < 3; ++k) {
      M16 += t(k) * (S0[k] + S0[k].transpose());
      for (int l = 0; l < 3; ++l) M16 += t(k) * t(l) * S[k][l];
    }
    return M16;
  }
};

RotationSystem rotationSystem(const MotionMoments& moments) {
  RotationSystem out;
  static const std::array<Eigen::Matrix4d, 8> E = eq8Basis();
  for (int a = 0; a < 8; ++a)
    for (int b = 0; b < 8; ++b) out.KtK += moments.Cc(a, b) * E[a].transpose() * E[b];
  // G0 = sum_m y_m F0[m] (m < 6), G_k = sum_m y_m F[k][m] (m >= 6), zero elsewhere.
  Eigen::Matrix4d F0[9], F[3][9];
  for (int m = 0; m < 9; ++m) {
    const Eigen::Vector3d e = Eigen::Vector3d::Unit(m % 3);
    F0[m] = m < 3   ? quaternionConstraint(pure(e), Eigen::Vector4d::Zero())
            : m < 6 ? quaternionConstraint(Eigen::Vector4d::Zero(), pure(e))
                    : Eigen::Matrix4d::Zero();
    for (int k = 0; k < 3; ++k) {
      F[k][m] = m >= 6 ? quaternionConstraint(pure(e.cross(Eigen::Vector3d::Unit(k))), Eigen::Vector4d::Zero())
                       : Eigen::Matrix4d::Zero();
    }
  }
  for (int k = 0; k < 3; ++k) {
    out.S0[k].setZero();
    for (int l = 0; l < 3; ++l) out.S[k][l].setZero();
  }
  for (int a = 0; a < 9; ++a) {
    for (int b = 0; b < 9; ++b) {
      const double yab = moments.Y(a, b);
      if (a < 6 && b < 6) out.S00 += yab * F0[a].transpose() * F0[b];
      if (a < 6 && b >= 6)
        for (int k = 0; k < 3; ++k) out.S0[k] += yab * F0[a].transpose() * F[k][b];
      if (a >= 6 && b >= 6)
        for (int k = 0; k < 3; ++k)
          for (int l = 0; l < 3; ++l) out.S[k][l] += yab * F[k][a].transpose() * F[l][b];
    }
  }
  return out;
}

// The translation step, Eq. 17 in least squares: N17 t_X = C17 r - d17 with r the entries of R_X.
// N17 = sum |w|^2 I - w w^T; d17 = sum [w]_x^T v_A = sum v_A x w; column 3 i + j of C17 is sum (e_i x w) v_B,j.
struct TranslationSystem {
  Eigen::LDLT<Eigen::Matrix3d> N17;
  Eigen::Vector3d d17;
  Eigen::Matrix<double, 3, 9> C17;

  Eigen::Vector3d solve(const Eigen::Matrix3d& R) const {
    const Eigen::Matrix<double, 9, 1> r =
        Eigen::Map<const Eigen::Matrix<double, 9, 1>>(Eigen::Matrix3d(R.transpose()).data());  // R_ij at 3 i + j
    return N17.solve(C17 * r - d17);
  }
};

TranslationSystem translationSystem(const MotionMoments& moments) {
  const Eigen::Matrix<double, 9, 9>& Y = moments.Y;
  const Eigen::Matrix3d Yww = Y.block<3, 3>(6, 6), Yvw = Y.block<3, 3>(0, 6), Ywb = Y.block<3, 3>(6, 3);
  TranslationSystem out;
  out.N17 = (Yww.trace() * Eigen::Matrix3d::Identity() - Yww).ldlt();
  out.d17 << Yvw(1, 2) - Yvw(2, 1), Yvw(2, 0) - Yvw(0, 2), Yvw(0, 1) - Yvw(1, 0);
  for (int i = 0; i < 3; ++i) {
    // (e_i x w)_p = sum_r eps(p, i, r) w_r, so the column is sum_r eps(p, i, r) Y(w_r, vB_j) = (e_i x Ywb.col(j))_p.
    for (int j = 0; j < 3; ++j) out.C17.col(3 * i + j) = Eigen::Vector3d::Unit(i).cross(Ywb.col(j));
  }
  return out;
}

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
  // Each of these matrices is linear in the motion's coefficient vectors c = [q_A; q_B] (Eq. 9) and
  // y = [v_A; v_B; w_A] (Eqs. 16-17), so only the sums of their outer products are accumulated per motion;
  // the matrices follow from them and fixed basis matrices once, at the end.
  const MotionMoments moments = motionMoments(motions);
  const RotationSystem rotation = rotationSystem(moments);
  const TranslationSystem translation = translationSystem(moments);
  const double scale = motionLengthScale(motions);
  const double w_length_scale = options.ata_twist_weight / scale;  // AtaWeighting::LengthScale

  Eigen::Isometry3d X = options.initial_camera_T_parent.value_or(Eigen::Isometry3d::Identity());
  SolverOutput out;
  out.converged = false;
  int stable = 0;
  for (int it = 1; it <= options.ata_max_iterations; ++it) {
    // Rotation step: Eq. 9 stacked with Eq. 16 at the current translation.
    const Eigen::Matrix4d M16 = rotation.eq16At(X.translation());
    // Weight of the Eq. 16 block (see ata.h): the ratio of the two blocks' residual levels at the current
    // estimate. When either is exactly zero (noise-free data) any weight gives the same answer.
    const Eigen::Vector4d x = quaternionWXYZ(X.linear());
    double w2 = w_length_scale * w_length_scale;
    if (options.ata_weighting == AtaWeighting::Residual) {
      const double e8 = x.dot(rotation.KtK * x), e16 = x.dot(M16 * x);
      if (e16 > 0.0 && e8 > 0.0) w2 = options.ata_twist_weight * options.ata_twist_weight * e8 / e16;
    }
    // Eq. 16 needs a translation estimate; without a given start there is none before the first
    // translation step (t_X = 0 makes u = v_A, wrong by the whole lever arm), so the first rotation comes
    // from Eq. 9 alone.
    if (it == 1 && !options.initial_camera_T_parent) w2 = 0.0;
    const Eigen::Matrix3d R = rotationFromNullVector(rotation.KtK + w2 * M16);

    // Translation step: Eq. 17, [w_A]_x t_X = R_X v_B - v_A, in least squares.
    const Eigen::Vector3d tX = translation.solve(R);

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
