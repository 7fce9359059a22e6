// A robot that never stops: every pose coordinate a sine of its own frequency, so that the angular speed keeps
// changing without repeating, and the streams a robot and a camera (eye-in-hand or eye-on-base) record of it with a
// camera stamp offset: what the time offset tests sample.
#pragma once

#include <Eigen/Geometry>
#include <cmath>
#include <random>

#include "handeye_ata/core/pose_stream.h"
#include "handeye_ata/core/se3.h"
#include "handeye_ata/core/types.h"

namespace handeye_ata {
namespace test {

struct Wobble {
  double amplitude = 1.0;  // scales every rotation and translation of the motion

  Eigen::Isometry3d at(double t) const {
    const double a = amplitude;
    const Eigen::Vector3d w(a * 0.30 * std::sin(1.3 * t), a * 0.25 * std::sin(0.7 * t + 1.0),
                            a * 0.40 * std::sin(0.45 * t + 2.0) + 0.2);
    const Eigen::Vector3d p(0.4 + a * 0.05 * std::sin(0.9 * t), a * 0.03 * std::sin(1.1 * t + 0.5),
                            0.3 + a * 0.04 * std::sin(0.6 * t));
    return makePose(w, p);
  }
};

/// What a session of `duration_s` records: the robot at `robot_hz` from t0, the camera at `camera_hz` with its
/// stamps `offset_s` late (the image of robot time t stamped t + offset_s), with Eq. 26 noise on the camera poses.
struct RecordedStreams {
  PoseStream robot, camera;
  Eigen::Isometry3d parent_T_camera, anchor_T_target;
};

template <class Trajectory>
RecordedStreams record(const Trajectory& traj, Setup setup, double offset_s, double t0 = 100.0,
                       double duration_s = 20.0, double robot_hz = 200.0, double camera_hz = 30.0,
                       double noise_deg = 0.0, double noise_mm = 0.0, uint64_t seed = 5) {
  RecordedStreams r;
  r.parent_T_camera = makePose(Eigen::Vector3d(0.1, -0.2, 1.5), Eigen::Vector3d(0.02, -0.01, 0.05));
  r.anchor_T_target = setup == Setup::EyeInHand
                          ? makePose(Eigen::Vector3d(3.0, 0.1, 0.0), Eigen::Vector3d(0.5, 0, -0.2))
                          : makePose(Eigen::Vector3d(0.2, 0.0, 0.3), Eigen::Vector3d(0, 0, 0.1));
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> n01(0.0, 1.0);
  for (int k = 0; k / robot_hz <= duration_s; ++k) {
    const double t = t0 + k / robot_hz;
    r.robot.push_back({t, traj.at(t)});
  }
  for (int k = 0; k / camera_hz <= duration_s; ++k) {
    const double t = t0 + 0.013 + k / camera_hz;  // robot time of the image; not on the robot's grid
    const Eigen::Isometry3d C =
        r.parent_T_camera.inverse() * anchorTParent(setup, traj.at(t)).inverse() * r.anchor_T_target;  // Eq. 25
    const Eigen::Vector3d dr(n01(rng), n01(rng), n01(rng)), dt(n01(rng), n01(rng), n01(rng));
    r.camera.push_back({t + offset_s, C * makePose(Eigen::Vector3d(dr * noise_deg * M_PI / 180.0),
                                                   Eigen::Vector3d(dt * noise_mm * 1e-3))});  // Eq. 26
  }
  return r;
}

}  // namespace test
}  // namespace handeye_ata
