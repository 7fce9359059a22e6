// A robot trajectory that pauses at given poses and moves smoothly between them, with its exact pose at
// any time: what the pairing tests and the test bag generator sample at their own rates.
#pragma once

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <vector>

#include "handeye_ata/core/pairing.h"
#include "handeye_ata/core/se3.h"

namespace handeye_ata {
namespace test {

struct PausingTrajectory {
  std::vector<Eigen::Isometry3d> poses;  // base_T_effector at each pause
  double start_s = 10.0;                 // time of the first pause's start
  double pause_s = 1.0;                  // time spent still at each pose
  double move_s = 0.5;                   // time to move to the next pose

  double period() const { return pause_s + move_s; }
  double end() const { return start_s + period() * static_cast<double>(poses.size()) - move_s; }
  /// Start time of pause k.
  double pauseStart(int k) const { return start_s + period() * k; }

  /// The exact pose at t: still during a pause, then a smoothstep in the rotation angle (about the fixed
  /// axis of the relative rotation) and in the translation, so that the speed is zero at both ends.
  Eigen::Isometry3d at(double t) const {
    if (t <= start_s) return poses.front();
    const int k = static_cast<int>(std::floor((t - start_s) / period()));
    if (k >= static_cast<int>(poses.size()) - 1) return poses.back();
    const double tau = t - start_s - k * period();
    if (tau <= pause_s) return poses[k];
    const double u = std::min(1.0, (tau - pause_s) / move_s);
    const double s = u * u * (3.0 - 2.0 * u);
    const Eigen::Isometry3d& a = poses[k];
    const Eigen::Isometry3d& b = poses[k + 1];
    const Eigen::Vector3d w = logSO3(a.linear().transpose() * b.linear());
    Eigen::Isometry3d out = Eigen::Isometry3d::Identity();
    out.linear() = a.linear() * expSO3(s * w);
    out.translation() = a.translation() + s * (b.translation() - a.translation());
    return out;
  }
};

/// A pose as the pairing receives it from a message (quaternion [qx, qy, qz, qw]).
inline StampedPose stamped(double t, const Eigen::Isometry3d& T) {
  StampedPose p;
  p.stamp = t;
  p.translation = T.translation();
  const Eigen::Quaterniond q(T.linear());
  p.rotation_xyzw = Eigen::Vector4d(q.x(), q.y(), q.z(), q.w());
  return p;
}

}  // namespace test
}  // namespace handeye_ata
