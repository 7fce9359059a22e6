#include "handeye_ata/core/rcm_chain.h"

#include <Eigen/Dense>
#include <cmath>

#include "handeye_ata/core/error.h"
#include "handeye_ata/core/se3.h"

namespace handeye_ata {

const char* const kEcmJointNames[4] = {"outer_yaw", "outer_pitch", "insertion", "outer_roll"};
const char* const kEcmJointNames23[4] = {"yaw", "pitch", "insertion", "roll"};

std::string toString(RcmConvention convention) { return convention == RcmConvention::Simple ? "simple" : "dvrk_ecm"; }

RcmConvention parseRcmConvention(const std::string& text) {
  if (text == "simple") return RcmConvention::Simple;
  if (text == "dvrk_ecm") return RcmConvention::DvrkEcm;
  throw HandEyeError("unknown RCM chain convention '" + text + "' (expected simple or dvrk_ecm)");
}

bool JointLimits::contains(const Vector4d& q, double tolerance) const {
  for (int k = 0; k < 4; ++k) {
    if (!(q(k) >= lower(k) - tolerance && q(k) <= upper(k) + tolerance)) return false;
  }
  return true;
}

Vector4d JointLimits::clamp(const Vector4d& q) const { return q.cwiseMax(lower).cwiseMin(upper); }

namespace {

Eigen::Isometry3d rotation(const Eigen::Vector3d& axis, double angle) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::AngleAxisd(angle, axis).toRotationMatrix();
  return T;
}
Eigen::Isometry3d along(const Eigen::Vector3d& axis, double d) {
  return Eigen::Isometry3d(Eigen::Translation3d(d * axis));
}

// One link of the modified (Craig) convention: Rx(alpha) Tx(a) Rz(theta) Tz(d), here with a = 0.
Eigen::Isometry3d modifiedDh(double alpha, double theta, double d) {
  return rotation(Eigen::Vector3d::UnitX(), alpha) * rotation(Eigen::Vector3d::UnitZ(), theta) *
         along(Eigen::Vector3d::UnitZ(), d);
}

Eigen::Isometry3d chainForward(RcmConvention convention, const Vector4d& q) {
  if (convention == RcmConvention::Simple) {
    return rotation(Eigen::Vector3d::UnitX(), q(0)) * rotation(Eigen::Vector3d::UnitY(), q(1)) *
           along(Eigen::Vector3d::UnitZ(), q(2)) * rotation(Eigen::Vector3d::UnitZ(), q(3));
  }
  const double h = 0.5 * M_PI;
  return modifiedDh(h, q(0) + h, 0.0) * modifiedDh(-h, q(1) - h, 0.0) * modifiedDh(h, 0.0, q(2) - 0.3822) *
         modifiedDh(0.0, q(3), 0.3829) * rotation(Eigen::Vector3d::UnitZ(), -h);
}

Eigen::Matrix<double, 6, 1> tipError(const Eigen::Isometry3d& T, const Eigen::Isometry3d& goal) {
  Eigen::Matrix<double, 6, 1> e;
  e.head<3>() = logSO3(goal.linear() * T.linear().transpose());
  e.tail<3>() = goal.translation() - T.translation();
  return e;
}

}  // namespace

Eigen::Isometry3d RcmChain::forward(const Vector4d& q) const {
  return base_T_rcm * chainForward(convention, q) * tip_T_effector;
}

Vector4d RcmChain::inverse(const Eigen::Isometry3d& base_T_effector, const Vector4d& seed, double* error) const {
  const Eigen::Isometry3d goal = base_T_rcm.inverse() * base_T_effector * tip_T_effector.inverse();
  Vector4d q = seed;
  if (convention == RcmConvention::Simple) {
    // Closed form: the tip at insertion * Rx(yaw) Ry(pitch) z = insertion * (sin p, -sin y cos p, cos y cos p).
    const Eigen::Vector3d p = goal.translation();
    const double insertion = p.norm();
    if (insertion > 1e-9) {
      q(2) = insertion;
      q(1) = std::asin(std::max(-1.0, std::min(1.0, p.x() / insertion)));
      q(0) = std::atan2(-p.y(), p.z());
      const Eigen::Matrix3d roll =
          chainForward(convention, Vector4d(q(0), q(1), 0.0, 0.0)).linear().transpose() * goal.linear();
      q(3) = std::atan2(roll(1, 0), roll(0, 0));
    }
  }
  // Gauss-Newton on the pose error (the simple convention's closed form only needs it off the chain).
  for (int iteration = 0; iteration < 50; ++iteration) {
    const Eigen::Isometry3d T = chainForward(convention, q);
    const Eigen::Matrix<double, 6, 1> e = tipError(T, goal);
    if (e.norm() < 1e-13) break;
    Eigen::Matrix<double, 6, 4> J;
    for (int k = 0; k < 4; ++k) {
      Vector4d dq = q;
      const double h = 1e-7;
      dq(k) += h;
      J.col(k) = -(tipError(chainForward(convention, dq), goal) - e) / h;
    }
    const Vector4d step = (J.transpose() * J + 1e-12 * Eigen::Matrix4d::Identity()).ldlt().solve(J.transpose() * e);
    q += step;
    if (step.norm() < 1e-14) break;
  }
  if (error) {
    const Eigen::Matrix<double, 6, 1> e = tipError(chainForward(convention, q), goal);
    *error = e.head<3>().norm() + e.tail<3>().norm();
  }
  return q;
}

}  // namespace handeye_ata
