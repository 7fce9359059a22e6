// target_detector node: detects the calibration target in camera images (mono, or stereo pairs paired by stamp)
// with the core detector (detection/detector.h) and publishes the target pose in the camera optical frame.
// Parameters, topics and their defaults: config/target_detector.yaml. Bad input is counted on ~status; the
// node never dies on it.
//
// Newest frame first: the subscriptions' callbacks only pair the images and leave the newest image (stereo: pair)
// in a queue of one, replacing (and counting as dropped) one the detector has not started on. A worker thread
// detects what is there when it is free, the left and right images of a pair at the same time on two threads. So
// the detector never works on an image older than the newest of its camera that has been paired, however slow it
// is against the camera's rate, and its poses come at most about two detection times after their images.
#pragma once

#include <cv_bridge/cv_bridge.h>
#include <geometry_msgs/PoseStamped.h>
#include <geometry_msgs/PoseWithCovarianceStamped.h>
#include <image_transport/image_transport.h>
#include <ros/ros.h>
#include <sensor_msgs/CameraInfo.h>
#include <sensor_msgs/Image.h>

#include <condition_variable>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>

#include "handeye_ata/TargetDetectorStatus.h"
#include "handeye_ata/detection/camera_model.h"
#include "handeye_ata/detection/detector.h"
#include "handeye_ata/detection/detector_settings.h"
#include "handeye_ata/detection/stereo.h"
#include "handeye_ata/ros/image_detection.h"
#include "handeye_ata/ros/stereo_pairing.h"

namespace handeye_ata {

/// A queue of one: put() replaces an item still waiting (and says so), take() waits for one; after stop(), take()
/// returns nullopt.
template <class T>
class NewestSlot {
 public:
  /// True when an item still waiting was replaced (dropped).
  bool put(T item) {
    std::lock_guard<std::mutex> lock(mutex_);
    const bool dropped = item_.has_value();
    item_ = std::move(item);
    ready_.notify_one();
    return dropped;
  }
  std::optional<T> take() {
    std::unique_lock<std::mutex> lock(mutex_);
    ready_.wait(lock, [this] { return item_.has_value() || stopped_; });
    if (stopped_) return std::nullopt;
    std::optional<T> item = std::move(item_);
    item_.reset();
    return item;
  }
  void stop() {
    std::lock_guard<std::mutex> lock(mutex_);
    stopped_ = true;
    ready_.notify_all();
  }

 private:
  std::mutex mutex_;
  std::condition_variable ready_;
  std::optional<T> item_;
  bool stopped_ = false;
};

class TargetDetectorNode {
 public:
  /// Reads the parameters; throws HandEyeError naming the parameter or file when they are unusable.
  TargetDetectorNode(ros::NodeHandle nh, ros::NodeHandle pnh);
  /// Stops the worker thread (after the detection it is on).
  ~TargetDetectorNode();

 private:
  // One camera: its detector and calibration (from a file, or the latest camera_info), and its outputs.
  struct Camera {
    std::string name;  // "" (mono), "left", "right"
    std::unique_ptr<CameraDetector> detector;
    // The latest camera_info's model, set by the subscription's thread and copied into the detector's source by
    // the worker before each image (camera files: set once).
    std::mutex info_mutex;
    CameraSource info;
    ros::Subscriber info_sub;
    std::string info_topic;
    ros::Publisher pose_pub, pose_covariance_pub, detection_pub;
    image_transport::Publisher debug_pub;
  };
  // What waits for the worker: an image (mono) or a pair, and when it arrived.
  struct Frame {
    sensor_msgs::ImageConstPtr left, right;  // right: null for mono
    ros::WallTime arrived;
  };

  void setUpCamera(Camera& camera, const std::string& prefix, const std::string& file);
  void onCameraInfo(Camera& camera, const sensor_msgs::CameraInfoConstPtr& info);
  void onImage(const sensor_msgs::ImageConstPtr& image);
  void onStereoImage(const sensor_msgs::ImageConstPtr& image, bool right);
  void onPair(const sensor_msgs::ImageConstPtr& left, const sensor_msgs::ImageConstPtr& right);
  /// Leaves the frame for the worker (replacing one not started on: counted as dropped).
  void offer(Frame frame);
  /// The worker thread: detects the newest frame whenever it is free.
  void work();
  void processImage(const Frame& frame);
  void processPair(const Frame& frame);
  /// Rate limit by image stamps; true when this image is to be skipped (and counts it).
  bool throttled(const ros::Time& stamp);
  /// The camera's latest model, for the detector (worker thread).
  void refreshModel(Camera& camera);
  /// Counts an image that could not be detected in (reason logged); false for it.
  bool usable(const ImageDetection& d);
  void publish(Camera& camera, const sensor_msgs::ImageConstPtr& image, const ImageDetection& d, bool publish_pose);
  void countDetection(const Detection& d);
  void countPair(const StereoDetection& pair);
  void problem(uint64_t& counter, const std::string& what);
  void publishStatus();

  ros::NodeHandle nh_, pnh_;
  image_transport::ImageTransport it_, pit_;
  DetectorSettings settings_;
  StampThrottle throttle_;
  Camera mono_, left_, right_;
  image_transport::Subscriber image_sub_, left_sub_, right_sub_;
  std::unique_ptr<StereoPairer> pairer_;
  ros::Publisher stereo_pub_, status_pub_;
  ros::WallTimer status_timer_;
  // status_ and the counts of stereo images are shared by the subscriptions' thread and the worker.
  std::mutex status_mutex_;
  TargetDetectorStatus status_;
  uint64_t stereo_images_ = 0;  // left and right images received
  NewestSlot<Frame> newest_;
  std::thread worker_;
};

}  // namespace handeye_ata
