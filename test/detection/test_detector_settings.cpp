// The target_detector node's settings parser (src/detection/detector_settings.cpp), which handeye_from_bag reads the
// same file with, and the stamp throttle both use.
#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include "detection_test_util.h"
#include "handeye_ata/detection/detector_settings.h"

using namespace handeye_ata;
using handeye_ata::test::packageDir;
using handeye_ata::test::thrownMessage;

namespace {

DetectorSettings parse(const std::string& text) { return parseDetectorSettings(YAML::Load(text), "params"); }

std::string target() { return packageDir() + "/config/targets/chessboard_9x6_2.5mm.yaml"; }

}  // namespace

TEST(DetectorSettings, TheShippedFileWithATargetGivesTheDefaults) {
  YAML::Node node = YAML::LoadFile(packageDir() + "/config/target_detector.yaml");
  node["target_file"] = target();
  const DetectorSettings s = parseDetectorSettings(node, "target_detector.yaml");
  EXPECT_EQ(s.target.type, TargetType::Chessboard);
  EXPECT_EQ(s.target.cols, 9);
  EXPECT_DOUBLE_EQ(s.target.square_size, 0.0025);
  EXPECT_FALSE(s.stereo);
  EXPECT_FALSE(s.rectified);
  EXPECT_EQ(s.sync, StereoSync::Approximate);
  EXPECT_EQ(s.sync_queue_size, 10);
  EXPECT_DOUBLE_EQ(s.sync_max_interval_s, 0.005);
  EXPECT_DOUBLE_EQ(s.max_rate_hz, 0.0);
  EXPECT_DOUBLE_EQ(s.detection.max_rms_px, DetectorOptions().max_rms_px);
  EXPECT_FALSE(s.stereo_check.enabled);
}

TEST(DetectorSettings, KeysAreReadAndOtherTopLevelKeysLeftAlone) {
  const DetectorSettings s = parse("{target_file: " + target() +
                                   ", stereo: true, rectified: true, sync: exact, sync_queue_size: 3, "
                                   "sync_max_interval_s: 0.01, max_rate_hz: 5, status_rate_hz: 2, "
                                   "left_camera_file: l.yaml, right_camera_file: r.yaml, image_transport: compressed, "
                                   "detection: {max_rms_px: 0.5}}");
  EXPECT_TRUE(s.stereo);
  EXPECT_TRUE(s.rectified);
  EXPECT_EQ(s.sync, StereoSync::Exact);
  EXPECT_EQ(s.sync_queue_size, 3);
  EXPECT_DOUBLE_EQ(s.sync_max_interval_s, 0.01);
  EXPECT_DOUBLE_EQ(s.max_rate_hz, 5.0);
  EXPECT_DOUBLE_EQ(s.status_rate_hz, 2.0);
  EXPECT_EQ(s.left_camera_file, "l.yaml");
  EXPECT_EQ(s.right_camera_file, "r.yaml");
  EXPECT_DOUBLE_EQ(s.detection.max_rms_px, 0.5);
}

TEST(DetectorSettings, BadValuesAreNamed) {
  EXPECT_NE(thrownMessage([] { parse("{stereo: true}"); }).find("params: target_file: required"), std::string::npos);
  const std::string t = "{target_file: " + target() + ", ";
  EXPECT_NE(
      thrownMessage([&] { parse(t + "sync: fast}"); }).find("params: sync: 'fast' (expected approximate or exact)"),
      std::string::npos);
  EXPECT_NE(thrownMessage([&] { parse(t + "max_rate_hz: -1}"); }).find("params: max_rate_hz: must not be negative"),
            std::string::npos);
  EXPECT_NE(thrownMessage([&] { parse(t + "sync_queue_size: 0}"); }).find("sync_queue_size: must be from 1 to 10000"),
            std::string::npos);
  EXPECT_NE(thrownMessage([&] { parse(t + "stereo: maybe}"); }).find("params: stereo: expected true or false"),
            std::string::npos);
  EXPECT_NE(thrownMessage([&] { parse(t + "detection: {max_rms: 1}}"); }).find("max_rms"), std::string::npos);
  EXPECT_NE(thrownMessage([] { parse("{target_file: /no/such/target.yaml}"); }).find("/no/such/target.yaml"),
            std::string::npos);
}

TEST(StampThrottle, KeepsAtMostTheRateByStampsAndStartsOverWhenTimeGoesBack) {
  StampThrottle every(0.0);
  EXPECT_FALSE(every.skip(1.0));
  EXPECT_FALSE(every.skip(1.0));
  StampThrottle t(2.0);  // at most one image per 0.5 s of stamps
  EXPECT_FALSE(t.skip(10.0));
  EXPECT_TRUE(t.skip(10.2));
  EXPECT_TRUE(t.skip(10.49));
  EXPECT_FALSE(t.skip(10.5));
  EXPECT_TRUE(t.skip(10.9));
  EXPECT_FALSE(t.skip(3.0));  // a bag played again
  EXPECT_TRUE(t.skip(3.1));
}
