// handeye_overlay: the visual check of a calibration. For every camera image whose target detection arrives
// (target_detector's ~detection, same stamp), it predicts the target pose in the camera from the robot pose in
// TF at the image stamp and the calibration (a result file: the hand-eye transform and the target pose it
// implies; Eq. 30), projects the target corners through the camera model, and publishes the image with predicted
// and detected corners drawn (~overlay), their distance in pixels (~reprojection), and the predicted and
// detected target as TF frames. Parameters: config/handeye_overlay.yaml. Bad input is reported on ~reprojection
// (problem) and in the image text; the node never dies on it.
//
// Threads: everything runs on the global callback queue (ros::spin in main); the TF listener fills its buffer
// on its own thread. Images wait (tf_wait_s, wall time) for the robot pose at their stamp.
#pragma once

#include <image_transport/image_transport.h>
#include <image_transport/subscriber_filter.h>
#include <message_filters/subscriber.h>
#include <message_filters/time_synchronizer.h>
#include <ros/ros.h>
#include <sensor_msgs/CameraInfo.h>
#include <sensor_msgs/Image.h>
#include <tf2_ros/buffer.h>
#include <tf2_ros/static_transform_broadcaster.h>
#include <tf2_ros/transform_broadcaster.h>
#include <tf2_ros/transform_listener.h>

#include <deque>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>

#include "handeye_ata/ReprojectionError.h"
#include "handeye_ata/TargetDetection.h"
#include "handeye_ata/detection/overlay.h"
#include "handeye_ata/detection/target.h"
#include "handeye_ata/io/yaml_io.h"
#include "handeye_ata/ros/image_detection.h"

namespace handeye_ata {

class CalibrationOverlayNode {
 public:
  /// Throws HandEyeError on unusable parameters (main() reports it and exits); a missing or bad calibration
  /// file is not an error: the node waits for a good one.
  CalibrationOverlayNode(ros::NodeHandle nh, ros::NodeHandle pnh);

 private:
  struct Pending {
    sensor_msgs::ImageConstPtr image;
    TargetDetectionConstPtr detection;
    ros::WallTime arrival;
  };
  void onPair(const sensor_msgs::ImageConstPtr& image, const TargetDetectionConstPtr& detection);
  void onCameraInfo(const sensor_msgs::CameraInfoConstPtr& info);
  // The camera frame of an image: the camera_frame parameter, else its frame_id without a leading '/'.
  std::string imageFrame(const sensor_msgs::Image& image) const;
  void onTimer(const ros::WallTimerEvent&);
  /// Reads the calibration file when it changed; publishes the predicted target's static TF.
  void reloadCalibration();
  /// Processes the pending images whose robot pose is in TF (or whose wait is over), in order.
  void processPending();
  void process(const Pending& p, const std::optional<Eigen::Isometry3d>& base_T_effector, std::string problem);
  // The pose of the camera whose image it is (`frame`) in the result's parent frame; nothing, with `problem`, when
  // the frame is neither calibrated camera and not connected to the calibrated one in TF.
  std::optional<Eigen::Isometry3d> parentTFrame(const std::string& frame, std::string* problem);
  // The image with the detected and predicted corners and the figures of `msg`, when anyone subscribes.
  void publishOverlay(const Pending& p, const ReprojectionError& msg, const Reprojection& r,
                      const std::vector<cv::Point2d>& detected);

  ros::NodeHandle nh_, pnh_;
  std::string calibration_file_;
  double reload_period_s_ = 1.0;
  double tf_wait_s_ = 0.5;
  std::string base_frame_param_, effector_frame_param_;
  std::string camera_frame_param_;  // the images' optical frame; "" = their frame_id (normalised)
  std::string predicted_frame_, detected_frame_;
  bool rectified_ = false;
  std::optional<Target> target_;  // target_file: predictions also without a detection

  std::optional<ResultFile> calibration_;
  std::string calibration_problem_;
  std::filesystem::file_time_type calibration_mtime_{};
  ros::WallTime last_reload_check_;

  CameraSource camera_;
  std::string info_topic_;
  std::deque<Pending> pending_;

  tf2_ros::Buffer tf_;
  tf2_ros::TransformListener listener_;
  tf2_ros::StaticTransformBroadcaster static_broadcaster_;
  tf2_ros::TransformBroadcaster broadcaster_;
  image_transport::ImageTransport it_, pit_;
  image_transport::SubscriberFilter image_sub_;
  message_filters::Subscriber<TargetDetection> detection_sub_;
  std::unique_ptr<message_filters::TimeSynchronizer<sensor_msgs::Image, TargetDetection>> sync_;
  ros::Subscriber info_sub_;
  image_transport::Publisher overlay_pub_;
  ros::Publisher reprojection_pub_;
  ros::WallTimer timer_;
};

}  // namespace handeye_ata
