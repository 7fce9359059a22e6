// Pose streams: every pose of one source over a stretch of time, in stamp order (the robot's base_T_effector,
// or the camera's camera_T_target), as the time offset estimation (core/time_offset.h) reads them, and the
// recorder that keeps the last stretch of both while a session runs.
#pragma once

#include <Eigen/Geometry>
#include <deque>
#include <string>
#include <vector>

namespace handeye_ata {

struct StampedTransform {
  double stamp = 0.0;  // seconds, on the clock of the stream's source
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
};
using PoseStream = std::vector<StampedTransform>;

/// Throws HandEyeError "WHAT: pose I at STAMP: reason" unless every pose is finite with a rotation matrix and the
/// stamps strictly increase.
void checkStream(const PoseStream& stream, const std::string& what);

/// The robot's and the camera's poses of the last `duration_s` seconds (each stream trimmed to its own newest stamp
/// minus duration_s), kept in stamp order whatever order they arrive in. A stamp more than duration_s before a
/// stream's newest means time jumped back (a bag played again): both streams start over.
class StreamRecorder {
 public:
  explicit StreamRecorder(double duration_s) : duration_s_(duration_s) {}

  void addRobot(double stamp, const Eigen::Isometry3d& base_T_effector) { add(&robot_, stamp, base_T_effector); }
  void addCamera(double stamp, const Eigen::Isometry3d& camera_T_target) { add(&camera_, stamp, camera_T_target); }
  void clear();

  PoseStream robot() const { return PoseStream(robot_.begin(), robot_.end()); }
  PoseStream camera() const { return PoseStream(camera_.begin(), camera_.end()); }
  double duration_s() const { return duration_s_; }

 private:
  void add(std::deque<StampedTransform>* stream, double stamp, const Eigen::Isometry3d& pose);

  double duration_s_;
  std::deque<StampedTransform> robot_, camera_;
};

}  // namespace handeye_ata
