// target_detector node: detects the calibration target in camera images (mono, or synchronised stereo pairs)
// with the core detector (detection/detector.h) and publishes the target pose in the camera optical frame.
// Parameters, topics and their defaults: config/target_detector.yaml. Bad input is counted on ~status; the
// node never dies on it.
#pragma once

#include <cv_bridge/cv_bridge.h>
#include <geometry_msgs/PoseStamped.h>
#include <geometry_msgs/PoseWithCovarianceStamped.h>
#include <image_transport/image_transport.h>
#include <image_transport/subscriber_filter.h>
#include <message_filters/sync_policies/approximate_time.h>
#include <message_filters/sync_policies/exact_time.h>
#include <message_filters/synchronizer.h>
#include <ros/ros.h>
#include <sensor_msgs/CameraInfo.h>
#include <sensor_msgs/Image.h>

#include <memory>
#include <optional>
#include <string>

#include "handeye_ata/TargetDetectorStatus.h"
#include "handeye_ata/detection/camera_model.h"
#include "handeye_ata/detection/detector.h"
#include "handeye_ata/detection/detector_settings.h"
#include "handeye_ata/detection/stereo.h"
#include "handeye_ata/ros/image_detection.h"

namespace handeye_ata {

class TargetDetectorNode {
 public:
  /// Reads the parameters; throws HandEyeError naming the parameter or file when they are unusable.
  TargetDetectorNode(ros::NodeHandle nh, ros::NodeHandle pnh);

 private:
  // One camera: its calibration (from a file or the latest camera_info) and its outputs.
  struct Camera {
    std::string name;  // "" (mono), "left", "right"
    CameraSource source;
    ros::Subscriber info_sub;
    ros::Publisher pose_pub, pose_covariance_pub, detection_pub;
    image_transport::Publisher debug_pub;
  };
  using ExactPolicy = message_filters::sync_policies::ExactTime<sensor_msgs::Image, sensor_msgs::Image>;
  using ApproximatePolicy = message_filters::sync_policies::ApproximateTime<sensor_msgs::Image, sensor_msgs::Image>;

  void setUpCamera(Camera& camera, const std::string& prefix, const std::string& file);
  void onCameraInfo(Camera& camera, const sensor_msgs::CameraInfoConstPtr& info);
  void onImage(const sensor_msgs::ImageConstPtr& image);
  void onPair(const sensor_msgs::ImageConstPtr& left, const sensor_msgs::ImageConstPtr& right);
  /// Rate limit by image stamps; true when this image is to be skipped (and counts it).
  bool throttled(const ros::Time& stamp);
  /// Checks and converts the image and runs the detector; nullopt on bad input (counted, reason logged).
  std::optional<Detection> detect(Camera& camera, const sensor_msgs::ImageConstPtr& image, cv::Mat& gray);
  void publish(Camera& camera, const sensor_msgs::ImageConstPtr& image, const Detection& d, const cv::Mat& gray,
               bool publish_pose);
  void countDetection(const Detection& d);
  void problem(uint64_t& counter, const std::string& what);
  void publishStatus();

  ros::NodeHandle nh_, pnh_;
  image_transport::ImageTransport it_, pit_;
  DetectorSettings settings_;
  std::unique_ptr<TargetDetector> detector_;
  StampThrottle throttle_;
  Camera mono_, left_, right_;
  image_transport::Subscriber image_sub_;
  std::unique_ptr<image_transport::SubscriberFilter> left_sub_, right_sub_;
  std::unique_ptr<message_filters::Synchronizer<ExactPolicy>> exact_sync_;
  std::unique_ptr<message_filters::Synchronizer<ApproximatePolicy>> approximate_sync_;
  ros::Publisher stereo_pub_, status_pub_;
  ros::Timer status_timer_;
  TargetDetectorStatus status_;
};

}  // namespace handeye_ata
