// Pairing camera observations with robot poses (src/core/pairing.cpp): interpolation, every rejection
// reason, the stillness gate, manual and auto modes, stereo matching, and order independence.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <functional>
#include <random>

#include "../common/trajectory.h"
#include "handeye_ata/core/pairing.h"
#include "handeye_ata/core/se3.h"
#include "test_util.h"

using namespace handeye_ata;
using handeye_ata::test::PausingTrajectory;
using handeye_ata::test::stamped;

namespace {

// Four poses rotated about different axes, far enough apart for the auto mode defaults.
PausingTrajectory fourPoses() {
  PausingTrajectory traj;
  traj.poses = {makePose(Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(0.4, 0, 0.3)),
                makePose(Eigen::Vector3d(0.3, 0, 0), Eigen::Vector3d(0.42, 0.02, 0.3)),
                makePose(Eigen::Vector3d(0, 0.3, 0.1), Eigen::Vector3d(0.38, -0.03, 0.32)),
                makePose(Eigen::Vector3d(0.1, -0.2, 0.3), Eigen::Vector3d(0.41, 0.01, 0.27))};
  return traj;
}

const Eigen::Isometry3d kCameraTTarget = makePose(Eigen::Vector3d(0.1, 0.2, -0.1), Eigen::Vector3d(0.01, 0.02, 0.3));

void feedRobot(SamplePairer* p, const PausingTrajectory& traj, double t0, double t1, double rate_hz) {
  for (int k = 0; t0 + k / rate_hz <= t1 + 1e-9; ++k)
    p->addRobotPose(stamped(t0 + k / rate_hz, traj.at(t0 + k / rate_hz)));
}

int count(const SamplePairer& p, Rejection r) { return p.stats().rejected[static_cast<int>(r)]; }

// Every valid pair on its own (no averaging over the pause, a single observation may be a sample): what the tests of
// the pairing's checks use.
PairingOptions singleObservations(CaptureMode mode = CaptureMode::Manual) {
  PairingOptions o;
  o.mode = mode;
  o.pause_max_observations = 1;
  o.pause_min_observations = 1;
  return o;
}

}  // namespace

TEST(CheckPose, RejectsNanAndNonUnitQuaternionsAndNormalisesSmallErrors) {
  StampedPose p;
  p.translation = Eigen::Vector3d(1, 2, 3);
  Eigen::Isometry3d T;
  EXPECT_FALSE(checkPose(p, 1e-3, &T).has_value());
  p.rotation_xyzw = Eigen::Vector4d(0, 0, 0, 1.0005);  // within tolerance: normalised
  ASSERT_FALSE(checkPose(p, 1e-3, &T).has_value());
  EXPECT_TRUE(isRotation(T.linear(), 1e-12));
  p.rotation_xyzw = Eigen::Vector4d(0, 0, 0, 2.0);
  EXPECT_EQ(checkPose(p, 1e-3, &T), Rejection::NonUnitQuaternion);
  p.rotation_xyzw = Eigen::Vector4d(0, 0, 0, 0);
  EXPECT_EQ(checkPose(p, 1e-3, &T), Rejection::NonUnitQuaternion);
  p.rotation_xyzw = Eigen::Vector4d(0, 0, 0, 1);
  p.translation.y() = std::nan("");
  EXPECT_EQ(checkPose(p, 1e-3, &T), Rejection::NotFinite);
  p.translation.y() = 0;
  p.rotation_xyzw.x() = INFINITY;
  EXPECT_EQ(checkPose(p, 1e-3, &T), Rejection::NotFinite);
  p.rotation_xyzw.x() = 0;
  p.stamp = std::nan("");
  EXPECT_EQ(checkPose(p, 1e-3, &T), Rejection::NotFinite);
}

TEST(RobotPoseBuffer, InterpolatesBetweenBracketingPoses) {
  RobotPoseBuffer buf;
  const Eigen::Isometry3d a = makePose(Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(0, 0, 0));
  const Eigen::Isometry3d b = makePose(Eigen::Vector3d(0, 0, 0.2), Eigen::Vector3d(0.01, 0, 0));
  buf.insert(1.00, a);
  buf.insert(1.01, b);
  const auto mid = buf.at(1.0025, 0.05);
  ASSERT_FALSE(mid.rejection) << mid.detail;
  EXPECT_POSE_NEAR(mid.pose, makePose(Eigen::Vector3d(0, 0, 0.05), Eigen::Vector3d(0.0025, 0, 0)), 1e-9, 1e-12);
  EXPECT_NEAR(mid.before_s, 0.0025, 1e-12);
  EXPECT_NEAR(mid.after_s, 0.0075, 1e-12);
  EXPECT_POSE_NEAR(buf.at(1.00, 0.05).pose, a, 1e-12, 1e-12);
  EXPECT_POSE_NEAR(buf.at(1.01, 0.05).pose, b, 1e-12, 1e-12);
}

TEST(RobotPoseBuffer, RejectsExtrapolationAndGaps) {
  RobotPoseBuffer buf;
  EXPECT_EQ(buf.at(1.0, 0.05).rejection, Rejection::Extrapolation);  // empty
  buf.insert(1.0, Eigen::Isometry3d::Identity());
  buf.insert(1.01, Eigen::Isometry3d::Identity());
  buf.insert(1.2, Eigen::Isometry3d::Identity());
  EXPECT_EQ(buf.at(0.99, 0.05).rejection, Rejection::Extrapolation);
  EXPECT_EQ(buf.at(1.21, 0.05).rejection, Rejection::Extrapolation);
  const auto gap = buf.at(1.1, 0.05);
  EXPECT_EQ(gap.rejection, Rejection::GapTooLarge);
  EXPECT_NE(gap.detail.find("0.190 s apart"), std::string::npos) << gap.detail;
  EXPECT_FALSE(buf.at(1.1, 0.2).rejection);  // a larger max_gap_s accepts it
  EXPECT_FALSE(buf.at(1.005, 0.05).rejection);
}

TEST(RobotPoseBuffer, KeepsStampOrderTrimsHistoryAndRestartsWhenTimeJumpsBack) {
  RobotPoseBuffer buf(2.0);
  const Eigen::Isometry3d a = makePose(Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(1, 0, 0));
  const Eigen::Isometry3d b = makePose(Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(2, 0, 0));
  buf.insert(1.02, b);
  buf.insert(1.00, a);  // out of order: inserted before
  EXPECT_EQ(buf.oldest(), 1.00);
  EXPECT_NEAR(buf.at(1.01, 0.05).pose.translation().x(), 1.5, 1e-12);
  buf.insert(1.02, a);  // same stamp: replaces
  EXPECT_EQ(buf.size(), 2u);
  EXPECT_NEAR(buf.at(1.01, 0.05).pose.translation().x(), 1.0, 1e-12);
  for (int k = 0; k <= 400; ++k) buf.insert(1.02 + 0.01 * k, a);  // up to 5.02: older than 3.02 trimmed
  EXPECT_NEAR(buf.oldest(), 3.02, 1e-9);
  buf.insert(0.5, b);  // 4.5 s before the newest: time jumped back
  EXPECT_EQ(buf.size(), 1u);
  EXPECT_EQ(buf.newest(), 0.5);
}

// How far interpolation of a 200 Hz robot stream is from the true pose while the robot moves (0.5 s
// smoothsteps between the poses of fourPoses()): the pairing error a moving robot would add, which the
// stillness gate keeps out of samples.
TEST(RobotPoseBuffer, InterpolationErrorOnAMovingRobotIsSmall) {
  const PausingTrajectory traj = fourPoses();
  RobotPoseBuffer buf;
  const double rate = 200.0, h = 1.0 / rate;
  for (int k = 0; traj.start_s + k * h <= traj.end(); ++k)
    buf.insert(traj.start_s + k * h, traj.at(traj.start_s + k * h));
  std::mt19937_64 rng(4);
  std::uniform_real_distribution<double> u(traj.start_s, traj.end() - 0.01);
  double max_rot = 0, max_trans = 0;
  for (int k = 0; k < 2000; ++k) {
    const double t = u(rng);
    const auto look = buf.at(t, 0.05);
    ASSERT_FALSE(look.rejection) << look.detail;
    const PoseError e = poseError(look.pose, traj.at(t));
    max_rot = std::max(max_rot, e.rotation_rad);
    max_trans = std::max(max_trans, e.translation);
  }
  // Linear interpolation of a curve with second derivative a over a step h errs by at most a h^2 / 8; a
  // smoothstep over distance d in time T has a <= 6 d / T^2. Slerp between samples follows the fixed
  // rotation axis of each move exactly, so only the angle's curvature errs.
  double d_rot = 0, d_trans = 0;
  for (size_t k = 0; k + 1 < traj.poses.size(); ++k) {
    const PoseError d = poseError(traj.poses[k], traj.poses[k + 1]);
    d_rot = std::max(d_rot, d.rotation_rad);
    d_trans = std::max(d_trans, d.translation);
  }
  const double bound = 6.0 / (traj.move_s * traj.move_s) * h * h / 8.0;
  std::printf(
      "interpolation error at 200 Hz while moving (peak %.0f deg/s, %.0f mm/s): max %.2e deg, %.2e mm "
      "(bounds %.2e deg, %.2e mm)\n",
      1.5 * d_rot / traj.move_s * 180 / M_PI, 1.5 * d_trans / traj.move_s * 1000, max_rot * 180 / M_PI,
      max_trans * 1000, bound * d_rot * 180 / M_PI, bound * d_trans * 1000);
  EXPECT_LE(max_rot, bound * d_rot * 1.01);
  EXPECT_LE(max_trans, bound * d_trans * 1.01);
  EXPECT_GT(max_rot, 0.0);  // the measurement saw motion
}

TEST(SamplePairer, ManualModeTakesTheNextValidPairAfterTheRequest) {
  const PausingTrajectory traj = fourPoses();
  SamplePairer p(singleObservations());
  feedRobot(&p, traj, traj.start_s, traj.pauseStart(0) + 0.6, 200.0);
  p.addObservation(stamped(traj.pauseStart(0) + 0.3, kCameraTTarget), traj.pauseStart(0) + 0.35);
  EXPECT_TRUE(p.update(traj.pauseStart(0) + 0.6, {}).empty());  // valid, but nobody asked
  EXPECT_EQ(p.stats().valid_pairs, 1);
  p.requestSample(traj.pauseStart(0) + 0.4);
  p.addObservation(stamped(traj.pauseStart(0) + 0.35, kCameraTTarget), traj.pauseStart(0) + 0.6);  // before it
  p.addObservation(stamped(traj.pauseStart(0) + 0.45, kCameraTTarget), traj.pauseStart(0) + 0.6);
  p.addObservation(stamped(traj.pauseStart(0) + 0.46, kCameraTTarget), traj.pauseStart(0) + 0.6);
  const auto taken = p.update(traj.pauseStart(0) + 0.6, {});
  ASSERT_EQ(taken.size(), 1u);  // one per request
  EXPECT_DOUBLE_EQ(taken[0].stamp, traj.pauseStart(0) + 0.45);
  EXPECT_POSE_NEAR(taken[0].base_T_effector, traj.poses[0], 1e-12, 1e-12);
  EXPECT_POSE_NEAR(taken[0].camera_T_target, kCameraTTarget, 1e-12, 1e-12);
  EXPECT_FALSE(p.requestPending());
  EXPECT_EQ(p.stats().taken, 1);
  EXPECT_EQ(p.stats().rejectedTotal(), 0);
  EXPECT_LE(p.stats().last_skew_s, 0.0025 + 1e-9);
}

TEST(SamplePairer, EachBadObservationIsRejectedAndCountedUnderItsReason) {
  const PausingTrajectory traj = fourPoses();
  const PairingOptions o = singleObservations(CaptureMode::Auto);
  SamplePairer p(o);
  const double t = traj.pauseStart(1);
  // Robot poses over pause 1, with a 0.2 s hole in the middle.
  feedRobot(&p, traj, t - 0.9, t + 0.4, 200.0);
  feedRobot(&p, traj, t + 0.6, t + 0.95, 200.0);

  StampedPose nan = stamped(t + 0.3, kCameraTTarget);
  nan.translation.x() = std::nan("");
  p.addObservation(nan, t + 1.0);
  EXPECT_EQ(count(p, Rejection::NotFinite), 1);

  StampedPose big = stamped(t + 0.3, kCameraTTarget);
  big.rotation_xyzw *= 1.1;
  p.addObservation(big, t + 1.0);
  EXPECT_EQ(count(p, Rejection::NonUnitQuaternion), 1);
  EXPECT_NE(p.stats().last_rejection.find("norm 1.1000"), std::string::npos) << p.stats().last_rejection;

  p.addObservation(stamped(t + 0.5, kCameraTTarget), t + 1.0);   // inside the hole
  p.addObservation(stamped(t + 0.68, kCameraTTarget), t + 1.0);  // its stillness window reaches into the hole
  p.addObservation(stamped(t + 0.84, kCameraTTarget), t + 1.0);  // valid
  p.addObservation(stamped(t + 0.9, kCameraTTarget), t + 1.0);   // window not covered yet: waits
  auto taken = p.update(t + 1.0, {});
  EXPECT_EQ(count(p, Rejection::GapTooLarge), 2) << p.stats().last_rejection;
  ASSERT_EQ(taken.size(), 1u);
  EXPECT_DOUBLE_EQ(taken[0].stamp, t + 0.84);
  EXPECT_EQ(p.pending(), 1u);
  // One arriving after the pairing has decided past its stamp cannot be sorted in any more.
  p.addObservation(stamped(t + 0.8, kCameraTTarget), t + 1.0);
  EXPECT_EQ(count(p, Rejection::Stale), 1);
  EXPECT_NE(p.stats().last_rejection.find("arrived after the pairing had decided up to"), std::string::npos)
      << p.stats().last_rejection;
  // No more robot poses: the waiting one is decided (extrapolation) once the newest stamp seen, here the camera's,
  // is max_wait_s past it, whatever the caller's clock says.
  EXPECT_TRUE(p.update(t + 5.0, taken).empty());
  EXPECT_EQ(p.pending(), 1u);
  p.addObservation(stamped(t + 1.35, kCameraTTarget), t + 5.0);
  EXPECT_TRUE(p.update(t + 5.0, taken).empty());
  EXPECT_EQ(p.pending(), 2u);  // t + 0.9 is 0.45 s behind the newest stamp: it waits
  p.addObservation(stamped(t + 1.45, kCameraTTarget), t + 5.0);
  EXPECT_TRUE(p.update(t + 5.0, taken).empty());
  EXPECT_EQ(p.pending(), 2u);  // t + 0.9 decided; t + 1.35 and t + 1.45 wait
  EXPECT_EQ(count(p, Rejection::Extrapolation), 1);
  EXPECT_NE(p.stats().last_rejection.find("robot poses stopped or lag"), std::string::npos) << p.stats().last_rejection;
  // The input ends: every waiting observation is decided with what has come.
  EXPECT_TRUE(p.finish(taken).empty());
  EXPECT_EQ(p.pending(), 0u);
  EXPECT_EQ(count(p, Rejection::Extrapolation), 3);
  EXPECT_NE(p.stats().last_rejection.find("before the input ended"), std::string::npos) << p.stats().last_rejection;

  // Before the oldest robot pose.
  SamplePairer q(o);
  q.addObservation(stamped(t, kCameraTTarget), t);
  feedRobot(&q, traj, t + 0.01, t + 0.5, 200.0);
  EXPECT_TRUE(q.update(t + 0.5, {}).empty());
  EXPECT_EQ(count(q, Rejection::Extrapolation), 1);

  // Robot poses with NaN or a bad quaternion are counted and kept out of the buffer.
  StampedPose bad_robot = stamped(t + 2.0, traj.at(t));
  bad_robot.rotation_xyzw = Eigen::Vector4d(0, 0, 0, 3);
  p.addRobotPose(bad_robot);
  bad_robot.translation.z() = INFINITY;
  p.addRobotPose(bad_robot);
  EXPECT_EQ(p.stats().robot_rejected[static_cast<int>(Rejection::NonUnitQuaternion)], 1);
  EXPECT_EQ(p.stats().robot_rejected[static_cast<int>(Rejection::NotFinite)], 1);
  EXPECT_NEAR(p.robotPoses().newest(), t + 0.95, 1e-9);
}

TEST(SamplePairer, StillnessGateRejectsObservationsWhileTheRobotMoves) {
  const PausingTrajectory traj = fourPoses();
  const PairingOptions o = singleObservations(CaptureMode::Auto);
  // Camera at 20 Hz over the whole run; the stale check sees only the newest robot pose, so feed each
  // observation with the robot stream ending just after it (as a live robot would).
  SamplePairer live(o);
  std::vector<Sample> all;
  double tr = traj.start_s;
  for (double tc = traj.start_s + 0.05; tc < traj.end() - 0.2; tc += 0.05) {
    for (; tr <= tc + 0.15; tr += 0.005) live.addRobotPose(stamped(tr, traj.at(tr)));
    live.addObservation(stamped(tc, kCameraTTarget), tc + 0.15);
    for (const auto& s : live.update(tc + 0.15, all)) all.push_back(s);
  }
  // One sample per pause, at the first observation whose window is still; the rest are too close.
  ASSERT_EQ(all.size(), traj.poses.size());
  for (size_t k = 0; k < all.size(); ++k) {
    EXPECT_POSE_NEAR(all[k].base_T_effector, traj.poses[k], 1e-12, 1e-12) << k;
    EXPECT_GE(all[k].stamp, traj.pauseStart(static_cast<int>(k)) + 0.1 - 1e-9) << k;  // window after the move
  }
  EXPECT_GT(count(live, Rejection::Moving), 10);
  EXPECT_GT(live.stats().skipped_close, 40);
  EXPECT_EQ(count(live, Rejection::Stale), 0);
  EXPECT_NE(live.stats().last_rejection.find("moving"), std::string::npos);
}

TEST(SamplePairer, AutoModeNeedsRotationOrTranslationAwayFromEverySample) {
  PairingOptions o = singleObservations(CaptureMode::Auto);
  o.still_window_s = 0.0;
  SamplePairer p(o);
  const Eigen::Isometry3d base = makePose(Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(0.4, 0, 0.3));
  std::vector<Sample> taken;
  auto offer = [&](double t, const Eigen::Isometry3d& robot) {
    p.addRobotPose(stamped(t - 0.01, robot));
    p.addRobotPose(stamped(t, robot));
    p.addObservation(stamped(t, kCameraTTarget), t);
    const auto out = p.update(t, taken);
    taken.insert(taken.end(), out.begin(), out.end());
    return out.size();
  };
  EXPECT_EQ(offer(1.0, base), 1u);
  EXPECT_EQ(offer(2.0, base * makePose(Eigen::Vector3d(0, 0, 4 * M_PI / 180), Eigen::Vector3d::Zero())),
            0u);  // 4 deg < 5 deg
  EXPECT_EQ(offer(3.0, base * makePose(Eigen::Vector3d(0, 0, 6 * M_PI / 180), Eigen::Vector3d::Zero())), 1u);
  EXPECT_EQ(offer(4.0, base * makePose(Eigen::Vector3d::Zero(), Eigen::Vector3d(0.008, 0, 0))), 0u);  // 8 mm
  EXPECT_EQ(offer(5.0, base * makePose(Eigen::Vector3d::Zero(), Eigen::Vector3d(0.012, 0, 0))), 1u);  // 12 mm
  EXPECT_EQ(p.stats().skipped_close, 2);
  // A request takes a close one anyway.
  p.requestSample(5.5);
  EXPECT_EQ(offer(6.0, base), 1u);
  EXPECT_EQ(taken.size(), 4u);
}

TEST(SamplePairer, StereoObservationsAreMatchedWithinTheTolerance) {
  const PausingTrajectory traj = fourPoses();
  PairingOptions o = singleObservations(CaptureMode::Auto);
  o.stereo = true;
  SamplePairer p(o);
  const double t = traj.pauseStart(0) + 0.5;
  feedRobot(&p, traj, traj.start_s, t + 0.3, 200.0);
  const Eigen::Isometry3d right = makePose(Eigen::Vector3d(0.1, 0.2, -0.1), Eigen::Vector3d(0.006, 0.02, 0.3));
  p.setStereoExtrinsic(kCameraTTarget * right.inverse());  // the right camera 4 mm along the left one's x
  p.addObservation(stamped(t, kCameraTTarget), t + 0.3);
  EXPECT_TRUE(p.update(t + 0.3, {}).empty());  // waits for the right camera
  EXPECT_EQ(p.pending(), 1u);
  p.addObservation(stamped(t + 0.003, right), t + 0.3, true);
  const auto taken = p.update(t + 0.3, {});
  ASSERT_EQ(taken.size(), 1u);
  ASSERT_TRUE(taken[0].camera_right_T_target.has_value());
  EXPECT_POSE_NEAR(*taken[0].camera_right_T_target, right, 1e-12, 1e-12);
  EXPECT_NEAR(p.stats().last_stereo_skew_s, 0.003, 1e-9);

  // A right observation 10 ms away does not match (tolerance 5 ms); a later right one decides it.
  p.addObservation(stamped(t + 0.1, kCameraTTarget), t + 0.3);
  p.addObservation(stamped(t + 0.11, right), t + 0.3, true);
  EXPECT_TRUE(p.update(t + 0.3, {}).empty());
  EXPECT_EQ(count(p, Rejection::NoRightMatch), 1);

  // Right observations are ignored in mono.
  SamplePairer mono;
  mono.addObservation(stamped(t, right), t, true);
  EXPECT_EQ(mono.stats().right_observations, 1);
  EXPECT_EQ(mono.pending(), 0u);
}

// The node and handeye_from_bag receive the same messages in different interleavings (rosbag play
// sends each topic on its own connection); the samples must not depend on it.
TEST(SamplePairer, SamplesDoNotDependOnHowTopicsInterleave) {
  const PausingTrajectory traj = fourPoses();
  PairingOptions o;
  o.mode = CaptureMode::Auto;
  std::vector<double> robot_t, cam_t;
  for (double t = traj.start_s; t <= traj.end(); t += 0.005) robot_t.push_back(t);
  for (double t = traj.start_s + 0.02; t < traj.end() - 0.2; t += 0.05) cam_t.push_back(t);
  auto run = [&](double camera_latency) {
    SamplePairer p(o);
    std::vector<Sample> all;
    size_t c = 0;
    for (double tr : robot_t) {
      p.addRobotPose(stamped(tr, traj.at(tr)));
      while (c < cam_t.size() && cam_t[c] + camera_latency <= tr) {
        p.addObservation(stamped(cam_t[c], kCameraTTarget), tr);
        ++c;
      }
      for (const auto& s : p.update(tr, all)) all.push_back(s);
    }
    // The input ends: the observations still on their way arrive, then the last pause is over.
    for (; c < cam_t.size(); ++c) p.addObservation(stamped(cam_t[c], kCameraTTarget), robot_t.back());
    for (const auto& s : p.update(robot_t.back(), all)) all.push_back(s);
    for (const auto& s : p.finish(all)) all.push_back(s);
    return all;
  };
  const auto a = run(0.02), b = run(0.13), c = run(0.3);
  ASSERT_EQ(a.size(), traj.poses.size());
  ASSERT_EQ(a.size(), b.size());
  ASSERT_EQ(a.size(), c.size());
  for (size_t k = 0; k < a.size(); ++k) {
    EXPECT_EQ(a[k].stamp, b[k].stamp);
    EXPECT_EQ(a[k].stamp, c[k].stamp);
    EXPECT_TRUE(a[k].base_T_effector.isApprox(c[k].base_T_effector, 0.0));
  }
}

TEST(MotionDiversity, AxisSpreadSeesRotationsAboutOneAxis) {
  SampleSet one_axis, two_axes;
  // Camera poses consistent with a target fixed in the base and the camera at the effector.
  const Eigen::Isometry3d base_T_target = makePose(Eigen::Vector3d(0.1, 0, 0), Eigen::Vector3d(0.5, 0, 0));
  for (int k = 0; k < 5; ++k) {
    Sample s;
    s.base_T_effector = makePose(Eigen::Vector3d(0, 0, 0.2 * k), Eigen::Vector3d(0.01 * k, 0, 0));
    s.camera_T_target = s.base_T_effector.inverse() * base_T_target;
    one_axis.samples.push_back(s);
    s.base_T_effector = makePose(Eigen::Vector3d(k % 2 ? 0.3 : 0.0, 0, 0.2 * k), Eigen::Vector3d(0.01 * k, 0, 0));
    s.camera_T_target = s.base_T_effector.inverse() * base_T_target;
    two_axes.samples.push_back(s);
  }
  EXPECT_LT(motionDiversity(one_axis).axis_spread_deg, 0.01);
  EXPECT_GT(motionDiversity(two_axes).axis_spread_deg, 10.0);
  EXPECT_NEAR(motionDiversity(one_axis).max_rotation_deg, 0.8 * 180.0 / M_PI, 1e-9);
  EXPECT_EQ(motionDiversity(SampleSet()).axis_spread_deg, 0.0);
}

namespace {

// A camera at 20 Hz over the trajectory with a small deterministic jitter, fed as a live node receives it (each
// observation with the robot stream up to just after it); `glitch` replaces observations by a wrong pose.
struct Session {
  std::vector<Sample> samples;
  std::vector<double> stamps;  // of the observations sent
};
Session runSession(SamplePairer* p, const PausingTrajectory& traj, const std::function<bool(double)>& glitch,
                   double jitter_m = 2e-5) {
  Session out;
  double tr = traj.start_s;
  int k = 0;
  for (double tc = traj.start_s + 0.05; tc < traj.end() - 0.2; tc += 0.05, ++k) {
    for (; tr <= tc + 0.15; tr += 0.005) p->addRobotPose(stamped(tr, traj.at(tr)));
    Eigen::Isometry3d seen =
        kCameraTTarget * makePose(Eigen::Vector3d(0, 0, 0),
                                  Eigen::Vector3d(jitter_m * std::sin(1.3 * k), 0, jitter_m * std::cos(2.1 * k)));
    if (glitch(tc)) seen = seen * makePose(Eigen::Vector3d(0, 0.1, 0), Eigen::Vector3d(0, 0.01, 0));
    p->addObservation(stamped(tc, seen), tc + 0.15);
    out.stamps.push_back(tc);
    for (const auto& s : p->update(tc + 0.15, out.samples)) out.samples.push_back(s);
  }
  for (const auto& s : p->finish(out.samples)) out.samples.push_back(s);
  return out;
}

}  // namespace

TEST(SamplePairerPauses, OneSamplePerPauseAveragesItsStillObservations) {
  const PausingTrajectory traj = fourPoses();
  PairingOptions o;
  o.mode = CaptureMode::Auto;
  SamplePairer p(o);
  const Session s = runSession(&p, traj, [](double) { return false; });
  ASSERT_EQ(s.samples.size(), traj.poses.size());
  int averaged = 0;
  for (size_t k = 0; k < s.samples.size(); ++k) {
    const Sample& sample = s.samples[k];
    EXPECT_POSE_NEAR(sample.base_T_effector, traj.poses[k], 1e-12, 1e-12) << k;
    // The still observations of the pause: those whose stillness window (0.1 s either side) sees the robot move
    // less than the limits, about 0.8 s of the 1 s pause at 20 Hz.
    EXPECT_GE(sample.observations, 12) << k;
    EXPECT_LE(sample.observations, 19) << k;
    EXPECT_GT(sample.stamp, traj.pauseStart(static_cast<int>(k)) + 0.4);
    EXPECT_LT(sample.stamp, traj.pauseStart(static_cast<int>(k)) + 0.6);
    ASSERT_TRUE(sample.camera_scatter.has_value());
    // The jitter (20 um on x and z) is in the scatter, and averaged out of the pose.
    EXPECT_NEAR(std::sqrt((*sample.camera_scatter)(3, 3)), 2e-5 / std::sqrt(2.0), 0.5e-5);
    EXPECT_LT((sample.camera_T_target.translation() - kCameraTTarget.translation()).norm(), 1e-5);
    averaged += sample.observations;
  }
  EXPECT_EQ(p.stats().valid_pairs, averaged);
  EXPECT_EQ(p.stats().taken, 4);
  EXPECT_EQ(p.stats().skipped_close, 0);
  EXPECT_EQ(p.stats().observations, p.stats().valid_pairs + p.stats().rejectedTotal());  // every one decided
  EXPECT_EQ(p.stats().last_pause_observations, s.samples.back().observations);
  EXPECT_GT(p.stats().last_jitter_translation_mm, 0.0);
}

TEST(SamplePairerPauses, AGlitchedMessageIsRejectedAndDoesNotPushTheGoodOnesOut) {
  const PausingTrajectory traj = fourPoses();
  PairingOptions o;
  o.mode = CaptureMode::Auto;
  SamplePairer clean(o);
  const Session reference = runSession(&clean, traj, [](double) { return false; });
  // The first still observation of pause 1, and one in the middle of pause 2, are glitched.
  const double first = traj.pauseStart(1) + 0.1, middle = traj.pauseStart(2) + 0.5;
  const auto glitch = [&](double t) { return std::abs(t - first) < 0.026 || std::abs(t - middle) < 0.026; };
  SamplePairer p(o);
  const Session s = runSession(&p, traj, glitch);
  ASSERT_EQ(s.samples.size(), traj.poses.size());
  EXPECT_EQ(count(p, Rejection::Inconsistent), 2) << p.stats().last_rejection;
  for (size_t k = 0; k < s.samples.size(); ++k) {
    const int lost = (k == 1 || k == 2) ? 1 : 0;
    EXPECT_EQ(s.samples[k].observations, reference.samples[k].observations - lost) << k;
    EXPECT_LT(poseError(s.samples[k].camera_T_target, kCameraTTarget).translation, 1e-5) << k;
  }
  // The same glitch taken on its own (no averaging) would have been the sample of pause 1.
  SamplePairer single(singleObservations(CaptureMode::Auto));
  const Session alone = runSession(&single, traj, glitch);
  ASSERT_EQ(alone.samples.size(), traj.poses.size());
  EXPECT_GT(poseError(alone.samples[1].camera_T_target, kCameraTTarget).translation, 0.005);

  // Manual: a request during pause 1 is answered by the good observations of the pause, after the glitch.
  SamplePairer manual;
  double tr = traj.start_s;
  std::vector<Sample> taken;
  for (double tc = traj.pauseStart(1) - 0.2; tc < traj.pauseStart(1) + 0.9; tc += 0.05) {
    for (; tr <= tc + 0.15; tr += 0.005) manual.addRobotPose(stamped(tr, traj.at(tr)));
    if (std::abs(tc - (traj.pauseStart(1) + 0.3)) < 0.01) manual.requestSample(tc);
    const Eigen::Isometry3d seen =
        glitch(tc) ? kCameraTTarget * makePose(Eigen::Vector3d(0, 0.1, 0), Eigen::Vector3d(0, 0.01, 0))
                   : kCameraTTarget;
    manual.addObservation(stamped(tc, seen), tc + 0.15);
    for (const auto& x : manual.update(tc + 0.15, taken)) taken.push_back(x);
  }
  for (const auto& x : manual.finish(taken)) taken.push_back(x);
  ASSERT_EQ(taken.size(), 1u);
  EXPECT_LT(poseError(taken[0].camera_T_target, kCameraTTarget).translation, 1e-9);
  EXPECT_EQ(count(manual, Rejection::Inconsistent), 1);
}

TEST(SamplePairerPauses, APauseEndsByTheStampsSeenOrWhenTheInputEnds) {
  PairingOptions o;
  o.mode = CaptureMode::Auto;
  o.max_age_s = 0.5;
  const Eigen::Isometry3d robot = makePose(Eigen::Vector3d(0.1, 0, 0), Eigen::Vector3d(0.4, 0, 0.3));
  const auto robotUntil = [&](SamplePairer* q, double from, double to) {
    for (int k = 0; from + 0.005 * k <= to + 1e-9; ++k) q->addRobotPose(stamped(from + 0.005 * k, robot));
  };
  SamplePairer p(o);
  robotUntil(&p, 0.0, 0.5);
  for (double t = 0.2; t <= 0.8 + 1e-9; t += 0.1) p.addObservation(stamped(t, kCameraTTarget), 1.0);
  robotUntil(&p, 0.505, 1.0);
  EXPECT_TRUE(p.update(1.0, {}).empty());
  EXPECT_EQ(p.pauseObservations(), 7u);
  // The camera stopped and the robot stays: the pause ends once the robot poses are max_age_s (0.5 s) past its last
  // observation's stillness window (0.8 + 0.1 s), by their stamps, whatever the caller's clock.
  robotUntil(&p, 1.005, 1.395);
  EXPECT_TRUE(p.update(100.0, {}).empty());
  EXPECT_TRUE(p.pauseOpen());
  robotUntil(&p, 1.4, 1.45);
  const auto taken = p.update(100.0, {});
  ASSERT_EQ(taken.size(), 1u);
  EXPECT_EQ(taken[0].observations, 7);
  EXPECT_FALSE(p.pauseOpen());
  // Now an observation stamped before that arrives too late: it would have belonged to the pause just ended.
  p.addObservation(stamped(0.84, kCameraTTarget), 100.0);
  EXPECT_EQ(count(p, Rejection::Stale), 1);
  p.addObservation(stamped(0.86, kCameraTTarget), 100.0);
  EXPECT_EQ(p.pending(), 1u);

  // pause_window_s: the observations of one pause lie within it of its first.
  o.pause_window_s = 0.35;
  SamplePairer w(o);
  robotUntil(&w, 0.0, 1.0);
  for (double t = 0.2; t <= 0.8 + 1e-9; t += 0.1) w.addObservation(stamped(t, kCameraTTarget), 1.0);
  const auto first_window = w.update(1.0, {});
  ASSERT_EQ(first_window.size(), 1u);
  EXPECT_EQ(first_window[0].observations, 4);  // 0.2 to 0.5
  EXPECT_EQ(w.pauseObservations(), 3u);
  EXPECT_TRUE(w.finish(first_window).empty());  // 0.6 to 0.8: the same pose
  EXPECT_EQ(w.stats().skipped_close, 1);

  // pause_max_observations ends it at once; finish() when the input ends.
  o.pause_window_s = 5.0;
  o.pause_max_observations = 3;
  SamplePairer q(o);
  robotUntil(&q, 0.0, 0.5);
  for (double t = 0.2; t <= 0.6 + 1e-9; t += 0.1) q.addObservation(stamped(t, kCameraTTarget), 1.0);
  robotUntil(&q, 0.505, 1.0);
  const auto first = q.update(1.0, {});
  ASSERT_EQ(first.size(), 1u);
  EXPECT_EQ(first[0].observations, 3);
  EXPECT_TRUE(q.pauseOpen());  // observations 0.5 and 0.6: too close to the first sample in auto mode
  EXPECT_TRUE(q.finish(first).empty());
  EXPECT_EQ(q.stats().skipped_close, 1);
  EXPECT_FALSE(q.pauseOpen());
}

TEST(SamplePairerPauses, ShortPausesGiveNoSampleWithMinObservations) {
  PairingOptions o;
  o.mode = CaptureMode::Auto;
  o.pause_min_observations = 3;
  const Eigen::Isometry3d robot = makePose(Eigen::Vector3d(0.1, 0, 0), Eigen::Vector3d(0.4, 0, 0.3));
  SamplePairer p(o);
  for (int k = 0; k <= 100; ++k) p.addRobotPose(stamped(0.005 * k, robot));
  p.addObservation(stamped(0.3, kCameraTTarget), 1.0);
  p.addObservation(stamped(0.35, kCameraTTarget), 1.0);
  for (int k = 101; k <= 200; ++k) p.addRobotPose(stamped(0.005 * k, robot));
  EXPECT_TRUE(p.update(1.0, {}).empty());
  EXPECT_TRUE(p.finish({}).empty());
  EXPECT_EQ(count(p, Rejection::ShortPause), 2);
  EXPECT_EQ(p.stats().pauses_refused, 1);
  EXPECT_NE(p.stats().last_rejection.find("short_pause: pause at 0.350: 2 agreeing observations in the pause, "
                                          "min_observations is 3"),
            std::string::npos)
      << p.stats().last_rejection;
}

// The stereo check is never skipped because the extrinsic has not come yet (a /tf_static the node subscribed to after
// it was sent, camera_infos that come later): the pause waits for it, and only an input that ends without one gives
// an unchecked sample, counted.
TEST(SamplePairerPauses, StereoPairsThatDisagreeThroughTheExtrinsicAreRejectedEvenWhenItComesLate) {
  const PausingTrajectory traj = fourPoses();
  PairingOptions o;
  o.mode = CaptureMode::Auto;
  o.stereo = true;
  o.max_age_s = 0.5;
  const Eigen::Isometry3d left_T_right = makePose(Eigen::Vector3d(0, 0.01, 0), Eigen::Vector3d(0.005, 0, 0));
  const Eigen::Isometry3d right = left_T_right.inverse() * kCameraTTarget;
  const Eigen::Isometry3d off = right * makePose(Eigen::Vector3d::Zero(), Eigen::Vector3d(0.003, 0, 0));
  enum class Extrinsic { Known, Later, Never };
  for (const Extrinsic when : {Extrinsic::Known, Extrinsic::Later, Extrinsic::Never}) {
    SCOPED_TRACE(static_cast<int>(when));
    SamplePairer p(o);
    if (when == Extrinsic::Known) p.setStereoExtrinsic(left_T_right);
    const double t = traj.pauseStart(0) + 0.3;
    feedRobot(&p, traj, traj.start_s, t + 0.35, 200.0);
    for (int k = 0; k < 4; ++k) {
      p.addObservation(stamped(t + 0.1 * k, kCameraTTarget), t + 0.5);
      p.addObservation(stamped(t + 0.1 * k + 0.001, k == 2 ? off : right), t + 0.5, true);
    }
    // The robot poses pass the pause by max_age_s: it is over.
    feedRobot(&p, traj, t + 0.355, traj.pauseStart(0) + 1.4, 200.0);
    std::vector<Sample> taken = p.update(t + 1.1, {});
    EXPECT_FALSE(p.pauseOpen());
    if (when == Extrinsic::Known) {
      ASSERT_EQ(taken.size(), 1u);
    } else {
      EXPECT_TRUE(taken.empty());
      EXPECT_EQ(p.pausesWaiting(), 1u);
      if (when == Extrinsic::Later) {
        p.setStereoExtrinsic(left_T_right);
        taken = p.update(t + 1.2, {});
      } else {
        taken = p.finish({});
      }
      ASSERT_EQ(taken.size(), 1u);
      EXPECT_EQ(p.pausesWaiting(), 0u);
    }
    if (when != Extrinsic::Never) {
      // 3 mm off: beyond the 2 mm check, so that pair is left out before the pause is averaged.
      EXPECT_EQ(count(p, Rejection::StereoInconsistent), 1);
      EXPECT_EQ(count(p, Rejection::Inconsistent), 0);
      EXPECT_NE(p.stats().last_rejection.find("disagree with the stereo extrinsic by 0.000 deg / 3.000 mm"),
                std::string::npos)
          << p.stats().last_rejection;
      EXPECT_EQ(p.stats().stereo_unchecked, 0);
    } else {
      // The input ended without the extrinsic: averaged unchecked, and counted; the pause's consensus still leaves
      // the pair out (3 mm from the others' right poses).
      EXPECT_EQ(count(p, Rejection::StereoInconsistent), 0);
      EXPECT_EQ(count(p, Rejection::Inconsistent), 1);
      EXPECT_EQ(p.stats().stereo_unchecked, 1);
    }
    EXPECT_EQ(taken[0].observations, 3);
    EXPECT_LT(poseError(*taken[0].camera_right_T_target, right).translation, 1e-9);
  }
}

TEST(SamplePairerPauses, CovariancesAndCornersGoIntoTheSample) {
  const Eigen::Isometry3d robot = makePose(Eigen::Vector3d(0.1, 0, 0), Eigen::Vector3d(0.4, 0, 0.3));
  PairingOptions o;
  o.mode = CaptureMode::Auto;
  SamplePairer p(o);
  for (int k = 0; k <= 100; ++k) p.addRobotPose(stamped(0.005 * k, robot));
  for (int k = 0; k < 3; ++k) {
    TargetObservation obs;
    obs.pose = stamped(0.3 + 0.1 * k, kCameraTTarget);
    obs.covariance = (k + 1) * 1e-8 * Matrix6d::Identity();
    // A partial view: point B is seen in every image, point A in the first two.
    obs.corners = {Eigen::Vector2d(100 + k, 50)};
    obs.corner_points = {Eigen::Vector3d(0.02, 0.01, 0)};
    if (k < 2) {
      obs.corners.push_back(Eigen::Vector2d(10, 20 + k));
      obs.corner_points.push_back(Eigen::Vector3d(0.0, 0.01, 0));
    }
    p.addObservation(obs, 1.0);
  }
  for (int k = 101; k <= 200; ++k) p.addRobotPose(stamped(0.005 * k, robot));
  p.update(1.0, {});
  const auto taken = p.finish({});
  ASSERT_EQ(taken.size(), 1u);
  const Sample& s = taken[0];
  ASSERT_EQ(p.targetPoints().size(), 2u);
  EXPECT_EQ(p.targetPoints()[0], Eigen::Vector3d(0.02, 0.01, 0));
  ASSERT_TRUE(s.camera_covariance.has_value());
  EXPECT_TRUE(s.camera_covariance->isApprox(2e-8 * Matrix6d::Identity()));
  EXPECT_EQ(s.corner_ids, (std::vector<int>{0, 1}));
  ASSERT_EQ(s.corners.size(), 2u);
  EXPECT_TRUE(s.corners[0].isApprox(Eigen::Vector2d(101, 50)));
  EXPECT_TRUE(s.corners[1].isApprox(Eigen::Vector2d(10, 20.5)));
  EXPECT_EQ(s.observations, 3);
}

TEST(SamplePairerPauses, ASymmetricTargetsMarkGoesIntoTheSample) {
  // A symmetric target's observations carry the turn to their other reading; one of the pause read the other way
  // is a half turn from the rest: turned to the pause's reading, it is averaged with them, and the sample is
  // marked.
  const Eigen::Isometry3d robot = makePose(Eigen::Vector3d(0.1, 0, 0), Eigen::Vector3d(0.4, 0, 0.3));
  const Eigen::Isometry3d turn = makePose(Eigen::Vector3d(0, 0, M_PI), Eigen::Vector3d(0.14, 0.1, 0));
  PairingOptions o;
  o.mode = CaptureMode::Auto;
  SamplePairer p(o);
  for (int k = 0; k <= 100; ++k) p.addRobotPose(stamped(0.005 * k, robot));
  for (int k = 0; k < 4; ++k) {
    TargetObservation obs;
    obs.pose = stamped(0.3 + 0.1 * k, k == 2 ? Eigen::Isometry3d(kCameraTTarget * turn) : kCameraTTarget);
    obs.target_T_turned = turn;
    p.addObservation(obs, 1.0);
  }
  for (int k = 101; k <= 200; ++k) p.addRobotPose(stamped(0.005 * k, robot));
  p.update(1.0, {});
  const auto taken = p.finish({});
  ASSERT_EQ(taken.size(), 1u);
  const Sample& s = taken[0];
  ASSERT_TRUE(s.target_T_turned.has_value());
  EXPECT_TRUE(s.target_T_turned->isApprox(turn, 1e-12));
  EXPECT_EQ(s.observations, 4);
  EXPECT_EQ(count(p, Rejection::Inconsistent), 0);
  EXPECT_TRUE(s.camera_T_target.isApprox(kCameraTTarget, 1e-9));
}

TEST(SamplePairerPauses, ASymmetricTargetsRightImageReadTheOtherWayIsTurnedToAgreeWithItsLeftOne) {
  // A 2 x 2 grid (20 x 10 mm), symmetric by the half turn about its centre's normal. In one pair of the pause the
  // right image is read the other way (its pose a half turn off, its corners named by the turned points): through
  // the extrinsic it disagrees with its left one as read, but not once turned. The pair is kept, its right reading
  // turned (pose and corner names), and the pause averages all four pairs in one reading.
  const Eigen::Isometry3d robot = makePose(Eigen::Vector3d(0.1, 0, 0), Eigen::Vector3d(0.4, 0, 0.3));
  const Eigen::Isometry3d turn = makePose(Eigen::Vector3d(0, 0, M_PI), Eigen::Vector3d(0.02, 0.01, 0));
  const Eigen::Isometry3d left_T_right = makePose(Eigen::Vector3d(0, 0.01, 0), Eigen::Vector3d(0.005, 0, 0));
  const Eigen::Isometry3d right = left_T_right.inverse() * kCameraTTarget;
  const std::vector<Eigen::Vector3d> points = {{0, 0, 0}, {0.02, 0, 0}, {0, 0.01, 0}, {0.02, 0.01, 0}};
  const std::vector<Eigen::Vector2d> pixels = {{100, 100}, {200, 100}, {100, 150}, {200, 150}};
  PairingOptions o;
  o.mode = CaptureMode::Auto;
  o.stereo = true;
  SamplePairer p(o);
  p.setStereoExtrinsic(left_T_right);
  for (int k = 0; k <= 100; ++k) p.addRobotPose(stamped(0.005 * k, robot));
  for (int k = 0; k < 4; ++k) {
    TargetObservation left, r;
    left.pose = stamped(0.3 + 0.1 * k, kCameraTTarget);
    left.target_T_turned = r.target_T_turned = turn;
    left.corners = r.corners = pixels;
    left.corner_points = r.corner_points = points;
    r.pose = stamped(0.3 + 0.1 * k + 0.001, right);
    if (k == 1) {
      r.pose = stamped(0.3 + 0.1 * k + 0.001, right * turn);
      for (auto& X : r.corner_points) X = turn.inverse() * X;  // the same pixels, named in the turned frame
    }
    p.addObservation(left, 1.0);
    p.addObservation(r, 1.0, true);
  }
  for (int k = 101; k <= 200; ++k) p.addRobotPose(stamped(0.005 * k, robot));
  p.update(1.0, {});
  const auto taken = p.finish({});
  ASSERT_EQ(taken.size(), 1u);
  EXPECT_EQ(count(p, Rejection::StereoInconsistent), 0);
  EXPECT_EQ(count(p, Rejection::Inconsistent), 0);
  const Sample& s = taken[0];
  EXPECT_EQ(s.observations, 4);
  ASSERT_TRUE(s.camera_right_T_target.has_value());
  EXPECT_LT(poseError(*s.camera_right_T_target, right).rotation_rad, 1e-9);
  EXPECT_LT(poseError(*s.camera_right_T_target, right).translation, 1e-9);
  // Every corner keeps its pixel under the name of its point as read by the other pairs.
  ASSERT_EQ(s.corners_right.size(), 4u);
  for (size_t k = 0; k < 4; ++k) {
    const int id = s.corner_ids_right.empty() ? static_cast<int>(k) : s.corner_ids_right[k];
    EXPECT_LT((p.targetPoints()[static_cast<size_t>(id)] - points[k]).norm(), 1e-12) << k;
    EXPECT_LT((s.corners_right[k] - pixels[k]).norm(), 1e-9) << k;
  }
  // The same pair of a target with one reading stays inconsistent.
  SamplePairer q(o);
  q.setStereoExtrinsic(left_T_right);
  for (int k = 0; k <= 100; ++k) q.addRobotPose(stamped(0.005 * k, robot));
  for (int k = 0; k < 4; ++k) {
    q.addObservation(stamped(0.3 + 0.1 * k, kCameraTTarget), 1.0);
    q.addObservation(stamped(0.3 + 0.1 * k + 0.001, k == 1 ? Eigen::Isometry3d(right * turn) : right), 1.0, true);
  }
  for (int k = 101; k <= 200; ++k) q.addRobotPose(stamped(0.005 * k, robot));
  q.update(1.0, {});
  EXPECT_EQ(q.finish({}).size(), 1u);
  EXPECT_EQ(count(q, Rejection::StereoInconsistent), 1);
}

TEST(SamplePairer, ARobotPoseFromTheFutureIsRefusedAndThePairingGoesOn) {
  const PausingTrajectory traj = fourPoses();
  SamplePairer p(singleObservations(CaptureMode::Auto));  // a sample per observation: no pause to close
  std::vector<Sample> taken;
  for (int k = 0; k < 4; ++k) {
    const double t = traj.pauseStart(k);
    for (int i = 0; i <= 180; ++i) {
      const double stamp = t + i / 200.0;
      p.addRobotPose(stamped(stamp, traj.at(stamp)), stamp);
    }
    // One pose stamped a day ahead of the clock (a bad publisher): refused, counted.
    p.addRobotPose(stamped(t + 86400.0, traj.at(t)), t + 0.9);
    p.addObservation(stamped(t + 0.5, kCameraTTarget), t + 0.9);
    for (const auto& s : p.update(t + 0.9, taken)) taken.push_back(s);
  }
  EXPECT_EQ(taken.size(), 4u);
  EXPECT_EQ(count(p, Rejection::Stale), 0) << p.stats().last_rejection;
  EXPECT_EQ(p.stats().robot_rejected[static_cast<int>(Rejection::Future)], 4);
  // Within max_future_s ahead is fine (a clock slightly behind), beyond it refused.
  p.addRobotPose(stamped(traj.pauseStart(3) + 10.5, traj.at(traj.pauseStart(3))), traj.pauseStart(3) + 1.0);
  EXPECT_EQ(p.stats().robot_rejected[static_cast<int>(Rejection::Future)], 4);
  EXPECT_EQ(p.stats().robot_poses, 4 * 181 + 1);
}

TEST(SamplePairer, AnObservationFromTheFutureIsRefused) {
  SamplePairer p;
  p.addObservation(stamped(1000.0, kCameraTTarget), 10.0);
  EXPECT_EQ(count(p, Rejection::Future), 1);
  EXPECT_NE(p.stats().last_rejection.find("990.000 s ahead of the clock"), std::string::npos)
      << p.stats().last_rejection;
  EXPECT_EQ(p.pending(), 0u);
  // A clock that has not started (simulated time before its first message) judges nothing.
  p.addObservation(stamped(1000.0, kCameraTTarget), 0.0);
  EXPECT_EQ(count(p, Rejection::Future), 1);
}

TEST(SamplePairer, AClockJumpingBackClearsTheBuffers) {
  const PausingTrajectory traj = fourPoses();
  SamplePairer p(singleObservations(CaptureMode::Auto));  // a sample per observation: no pause to close
  std::vector<Sample> taken;
  // The session, then the same bag played again from its start: the stamps and the clock go back 6 s.
  for (double offset : {0.0, -6.0}) {
    for (int k = 0; k < 2; ++k) {
      const double t = traj.pauseStart(2 * (offset == 0.0 ? 0 : 1) + k) + (offset == 0.0 ? 0.0 : offset);
      const int pose = 2 * (offset == 0.0 ? 0 : 1) + k;
      for (int i = 0; i <= 180; ++i) {
        const double stamp = t + i / 200.0;
        p.addRobotPose(stamped(stamp, traj.at(traj.pauseStart(pose) + i / 200.0)), stamp);
      }
      p.addObservation(stamped(t + 0.5, kCameraTTarget), t + 0.9);
      for (const auto& s : p.update(t + 0.9, taken)) taken.push_back(s);
    }
  }
  EXPECT_EQ(taken.size(), 4u) << p.stats().last_rejection;
  EXPECT_EQ(p.stats().clock_jumps_back, 1);
  EXPECT_EQ(count(p, Rejection::Stale), 0);
  // The robot poses before the jump are gone: only those since it remain.
  EXPECT_LT(p.robotPoses().newest(), traj.pauseStart(3));
  EXPECT_EQ(p.robotPoses().size(), 2u * 181u);
}

TEST(CheckPose, TranslationsBeyondTheBoundAreNotFinite) {
  StampedPose p;
  p.translation = Eigen::Vector3d(1.8e300, 0, 0);
  EXPECT_EQ(checkPose(p, 1e-3, nullptr), Rejection::NotFinite);
  p.translation = Eigen::Vector3d(999, 0, 0);
  EXPECT_FALSE(checkPose(p, 1e-3, nullptr).has_value());
}

namespace {

// A stereo session as a rig streams it: robot poses at 400 Hz with encoder jitter (0.02 deg and 0.02 mm, which trips
// the stillness gate now and then), both cameras at 20 Hz (the right one stamped 2 ms after the left), 2 % NaN
// messages, 2 % left poses 0.5 m off (the right one fine) and a wild left pose as the first still observation of
// pause 1. Each message is given with its stream (0 robot, 1 left, 2 right) and its stamp; `Arrival` says when it
// comes.
struct Message {
  int stream;
  StampedPose pose;
  double arrival = 0.0;
};
struct RigSession {
  PausingTrajectory traj;
  Eigen::Isometry3d effector_T_left, left_T_right, base_T_target;
  std::vector<Message> messages;  // in stamp order per stream
  std::vector<double> glitch_stamps;

  Eigen::Isometry3d leftTTarget(const Eigen::Isometry3d& base_T_effector) const {
    return effector_T_left.inverse() * base_T_effector.inverse() * base_T_target;
  }
};

RigSession rigSession(unsigned seed) {
  RigSession r;
  r.traj = fourPoses();
  r.traj.pause_s = 2.0;
  r.traj.move_s = 0.8;
  r.effector_T_left = makePose(Eigen::Vector3d(-0.5, 0.02, 0.01), Eigen::Vector3d(0.002, -0.003, 0.01));
  r.left_T_right = makePose(Eigen::Vector3d(0.003, -0.005, 0.002), Eigen::Vector3d(0.0052, 0.0001, -0.0002));
  r.base_T_target = makePose(Eigen::Vector3d(M_PI, 0.1, 0), Eigen::Vector3d(0.45, 0.0, 0.5));
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> n01(0.0, 1.0);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  const auto noise = [&](double rad, double m) {
    return makePose(Eigen::Vector3d(rad * n01(rng), rad * n01(rng), rad * n01(rng)),
                    Eigen::Vector3d(m * n01(rng), m * n01(rng), m * n01(rng)));
  };
  for (double t = r.traj.start_s - 0.3; t <= r.traj.end() + 0.3; t += 0.0025) {
    r.messages.push_back({0, stamped(t, r.traj.at(t) * noise(0.02 * M_PI / 180.0, 2e-5))});
  }
  const double first_still = r.traj.pauseStart(1) + 0.15;
  for (double t = r.traj.start_s + 0.007; t <= r.traj.end() + 0.2; t += 0.05) {
    Eigen::Isometry3d left = r.leftTTarget(r.traj.at(t)) * noise(3e-4, 5e-5);
    const Eigen::Isometry3d right = r.left_T_right.inverse() * r.leftTTarget(r.traj.at(t)) * noise(3e-4, 5e-5);
    const bool wild = std::abs(t - first_still) < 0.025 || u01(rng) < 0.02;
    if (wild) {
      left.translation().z() += 0.5;
      r.glitch_stamps.push_back(t);
    }
    Message l{1, stamped(t, left)}, rm{2, stamped(t + 0.002, right)};
    for (Message* m : {&l, &rm}) {
      if (u01(rng) < 0.02) m->pose.translation.x() = std::nan("");
    }
    r.messages.push_back(l);
    r.messages.push_back(rm);
  }
  return r;
}

// Arrival times: each stream late by its latency plus a jitter up to `jitter_s`, in order within the stream (one
// publisher per topic), interleaved across streams by arrival.
std::vector<Message> arrive(std::vector<Message> messages, const std::array<double, 3>& latency_s, double jitter_s,
                            unsigned seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0.0, jitter_s);
  std::array<double, 3> last{-1e9, -1e9, -1e9};
  for (Message& m : messages) {
    m.arrival = std::max(last[m.stream], m.pose.stamp + latency_s[m.stream] + u(rng));
    last[m.stream] = m.arrival;
  }
  std::stable_sort(messages.begin(), messages.end(),
                   [](const Message& a, const Message& b) { return a.arrival < b.arrival; });
  return messages;
}

struct RigRun {
  std::vector<Sample> samples;
  PairingStats stats;
};

// Feeds the messages in arrival order, letting the pairing decide after a random share of them (a timer's phase, a
// loaded CPU that serves several messages at once), then ends the input.
RigRun feedRig(const PairingOptions& options, const RigSession& rig, const std::vector<Message>& arrivals,
               double update_share, unsigned seed) {
  SamplePairer p(options);
  p.setStereoExtrinsic(rig.left_T_right);
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  RigRun out;
  for (const Message& m : arrivals) {
    if (m.stream == 0) {
      p.addRobotPose(m.pose, m.arrival);
    } else {
      p.addObservation(m.pose, m.arrival, m.stream == 2);
    }
    if (u01(rng) < update_share) {
      for (const Sample& s : p.update(m.arrival, out.samples)) out.samples.push_back(s);
    }
  }
  for (const Sample& s : p.finish(out.samples)) out.samples.push_back(s);
  out.stats = p.stats();
  return out;
}

}  // namespace

// The live node and handeye_from_bag receive the same messages, the node with other latencies, another interleaving
// of the topics and its own timer; the samples (and every counter) must be the same, bit for bit, as long as the robot
// poses and the right camera lag the left one by less than max_wait_s and every observation the robot poses by less
// than max_age_s.
TEST(SamplePairerPauses, ShuffledArrivalsGiveTheSameSamples) {
  const RigSession rig = rigSession(21);
  PairingOptions o;
  o.mode = CaptureMode::Auto;
  o.stereo = true;
  struct Schedule {
    std::array<double, 3> latency;
    double jitter, update_share;
  };
  const std::vector<Schedule> schedules = {
      {{0.0005, 0.030, 0.031}, 0.004, 1.0},  // as a bag records them, decided after every message
      {{0.0005, 0.030, 0.031}, 0.004, 0.1},  // the same, decided now and then
      {{0.30, 0.030, 0.031}, 0.05, 1.0},     // the robot poses lag the cameras by 0.3 s
      {{0.0005, 0.35, 0.10}, 0.10, 0.5},     // the left camera lags by up to 0.45 s, the right one less
      {{0.10, 0.20, 0.40}, 0.30, 0.3},       // every stream late and jittery
      {{0.0005, 0.0005, 0.0005}, 0.40, 1.0}  // all at once, each stream up to 0.4 s late
  };
  std::vector<RigRun> runs;
  for (size_t k = 0; k < schedules.size(); ++k) {
    const Schedule& s = schedules[k];
    runs.push_back(feedRig(o, rig, arrive(rig.messages, s.latency, s.jitter, 100 + k), s.update_share, 200 + k));
  }
  const RigRun& ref = runs.front();
  ASSERT_EQ(ref.samples.size(), rig.traj.poses.size());
  for (size_t k = 0; k < ref.samples.size(); ++k) {
    const Sample& s = ref.samples[k];
    EXPECT_POSE_NEAR(s.base_T_effector, rig.traj.poses[k], 2e-4, 2e-5) << k;
    // No glitch in it: both cameras agree with the truth at the sample's robot pose.
    EXPECT_LT(poseError(s.camera_T_target, rig.leftTTarget(s.base_T_effector)).translation, 1e-4) << k;
    EXPECT_LT(poseError(*s.camera_right_T_target, rig.left_T_right.inverse() * rig.leftTTarget(s.base_T_effector))
                  .translation,
              1e-4)
        << k;
    // The still part of a 2 s pause at 20 Hz, less the NaN, wild and jitter-tripped ones.
    EXPECT_GE(s.observations, 20) << k;
  }
  EXPECT_GT(ref.stats.rejected[static_cast<int>(Rejection::StereoInconsistent)], 0);
  EXPECT_EQ(ref.stats.rejected[static_cast<int>(Rejection::Stale)], 0);
  for (size_t r = 1; r < runs.size(); ++r) {
    SCOPED_TRACE("schedule " + std::to_string(r));
    ASSERT_EQ(runs[r].samples.size(), ref.samples.size());
    for (size_t k = 0; k < ref.samples.size(); ++k) {
      const Sample &a = ref.samples[k], &b = runs[r].samples[k];
      EXPECT_EQ(a.stamp, b.stamp) << k;
      EXPECT_EQ(a.observations, b.observations) << k;
      EXPECT_TRUE(a.base_T_effector.isApprox(b.base_T_effector, 0.0)) << k;
      EXPECT_TRUE(a.camera_T_target.isApprox(b.camera_T_target, 0.0)) << k;
      EXPECT_TRUE(a.camera_right_T_target->isApprox(*b.camera_right_T_target, 0.0)) << k;
    }
    EXPECT_EQ(runs[r].stats.rejected, ref.stats.rejected);
    EXPECT_EQ(runs[r].stats.valid_pairs, ref.stats.valid_pairs);
    EXPECT_EQ(runs[r].stats.pauses_refused, ref.stats.pauses_refused);
    EXPECT_EQ(runs[r].stats.skipped_close, ref.stats.skipped_close);
  }
}

// An encoder's jitter that trips the stillness gate at the pause's pose loses that observation, not the pause: the
// sample is the average of the still part, not of what came before the first trip.
TEST(SamplePairerPauses, JitterThatTripsTheStillnessGateDoesNotEndThePause) {
  const RigSession rig = rigSession(5);
  PairingOptions o;
  o.mode = CaptureMode::Auto;
  o.stereo = true;
  const RigRun run = feedRig(o, rig, arrive(rig.messages, {0.0005, 0.03, 0.031}, 0.004, 1), 1.0, 2);
  ASSERT_EQ(run.samples.size(), rig.traj.poses.size());
  EXPECT_GT(run.stats.rejected[static_cast<int>(Rejection::Moving)], 4 * 12);  // the moves, and some jitter
  EXPECT_EQ(run.stats.skipped_close, 0);                                       // no pause split into parts
  for (const Sample& s : run.samples) EXPECT_GE(s.observations, 20);
}

// A single observation never becomes a sample by default; one that is wild (in the left camera) at the start of a
// pause is never its sample, with the extrinsic known or not.
TEST(SamplePairerPauses, ASingleOrWildObservationIsNeverASample) {
  const PausingTrajectory traj = fourPoses();
  PairingOptions o;
  o.mode = CaptureMode::Auto;
  SamplePairer p(o);
  feedRobot(&p, traj, traj.start_s, traj.pauseStart(0) + 1.6, 200.0);
  p.addObservation(stamped(traj.pauseStart(0) + 0.5, kCameraTTarget), traj.pauseStart(0) + 1.6);
  EXPECT_TRUE(p.update(traj.pauseStart(0) + 1.6, {}).empty());
  EXPECT_TRUE(p.finish({}).empty());
  EXPECT_EQ(p.stats().pauses_refused, 1);
  EXPECT_EQ(count(p, Rejection::ShortPause), 1);

  o.stereo = true;
  const Eigen::Isometry3d left_T_right = makePose(Eigen::Vector3d(0, 0.01, 0), Eigen::Vector3d(0.005, 0, 0));
  const Eigen::Isometry3d right = left_T_right.inverse() * kCameraTTarget;
  Eigen::Isometry3d wild = kCameraTTarget;
  wild.translation().z() += 0.5;
  for (const bool known : {true, false}) {
    for (const int good : {0, 1, 3}) {
      SCOPED_TRACE(std::string(known ? "extrinsic known, " : "no extrinsic, ") + std::to_string(good) + " good");
      SamplePairer q(o);
      if (known) q.setStereoExtrinsic(left_T_right);
      const double t = traj.pauseStart(0) + 0.2;
      feedRobot(&q, traj, traj.start_s, traj.pauseStart(0) + 1.6, 200.0);
      for (int k = 0; k <= good; ++k) {
        q.addObservation(stamped(t + 0.05 * k, k == 0 ? wild : kCameraTTarget), t + 1.0);
        q.addObservation(stamped(t + 0.05 * k, right), t + 1.0, true);
      }
      std::vector<Sample> taken = q.update(t + 1.4, {});
      for (const Sample& s : q.finish(taken)) taken.push_back(s);
      if (known) {
        EXPECT_EQ(count(q, Rejection::StereoInconsistent), 1);  // left out before the pause is averaged
      } else {
        // The pause's consensus leaves it out; with one good observation there is no majority (both left out).
        EXPECT_EQ(count(q, Rejection::Inconsistent), good == 0 ? 0 : good == 1 ? 2 : 1);
      }
      if (good < 2) {
        EXPECT_TRUE(taken.empty());
        EXPECT_EQ(q.stats().pauses_refused, 1);
      } else {
        ASSERT_EQ(taken.size(), 1u);
        EXPECT_EQ(taken[0].observations, good);
        EXPECT_LT(poseError(taken[0].camera_T_target, kCameraTTarget).translation, 1e-12);
      }
    }
  }
}

// ~status's "last sample: the average of N observations" is what the sample taken averaged: a later pause skipped as
// too close to it (or refused) does not change it.
TEST(SamplePairerPauses, TheLastSampleFiguresAreThoseOfTheSampleTaken) {
  PairingOptions o;
  o.mode = CaptureMode::Auto;
  o.pause_window_s = 0.35;  // splits one stay into pauses of 4 and 3 observations
  const Eigen::Isometry3d robot = makePose(Eigen::Vector3d(0.1, 0, 0), Eigen::Vector3d(0.4, 0, 0.3));
  SamplePairer p(o);
  for (int k = 0; k <= 200; ++k) p.addRobotPose(stamped(0.005 * k, robot));
  for (double t = 0.2; t <= 0.8 + 1e-9; t += 0.1) {
    const double jitter = 1e-5 * std::sin(40.0 * t);
    p.addObservation(stamped(t, kCameraTTarget * makePose(Eigen::Vector3d::Zero(), Eigen::Vector3d(jitter, 0, 0))),
                     1.0);
  }
  const auto taken = p.update(1.0, {});
  ASSERT_EQ(taken.size(), 1u);
  EXPECT_EQ(taken[0].observations, 4);
  const double jitter_mm = p.stats().last_jitter_translation_mm;
  EXPECT_GT(jitter_mm, 0.0);
  EXPECT_TRUE(p.finish(taken).empty());
  EXPECT_EQ(p.stats().skipped_close, 1);
  EXPECT_EQ(p.stats().last_pause_observations, 4);
  EXPECT_EQ(p.stats().last_jitter_translation_mm, jitter_mm);
}

// Manual mode: a request is answered by the next pause as soon as it holds pause_min_observations, one of them
// stamped at or after the request; the pause's earlier observations are in the average.
TEST(SamplePairerPauses, ARequestIsAnsweredOnceThePauseHoldsMinObservations) {
  PairingOptions o;
  o.pause_min_observations = 3;
  const Eigen::Isometry3d robot = makePose(Eigen::Vector3d(0.1, 0, 0), Eigen::Vector3d(0.4, 0, 0.3));
  SamplePairer p(o);
  std::vector<Sample> taken;
  int k = 0;
  for (double t = 0.1; t <= 1.5 + 1e-9; t += 0.1) {
    for (; 0.005 * k <= t + 0.1 + 1e-9; ++k) p.addRobotPose(stamped(0.005 * k, robot));
    if (std::abs(t - 0.8) < 1e-9) p.requestSample(0.75);
    p.addObservation(stamped(t, kCameraTTarget), t + 0.1);
    for (const Sample& s : p.update(t + 0.1, taken)) taken.push_back(s);
  }
  ASSERT_EQ(taken.size(), 1u);
  EXPECT_EQ(taken[0].observations, 8);  // 0.1 to 0.8: the observation at 0.8 answered it
  EXPECT_FALSE(p.requestPending());
  EXPECT_TRUE(p.finish(taken).empty());  // the rest of the stay: no request
}
