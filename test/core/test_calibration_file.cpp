// Reading results for deployment (src/io/calibration_file.cpp): our result file, easy_handeye's two
// layouts and easy_handeye2's .calib give the same parent, child and transform.
#include <gtest/gtest.h>

#include <cmath>

#include "handeye_ata/core/error.h"
#include "handeye_ata/io/calibration_file.h"
#include "test_util.h"

using namespace handeye_ata;

namespace {
// One calibration, written the ways easy_handeye writes it (quaternion of a 90 deg turn about z).
const double kS = std::sqrt(0.5);
const Eigen::Isometry3d kTruth = makePose(Eigen::Quaterniond(kS, 0, 0, kS), Eigen::Vector3d(0.05, -0.02, 0.1));

const char* kFlatEyeOnHand =
    "eye_on_hand: true\n"
    "robot_effector_frame: tool0\n"
    "tracking_base_frame: camera_link\n"
    "transformation: {x: 0.05, y: -0.02, z: 0.1, qx: 0.0, qy: 0.0, qz: 0.7071067811865476, qw: 0.7071067811865476}\n";

const char* kNestedEyeOnBase =
    "parameters:\n"
    "  eye_on_hand: false\n"
    "  freehand_robot_movement: false\n"
    "  move_group: manipulator\n"
    "  move_group_namespace: /\n"
    "  namespace: /my_eob_calib/\n"
    "  robot_base_frame: base_link\n"
    "  robot_effector_frame: tool0\n"
    "  tracking_base_frame: camera_link\n"
    "  tracking_marker_frame: marker\n"
    "transformation:\n"
    "  qw: 0.7071067811865476\n"
    "  qx: 0.0\n"
    "  qy: 0.0\n"
    "  qz: 0.7071067811865476\n"
    "  x: 0.05\n"
    "  y: -0.02\n"
    "  z: 0.1\n";

// easy_handeye2's .calib: an easy_handeye2_msgs/HandeyeCalibration as YAML, fields in message order.
std::string calib2(const std::string& type) {
  return "parameters:\n"
         "  name: my_calib\n"
         "  calibration_type: " +
         type +
         "\n"
         "  robot_base_frame: base_link\n"
         "  robot_effector_frame: tool0\n"
         "  tracking_base_frame: camera_link\n"
         "  tracking_marker_frame: marker\n"
         "  freehand_robot_movement: true\n"
         "  move_group_namespace: /\n"
         "  move_group: manipulator\n"
         "transform:\n"
         "  translation:\n"
         "    x: 0.05\n"
         "    y: -0.02\n"
         "    z: 0.1\n"
         "  rotation:\n"
         "    x: 0.0\n"
         "    y: 0.0\n"
         "    z: 0.7071067811865476\n"
         "    w: 0.7071067811865476\n";
}
}  // namespace

TEST(CalibrationFile, ReadsEasyHandeyeFlatLayout) {
  const ResultFile r = parseDeployedCalibration(kFlatEyeOnHand, "flat.yaml");
  EXPECT_EQ(r.setup, handeye_ata::Setup::EyeInHand);
  EXPECT_EQ(r.parent_frame, "tool0");
  EXPECT_EQ(r.child_frame, "camera_link");
  EXPECT_EQ(r.method, "easy_handeye");
  EXPECT_POSE_NEAR(r.parent_T_child, kTruth, 1e-12, 1e-12);
}

TEST(CalibrationFile, ReadsEasyHandeyeParametersLayout) {
  const ResultFile r = parseDeployedCalibration(kNestedEyeOnBase, "nested.yaml");
  EXPECT_EQ(r.setup, handeye_ata::Setup::EyeOnBase);
  EXPECT_EQ(r.parent_frame, "base_link");  // eye-on-base: the robot base is the parent
  EXPECT_EQ(r.child_frame, "camera_link");
  EXPECT_POSE_NEAR(r.parent_T_child, kTruth, 1e-12, 1e-12);
}

TEST(CalibrationFile, ReadsEasyHandeye2CalibFiles) {
  const ResultFile in_hand = parseDeployedCalibration(calib2("eye_in_hand"), "my_calib.calib");
  EXPECT_EQ(in_hand.setup, handeye_ata::Setup::EyeInHand);
  EXPECT_EQ(in_hand.parent_frame, "tool0");
  EXPECT_EQ(in_hand.child_frame, "camera_link");
  EXPECT_EQ(in_hand.method, "easy_handeye2");
  EXPECT_POSE_NEAR(in_hand.parent_T_child, kTruth, 1e-12, 1e-12);
  const ResultFile on_base = parseDeployedCalibration(calib2("eye_on_base"), "my_calib.calib");
  EXPECT_EQ(on_base.setup, handeye_ata::Setup::EyeOnBase);
  EXPECT_EQ(on_base.parent_frame, "base_link");
  EXPECT_POSE_NEAR(on_base.parent_T_child, kTruth, 1e-12, 1e-12);
}

TEST(CalibrationFile, ReadsOurResultFile) {
  CalibrationResult result;
  result.setup = handeye_ata::Setup::EyeInHand;
  result.parent_frame = "tool0";
  result.child_frame = "camera_link";
  result.parent_T_camera = kTruth;
  result.method = "ata";
  const ResultFile r = parseDeployedCalibration(resultToYaml(result), "ours.yaml");
  EXPECT_EQ(r.parent_frame, "tool0");
  EXPECT_POSE_NEAR(r.parent_T_child, kTruth, 1e-9, 1e-9);
}

TEST(CalibrationFile, BadFilesNameTheProblem) {
  auto error = [](const std::string& yaml) {
    try {
      parseDeployedCalibration(yaml, "c.yaml");
    } catch (const HandEyeError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(error("a: 1").find("neither a handeye_ata result"), std::string::npos);
  EXPECT_NE(
      error("eye_on_hand: true\ntracking_base_frame: c\ntransformation: {x: 0}").find("robot_effector_frame: missing"),
      std::string::npos);
  EXPECT_NE(error("parameters: {eye_on_hand: false, tracking_base_frame: c}\ntransformation: {x: 0}")
                .find("parameters.robot_base_frame: missing"),
            std::string::npos);
  EXPECT_NE(error("eye_on_hand: true\nrobot_effector_frame: t\ntracking_base_frame: c\n"
                  "transformation: {x: 0, y: 0, z: 0, qx: 0, qy: 0, qz: 0, qw: 2}")
                .find("has norm 2"),
            std::string::npos);
  EXPECT_NE(error("eye_on_hand: true\nrobot_effector_frame: t\ntracking_base_frame: c\n"
                  "transformation: {x: 0, y: 0, qx: 0, qy: 0, qz: 0, qw: 1}")
                .find("transformation.z: missing"),
            std::string::npos);
  EXPECT_NE(error("format: handeye_ata/samples-1\nsetup: eye_in_hand").find("expected 'handeye_ata/result-1'"),
            std::string::npos);
  // easy_handeye2: the field named, with what was expected.
  std::string bad = calib2("eye_to_hand");
  EXPECT_NE(error(bad).find("c.yaml: parameters.calibration_type: 'eye_to_hand' (expected eye_in_hand or eye_on_base)"),
            std::string::npos);
  bad = calib2("eye_in_hand");
  bad.replace(bad.find("  robot_effector_frame: tool0\n"), std::string("  robot_effector_frame: tool0\n").size(), "");
  EXPECT_NE(error(bad).find("parameters.robot_effector_frame: missing"), std::string::npos);
  bad = calib2("eye_in_hand");
  bad.replace(bad.find("    w: 0.7071067811865476"), std::string("    w: 0.7071067811865476").size(), "    w: 0.5");
  EXPECT_NE(error(bad).find("transform.rotation: quaternion [x, y, z, w] has norm"), std::string::npos);
  bad = calib2("eye_in_hand");
  bad.replace(bad.find("    y: -0.02\n"), std::string("    y: -0.02\n").size(), "    y: abc\n");
  EXPECT_NE(error(bad).find("transform.translation.y: expected a number"), std::string::npos);
  EXPECT_NE(error("parameters: {name: x}\ntransform: {}").find("parameters.calibration_type: missing"),
            std::string::npos);
  EXPECT_THROW(loadDeployedCalibration("/nonexistent/calibration.yaml"), HandEyeError);
}
