// Stereo detection and the consistency check against the extrinsic (src/detection/stereo.cpp).
#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <cstdio>

#include "detection_test_util.h"
#include "handeye_ata/core/error.h"
#include "handeye_ata/detection/stereo.h"

using namespace handeye_ata;
using namespace handeye_ata::test;

namespace {

// A stereo head: the right camera 60 mm to the right, turned 3 deg towards the left one.
const Eigen::Isometry3d kLeftTRight =
    makePose(Eigen::Vector3d(0, -3.0 * M_PI / 180.0, 0), Eigen::Vector3d(0.06, 0, 0.002));

struct StereoScene {
  Target target = smallGrid();
  PinholeCamera left = testCamera();
  PinholeCamera right = makePinholeCamera(640, 480, 605, 603, 322, 238, {-0.18, 0.04, 0, 0, 0});
  Eigen::Isometry3d left_T_target = viewOf(target, Eigen::Vector3d(0.03, 0.0, 0.2), 25, 60, 5);
  cv::Mat left_image, right_image;
  StereoScene() {
    const TargetRenderer renderer(target, testRenderOptions());
    left_image = renderer.render(left, left_T_target, 1);
    right_image = renderer.render(right, kLeftTRight.inverse() * left_T_target, 2);
  }
};

// The check against the true extrinsic, with the default limits.
StereoCheckOptions trueCheck() {
  StereoCheckOptions check;
  check.enabled = true;
  check.left_T_right = kLeftTRight;
  return check;
}

}  // namespace

TEST(Stereo, ConsistentPairIsAccepted) {
  const StereoScene s;
  const TargetDetector detector(s.target);
  const StereoCheckOptions check = trueCheck();
  const StereoDetection pair = detectStereo(detector, s.left_image, s.left, detector, s.right_image, s.right, check);
  ASSERT_TRUE(pair.ok) << pair.reason;
  EXPECT_TRUE(pair.checked);
  EXPECT_LT(pair.rotation_difference_deg, check.max_rotation_deg);
  EXPECT_LT(pair.translation_difference_m, check.max_translation_m);
  std::printf("[ measured ] consistent pair at 0.2 m: poses differ by %.4f deg, %.4f mm\n",
              pair.rotation_difference_deg, pair.translation_difference_m * 1000.0);
  EXPECT_LT(poseError(pair.right.camera_T_target, kLeftTRight.inverse() * s.left_T_target).translation, 0.0005);
}

TEST(Stereo, WrongExtrinsicIsRejected) {
  const StereoScene s;
  const TargetDetector detector(s.target);
  StereoCheckOptions check = trueCheck();
  // 5 mm off in the baseline.
  check.left_T_right = kLeftTRight * makePose(Eigen::Vector3d::Zero(), Eigen::Vector3d(0.005, 0, 0));
  StereoDetection pair = detectStereo(detector, s.left_image, s.left, detector, s.right_image, s.right, check);
  EXPECT_FALSE(pair.ok);
  EXPECT_TRUE(pair.checked);
  EXPECT_TRUE(pair.left.ok() && pair.right.ok());
  EXPECT_NEAR(pair.translation_difference_m, 0.005, 0.001);
  EXPECT_NE(pair.reason.find("stereo poses disagree"), std::string::npos) << pair.reason;
  // 1 deg off in rotation.
  check.left_T_right = kLeftTRight * makePose(Eigen::Vector3d(0, 0, M_PI / 180.0), Eigen::Vector3d::Zero());
  pair = detectStereo(detector, s.left_image, s.left, detector, s.right_image, s.right, check);
  EXPECT_FALSE(pair.ok);
  EXPECT_NEAR(pair.rotation_difference_deg, 1.0, 0.1);
  // Without the check the same pair passes, unchecked.
  check.enabled = false;
  pair = detectStereo(detector, s.left_image, s.left, detector, s.right_image, s.right, check);
  EXPECT_TRUE(pair.ok);
  EXPECT_FALSE(pair.checked);
}

TEST(Stereo, TargetMissingInOneImage) {
  const StereoScene s;
  const TargetDetector detector(s.target);
  const StereoCheckOptions check = trueCheck();
  const cv::Mat blank(480, 640, CV_8UC1, cv::Scalar(100));
  const StereoDetection pair = detectStereo(detector, s.left_image, s.left, detector, blank, s.right, check);
  EXPECT_FALSE(pair.ok);
  EXPECT_FALSE(pair.checked);
  EXPECT_EQ(pair.reason.rfind("right: ", 0), 0u) << pair.reason;
}

TEST(Stereo, CheckSettingsFromYaml) {
  const StereoCheckOptions o = parseStereoCheckOptions(
      YAML::Load("enabled: true\nleft_T_right: {translation: [0.06, 0, 0], rotation: [0, 0, 0, 1]}\n"
                 "max_rotation_deg: 0.2\nmax_translation_m: 0.001"),
      "s.yaml");
  EXPECT_TRUE(o.enabled);
  EXPECT_NEAR(o.left_T_right.translation().x(), 0.06, 1e-12);
  EXPECT_EQ(o.max_rotation_deg, 0.2);
  const auto error = [](const std::string& yaml) {
    return thrownMessage([&] { parseStereoCheckOptions(YAML::Load(yaml), "s.yaml"); });
  };
  EXPECT_NE(error("enabled: true").find("left_T_right: missing"), std::string::npos);
  EXPECT_NE(error("enable: true").find("stereo_check.enable: unknown key"), std::string::npos);
  EXPECT_NE(error("left_T_right: {translation: [0, 0, 0], rotation: [0, 0, 0, 2]}").find("norm 2"), std::string::npos);
  EXPECT_NE(error("max_translation_m: 0").find("must be positive"), std::string::npos);
  // The shipped node configuration parses.
  const YAML::Node root = YAML::LoadFile(packageDir() + "/config/target_detector.yaml");
  const StereoCheckOptions shipped = parseStereoCheckOptions(root["stereo_check"], "target_detector.yaml");
  const StereoCheckOptions defaults;
  EXPECT_EQ(shipped.enabled, defaults.enabled);
  EXPECT_EQ(shipped.max_rotation_deg, defaults.max_rotation_deg);
  EXPECT_EQ(shipped.max_translation_m, defaults.max_translation_m);
}
