// Samples from bags (src/ros/bag_collection.cpp and the SampleCollector it shares with the node), without
// a master: robot pose from TF chains or from a TransformStamped topic, the target from a topic or from TF,
// and the stereo extrinsic from TF, the two camera_infos or the parameter, in that order of preference.
#include <gtest/gtest.h>
#include <rosbag/bag.h>
#include <std_msgs/String.h>
#include <unistd.h>
#include <yaml-cpp/yaml.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <functional>
#include <string>

#include "../common/test_paths.h"
#include "../core/test_util.h"
#include "handeye_ata/core/error.h"
#include "handeye_ata/io/yaml_io.h"
#include "handeye_ata/pipeline/time_offset.h"
#include "handeye_ata/ros/bag_collection.h"

using namespace handeye_ata;
namespace fs = std::filesystem;

namespace {

class BagCollectionTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("handeye_bag_" + std::to_string(getpid()) + "_" +
                                        ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::create_directories(dir_);
    settings_.pairing.mode = CaptureMode::Auto;
  }
  void TearDown() override { fs::remove_all(dir_); }

  // Runs make_test_bag with `args`; returns the bag path.
  std::string makeBag(const std::string& args) {
    const std::string bag = (dir_ / "s.bag").string();
    const std::string cmd =
        handeye_ata::test::toolPath("make_test_bag") + " --out " + bag + " --truth " + truth() + " " + args;
    EXPECT_EQ(std::system(cmd.c_str()), 0) << cmd;
    return bag;
  }
  std::string truth() const { return (dir_ / "truth.yaml").string(); }

  fs::path dir_;
  NodeSettings settings_;
};

}  // namespace

TEST_F(BagCollectionTest, RobotFromATfChainAndTargetFromATopic) {
  const std::string bag = makeBag("--poses 6");
  const BagCollection c = collectFromBag(bag, settings_);
  ASSERT_EQ(c.samples.samples.size(), 6u) << c.stats.last_rejection << " " << c.tf_problem;
  EXPECT_FALSE(c.samples.left_T_right.has_value());
  EXPECT_EQ(c.stats.rejectedTotal() - c.stats.rejected[static_cast<int>(Rejection::Moving)], 0)
      << c.stats.last_rejection;
  const CalibrationResult r = calibrate(c.samples, CalibrationOptions());
  EXPECT_POSE_NEAR(r.parent_T_camera, loadResult(truth()).parent_T_child, 0.2 * M_PI / 180, 0.001);
}

TEST_F(BagCollectionTest, RobotFromATransformStampedTopicGivesTheSameSamples) {
  const BagCollection tf = collectFromBag(makeBag("--poses 5"), settings_);
  settings_.robot_source = PoseSource::Topic;
  settings_.robot_pose_topic = "ECM/measured_cp";  // relative names read as global ones
  const BagCollection topic = collectFromBag(makeBag("--poses 5 --robot-topic /ECM/measured_cp"), settings_);
  ASSERT_EQ(topic.samples.samples.size(), 5u) << topic.stats.last_rejection;
  ASSERT_EQ(tf.samples.samples.size(), 5u);
  for (size_t k = 0; k < 5; ++k) {
    EXPECT_EQ(topic.samples.samples[k].stamp, tf.samples.samples[k].stamp);
    // The TF version composes a static and a moving link; the topic carries the product directly.
    EXPECT_POSE_NEAR(topic.samples.samples[k].base_T_effector, tf.samples.samples[k].base_T_effector, 1e-9, 1e-12);
  }
}

TEST_F(BagCollectionTest, TargetPosesWithCovarianceKeepIt) {
  // Camera noise 0.05 deg and 0.2 mm per axis, published as PoseWithCovarianceStamped in ROS's convention.
  const BagCollection c = collectFromBag(makeBag("--poses 5 --covariance"), settings_);
  ASSERT_EQ(c.samples.samples.size(), 5u) << c.stats.last_rejection;
  EXPECT_EQ(c.wrong_type, 0);
  Matrix6d C = Matrix6d::Zero();
  C.topLeftCorner<3, 3>().diagonal().setConstant(std::pow(0.05 * M_PI / 180.0, 2));
  C.bottomRightCorner<3, 3>().diagonal().setConstant(std::pow(0.2e-3, 2));
  for (const Sample& s : c.samples.samples) {
    ASSERT_TRUE(s.camera_covariance.has_value());
    EXPECT_TRUE(s.camera_covariance->isApprox(C, 1e-9));  // back in the samples' convention
    EXPECT_GT(s.observations, 10);
    ASSERT_TRUE(s.camera_scatter.has_value());
  }
}

TEST_F(BagCollectionTest, TargetFromTf) {
  settings_.target_source = PoseSource::Tf;
  const BagCollection c = collectFromBag(makeBag("--poses 5 --target-tf"), settings_);
  ASSERT_EQ(c.samples.samples.size(), 5u) << c.stats.last_rejection << " " << c.tf_problem;
  EXPECT_EQ(c.stats.observations, c.stats.valid_pairs + c.stats.rejectedTotal());  // every one decided
}

TEST_F(BagCollectionTest, StereoExtrinsicFromTfThenCameraInfoThenParameter) {
  settings_.frames.camera_right = "camera_right";
  settings_.target_pose_right_topic = "/right/target_pose";
  settings_.camera_info_topic = "/left/camera_info";
  settings_.camera_right_info_topic = "/right/camera_info";
  settings_.stereo_baseline_m = 0.007;
  settings_.pairing.stereo = true;
  const std::string stereo = "--poses 4 --right-topic /right/target_pose --baseline 0.005";

  BagCollection c = collectFromBag(makeBag(stereo + " --stereo-tf --right-info-topic /right/camera_info"), settings_);
  ASSERT_EQ(c.samples.samples.size(), 4u) << c.stats.last_rejection;
  for (const auto& s : c.samples.samples) EXPECT_TRUE(s.camera_right_T_target.has_value());
  EXPECT_EQ(c.stereo_source, "tf");
  ASSERT_TRUE(c.samples.left_T_right.has_value());
  EXPECT_NEAR(c.samples.left_T_right->translation().x(), 0.005, 1e-12);

  const std::string infos = " --right-info-topic /right/camera_info --left-info-topic /left/camera_info";
  c = collectFromBag(makeBag(stereo + infos), settings_);
  EXPECT_EQ(c.stereo_source, "camera_info");
  EXPECT_NEAR(c.samples.left_T_right->translation().x(), 0.005, 1e-12);

  // The right camera_info alone does not give the extrinsic: the left rectification is unknown.
  c = collectFromBag(makeBag(stereo + " --right-info-topic /right/camera_info"), settings_);
  EXPECT_EQ(c.stereo_source, "parameter");
  c = collectFromBag(makeBag(stereo), settings_);
  EXPECT_EQ(c.stereo_source, "parameter");
  EXPECT_NEAR(c.samples.left_T_right->translation().x(), 0.007, 1e-12);

  // The right camera runs 1 ms behind the left one: outside a 0.5 ms tolerance no pair matches.
  settings_.pairing.stereo_tolerance_s = 0.0005;
  c = collectFromBag(makeBag(stereo), settings_);
  EXPECT_EQ(c.samples.samples.size(), 0u);
  EXPECT_GT(c.stats.rejected[static_cast<int>(Rejection::NoRightMatch)], 10);
}

TEST_F(BagCollectionTest, WrongMessageTypesAndUnreadableBagsAreReported) {
  const std::string bag = (dir_ / "wrong.bag").string();
  {
    rosbag::Bag b;
    b.open(bag, rosbag::bagmode::Write);
    std_msgs::String m;
    m.data = "not a pose";
    b.write("/target_pose", ros::Time(1.0), m);
    b.close();
  }
  const BagCollection c = collectFromBag(bag, settings_);
  EXPECT_EQ(c.wrong_type, 1);
  EXPECT_EQ(c.samples.samples.size(), 0u);
  EXPECT_THROW(collectFromBag((dir_ / "missing.bag").string(), settings_), HandEyeError);
}

// ---- images in the bag (the full path is tested by test/ros/end_to_end.test) ----

namespace {
std::string thrown(const std::function<void()>& f) {
  try {
    f();
  } catch (const HandEyeError& e) {
    return e.what();
  }
  return "";
}
}  // namespace

TEST_F(BagCollectionTest, ImagesMustMatchTheMonoOrStereoParametersAndAreCounted) {
  const std::string bag = makeBag("--poses 3");
  BagImages images;
  images.detector = parseDetectorSettings(
      YAML::Load("{target_file: " + handeye_ata::test::packageDir() + "/config/targets/chessboard_9x6_8mm.yaml}"),
      "test");
  images.image_topic = "/camera/image_raw";
  images.right_image_topic = "/camera_right/image_raw";
  EXPECT_NE(thrown([&] { collectFromBag(bag, settings_, images); }).find("the parameters are mono"), std::string::npos);
  NodeSettings stereo = settings_;
  stereo.frames.camera_right = "camera_right";
  stereo.target_pose_right_topic = "/target_pose_right";
  images.right_image_topic.clear();
  EXPECT_NE(thrown([&] { collectFromBag(bag, stereo, images); }).find("no right image topic"), std::string::npos);
  // A bag of target poses and no images: the poses are not read, nothing is detected, no sample is taken.
  const BagCollection c = collectFromBag(bag, settings_, images);
  EXPECT_EQ(c.images, 0);
  EXPECT_EQ(c.stats.observations, 0);
  EXPECT_EQ(c.samples.samples.size(), 0u);
  EXPECT_GT(c.stats.robot_poses, 0);
}

// A session that barely pauses, its camera stamps 60 ms late: the bag's streams, recorded by the pairing, give the
// offset; samples taken while moving (continuous collection) need it.
TEST_F(BagCollectionTest, RecordsBothStreamsAndTheyGiveTheTimeOffsetWhichContinuousCollectionNeeds) {
  const std::string bag = makeBag("--poses 10 --pause 0.1 --move 1.2 --camera-rate 30 --stamp-offset 0.06 --seed 4");
  settings_.pairing.record_streams_s = 1e9;
  const BagCollection c = collectFromBag(bag, settings_);
  ASSERT_GT(c.camera_stream.size(), 300u);
  ASSERT_GT(c.robot_stream.size(), 2000u);
  EXPECT_DOUBLE_EQ(c.camera_stream.front().stamp, 100.013 + 0.06);  // raw stamps, on the camera's clock
  CalibrationOptions options;
  options.refinement.sigmas.camera_rotation_deg = 0.05;
  options.refinement.sigmas.camera_translation_m = 0.0002;
  options.refinement.sigmas.isotropicCamera();
  const TimeOffsetEstimate e = estimateTimeOffset(c.robot_stream, c.camera_stream, Setup::EyeInHand, options);
  EXPECT_NEAR(e.correlation.offset_s, 0.06, 0.005);
  ASSERT_TRUE(e.sigma_s.has_value()) << (e.warnings.empty() ? "" : e.warnings.front());
  EXPECT_NEAR(e.offset_s, 0.06, 0.001);
  EXPECT_LT(*e.sigma_s, 0.001);

  // Continuous collection: samples while moving, paired at the estimate or without it.
  const Eigen::Isometry3d true_X = loadResult(truth()).parent_T_child;
  settings_.pairing.record_streams_s = 0.0;
  settings_.pairing.still_window_s = 0.0;
  settings_.pairing.pause_max_observations = 1;  // continuous collection: each observation of the moving arm alone
  settings_.pairing.pause_min_observations = 1;
  auto error_mm = [&](double offset_s, size_t* samples) {
    settings_.pairing.time_offset_s = offset_s;
    const BagCollection moving = collectFromBag(bag, settings_);
    *samples = moving.samples.samples.size();
    const CalibrationResult r = calibrate(moving.samples, options);
    return poseError(r.parent_T_camera, true_X).translation * 1000.0;
  };
  size_t with = 0, without = 0;
  const double compensated = error_mm(e.offset_s, &with), uncompensated = error_mm(0.0, &without);
  EXPECT_GT(with, 20u);
  EXPECT_GT(without, 20u);
  EXPECT_LT(compensated, 1.0);
  EXPECT_GT(uncompensated, 3.0 * compensated) << "compensated " << compensated << " mm";
}
