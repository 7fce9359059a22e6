#include "handeye_ata/solvers/ata.h"

#include <cmath>

#include "handeye_ata/core/se3.h"
#include "handeye_ata/solvers/common.h"

namespace handeye_ata {

namespace {

struct MotionTwists {
  Eigen::Vector4d a, b;         // rotation quaternions [w, x, y, z] (Eq. 7)
  Eigen::Vector3d w_A, v_A, v_B;  // twist parts (Eqs. 13-15)
};

// Eq. 16 for one motion, with u = v_A - [t_X]_x w_A against v_B, both as pure quaternions.
Eigen::Matrix4d twistConstraint(const MotionTwists& m, const Eigen::Vector3d& t_X) {
  const Eigen::Vector3d u = m.v_A - t_X.cross(m.w_A);
  return quaternionConstraint(Eigen::Vector4d(0.0, u.x(), u.y(), u.z()),
                              Eigen::Vector4d(0.0, m.v_B.x(), m.v_B.y(), m.v_B.z()));
}

}  // namespace

SolverOutput solveAta(const std::vector<Motion>& motions, const SolverOptions& options) {
  requireMotions(motions, "ata");
  std::vector<MotionTwists> twists;
  twists.reserve(motions.size());
  Eigen::Matrix4d KtK = Eigen::Matrix4d::Zero();  // Eq. 9: constant over the iterations
  for (const auto& m : motions) {
    MotionTwists t;
    t.a = quaternionWXYZ(m.A.linear());
    t.b = quaternionWXYZ(m.B.linear());
    const Vector6d xa = logSE3(m.A), xb = logSE3(m.B);
    t.w_A = xa.head<3>();
    t.v_A = xa.tail<3>();
    t.v_B = xb.tail<3>();
    const Eigen::Matrix4d K = quaternionConstraint(t.a, t.b);  // Eq. 8
    KtK += K.transpose() * K;
    twists.push_back(t);
  }
  const double scale = motionLengthScale(motions);
  const double w_length_scale = options.ata_twist_weight / scale;  // AtaWeighting::LengthScale

  // Eq. 17 normal matrix sum [w_A]_x^T [w_A]_x is also constant.
  Eigen::Matrix3d N17 = Eigen::Matrix3d::Zero();
  for (const auto& t : twists) N17 += skew(t.w_A).transpose() * skew(t.w_A);
  const auto N17_ldlt = N17.ldlt();

  Eigen::Isometry3d X = options.initial_camera_T_parent.value_or(Eigen::Isometry3d::Identity());
  SolverOutput out;
  out.converged = false;
  int stable = 0;
  for (int it = 1; it <= options.ata_max_iterations; ++it) {
    // Rotation step: Eq. 9 stacked with Eq. 16 at the current translation.
    const Eigen::Vector4d x = quaternionWXYZ(X.linear());
    Eigen::Matrix4d M16 = Eigen::Matrix4d::Zero();
    for (const auto& t : twists) {
      const Eigen::Matrix4d K16 = twistConstraint(t, X.translation());
      M16 += K16.transpose() * K16;
    }
    // Weight of the Eq. 16 block (see ata.h): the ratio of the two blocks' residual levels at the current
    // estimate. When either is exactly zero (noise-free data) any weight gives the same answer.
    double w2 = w_length_scale * w_length_scale;
    if (options.ata_weighting == AtaWeighting::Residual) {
      const double e8 = x.dot(KtK * x), e16 = x.dot(M16 * x);
      if (e16 > 0.0 && e8 > 0.0) w2 = options.ata_twist_weight * options.ata_twist_weight * e8 / e16;
    }
    const Eigen::Matrix4d M = KtK + w2 * M16;
    const Eigen::Matrix3d R = rotationFromNullVector(M);

    // Translation step: Eq. 17, [w_A]_x t_X = R_X v_B - v_A.
    Eigen::Vector3d rhs = Eigen::Vector3d::Zero();
    for (const auto& t : twists) rhs += skew(t.w_A).transpose() * (R * t.v_B - t.v_A);
    const Eigen::Vector3d tX = N17_ldlt.solve(rhs);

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
