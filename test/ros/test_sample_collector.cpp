// The frames of what the SampleCollector (src/ros/sample_collector.cpp) is fed, as a real dVRK publishes them: a
// robot pose whose frame is not robot_base_frame (measured_cp in Cart) is used with a lasting warning, a target pose in
// another frame is rejected (wrong_frame) or brought into the camera frame through TF, gscam's leading '/' is
// dropped, a TF lookup problem lasts until that lookup succeeds, and the stereo extrinsic comes from the two
// camera_infos of a rectified pair. No master: messages are fed directly.
#include <gtest/gtest.h>

#include "../common/test_paths.h"
#include "../core/test_util.h"
#include "handeye_ata/ros/camera_models.h"
#include "handeye_ata/ros/conversions.h"
#include "handeye_ata/ros/sample_collector.h"

using namespace handeye_ata;

namespace {

StampedPose pose(const Eigen::Isometry3d& T, double stamp, const std::string& frame) {
  return toStampedPose(toPoseStamped(T, frame, ros::Time(stamp)));
}

NodeSettings settings() {
  NodeSettings s;
  s.frames.robot_base = "ECM_base";
  s.frames.robot_effector = "ECM";
  s.frames.camera = "left";
  s.robot_source = PoseSource::Topic;
  s.robot_pose_topic = "/ECM/measured_cp";
  s.pairing.mode = CaptureMode::Auto;
  s.pairing.still_window_s = 0.0;
  s.pairing.pause_max_observations = 1;  // a sample per observation: these tests are about frames, not pauses
  s.pairing.pause_min_observations = 1;
  return s;
}

bool mentions(const std::vector<std::string>& problems, const std::string& what) {
  for (const auto& p : problems)
    if (p.find(what) != std::string::npos) return true;
  return false;
}

tf2_msgs::TFMessage tfOf(const Eigen::Isometry3d& T, const std::string& parent, const std::string& child, double t) {
  tf2_msgs::TFMessage m;
  m.transforms.push_back(toTransformStamped(T, parent, child, ros::Time(t)));
  return m;
}

const Eigen::Isometry3d kCameraTTarget = makePose(Eigen::Vector3d(0.1, -0.2, 0.05), Eigen::Vector3d(0.01, 0.0, 0.12));

// Feeds robot poses over [t - 0.1, t + 0.1] (the robot still, turned by t deg about z: each pair far from the
// others) and one target pose at t; returns the samples taken.
std::vector<Sample> feedPair(SampleCollector& c, SampleStore& store, double t, const std::string& robot_frame,
                             const StampedPose& target) {
  const Eigen::Isometry3d robot = makePose(Eigen::Vector3d(0, 0, t * M_PI / 180.0), Eigen::Vector3d::Zero());
  for (int k = -10; k <= 10; ++k) c.onRobotPose(pose(robot, t + 0.01 * k, robot_frame), t + 0.01 * k);
  c.onTargetPose(target, false, t + 0.1);
  return c.process(t + 0.1, &store);
}

}  // namespace

TEST(SampleCollectorFrames, RobotPoseInAnotherBaseIsUsedWithALastingWarning) {
  SampleCollector c(settings());
  SampleStore store(settings().sessionHeader(), "");
  store.open(false);
  // dVRK with setup joints: /ECM/measured_cp is in Cart.
  ASSERT_EQ(feedPair(c, store, 10.0, "Cart", pose(kCameraTTarget, 10.0, "left")).size(), 1u);
  EXPECT_TRUE(
      mentions(c.problems(), "robot poses on /ECM/measured_cp are in frame Cart, not robot_base_frame ECM_base"))
      << (c.problems().empty() ? "no problem" : c.problems()[0]);
  // Still there after more poses in Cart; gone when they come in the base (local/measured_cp), leading '/' or not.
  c.onRobotPose(pose(Eigen::Isometry3d::Identity(), 10.5, "Cart"), 10.5);
  EXPECT_TRUE(mentions(c.problems(), "frame Cart"));
  c.onRobotPose(pose(Eigen::Isometry3d::Identity(), 10.6, "/ECM_base"), 10.6);
  EXPECT_TRUE(c.problems().empty()) << c.problems()[0];
  // Switched off (dVRK 1.7's PoseStamped carry the arm's own name).
  NodeSettings off = settings();
  off.check_robot_pose_frame = false;
  SampleCollector quiet(off);
  quiet.onRobotPose(pose(Eigen::Isometry3d::Identity(), 1.0, "ECM"), 1.0);
  EXPECT_TRUE(quiet.problems().empty());
}

TEST(SampleCollectorFrames, TargetPoseInAnotherFrameIsRejectedByReason) {
  SampleCollector c(settings());
  SampleStore store(settings().sessionHeader(), "");
  store.open(false);
  // aruco_ros with reference_frame: the pose of the marker in some other frame.
  EXPECT_TRUE(feedPair(c, store, 10.0, "ECM_base", pose(kCameraTTarget, 10.0, "world")).empty());
  const PairingStats& s = c.pairer().stats();
  EXPECT_EQ(s.rejected[static_cast<int>(Rejection::WrongFrame)], 1);
  EXPECT_EQ(s.observations, 1);
  EXPECT_NE(s.last_rejection.find("wrong_frame: target pose at 10.000 is in frame world, not the camera frame left"),
            std::string::npos)
      << s.last_rejection;
  // The camera frame with gscam's leading '/', or no frame at all: taken.
  EXPECT_EQ(feedPair(c, store, 20.0, "ECM_base", pose(kCameraTTarget, 20.0, "/left")).size(), 1u);
  EXPECT_EQ(feedPair(c, store, 30.0, "ECM_base", pose(kCameraTTarget, 30.0, "")).size(), 1u);
  EXPECT_EQ(toString(Rejection::WrongFrame), "wrong_frame");
}

TEST(SampleCollectorFrames, TargetPoseInAnotherFrameIsTransformedThroughTfWhenAsked) {
  NodeSettings s = settings();
  s.transform_target_poses = true;
  SampleCollector c(s);
  SampleStore store(s.sessionHeader(), "");
  store.open(false);
  const Eigen::Isometry3d left_T_marker_frame = makePose(Eigen::Vector3d(0.0, 0.3, 0.0), Eigen::Vector3d(0.02, 0, 0));
  const StampedPose in_other = pose(left_T_marker_frame.inverse() * kCameraTTarget, 10.0, "marker_frame");
  // Before TF knows the frame: rejected, and the problem stays in the status until the lookup works.
  EXPECT_TRUE(feedPair(c, store, 10.0, "ECM_base", in_other).empty());
  EXPECT_EQ(c.pairer().stats().rejected[static_cast<int>(Rejection::WrongFrame)], 1);
  EXPECT_TRUE(mentions(c.problems(), "target pose left -> marker_frame from TF")) << c.tfProblem();
  c.onTf(tfOf(left_T_marker_frame, "/left", "marker_frame", 0.0), true, 15.0);
  EXPECT_TRUE(mentions(c.problems(), "marker_frame"));  // a TF message alone does not clear it
  const StampedPose later = pose(left_T_marker_frame.inverse() * kCameraTTarget, 20.0, "marker_frame");
  const std::vector<Sample> taken = feedPair(c, store, 20.0, "ECM_base", later);
  ASSERT_EQ(taken.size(), 1u) << c.pairer().stats().last_rejection;
  EXPECT_POSE_NEAR(taken[0].camera_T_target, kCameraTTarget, 1e-9, 1e-9);
  EXPECT_TRUE(c.problems().empty()) << c.problems()[0];
}

TEST(SampleCollectorFrames, TfProblemStaysUntilThatLookupSucceeds) {
  NodeSettings s = settings();
  s.robot_source = PoseSource::Tf;
  s.target_source = PoseSource::Tf;
  s.frames.target = "target";
  SampleCollector c(s);
  // The robot chain works (gscam-era names with '/'), the target is published in a frame not connected to the camera.
  c.onTf(tfOf(Eigen::Isometry3d::Identity(), "/ECM_base", "/ECM", 1.0), false, 1.0);
  EXPECT_TRUE(c.problems().empty()) << c.problems()[0];
  c.onTf(tfOf(kCameraTTarget, "elsewhere", "target", 1.01), false, 1.01);
  EXPECT_NE(c.tfProblem().find("target pose left -> target from TF"), std::string::npos) << c.tfProblem();
  // A later robot pose does not hide it (it did: one problem string, cleared by any successful robot lookup).
  c.onTf(tfOf(Eigen::Isometry3d::Identity(), "ECM_base", "ECM", 1.02), false, 1.02);
  EXPECT_NE(c.tfProblem().find("target pose left -> target"), std::string::npos) << c.tfProblem();
  // A robot lookup problem and a target one are both shown.
  NodeSettings r = s;
  r.frames.robot_base = "Cart";
  SampleCollector both(r);
  both.onTf(tfOf(kCameraTTarget, "elsewhere", "target", 1.0), false, 1.0);
  EXPECT_NE(both.tfProblem().find("robot pose Cart -> ECM from TF"), std::string::npos) << both.tfProblem();
  EXPECT_NE(both.tfProblem().find("; target pose left -> target"), std::string::npos) << both.tfProblem();
  EXPECT_EQ(both.problems().size(), 2u);
}

TEST(SampleCollectorFrames, StereoExtrinsicFromBothCameraInfos) {
  NodeSettings s = settings();
  s.frames.camera_right = "right";
  s.target_pose_right_topic = "right/pose";
  s.pairing.stereo = true;
  SampleCollector c(s);
  std::string source;
  EXPECT_FALSE(c.stereoExtrinsic(&source).has_value());
  // A rectified pair with a non-identity R: right camera 5 mm to the right, turned 1 deg about y.
  const Eigen::Matrix3d R1 = expSO3(Eigen::Vector3d(0.0, -0.5 * M_PI / 180.0, 0.0));
  const Eigen::Matrix3d R2 = expSO3(Eigen::Vector3d(0.0, 0.5 * M_PI / 180.0, 0.0));
  sensor_msgs::CameraInfo left = readCameraFile(handeye_ata::test::packageDir() + "/test/data/camera_640x480.yaml");
  sensor_msgs::CameraInfo right = left;
  for (int i = 0; i < 9; ++i) {
    left.R[i] = R1(i / 3, i % 3);
    right.R[i] = R2(i / 3, i % 3);
  }
  right.P[3] = -right.P[0] * 0.005;
  c.onCameraInfo(right, true);
  EXPECT_FALSE(c.stereoExtrinsic(&source).has_value());  // the left R is still unknown
  EXPECT_TRUE(c.hasCameraInfo(true));
  EXPECT_FALSE(c.hasCameraInfo(false));
  c.onCameraInfo(left, false);
  const auto left_T_right = c.stereoExtrinsic(&source);
  ASSERT_TRUE(left_T_right.has_value());
  EXPECT_EQ(source, "camera_info");
  Eigen::Isometry3d expected = Eigen::Isometry3d::Identity();
  expected.linear() = R1.transpose() * R2;
  expected.translation() = R1.transpose() * Eigen::Vector3d(0.005, 0, 0);
  EXPECT_POSE_NEAR(*left_T_right, expected, 1e-12, 1e-12);
  // Left and right swapped on the topics: no baseline in the "right" one, and the status says why.
  c.onCameraInfo(right, false);
  c.onCameraInfo(left, true);
  EXPECT_FALSE(c.stereoExtrinsic(&source).has_value());
  EXPECT_TRUE(mentions(c.problems(), "no stereo extrinsic from the camera_info pair")) << c.problems().size();
}

// The stereo extrinsic coming after the observations (a /tf_static the node subscribed to after it was sent, camera
// infos that come later): the pause waits for it, with a warning, and its wild pair is left out once it comes, as
// handeye_from_bag leaves it out with the extrinsic read first.
TEST(SampleCollectorFrames, APauseWaitsForTheStereoExtrinsicToCheckItsPairs) {
  NodeSettings s = settings();
  s.frames.camera_right = "right";
  s.target_pose_right_topic = "right/pose";
  s.pairing.stereo = true;
  s.pairing.pause_max_observations = 150;
  s.pairing.pause_min_observations = 2;
  s.pairing.max_age_s = 0.5;
  SampleCollector c(s);
  SampleStore store(s.sessionHeader(), "");
  store.open(false);
  const Eigen::Isometry3d left_T_right = makePose(Eigen::Vector3d::Zero(), Eigen::Vector3d(0.005, 0, 0));
  const Eigen::Isometry3d robot = makePose(Eigen::Vector3d(0, 0, 0.3), Eigen::Vector3d(0.1, 0, 0.2));
  Eigen::Isometry3d wild = kCameraTTarget;
  wild.translation().z() += 0.5;  // the left camera's pose, the right one fine
  std::vector<Sample> taken;
  int k = 0;
  for (double t = 10.0; t <= 10.3 + 1e-9; t += 0.1) {
    for (; 9.9 + 0.01 * k <= t + 0.05; ++k) c.onRobotPose(pose(robot, 9.9 + 0.01 * k, "ECM_base"), t);
    c.onTargetPose(pose(t < 10.05 ? wild : kCameraTTarget, t, "left"), false, t);
    c.onTargetPose(pose(left_T_right.inverse() * kCameraTTarget, t, "right"), true, t);
    for (const Sample& x : c.process(t, &store)) taken.push_back(x);
  }
  // The robot poses pass the pause by max_age_s: it is over, and waits.
  for (; 9.9 + 0.01 * k <= 11.0; ++k) c.onRobotPose(pose(robot, 9.9 + 0.01 * k, "ECM_base"), 11.0);
  for (const Sample& x : c.process(11.0, &store)) taken.push_back(x);
  EXPECT_TRUE(taken.empty());
  EXPECT_EQ(c.pairer().pausesWaiting(), 1u);
  EXPECT_TRUE(mentions(c.problems(), "the pauses ended so far wait for the stereo extrinsic (TF left -> right"))
      << c.problems().size();
  c.onTf(tfOf(left_T_right, "left", "right", 9.0), true, 11.0);
  for (const Sample& x : c.process(11.0, &store)) taken.push_back(x);
  ASSERT_EQ(taken.size(), 1u);
  EXPECT_EQ(taken[0].observations, 3);
  EXPECT_LT(poseError(taken[0].camera_T_target, kCameraTTarget).translation, 1e-9);
  EXPECT_EQ(c.pairer().stats().rejected[static_cast<int>(Rejection::StereoInconsistent)], 1);
  EXPECT_EQ(c.stereoSource(), "tf");
  EXPECT_FALSE(mentions(c.problems(), "waits for the stereo extrinsic"));
}
