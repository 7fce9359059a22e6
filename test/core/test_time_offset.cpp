// The time offset's first step (src/core/time_offset.cpp): angular speeds, their correlation and its errors; the
// streams it reads (src/core/pose_stream.cpp); the pairing that applies an offset (src/core/pairing.cpp).
#include <gtest/gtest.h>

#include <cmath>

#include "../common/trajectory.h"
#include "../common/wobble.h"
#include "handeye_ata/core/error.h"
#include "handeye_ata/core/pairing.h"
#include "handeye_ata/core/se3.h"
#include "handeye_ata/core/time_offset.h"
#include "test_util.h"

using namespace handeye_ata;
using handeye_ata::test::record;
using handeye_ata::test::stamped;
using handeye_ata::test::Wobble;

namespace {

// Expects `f` to throw a HandEyeError whose message contains `part`.
template <class F>
void expectError(F f, const std::string& part) {
  try {
    f();
    ADD_FAILURE() << "no error; expected one containing '" << part << "'";
  } catch (const HandEyeError& e) {
    EXPECT_NE(std::string(e.what()).find(part), std::string::npos) << e.what();
  }
}

PoseStream invert(const PoseStream& s) {
  PoseStream out = s;
  for (auto& p : out) p.pose = p.pose.inverse();
  return out;
}

// Feeds both streams to `pairer` in stamp order, as they arrive live (each camera pose once the robot poses up to its
// stamp are in), updating after each observation; returns the samples taken.
std::vector<Sample> feed(SamplePairer* pairer, const PoseStream& robot, const PoseStream& camera) {
  std::vector<Sample> taken;
  size_t j = 0;
  for (const auto& c : camera) {
    while (j < robot.size() && robot[j].stamp <= c.stamp) {
      pairer->addRobotPose(stamped(robot[j].stamp, robot[j].pose));
      ++j;
    }
    pairer->addObservation(stamped(c.stamp, c.pose), c.stamp);
    for (const Sample& s : pairer->update(c.stamp, taken)) taken.push_back(s);
  }
  for (; j < robot.size(); ++j) pairer->addRobotPose(stamped(robot[j].stamp, robot[j].pose));
  for (const Sample& s : pairer->update(camera.back().stamp, taken)) taken.push_back(s);
  return taken;
}

}  // namespace

TEST(AngularSpeed, IsTheRateOfAConstantTurnAndUndefinedOutsideTheStream) {
  PoseStream s;
  const Eigen::Vector3d axis = Eigen::Vector3d(1, 2, -1).normalized();
  for (int k = 0; k <= 100; ++k)
    s.push_back({10.0 + 0.01 * k, makePose(Eigen::Vector3d(0.5 * 0.01 * k * axis), Eigen::Vector3d(0, 0, 0))});
  const std::vector<double> v = angularSpeed(streamBuffer(s), 9.9, 0.01, 141, 0.1, 0.05);
  int defined = 0;
  for (size_t k = 0; k < v.size(); ++k) {
    const double t = 9.9 + 0.01 * k;
    if (t < 10.05 - 1e-9 || t > 10.95 + 1e-9) {
      EXPECT_TRUE(std::isnan(v[k])) << "t " << t;
    } else if (!std::isnan(v[k])) {
      EXPECT_NEAR(v[k], 0.5, 1e-9) << "t " << t;
      ++defined;
    }
  }
  EXPECT_GE(defined, 85);
}

TEST(AngularSpeed, IsUndefinedAcrossAGap) {
  PoseStream s;
  for (int k = 0; k <= 100; ++k) {
    if (k > 40 && k < 60) continue;  // 0.2 s without poses
    s.push_back({0.01 * k, makePose(Eigen::Vector3d(0, 0, 0.3 * 0.01 * k), Eigen::Vector3d(0, 0, 0))});
  }
  const std::vector<double> v = angularSpeed(streamBuffer(s), 0.0, 0.01, 101, 0.04, 0.05);
  EXPECT_TRUE(std::isnan(v[50]));
  EXPECT_NEAR(v[20], 0.3, 1e-9);
  EXPECT_NEAR(v[80], 0.3, 1e-9);
}

TEST(CorrelateAngularSpeeds, FindsTheOffsetOfExactStreams) {
  for (const double d : {0.0, 0.03, 0.1, -0.072, 0.3}) {
    const auto r = record(Wobble(), Setup::EyeInHand, d);
    const SpeedCorrelation c = correlateAngularSpeeds(r.robot, r.camera);
    EXPECT_NEAR(c.offset_s, d, 0.0005) << "offset " << d;
    EXPECT_GT(c.peak, 0.99);
    EXPECT_GT(c.overlap_s, 18.0);
    EXPECT_GT(c.moving_s, 10.0);
    EXPECT_EQ(c.robot_poses, static_cast<int>(r.robot.size()));
    EXPECT_FALSE(c.curve.empty());
  }
}

TEST(CorrelateAngularSpeeds, FindsItThroughNoiseForBothSetupsAndEitherCameraPoseDirection) {
  for (const handeye_ata::Setup setup : {Setup::EyeInHand, Setup::EyeOnBase}) {
    const auto r = record(Wobble(), setup, 0.055, 100.0, 20.0, 200.0, 30.0, 0.2, 0.5);
    const SpeedCorrelation c = correlateAngularSpeeds(r.robot, r.camera);
    EXPECT_NEAR(c.offset_s, 0.055, 0.003) << toString(setup);
    // The camera's pose in the target frame (the ETH files) turns by the same angles.
    EXPECT_NEAR(correlateAngularSpeeds(r.robot, invert(r.camera)).offset_s, c.offset_s, 1e-9);
  }
}

TEST(CorrelateAngularSpeeds, FindsItOnAPausingSessionWhoseCameraSeesTheMoves) {
  test::PausingTrajectory traj;
  std::mt19937_64 rng(3);
  for (int k = 0; k < 12; ++k) traj.poses.push_back(test::randomPose(rng, 0.5, 0.05));
  traj.start_s = 100.0;
  traj.pause_s = 0.4;
  traj.move_s = 1.0;
  const auto r = record(traj, Setup::EyeInHand, 0.08, 99.0, 18.0, 100.0, 20.0, 0.1, 0.3);
  EXPECT_NEAR(correlateAngularSpeeds(r.robot, r.camera).offset_s, 0.08, 0.003);
}

TEST(CorrelateAngularSpeeds, NamesBadInput) {
  const auto r = record(Wobble(), Setup::EyeInHand, 0.04);
  // Too few poses.
  expectError([&] { correlateAngularSpeeds(PoseStream(r.robot.begin(), r.robot.begin() + 5), r.camera); },
              "too few poses: the robot stream has 5");
  // Streams that do not overlap: the camera an hour later.
  PoseStream later = r.camera;
  for (auto& p : later) p.stamp += 3600.0;
  expectError([&] { correlateAngularSpeeds(r.robot, later); }, "the streams do not overlap");
  // Barely overlapping: only a few camera poses within the robot's span.
  PoseStream tail(r.camera.begin(), r.camera.begin() + 40);
  for (size_t k = 0; k < tail.size(); ++k) tail[k].stamp = 100.0 + 20.3 + k / 30.0;  // the robot ends at 120
  expectError([&] { correlateAngularSpeeds(r.robot, tail); }, "too few poses where the streams overlap");
  // No moving segment: the robot still.
  PoseStream still = r.robot;
  for (auto& p : still) p.pose = r.robot.front().pose;
  PoseStream still_camera = r.camera;
  for (auto& p : still_camera) p.pose = r.camera.front().pose;
  expectError([&] { correlateAngularSpeeds(still, still_camera); }, "no moving segment");
  // Turning at one constant speed: moving, but nothing to align.
  PoseStream steady;
  for (const auto& p : r.robot)
    steady.push_back({p.stamp, makePose(Eigen::Vector3d(0, 0, 0.5 * p.stamp), Eigen::Vector3d(0, 0, 0))});
  expectError([&] { correlateAngularSpeeds(steady, steady); }, "do not vary");
  // Stamps out of order, a NaN.
  PoseStream unordered = r.camera;
  std::swap(unordered[3], unordered[4]);
  expectError([&] { correlateAngularSpeeds(r.robot, unordered); }, "camera stream: pose 4");
  PoseStream nan = r.robot;
  nan[7].pose.translation().x() = NAN;
  expectError([&] { correlateAngularSpeeds(nan, r.camera); }, "robot stream: pose 7 at");
  // Bad settings.
  TimeOffsetOptions o;
  o.resolution_s = 0.0;
  expectError([&] { correlateAngularSpeeds(r.robot, r.camera, o); }, "resolution_s must be positive");
}

TEST(CorrelateAngularSpeeds, NeedsTheMovesInViewOfTheCamera) {
  // The camera sees the target only while the robot is still (pauses): no moving segment to correlate.
  test::PausingTrajectory traj;
  std::mt19937_64 rng(4);
  for (int k = 0; k < 10; ++k) traj.poses.push_back(test::randomPose(rng, 0.5, 0.05));
  traj.start_s = 100.0;
  const auto r = record(traj, Setup::EyeInHand, 0.05, 99.0, 16.0);
  PoseStream paused;
  for (const auto& p : r.camera) {
    const double t = p.stamp - 0.05 - traj.start_s;
    const double into = t - std::floor(t / traj.period()) * traj.period();
    if (t > 0.0 && into > 0.1 && into < traj.pause_s - 0.1) paused.push_back(p);
  }
  expectError([&] { correlateAngularSpeeds(r.robot, paused); }, "no moving segment");
}

TEST(StreamRecorder, KeepsOrderAndTheLastStretchAndStartsOverWhenTimeJumpsBack) {
  StreamRecorder rec(2.0);
  const Eigen::Isometry3d I = Eigen::Isometry3d::Identity();
  for (double t : {1.0, 1.5, 1.2, 2.0, 3.5}) rec.addRobot(t, I);
  rec.addRobot(2.0, makePose(Eigen::Vector3d(0, 0, 0.1), Eigen::Vector3d(0, 0, 0)));  // same stamp: replaced
  PoseStream r = rec.robot();
  ASSERT_EQ(r.size(), 3u);  // 1.0 and 1.2 are older than 3.5 - 2
  EXPECT_DOUBLE_EQ(r[0].stamp, 1.5);
  EXPECT_DOUBLE_EQ(r[1].stamp, 2.0);
  EXPECT_NEAR(rotationAngle(r[1].pose.linear()), 0.1, 1e-12);
  EXPECT_DOUBLE_EQ(r[2].stamp, 3.5);
  rec.addCamera(3.4, I);
  rec.addRobot(0.5, I);  // 3 s back: a bag played again
  EXPECT_EQ(rec.robot().size(), 1u);
  EXPECT_TRUE(rec.camera().empty());
}

TEST(PairStreams, InterpolatesTheRobotAtTheCameraStampMinusTheOffset) {
  const auto r = record(Wobble(), Setup::EyeInHand, 0.047);
  std::vector<int> index;
  const std::vector<Sample> paired = pairStreams(r.robot, r.camera, 0.047, 0.05, &index);
  ASSERT_EQ(paired.size(), index.size());
  ASSERT_GT(paired.size(), 550u);
  double worst_right = 0.0, worst_wrong = 0.0;
  for (size_t k = 0; k < paired.size(); ++k) {
    EXPECT_NEAR(paired[k].stamp, r.camera[index[k]].stamp - 0.047, 1e-12);
    const Eigen::Isometry3d implied = paired[k].base_T_effector * r.parent_T_camera * paired[k].camera_T_target;
    worst_right = std::max(worst_right, poseError(implied, r.anchor_T_target).translation);
  }
  for (const Sample& s : pairStreams(r.robot, r.camera, 0.0, 0.05)) {
    const Eigen::Isometry3d implied = s.base_T_effector * r.parent_T_camera * s.camera_T_target;
    worst_wrong = std::max(worst_wrong, poseError(implied, r.anchor_T_target).translation);
  }
  EXPECT_LT(worst_right, 2e-4);  // the interpolation between 200 Hz poses
  EXPECT_GT(worst_wrong, 10.0 * worst_right);
}

TEST(SamplePairer, PairsWithTheRobotPoseAtTheStampMinusTheOffsetAndRecordsRawStamps) {
  const auto r = record(Wobble(), Setup::EyeInHand, 0.06, 100.0, 3.0);
  PairingOptions o;
  o.mode = CaptureMode::Auto;
  o.still_window_s = 0.0;  // continuous collection: samples while moving, each observation alone
  o.pause_max_observations = 1;
  o.pause_min_observations = 1;
  o.auto_min_rotation_deg = 0.0;
  o.auto_min_translation_mm = 0.0;
  o.time_offset_s = 0.06;
  o.record_streams_s = 10.0;
  SamplePairer pairer(o);
  const std::vector<Sample> taken = feed(&pairer, r.robot, r.camera);
  ASSERT_GT(taken.size(), 80u);
  for (const Sample& s : taken) {
    const Eigen::Isometry3d implied = s.base_T_effector * r.parent_T_camera * s.camera_T_target;
    EXPECT_LT(poseError(implied, r.anchor_T_target).translation, 2e-4) << "stamp " << s.stamp;
  }
  EXPECT_NEAR(taken.front().stamp, r.camera.front().stamp - 0.06, 1e-9);  // on the robot's clock
  ASSERT_NE(pairer.recorder(), nullptr);
  EXPECT_EQ(pairer.recorder()->camera().size(), r.camera.size());
  EXPECT_DOUBLE_EQ(pairer.recorder()->camera().front().stamp, r.camera.front().stamp);  // raw
  EXPECT_EQ(pairer.recorder()->robot().size(), r.robot.size());
  EXPECT_EQ(SamplePairer(PairingOptions()).recorder(), nullptr);

  // Without the offset the same observations pair with the wrong robot poses.
  o.time_offset_s = 0.0;
  SamplePairer wrong(o);
  const std::vector<Sample> wrong_taken = feed(&wrong, r.robot, r.camera);
  EXPECT_GT(wrong_taken.size(), 80u);
  double worst = 0.0;
  for (const Sample& s : wrong_taken) {
    worst = std::max(
        worst, poseError(s.base_T_effector * r.parent_T_camera * s.camera_T_target, r.anchor_T_target).translation);
  }
  EXPECT_GT(worst, 2e-3);
}
