// ROS <-> core conversions (src/ros/conversions.cpp), without a master.
#include <gtest/gtest.h>

#include <cmath>

#include "../core/test_util.h"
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
