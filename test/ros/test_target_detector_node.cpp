// rostest of the target_detector node (test/ros/target_detector.test): rendered images of known poses in,
// PoseStamped / detection / debug image / status out; every kind of bad input is counted on ~status and the
// node keeps working after it.
#include <cv_bridge/cv_bridge.h>
#include <geometry_msgs/PoseStamped.h>
#include <geometry_msgs/PoseWithCovarianceStamped.h>
#include <gtest/gtest.h>
#include <ros/ros.h>
#include <sensor_msgs/CameraInfo.h>
#include <sensor_msgs/Image.h>
#include <tf2_eigen/tf2_eigen.h>

#include <functional>
#include <mutex>
#include <opencv2/imgproc.hpp>
#include <vector>

#include "../common/test_paths.h"
#include "handeye_ata/StereoTargetDetection.h"
#include "handeye_ata/TargetDetection.h"
#include "handeye_ata/TargetDetectorStatus.h"
#include "handeye_ata/core/se3.h"
#include "handeye_ata/detection/camera_model.h"
#include "handeye_ata/detection/render.h"
#include "handeye_ata/ros/camera_models.h"
#include "handeye_ata/ros/conversions.h"

using namespace handeye_ata;

namespace {

const std::string kPackage = handeye_ata::test::packageDir();

// Every message received on a topic.
template <typename M>
class Inbox {
 public:
  Inbox(ros::NodeHandle& nh, const std::string& topic)
      : sub_(nh.subscribe<M>(topic, 50, [this](const boost::shared_ptr<const M>& m) {
          std::lock_guard<std::mutex> lock(mutex_);
          messages_.push_back(*m);
        })) {}
  std::vector<M> all() {
    std::lock_guard<std::mutex> lock(mutex_);
    return messages_;
  }
  size_t size() { return all().size(); }
  M last() { return all().back(); }
  ros::Subscriber& subscriber() { return sub_; }

 private:
  std::mutex mutex_;
  std::vector<M> messages_;
  ros::Subscriber sub_;
};

bool waitFor(const std::function<bool()>& condition, double timeout_s = 20.0) {
  const ros::WallTime end = ros::WallTime::now() + ros::WallDuration(timeout_s);
  while (ros::ok() && ros::WallTime::now() < end) {
    if (condition()) return true;
    ros::WallDuration(0.02).sleep();
  }
  return condition();
}

sensor_msgs::ImagePtr imageMsg(const cv::Mat& image, const std::string& encoding, const ros::Time& stamp,
                               const std::string& frame) {
  std_msgs::Header header;
  header.stamp = stamp;
  header.frame_id = frame;
  return cv_bridge::CvImage(header, encoding, image).toImageMsg();
}

// test/data/camera_640x480.yaml as its camera driver would publish it (camera_calibration_parsers, as gscam reads it).
sensor_msgs::CameraInfo cameraInfo(const std::string& frame) {
  sensor_msgs::CameraInfo info = readCameraFile(kPackage + "/test/data/camera_640x480.yaml");
  info.header.frame_id = frame;
  return info;
}

Eigen::Isometry3d poseOf(const geometry_msgs::Pose& p) {
  Eigen::Isometry3d T;
  tf2::fromMsg(p, T);
  return T;
}

// The target seen with its pattern centre at `centre`, tilted by `tilt_deg` about an in-plane axis.
Eigen::Isometry3d view(const Target& target, const Eigen::Vector3d& centre, double tilt_deg, double axis_deg) {
  const Rect e = boardLayout(target).extent;
  const Eigen::Vector3d middle(0.5 * (e.x0 + e.x1), 0.5 * (e.y0 + e.y1), 0.0);
  const double a = axis_deg * M_PI / 180.0;
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() =
      Eigen::AngleAxisd(tilt_deg * M_PI / 180.0, Eigen::Vector3d(std::cos(a), std::sin(a), 0)).toRotationMatrix();
  T.translation() = centre - T.linear() * middle;
  return T;
}

RenderOptions renderOptions() {
  RenderOptions o;
  o.blur_sigma_px = 1.0;
  o.noise_sigma = 2.0;
  return o;
}

uint64_t count(Inbox<TargetDetectorStatus>& status, uint64_t TargetDetectorStatus::*field) {
  return status.size() ? status.last().*field : 0;
}

}  // namespace

TEST(TargetDetectorNode, MonoPosesAndEveryBadInput) {
  ros::NodeHandle nh;
  const PinholeCamera camera = loadPinholeCamera(kPackage + "/test/data/camera_640x480.yaml", false);
  const Target target = loadTarget(kPackage + "/config/targets/chessboard_9x6_8mm.yaml");
  const TargetRenderer renderer(target, renderOptions());
  const Eigen::Isometry3d truth = view(target, Eigen::Vector3d(0.005, -0.003, 0.16), 30.0, 40.0);
  const cv::Mat good = renderer.render(camera, truth);

  Inbox<TargetDetectorStatus> status(nh, "/mono/detector/status");
  Inbox<geometry_msgs::PoseStamped> poses(nh, "/mono/detector/target_pose");
  Inbox<geometry_msgs::PoseWithCovarianceStamped> covariances(nh, "/mono/detector/target_pose_with_covariance");
  Inbox<TargetDetection> detections(nh, "/mono/detector/detection");
  Inbox<sensor_msgs::Image> debug(nh, "/mono/detector/debug_image");
  ros::Publisher image_pub = nh.advertise<sensor_msgs::Image>("/mono/image", 5);
  ros::Publisher info_pub = nh.advertise<sensor_msgs::CameraInfo>("/mono/camera_info", 1, true);
  ASSERT_TRUE(waitFor([&] { return status.size() > 0 && image_pub.getNumSubscribers() > 0; })) << "node not up";
  ASSERT_TRUE(waitFor([&] { return debug.subscriber().getNumPublishers() > 0; }));
  const std::string frame = "/mono_camera_optical";  // gscam's style: the poses come without the leading '/'
  double t = 100.0;
  // Publishes one image and waits for `field` of the status to grow.
  const auto expectCounted = [&](const sensor_msgs::ImagePtr& msg, uint64_t TargetDetectorStatus::*field,
                                 const std::string& what) {
    const uint64_t before = count(status, field), received = count(status, &TargetDetectorStatus::images_received);
    image_pub.publish(msg);
    EXPECT_TRUE(waitFor([&] { return count(status, field) > before; })) << what << ": not counted";
    EXPECT_TRUE(waitFor([&] { return count(status, &TargetDetectorStatus::images_received) > received; })) << what;
  };

  // No camera_info yet.
  expectCounted(imageMsg(good, "mono8", ros::Time(t += 1), frame), &TargetDetectorStatus::missing_camera_info,
                "image before camera_info");
  EXPECT_NE(status.last().last_problem.find("no camera_info received yet"), std::string::npos);
  EXPECT_EQ(poses.size(), 0u);

  // With camera_info: the pose, stamped with the image's stamp and frame.
  info_pub.publish(cameraInfo(frame));
  const ros::Time good_stamp(t += 1);
  ASSERT_TRUE(waitFor([&] {
    if (poses.size() > 0) return true;
    image_pub.publish(imageMsg(good, "mono8", good_stamp, frame));  // again, until the camera_info has arrived
    ros::WallDuration(0.3).sleep();
    return poses.size() > 0;
  })) << "no pose";
  const geometry_msgs::PoseStamped pose = poses.last();
  EXPECT_EQ(pose.header.stamp, good_stamp);
  EXPECT_EQ(pose.header.frame_id, "mono_camera_optical");
  const PoseError e = poseError(poseOf(pose.pose), truth);
  EXPECT_LT(e.translation, 0.00025);
  EXPECT_LT(e.rotation_rad * 180.0 / M_PI, 0.15);
  ASSERT_TRUE(waitFor([&] { return detections.size() > 0 && debug.size() > 0; }));
  const TargetDetection d = detections.last();
  EXPECT_TRUE(d.ok);
  EXPECT_EQ(d.status, "ok");
  EXPECT_EQ(d.corners, 54u);
  EXPECT_EQ(d.image_points.size(), 54u);
  EXPECT_EQ(d.target_points.size(), 54u);
  EXPECT_LT(d.rms_px, 0.2);
  // The covariance, in the samples' convention on ~detection and in ROS's on ~target_pose_with_covariance: the
  // same matrix seen from the two conventions; the viewing ray (the camera's z) is the least certain position.
  ASSERT_TRUE(d.has_covariance);
  EXPECT_GT(d.sigma_px, 0.0);
  EXPECT_EQ(d.image_width, 640u);
  EXPECT_DOUBLE_EQ(d.K[0], camera.K(0, 0));
  EXPECT_EQ(d.D, camera.D);
  ASSERT_TRUE(waitFor([&] { return covariances.size() > 0; }));
  const geometry_msgs::PoseWithCovarianceStamped pc = covariances.last();
  EXPECT_EQ(pc.header.stamp, good_stamp);
  EXPECT_EQ(pc.header.frame_id, "mono_camera_optical");
  EXPECT_LT(poseError(poseOf(pc.pose.pose), poseOf(pose.pose)).translation, 1e-12);
  const Matrix6d ours = Eigen::Map<const Eigen::Matrix<double, 6, 6, Eigen::RowMajor>>(d.covariance.data());
  EXPECT_TRUE(fromRosCovariance(pc.pose.covariance, poseOf(pc.pose.pose)).isApprox(ours, 1e-9));
  EXPECT_GT(pc.pose.covariance[14], pc.pose.covariance[0]);  // z z against x x, camera frame, metres
  EXPECT_GT(pc.pose.covariance[14], pc.pose.covariance[7]);
  EXPECT_EQ(debug.last().encoding, "bgr8");
  EXPECT_EQ(debug.last().width, 640u);
  EXPECT_EQ(debug.last().header.stamp, good_stamp);

  // Bad input, each counted.
  expectCounted(imageMsg(cv::Mat(480, 640, CV_32FC1, cv::Scalar(1.0)), "32FC1", ros::Time(t += 1), frame),
                &TargetDetectorStatus::bad_encoding, "32FC1 image");
  sensor_msgs::ImagePtr empty(new sensor_msgs::Image);
  empty->header.stamp = ros::Time(t += 1);
  empty->encoding = "mono8";
  expectCounted(empty, &TargetDetectorStatus::empty_image, "empty image");
  sensor_msgs::ImagePtr truncated = imageMsg(good, "mono8", ros::Time(t += 1), frame);
  truncated->data.resize(1000);
  expectCounted(truncated, &TargetDetectorStatus::empty_image, "truncated image");
  sensor_msgs::ImagePtr unknown = imageMsg(good, "mono8", ros::Time(t += 1), frame);
  unknown->encoding = "no_such_encoding";
  expectCounted(unknown, &TargetDetectorStatus::bad_encoding, "unknown encoding");
  expectCounted(imageMsg(cv::Mat(480, 640, CV_8UC1, cv::Scalar(90)), "mono8", ros::Time(t += 1), frame),
                &TargetDetectorStatus::target_not_found, "image without target");
  expectCounted(imageMsg(cv::Mat(240, 320, CV_8UC1, cv::Scalar(90)), "mono8", ros::Time(t += 1), frame),
                &TargetDetectorStatus::camera_info_mismatch, "image of the wrong size");
  EXPECT_NE(status.last().last_problem.find("camera calibration is for 640 x 480"), std::string::npos)
      << status.last().last_problem;
  // An uncalibrated camera_info (K = 0) is refused until a good one comes.
  sensor_msgs::CameraInfo uncalibrated = cameraInfo(frame);
  uncalibrated.K.fill(0.0);
  info_pub.publish(uncalibrated);
  ASSERT_TRUE(waitFor([&] {
    image_pub.publish(imageMsg(good, "mono8", ros::Time(t += 1), frame));
    ros::WallDuration(0.2).sleep();
    return count(status, &TargetDetectorStatus::camera_info_mismatch) >= 2;
  }));
  EXPECT_NE(status.last().last_problem.find("not calibrated"), std::string::npos) << status.last().last_problem;
  // The node is alive and detects again, in colour too.
  info_pub.publish(cameraInfo(frame));
  const size_t before = poses.size();
  cv::Mat bgr;
  cv::cvtColor(good, bgr, cv::COLOR_GRAY2BGR);
  const ros::Time last_stamp(t += 1);
  ASSERT_TRUE(waitFor([&] {
    image_pub.publish(imageMsg(bgr, "bgr8", last_stamp, frame));
    ros::WallDuration(0.3).sleep();
    return poses.size() > before;
  }));
  EXPECT_EQ(poses.last().header.stamp, last_stamp);
  EXPECT_LT(poseError(poseOf(poses.last().pose), truth).translation, 0.00025);
}

TEST(TargetDetectorNode, StereoPairsAreCheckedAgainstTheExtrinsic) {
  ros::NodeHandle nh;
  const PinholeCamera left = loadPinholeCamera(kPackage + "/test/data/camera_640x480.yaml", false);
  const PinholeCamera right = loadPinholeCamera(kPackage + "/test/data/camera_right_640x480.yaml", false);
  const Eigen::Isometry3d left_T_right =
      makePose(Eigen::Vector3d(0, -3.0 * M_PI / 180.0, 0), Eigen::Vector3d(0.06, 0.0, 0.002));  // as in the .test
  const Target target = loadTarget(kPackage + "/config/targets/apriltag_grid_4x3_12mm.yaml");
  const TargetRenderer renderer(target, renderOptions());
  const Eigen::Isometry3d truth = view(target, Eigen::Vector3d(0.03, 0.0, 0.2), 25.0, 60.0);

  Inbox<TargetDetectorStatus> status(nh, "/stereo/detector/status");
  Inbox<geometry_msgs::PoseStamped> left_poses(nh, "/stereo/detector/left/target_pose");
  Inbox<geometry_msgs::PoseStamped> right_poses(nh, "/stereo/detector/right/target_pose");
  Inbox<StereoTargetDetection> pairs(nh, "/stereo/detector/stereo_detection");
  ros::Publisher left_pub = nh.advertise<sensor_msgs::Image>("/stereo/left/image", 5);
  ros::Publisher right_pub = nh.advertise<sensor_msgs::Image>("/stereo/right/image", 5);
  ASSERT_TRUE(waitFor([&] {
    return status.size() > 0 && left_pub.getNumSubscribers() > 0 && right_pub.getNumSubscribers() > 0 &&
           pairs.subscriber().getNumPublishers() > 0;
  }));
  const cv::Mat left_image = renderer.render(left, truth, 1);
  const cv::Mat right_image = renderer.render(right, left_T_right.inverse() * truth, 2);
  const ros::Time stamp(200.0);
  // Both channels with one frame_id, as dVRK's gscam launch files publish them; the node names each camera's frame.
  left_pub.publish(imageMsg(left_image, "mono8", stamp, "/decklink_frame"));
  right_pub.publish(imageMsg(right_image, "mono8", stamp, "/decklink_frame"));
  ASSERT_TRUE(waitFor([&] { return pairs.size() > 0 && left_poses.size() > 0 && right_poses.size() > 0; }));
  const StereoTargetDetection pair = pairs.last();
  EXPECT_TRUE(pair.ok) << pair.reason;
  EXPECT_TRUE(pair.checked);
  EXPECT_EQ(left_poses.last().header.frame_id, "left_optical");
  EXPECT_EQ(right_poses.last().header.frame_id, "right_optical");
  EXPECT_EQ(right_poses.last().header.stamp, stamp);
  EXPECT_LT(poseError(poseOf(left_poses.last().pose), truth).translation, 0.00025);
  EXPECT_LT(poseError(poseOf(right_poses.last().pose), left_T_right.inverse() * truth).translation, 0.00025);

  // A pair the extrinsic does not explain (the right view rendered 6 mm further right) is rejected.
  const Eigen::Isometry3d wrong = makePose(Eigen::Vector3d::Zero(), Eigen::Vector3d(0.006, 0, 0));
  const ros::Time stamp2(201.0);
  left_pub.publish(imageMsg(left_image, "mono8", stamp2, "left_optical"));
  right_pub.publish(
      imageMsg(renderer.render(right, (left_T_right * wrong).inverse() * truth, 3), "mono8", stamp2, "right_optical"));
  ASSERT_TRUE(waitFor([&] { return count(status, &TargetDetectorStatus::stereo_inconsistent) >= 1; }));
  ASSERT_TRUE(waitFor([&] { return pairs.size() >= 2; }));
  EXPECT_FALSE(pairs.last().ok);
  EXPECT_NE(pairs.last().reason.find("stereo poses disagree"), std::string::npos) << pairs.last().reason;
  EXPECT_EQ(left_poses.last().header.stamp, stamp);  // nothing published for the rejected pair
  EXPECT_EQ(count(status, &TargetDetectorStatus::detections_ok), 1u);
}

TEST(TargetDetectorNode, RateLimitByImageStamps) {
  ros::NodeHandle nh;
  const PinholeCamera camera = loadPinholeCamera(kPackage + "/test/data/camera_640x480.yaml", false);
  const Target target = loadTarget(kPackage + "/config/targets/chessboard_9x6_8mm.yaml");
  const cv::Mat good = TargetRenderer(target, renderOptions()).render(camera, view(target, {0, 0, 0.16}, 25.0, 0.0));
  Inbox<TargetDetectorStatus> status(nh, "/throttled/detector/status");
  Inbox<geometry_msgs::PoseStamped> poses(nh, "/throttled/detector/target_pose");
  ros::Publisher pub = nh.advertise<sensor_msgs::Image>("/throttled/image", 10);
  ASSERT_TRUE(waitFor([&] { return status.size() > 0 && pub.getNumSubscribers() > 0; }));
  // Six images 0.1 s apart at max_rate_hz 2: the first and the sixth (0.5 s later) are processed.
  for (int k = 0; k < 6; ++k) {
    pub.publish(imageMsg(good, "mono8", ros::Time(300.0 + 0.1 * k), "cam"));
    ros::WallDuration(0.15).sleep();
  }
  ASSERT_TRUE(waitFor([&] { return count(status, &TargetDetectorStatus::images_received) == 6 && poses.size() == 2; }));
  ros::WallDuration(0.5).sleep();
  EXPECT_EQ(count(status, &TargetDetectorStatus::skipped_rate), 4u);
  EXPECT_EQ(poses.size(), 2u);
  EXPECT_EQ(poses.all()[1].header.stamp, ros::Time(300.5));
}

namespace {

// An image without the board whose whole search costs the detector tens of milliseconds: far slower than images
// arrive in a burst.
cv::Mat boardlessImage() {
  cv::Mat noise(480, 640, CV_8UC1);
  cv::RNG(5).fill(noise, cv::RNG::UNIFORM, 0, 256);
  cv::GaussianBlur(noise, noise, cv::Size(0, 0), 1.5);
  return noise;
}

}  // namespace

TEST(TargetDetectorNode, ABurstFasterThanTheDetectorDropsTheOlderImagesNeverTheNewest) {
  ros::NodeHandle nh;
  const PinholeCamera camera = loadPinholeCamera(kPackage + "/test/data/camera_640x480.yaml", false);
  const Target target = loadTarget(kPackage + "/config/targets/chessboard_9x6_8mm.yaml");
  const Eigen::Isometry3d truth = view(target, {0.0, 0.0, 0.16}, 25.0, 30.0);
  const cv::Mat good = TargetRenderer(target, renderOptions()).render(camera, truth);
  const cv::Mat boardless = boardlessImage();
  Inbox<TargetDetectorStatus> status(nh, "/newest/detector/status");
  Inbox<TargetDetection> detections(nh, "/newest/detector/detection");
  ros::Publisher pub = nh.advertise<sensor_msgs::Image>("/newest/image", 20);
  ASSERT_TRUE(waitFor([&] { return status.size() > 0 && pub.getNumSubscribers() > 0; }));
  ASSERT_TRUE(waitFor([&] { return detections.subscriber().getNumPublishers() > 0; }));
  // Eight images back to back (fewer than the subscription's queue), the board only in the last one.
  const int n = 8;
  for (int k = 0; k < n; ++k) {
    pub.publish(imageMsg(k + 1 < n ? boardless : good, "mono8", ros::Time(500.0 + 0.01 * k), "cam"));
  }
  // Every image is either detected in (a ~detection message) or dropped for a newer one, and none is left waiting.
  ASSERT_TRUE(waitFor([&] {
    return count(status, &TargetDetectorStatus::images_received) == n &&
           detections.size() + count(status, &TargetDetectorStatus::dropped) == n;
  })) << detections.size()
      << " detections, " << count(status, &TargetDetectorStatus::dropped) << " dropped";
  EXPECT_GT(count(status, &TargetDetectorStatus::dropped), 0u);
  // The newest image was detected in, and the images were taken in their order.
  const std::vector<TargetDetection> all = detections.all();
  EXPECT_EQ(all.back().header.stamp, ros::Time(500.0 + 0.01 * (n - 1)));
  EXPECT_TRUE(all.back().ok) << all.back().reason;
  for (size_t i = 1; i < all.size(); ++i) EXPECT_GT(all[i].header.stamp, all[i - 1].header.stamp);
  ASSERT_TRUE(waitFor([&] { return status.last().max_latency_s > 0.0; }));
  EXPECT_LT(status.last().last_latency_s, status.last().max_latency_s + 1e-9);
}

TEST(TargetDetectorNode, StereoImagesArePairedByStampAsSoonAsBothHaveCome) {
  ros::NodeHandle nh;
  const PinholeCamera left = loadPinholeCamera(kPackage + "/test/data/camera_640x480.yaml", false);
  const PinholeCamera right = loadPinholeCamera(kPackage + "/test/data/camera_right_640x480.yaml", false);
  const Target target = loadTarget(kPackage + "/config/targets/chessboard_9x6_8mm.yaml");
  const TargetRenderer renderer(target, renderOptions());
  const Eigen::Isometry3d truth = view(target, {0.0, 0.0, 0.2}, 20.0, 30.0);
  const Eigen::Isometry3d left_T_right =
      makePose(Eigen::Vector3d(0, -3.0 * M_PI / 180.0, 0), Eigen::Vector3d(0.06, 0.0, 0.002));
  const cv::Mat left_image = renderer.render(left, truth, 1);
  const cv::Mat right_image = renderer.render(right, left_T_right.inverse() * truth, 2);
  Inbox<TargetDetectorStatus> status(nh, "/pairs/detector/status");
  Inbox<StereoTargetDetection> pairs(nh, "/pairs/detector/stereo_detection");
  ros::Publisher left_pub = nh.advertise<sensor_msgs::Image>("/pairs/left/image", 20);
  ros::Publisher right_pub = nh.advertise<sensor_msgs::Image>("/pairs/right/image", 20);
  ASSERT_TRUE(waitFor([&] {
    return status.size() > 0 && left_pub.getNumSubscribers() > 0 && right_pub.getNumSubscribers() > 0 &&
           pairs.subscriber().getNumPublishers() > 0;
  }));
  // The right image 2 ms after the left one (channels not synchronised in hardware): detected as a pair with no
  // image after them (ApproximateTime by itself would wait for the next left image).
  left_pub.publish(imageMsg(left_image, "mono8", ros::Time(600.0), "left"));
  right_pub.publish(imageMsg(right_image, "mono8", ros::Time(600.002), "right"));
  ASSERT_TRUE(waitFor([&] { return pairs.size() == 1; }, 10.0));
  EXPECT_TRUE(pairs.last().ok) << pairs.last().reason;
  EXPECT_EQ(pairs.last().left.header.stamp, ros::Time(600.0));
  EXPECT_EQ(pairs.last().right.header.stamp, ros::Time(600.002));
  // A left image whose right one never comes is counted as unpaired.
  left_pub.publish(imageMsg(left_image, "mono8", ros::Time(601.0), "left"));
  EXPECT_TRUE(waitFor([&] { return count(status, &TargetDetectorStatus::unpaired) == 1; }));
  // A burst of pairs faster than the detector: the older ones are dropped, the newest is detected.
  const cv::Mat boardless = boardlessImage();
  const int n = 6;
  for (int k = 0; k < n; ++k) {
    const double t = 602.0 + 0.05 * k;
    left_pub.publish(imageMsg(k + 1 < n ? boardless : left_image, "mono8", ros::Time(t), "left"));
    right_pub.publish(imageMsg(k + 1 < n ? boardless : right_image, "mono8", ros::Time(t + 0.001), "right"));
  }
  ASSERT_TRUE(waitFor([&] {
    return count(status, &TargetDetectorStatus::images_received) == n + 1 &&
           pairs.size() - 1 + count(status, &TargetDetectorStatus::dropped) == n;
  })) << pairs.size()
      << " pairs detected, " << count(status, &TargetDetectorStatus::dropped) << " dropped";
  EXPECT_GT(count(status, &TargetDetectorStatus::dropped), 0u);
  EXPECT_EQ(pairs.last().left.header.stamp, ros::Time(602.0 + 0.05 * (n - 1)));
  EXPECT_TRUE(pairs.last().ok) << pairs.last().reason;
  EXPECT_EQ(count(status, &TargetDetectorStatus::unpaired), 1u);  // the lone left image, dropped by the pairing
}

int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "test_target_detector_node");
  ros::AsyncSpinner spinner(2);
  spinner.start();
  const int result = RUN_ALL_TESTS();
  spinner.stop();
  return result;
}
