// ROS <-> core conversions (src/ros/conversions.cpp), without a master.
#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <cmath>
#include <random>

#include "../core/test_util.h"
#include "handeye_ata/core/projection.h"
#include "handeye_ata/core/se3.h"
#include "handeye_ata/io/node_settings.h"
#include "handeye_ata/ros/conversions.h"

using namespace handeye_ata;

TEST(Conversions, PoseMessagesKeepTheRawQuaternion) {
  geometry_msgs::PoseStamped p;
  p.header.stamp = ros::Time(12, 500000000);
  p.pose.position.x = 1.0;
  p.pose.orientation.w = 2.0;  // not normalised: the pairing must see it
  const StampedPose a = toStampedPose(p);
  EXPECT_DOUBLE_EQ(a.stamp, 12.5);
  EXPECT_EQ(a.translation.x(), 1.0);
  EXPECT_EQ(a.rotation_xyzw, Eigen::Vector4d(0, 0, 0, 2.0));
  geometry_msgs::TransformStamped t;
  t.header.stamp = ros::Time(3.25);
  t.transform.translation.z = -0.5;
  t.transform.rotation.x = 1.0;
  const StampedPose b = toStampedPose(t);
  EXPECT_DOUBLE_EQ(b.stamp, 3.25);
  EXPECT_EQ(b.translation.z(), -0.5);
  EXPECT_EQ(b.rotation_xyzw, Eigen::Vector4d(1, 0, 0, 0));
}

TEST(Conversions, TransformsRoundTripWithTheCanonicalSign) {
  std::mt19937_64 rng(9);
  for (int k = 0; k < 20; ++k) {
    const Eigen::Isometry3d T = test::randomPose(rng);
    const geometry_msgs::TransformStamped m = toTransformStamped(T, "tool", "camera", ros::Time(1.0));
    EXPECT_EQ(m.header.frame_id, "tool");
    EXPECT_EQ(m.child_frame_id, "camera");
    EXPECT_GE(m.transform.rotation.w, 0.0);
    EXPECT_POSE_NEAR(toIsometry(m.transform), T, 1e-12, 1e-12);
  }
}

TEST(Conversions, PoseMessagesCarryTheirFrameWithoutALeadingSlash) {
  geometry_msgs::PoseStamped p;
  p.header.frame_id = "/decklink_frame";
  p.pose.orientation.w = 1.0;
  EXPECT_EQ(toStampedPose(p).frame_id, "decklink_frame");
  geometry_msgs::TransformStamped t;
  t.header.frame_id = "Cart";
  EXPECT_EQ(toStampedPose(t).frame_id, "Cart");
  // geometry_msgs/Pose (dVRK 1.7 with -c v1_3_0) is refused by name, with what to use instead.
  const std::string why = poseTypeProblem("/dvrk/ECM/position_cartesian_current", "geometry_msgs/Pose");
  EXPECT_NE(why.find("carries no stamp"), std::string::npos) << why;
  EXPECT_NE(why.find("robot_source: tf"), std::string::npos) << why;
  EXPECT_NE(poseTypeProblem("/x", "std_msgs/String").find("expected geometry_msgs/PoseStamped"), std::string::npos);
}

TEST(Conversions, ParameterTreesBecomeYamlTheSettingsParserReads) {
  XmlRpc::XmlRpcValue params;
  params["mode"] = std::string("auto");
  params["resume"] = true;
  params["max_gap_s"] = 0.02;
  params["auto_min_rotation_deg"] = 7;  // an int on the parameter server
  params["camera_right_frame"] = std::string("");
  params["solver"]["method"] = std::string("park");
  params["solver"]["sigmas"]["robot_rotation_deg"] = 0.05;
  const NodeSettings s = parseNodeSettings(toYaml(params), "params");
  EXPECT_EQ(s.pairing.mode, CaptureMode::Auto);
  EXPECT_TRUE(s.resume);
  EXPECT_EQ(s.pairing.max_gap_s, 0.02);
  EXPECT_EQ(s.pairing.auto_min_rotation_deg, 7.0);
  EXPECT_EQ(s.frames.camera_right, "");
  EXPECT_EQ(s.solver.method, "park");
  EXPECT_EQ(s.solver.refinement.sigmas.robot_rotation_deg, 0.05);
}

namespace {

using handeye_ata::Matrix6d;
using handeye_ata::Vector6d;

// A pose perturbed by a small error in the core's convention (right-multiplied, rotation first).
Eigen::Isometry3d perturbed(const Eigen::Isometry3d& T, const Vector6d& e) {
  Eigen::Isometry3d out = T;
  out.linear() = T.linear() * handeye_ata::expSO3(e.head<3>());
  out.translation() = T.translation() + T.linear() * e.tail<3>();
  return out;
}

// ROS's PoseWithCovariance error of `measured` against `T`: [position difference; rotation about the parent's axes].
Vector6d rosError(const Eigen::Isometry3d& T, const Eigen::Isometry3d& measured) {
  Vector6d e;
  e.head<3>() = measured.translation() - T.translation();
  e.tail<3>() = handeye_ata::logSO3(measured.linear() * T.linear().transpose());
  return e;
}

}  // namespace

// The covariance in ROS's convention is that of the errors ROS defines, computed from poses perturbed in the
// core's convention: a Monte Carlo of small errors, each pose compared as ROS compares poses.
TEST(Conversions, PoseCovarianceInRosConventionIsThatOfTheParentFrameErrors) {
  const Eigen::Isometry3d T = handeye_ata::makePose(Eigen::Vector3d(0.4, -1.1, 0.7), Eigen::Vector3d(0.02, -0.01, 0.3));
  Matrix6d A;
  A << 3, 0.5, 0, 0, 0.2, 0,  //
      0, 2, 0.1, 0, 0, 0,     //
      0, 0, 1, 0, 0, 0.3,     //
      0.2, 0, 0, 1.5, 0, 0,   //
      0, 0, 0, 0.4, 1, 0,     //
      0, 0.1, 0, 0, 0, 4;
  const Matrix6d C = 1e-8 * A * A.transpose();  // rad^2 and m^2 scale: small errors
  const Eigen::LLT<Matrix6d> llt(C);
  std::mt19937 rng(5);
  std::normal_distribution<double> g(0.0, 1.0);
  Matrix6d observed = Matrix6d::Zero();
  const int n = 20000;
  for (int k = 0; k < n; ++k) {
    Vector6d z;
    for (int i = 0; i < 6; ++i) z(i) = g(rng);
    const Vector6d e = rosError(T, perturbed(T, llt.matrixL() * z));
    observed += e * e.transpose() / n;
  }
  const boost::array<double, 36> ros = handeye_ata::toRosCovariance(C, T);
  const Matrix6d predicted = Eigen::Map<const Eigen::Matrix<double, 6, 6, Eigen::RowMajor>>(ros.data());
  for (int i = 0; i < 6; ++i) {
    for (int j = 0; j < 6; ++j) {
      EXPECT_NEAR(observed(i, j), predicted(i, j), 0.05 * std::sqrt(predicted(i, i) * predicted(j, j)))
          << i << ", " << j;
    }
  }
  // And back.
  EXPECT_TRUE(handeye_ata::fromRosCovariance(ros, T).isApprox(C, 1e-12));
}

TEST(Conversions, TargetMessagesCarryCovarianceCornersAndTheirCamera) {
  const Eigen::Isometry3d T = handeye_ata::makePose(Eigen::Vector3d(0.2, 0.1, -0.3), Eigen::Vector3d(0.01, 0.0, 0.2));
  Matrix6d C = 1e-8 * Matrix6d::Identity();
  C(5, 5) = 4e-6;  // along the viewing ray
  std_msgs::Header header;
  header.stamp = ros::Time(12.5);
  header.frame_id = "cam";
  const auto pwc = handeye_ata::toPoseWithCovarianceStamped(T, C, header);
  EXPECT_EQ(pwc.header.frame_id, "cam");
  const handeye_ata::TargetMessage from_pwc = handeye_ata::toTargetMessage(pwc);
  ASSERT_TRUE(from_pwc.recognised && from_pwc.observation && from_pwc.observation->covariance);
  EXPECT_TRUE(from_pwc.observation->covariance->isApprox(C, 1e-12));
  EXPECT_DOUBLE_EQ(from_pwc.observation->pose.stamp, 12.5);
  EXPECT_FALSE(from_pwc.camera.has_value());
  // An all-zero covariance (a detector that does not know) is none.
  auto unknown = pwc;
  unknown.pose.covariance.fill(0.0);
  EXPECT_FALSE(handeye_ata::toTargetMessage(unknown).observation->covariance.has_value());

  // A detection: covariance as it is (the core's convention), corners in the samples' camera model.
  handeye_ata::Detection d;
  d.status = handeye_ata::DetectionStatus::Ok;
  d.has_pose = true;
  d.camera_T_target = T;
  d.covariance = C;
  d.image_points = {{100.5, 200.25}, {300.0, 100.0}};
  d.target_points = {{0, 0, 0}, {0.01, 0, 0}};
  d.point_ids = {0, 1};
  handeye_ata::PinholeCamera raw = handeye_ata::makePinholeCamera(640, 480, 600, 610, 320, 240, {-0.2, 0.05, 0, 0, 0});
  const handeye_ata::TargetDetection msg = handeye_ata::toDetectionMsg(d, header, raw);
  EXPECT_TRUE(msg.has_covariance);
  EXPECT_DOUBLE_EQ(msg.covariance[35], 4e-6);
  EXPECT_DOUBLE_EQ(msg.image_points[0].y, 200.25);  // float64: exact
  const handeye_ata::TargetMessage m = handeye_ata::toTargetMessage(msg);
  ASSERT_TRUE(m.observation && m.camera);
  EXPECT_TRUE(m.observation->covariance->isApprox(C, 0.0));
  ASSERT_EQ(m.observation->corners.size(), 2u);
  EXPECT_EQ(m.observation->corners[0], Eigen::Vector2d(100.5, 200.25));  // plumb_bob raw: the pixels themselves
  EXPECT_EQ(m.observation->corner_points[1], Eigen::Vector3d(0.01, 0, 0));
  EXPECT_EQ(m.camera->distortion_model, "plumb_bob");
  EXPECT_EQ(m.camera->D, raw.D);
  EXPECT_DOUBLE_EQ(m.camera->K(1, 1), 610);
  EXPECT_FALSE(msg.symmetric);
  EXPECT_FALSE(m.observation->target_T_turned.has_value());
  // A symmetric target's detection: the turn to the other reading goes through the message into the observation.
  handeye_ata::Detection symmetric = d;
  const Eigen::Isometry3d turn = handeye_ata::makePose(Eigen::Vector3d(0, 0, M_PI), Eigen::Vector3d(0.07, 0.05, 0));
  symmetric.target_T_turned = turn;
  const handeye_ata::TargetDetection sym_msg = handeye_ata::toDetectionMsg(symmetric, header, raw);
  EXPECT_TRUE(sym_msg.symmetric);
  const handeye_ata::TargetMessage sym = handeye_ata::toTargetMessage(sym_msg);
  ASSERT_TRUE(sym.observation && sym.observation->target_T_turned);
  EXPECT_TRUE(sym.observation->target_T_turned->isApprox(turn, 1e-9));
  // A rectified camera: the pixels of an undistorted camera in the camera's own frame, which project the target
  // points of the pose there.
  handeye_ata::PinholeCamera rectified = handeye_ata::makePinholeCamera(640, 480, 600, 600, 320, 240);
  rectified.camera_R_image = handeye_ata::expSO3(Eigen::Vector3d(0.02, -0.01, 0.03));
  d.image_points = handeye_ata::projectTargetPoints(d.target_points, T, rectified);
  const handeye_ata::TargetMessage r = handeye_ata::toTargetMessage(handeye_ata::toDetectionMsg(d, header, rectified));
  ASSERT_TRUE(r.camera);
  EXPECT_EQ(r.camera->distortion_model, "none");
  const auto expected =
      handeye_ata::projectTarget(*r.camera, T, {Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(0.01, 0, 0)});
  for (int k = 0; k < 2; ++k) EXPECT_LT((r.observation->corners[k] - expected[k]).norm(), 1e-6) << k;
  // A detection that was not accepted is recognised but no observation.
  d.status = handeye_ata::DetectionStatus::RmsTooHigh;
  const handeye_ata::TargetMessage rejected = handeye_ata::toTargetMessage(handeye_ata::toDetectionMsg(d, header, raw));
  EXPECT_TRUE(rejected.recognised);
  EXPECT_FALSE(rejected.observation.has_value());
}

TEST(Conversions, TheComputeAnswerAndTheSampleListCarryTheSymmetricReadings) {
  // A symmetric target's result: the samples marked and those used turned go into the /compute_handeye answer; the
  // sample list says which samples are marked.
  handeye_ata::CalibrationResult r;
  r.symmetry.marked = 4;
  r.symmetry.turned = {1, 3};
  r.symmetry.turned_right = {2};
  r.symmetry.fits_neither = {0};
  handeye_ata::ComputeHandEye::Response res;
  handeye_ata::fillResponse(r, ros::Time(1.0), &res);
  EXPECT_EQ(res.symmetric_samples, 4);
  EXPECT_EQ(res.turned, (std::vector<int>{1, 3}));
  EXPECT_EQ(res.turned_right, (std::vector<int>{2}));
  EXPECT_EQ(res.fits_neither, (std::vector<int>{0}));
  handeye_ata::fillResponse(handeye_ata::CalibrationResult(), ros::Time(1.0), &res);
  EXPECT_EQ(res.symmetric_samples, 0);
  EXPECT_TRUE(res.turned.empty());
  handeye_ata::Sample s;
  EXPECT_FALSE(handeye_ata::toSampleInfo(s, 0).symmetric);
  s.target_T_turned = Eigen::Isometry3d::Identity();
  EXPECT_TRUE(handeye_ata::toSampleInfo(s, 5).symmetric);
  EXPECT_EQ(handeye_ata::toSampleInfo(s, 5).index, 5);
}
