#include "handeye_ata/ros/target_detector.h"

#include "handeye_ata/StereoTargetDetection.h"
#include "handeye_ata/TargetDetection.h"
#include "handeye_ata/core/error.h"
#include "handeye_ata/ros/conversions.h"

namespace handeye_ata {

namespace {

// The node's private parameters as YAML, for the settings parser handeye_from_bag uses on the same file.
YAML::Node privateParams(const ros::NodeHandle& pnh) {
  XmlRpc::XmlRpcValue value;
  if (!ros::param::get(pnh.getNamespace(), value)) return YAML::Node(YAML::NodeType::Map);
  return toYamlNode(value);
}

}  // namespace

TargetDetectorNode::TargetDetectorNode(ros::NodeHandle nh, ros::NodeHandle pnh)
    : nh_(nh),
      pnh_(pnh),
      it_(nh),
      pit_(pnh),
      settings_(parseDetectorSettings(privateParams(pnh), pnh.getNamespace() + " parameters")),
      throttle_(settings_.max_rate_hz) {
  detector_ = std::make_unique<TargetDetector>(settings_.target, settings_.detection);

  status_pub_ = pnh_.advertise<TargetDetectorStatus>("status", 10, true);
  const image_transport::TransportHints hints("raw", ros::TransportHints(), pnh_);
  if (!settings_.stereo) {
    setUpCamera(mono_, "", settings_.camera_file);
    image_sub_ = it_.subscribe("image", 5, &TargetDetectorNode::onImage, this, hints);
  } else {
    setUpCamera(left_, "left", settings_.left_camera_file);
    setUpCamera(right_, "right", settings_.right_camera_file);
    stereo_pub_ = pnh_.advertise<StereoTargetDetection>("stereo_detection", 10);
    const int queue = settings_.sync_queue_size;
    left_sub_ = std::make_unique<image_transport::SubscriberFilter>(it_, "left/image", queue, hints);
    right_sub_ = std::make_unique<image_transport::SubscriberFilter>(it_, "right/image", queue, hints);
    if (settings_.sync == StereoSync::Exact) {
      exact_sync_ =
          std::make_unique<message_filters::Synchronizer<ExactPolicy>>(ExactPolicy(queue), *left_sub_, *right_sub_);
      exact_sync_->registerCallback(&TargetDetectorNode::onPair, this);
    } else {
      approximate_sync_ = std::make_unique<message_filters::Synchronizer<ApproximatePolicy>>(ApproximatePolicy(queue),
                                                                                             *left_sub_, *right_sub_);
      if (settings_.sync_max_interval_s > 0.0) {
        approximate_sync_->setMaxIntervalDuration(ros::Duration(settings_.sync_max_interval_s));
      }
      approximate_sync_->registerCallback(&TargetDetectorNode::onPair, this);
    }
  }
  status_timer_ = nh_.createTimer(ros::Duration(1.0 / settings_.status_rate_hz),
                                  [this](const ros::TimerEvent&) { publishStatus(); });
  publishStatus();
  ROS_INFO_STREAM("target_detector: " << describeTarget(settings_.target) << (settings_.stereo ? ", stereo" : ", mono")
                                      << (settings_.rectified ? ", rectified images" : ""));
}

void TargetDetectorNode::setUpCamera(Camera& camera, const std::string& prefix, const std::string& file) {
  camera.name = prefix;
  const std::string ns = prefix.empty() ? "" : prefix + "/";
  if (!file.empty()) {
    camera.source.setFile(file, settings_.rectified);
  } else {
    camera.info_sub = nh_.subscribe<sensor_msgs::CameraInfo>(
        ns + "camera_info", 1,
        [this, &camera](const sensor_msgs::CameraInfoConstPtr& info) { onCameraInfo(camera, info); });
  }
  camera.pose_pub = pnh_.advertise<geometry_msgs::PoseStamped>(ns + "target_pose", 10);
  camera.pose_covariance_pub =
      pnh_.advertise<geometry_msgs::PoseWithCovarianceStamped>(ns + "target_pose_with_covariance", 10);
  camera.detection_pub = pnh_.advertise<TargetDetection>(ns + "detection", 10);
  camera.debug_pub = pit_.advertise(ns + "debug_image", 1);
}

void TargetDetectorNode::onCameraInfo(Camera& camera, const sensor_msgs::CameraInfoConstPtr& info) {
  const std::string previous = camera.source.infoError();
  // A refused one leaves no model: images are counted as camera_info_mismatch until a good one comes.
  if (!camera.source.onCameraInfo(*info, nh_.resolveName(camera.info_sub.getTopic()), settings_.rectified) &&
      camera.source.infoError() != previous) {
    ROS_WARN_STREAM("target_detector: camera_info refused: " << camera.source.infoError());
  }
}

bool TargetDetectorNode::throttled(const ros::Time& stamp) {
  // Image stamps, not wall time, so that bag playback at any speed thins the same images.
  if (!throttle_.skip(stamp.toSec())) return false;
  ++status_.skipped_rate;
  return true;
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
  ImageDetection d = detectInImage(*detector_, image, camera.source, who, camera.info_sub.getTopic());
  switch (d.problem) {
    case ImageProblem::None:
      gray = d.gray;
      return d.detection;
    case ImageProblem::EmptyImage:
      problem(status_.empty_image, d.what);
      break;
    case ImageProblem::BadEncoding:
      problem(status_.bad_encoding, d.what);
      break;
    case ImageProblem::MissingCameraInfo:
      problem(status_.missing_camera_info, d.what);
      break;
    case ImageProblem::CameraInfoMismatch:
      problem(status_.camera_info_mismatch, d.what);
      break;
  }
  return std::nullopt;
}

void TargetDetectorNode::countDetection(const Detection& d) {
  switch (d.status) {
    case DetectionStatus::Ok:
      ++status_.detections_ok;
      return;
    case DetectionStatus::NoTarget:
      ++status_.target_not_found;
      break;
    case DetectionStatus::TooFewCorners:
      ++status_.too_few_corners;
      break;
    case DetectionStatus::RmsTooHigh:
      ++status_.rms_too_high;
      break;
    case DetectionStatus::TooOblique:
      ++status_.too_oblique;
      break;
    case DetectionStatus::PnpFailed:
      ++status_.pnp_failed;
      break;
  }
  status_.last_problem = toString(d.status) + ": " + d.reason;
}

void TargetDetectorNode::publish(Camera& camera, const sensor_msgs::ImageConstPtr& image, const Detection& d,
                                 const cv::Mat& gray, bool publish_pose) {
  std_msgs::Header header = image->header;  // the image's stamp, the camera's optical frame
  header.frame_id = reportedFrame(settings_, camera.name, image->header.frame_id);
  camera.detection_pub.publish(toDetectionMsg(d, header, *camera.source.model()));
  if (publish_pose) {
    geometry_msgs::PoseStamped pose;
    pose.header = header;
    pose.pose = toPoseMsg(d.camera_T_target);
    camera.pose_pub.publish(pose);
    if (d.covariance) {
      camera.pose_covariance_pub.publish(toPoseWithCovarianceStamped(d.camera_T_target, *d.covariance, header));
    }
  }
  if (camera.debug_pub.getNumSubscribers() > 0) {
    camera.debug_pub.publish(
        cv_bridge::CvImage(image->header, "bgr8", drawDetection(gray, d, *camera.source.model(), settings_.target))
            .toImageMsg());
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
  checkStereoConsistency(pair, settings_.stereo_check);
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
  std_msgs::Header left_header = left->header, right_header = right->header;
  left_header.frame_id = reportedFrame(settings_, "left", left->header.frame_id);
  right_header.frame_id = reportedFrame(settings_, "right", right->header.frame_id);
  stereo_pub_.publish(
      toStereoDetectionMsg(pair, left_header, right_header, *left_.source.model(), *right_.source.model()));
}

void TargetDetectorNode::publishStatus() {
  status_.header.stamp = ros::Time::now();
  status_pub_.publish(status_);
}

}  // namespace handeye_ata
