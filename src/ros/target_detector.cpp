#include "handeye_ata/ros/target_detector.h"

#include <opencv2/imgproc.hpp>

#include "handeye_ata/StereoTargetDetection.h"
#include "handeye_ata/TargetDetection.h"
#include "handeye_ata/core/error.h"
#include "handeye_ata/ros/conversions.h"

namespace handeye_ata {


namespace {

template <typename T>
T param(const ros::NodeHandle& pnh, const std::string& name, const T& fallback) {
  T value;
  return pnh.getParam(name, value) ? value : fallback;
}

// A sub-tree of private parameters as YAML (absent: null), for the core's readers.
YAML::Node yamlParam(const ros::NodeHandle& pnh, const std::string& name) {
  XmlRpc::XmlRpcValue value;
  if (!pnh.getParam(name, value)) return YAML::Node();
  return toYamlNode(value);
}

}  // namespace

TargetDetectorNode::TargetDetectorNode(ros::NodeHandle nh, ros::NodeHandle pnh)
    : nh_(nh), pnh_(pnh), it_(nh), pit_(pnh) {
  const std::string source = pnh_.getNamespace() + " parameters";
  const std::string target_file = param<std::string>(pnh_, "target_file", "");
  if (target_file.empty()) throw HandEyeError(pnh_.resolveName("target_file") + ": required (a config/targets/*.yaml)");
  target_ = loadTarget(target_file);
  detector_ = std::make_unique<TargetDetector>(target_, parseDetectorOptions(yamlParam(pnh_, "detection"), source));
  stereo_check_ = parseStereoCheckOptions(yamlParam(pnh_, "stereo_check"), source);
  stereo_ = param(pnh_, "stereo", false);
  rectified_ = param(pnh_, "rectified", false);
  max_rate_hz_ = param(pnh_, "max_rate_hz", 0.0);
  if (max_rate_hz_ < 0.0) throw HandEyeError(pnh_.resolveName("max_rate_hz") + ": must not be negative");
  const double status_rate = param(pnh_, "status_rate_hz", 1.0);
  if (!(status_rate > 0.0)) throw HandEyeError(pnh_.resolveName("status_rate_hz") + ": must be positive");

  status_pub_ = pnh_.advertise<TargetDetectorStatus>("status", 10, true);
  const image_transport::TransportHints hints("raw", ros::TransportHints(), pnh_);
  if (!stereo_) {
    setUpCamera(mono_, "", "camera_file");
    image_sub_ = it_.subscribe("image", 5, &TargetDetectorNode::onImage, this, hints);
  } else {
    setUpCamera(left_, "left", "left_camera_file");
    setUpCamera(right_, "right", "right_camera_file");
    stereo_pub_ = pnh_.advertise<StereoTargetDetection>("stereo_detection", 10);
    const int queue = param(pnh_, "sync_queue_size", 10);
    if (queue < 1) throw HandEyeError(pnh_.resolveName("sync_queue_size") + ": must be at least 1");
    left_sub_ = std::make_unique<image_transport::SubscriberFilter>(it_, "left/image", queue, hints);
    right_sub_ = std::make_unique<image_transport::SubscriberFilter>(it_, "right/image", queue, hints);
    const std::string sync = param<std::string>(pnh_, "sync", "approximate");
    if (sync == "exact") {
      exact_sync_ =
          std::make_unique<message_filters::Synchronizer<ExactPolicy>>(ExactPolicy(queue), *left_sub_, *right_sub_);
      exact_sync_->registerCallback(&TargetDetectorNode::onPair, this);
    } else if (sync == "approximate") {
      approximate_sync_ = std::make_unique<message_filters::Synchronizer<ApproximatePolicy>>(ApproximatePolicy(queue),
                                                                                              *left_sub_, *right_sub_);
      const double max_interval = param(pnh_, "sync_max_interval_s", 0.005);
      if (max_interval > 0.0) approximate_sync_->setMaxIntervalDuration(ros::Duration(max_interval));
      approximate_sync_->registerCallback(&TargetDetectorNode::onPair, this);
    } else {
      throw HandEyeError(pnh_.resolveName("sync") + ": '" + sync + "' (expected approximate or exact)");
    }
  }
  status_timer_ =
      nh_.createTimer(ros::Duration(1.0 / status_rate), [this](const ros::TimerEvent&) { publishStatus(); });
  publishStatus();
  ROS_INFO_STREAM("target_detector: " << describeTarget(target_) << (stereo_ ? ", stereo" : ", mono")
                                      << (rectified_ ? ", rectified images" : ""));
}

void TargetDetectorNode::setUpCamera(Camera& camera, const std::string& prefix, const std::string& file_param) {
  camera.name = prefix;
  const std::string ns = prefix.empty() ? "" : prefix + "/";
  const std::string file = param<std::string>(pnh_, file_param, "");
  if (!file.empty()) {
    camera.model = pinholeCamera(loadCameraCalibration(file), rectified_);
    camera.from_file = true;
  } else {
    camera.info_sub = nh_.subscribe<sensor_msgs::CameraInfo>(
        ns + "camera_info", 1,
        [this, &camera](const sensor_msgs::CameraInfoConstPtr& info) { onCameraInfo(camera, info); });
  }
  camera.pose_pub = pnh_.advertise<geometry_msgs::PoseStamped>(ns + "target_pose", 10);
  camera.detection_pub = pnh_.advertise<TargetDetection>(ns + "detection", 10);
  camera.debug_pub = pit_.advertise(ns + "debug_image", 1);
}

void TargetDetectorNode::onCameraInfo(Camera& camera, const sensor_msgs::CameraInfoConstPtr& info) {
  try {
    camera.model = pinholeCamera(fromCameraInfo(*info, nh_.resolveName(camera.info_sub.getTopic())), rectified_);
    camera.info_error.clear();
  } catch (const HandEyeError& e) {
    // Keep no model rather than a stale one: images are counted as camera_info_mismatch until a good one comes.
    if (camera.info_error != e.what()) ROS_WARN_STREAM("target_detector: camera_info refused: " << e.what());
    camera.model.reset();
    camera.info_error = e.what();
  }
}

bool TargetDetectorNode::throttled(const ros::Time& stamp) {
  if (max_rate_hz_ <= 0.0) return false;
  // Image stamps, not wall time, so that bag playback at any speed thins the same images; a stamp going
  // backwards (a bag restarting) starts over.
  if (!last_processed_.isZero() && stamp >= last_processed_ && (stamp - last_processed_).toSec() < 1.0 / max_rate_hz_) {
    ++status_.skipped_rate;
    return true;
  }
  last_processed_ = stamp;
  return false;
}

void TargetDetectorNode::problem(uint64_t& counter, const std::string& what) {
  ++counter;
  status_.last_problem = what;
  ROS_WARN_STREAM_THROTTLE(5.0, "target_detector: " << what);
  publishStatus();
}

std::optional<Detection> TargetDetectorNode::detect(Camera& camera, const sensor_msgs::ImageConstPtr& image,
                                                    cv::Mat& gray) {
  const std::string who = camera.name.empty() ? "image" : camera.name + " image";
  if (image->width == 0 || image->height == 0 ||
      image->data.size() < static_cast<size_t>(image->step) * image->height || image->step < image->width) {
    problem(status_.empty_image, who + ": empty or truncated (" + std::to_string(image->width) + " x " +
                                     std::to_string(image->height) + ", " + std::to_string(image->data.size()) +
                                     " bytes)");
    return std::nullopt;
  }
  try {
    gray = cv_bridge::toCvShare(image, "mono8")->image;
  } catch (const std::exception& e) {  // cv_bridge::Exception, or cv::Exception from a conversion
    problem(status_.bad_encoding, who + ": encoding '" + image->encoding + "' cannot be converted to mono8 (" +
                                      e.what() + ")");
    return std::nullopt;
  }
  if (!camera.model) {
    if (!camera.info_error.empty()) problem(status_.camera_info_mismatch, who + ": " + camera.info_error);
    else problem(status_.missing_camera_info, who + ": no camera_info received yet on " + camera.info_sub.getTopic());
    return std::nullopt;
  }
  try {
    return detector_->detect(gray, *camera.model);
  } catch (const HandEyeError& e) {
    problem(status_.camera_info_mismatch, who + ": " + e.what());
  } catch (const std::exception& e) {  // OpenCV on pathological input: count it, stay alive
    problem(status_.camera_info_mismatch, who + ": detection failed: " + e.what());
  }
  return std::nullopt;
}

void TargetDetectorNode::countDetection(const Detection& d) {
  switch (d.status) {
    case DetectionStatus::Ok: ++status_.detections_ok; return;
    case DetectionStatus::NoTarget: ++status_.target_not_found; break;
    case DetectionStatus::TooFewCorners: ++status_.too_few_corners; break;
    case DetectionStatus::RmsTooHigh: ++status_.rms_too_high; break;
    case DetectionStatus::TooOblique: ++status_.too_oblique; break;
    case DetectionStatus::PnpFailed: ++status_.pnp_failed; break;
  }
  status_.last_problem = toString(d.status) + ": " + d.reason;
}

void TargetDetectorNode::publish(Camera& camera, const sensor_msgs::ImageConstPtr& image, const Detection& d,
                                 const cv::Mat& gray, bool publish_pose) {
  camera.detection_pub.publish(toDetectionMsg(d, image->header));
  if (publish_pose) {
    geometry_msgs::PoseStamped pose;
    pose.header = image->header;  // the image's stamp and the camera's optical frame
    pose.pose = toPoseMsg(d.camera_T_target);
    camera.pose_pub.publish(pose);
  }
  if (camera.debug_pub.getNumSubscribers() > 0) {
    camera.debug_pub.publish(
        cv_bridge::CvImage(image->header, "bgr8", drawDetection(gray, d, *camera.model, target_)).toImageMsg());
  }
}

void TargetDetectorNode::onImage(const sensor_msgs::ImageConstPtr& image) {
  ++status_.images_received;
  if (throttled(image->header.stamp)) return;
  cv::Mat gray;
  const std::optional<Detection> d = detect(mono_, image, gray);
  if (!d) return;
  countDetection(*d);
  publish(mono_, image, *d, gray, d->ok());
}

void TargetDetectorNode::onPair(const sensor_msgs::ImageConstPtr& left, const sensor_msgs::ImageConstPtr& right) {
  ++status_.images_received;
  if (throttled(left->header.stamp)) return;
  cv::Mat left_gray, right_gray;
  std::optional<Detection> l = detect(left_, left, left_gray);
  std::optional<Detection> r = detect(right_, right, right_gray);
  if (!l || !r) return;
  StereoDetection pair;
  pair.left = *l;
  pair.right = *r;
  checkStereoConsistency(pair, stereo_check_);
  if (pair.ok) {
    ++status_.detections_ok;
  } else if (pair.left.ok() && pair.right.ok()) {
    ++status_.stereo_inconsistent;
    status_.last_problem = pair.reason;
  } else {
    for (const Detection* d : {&pair.left, &pair.right})
      if (!d->ok()) countDetection(*d);
    status_.last_problem = pair.reason;
  }
  publish(left_, left, pair.left, left_gray, pair.ok);
  publish(right_, right, pair.right, right_gray, pair.ok);
  stereo_pub_.publish(toStereoDetectionMsg(pair, left->header, right->header));
}

void TargetDetectorNode::publishStatus() {
  status_.header.stamp = ros::Time::now();
  status_pub_.publish(status_);
}

}  // namespace handeye_ata
