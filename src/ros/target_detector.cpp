#include "handeye_ata/ros/target_detector.h"

#include <algorithm>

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
  status_pub_ = pnh_.advertise<TargetDetectorStatus>("status", 10, true);
  const image_transport::TransportHints hints("raw", ros::TransportHints(), pnh_);
  // The callbacks only pair and hand over: a short queue is enough, and an older image is of no use anyway.
  const int queue = std::max(2, std::min(settings_.sync_queue_size, 10));
  if (!settings_.stereo) {
    setUpCamera(mono_, "", settings_.camera_file);
    image_sub_ = it_.subscribe("image", queue, &TargetDetectorNode::onImage, this, hints);
  } else {
    setUpCamera(left_, "left", settings_.left_camera_file);
    setUpCamera(right_, "right", settings_.right_camera_file);
    stereo_pub_ = pnh_.advertise<StereoTargetDetection>("stereo_detection", 10);
    pairer_ = std::make_unique<StereoPairer>(
        settings_, [this](const sensor_msgs::ImageConstPtr& l, const sensor_msgs::ImageConstPtr& r) { onPair(l, r); });
    left_sub_ = it_.subscribe(
        "left/image", queue, [this](const sensor_msgs::ImageConstPtr& image) { onStereoImage(image, false); },
        ros::VoidPtr(), hints);
    right_sub_ = it_.subscribe(
        "right/image", queue, [this](const sensor_msgs::ImageConstPtr& image) { onStereoImage(image, true); },
        ros::VoidPtr(), hints);
  }
  // Wall time: the counts keep coming when a bag's clock stops (paused, or at its end after the last detections).
  status_timer_ = nh_.createWallTimer(ros::WallDuration(1.0 / settings_.status_rate_hz),
                                      [this](const ros::WallTimerEvent&) { publishStatus(); });
  publishStatus();
  worker_ = std::thread([this] { work(); });
  ROS_INFO_STREAM("target_detector: " << describeTarget(settings_.target) << (settings_.stereo ? ", stereo" : ", mono")
                                      << (settings_.rectified ? ", rectified images" : ""));
}

TargetDetectorNode::~TargetDetectorNode() {
  newest_.stop();
  if (worker_.joinable()) worker_.join();
}

void TargetDetectorNode::setUpCamera(Camera& camera, const std::string& prefix, const std::string& file) {
  camera.name = prefix;
  camera.detector = std::make_unique<CameraDetector>(settings_, prefix.empty() ? "image" : prefix + " image");
  const std::string ns = prefix.empty() ? "" : prefix + "/";
  if (!file.empty()) {
    camera.info.setFile(file, settings_.rectified);
  } else {
    camera.info_sub = nh_.subscribe<sensor_msgs::CameraInfo>(
        ns + "camera_info", 1,
        [this, &camera](const sensor_msgs::CameraInfoConstPtr& info) { onCameraInfo(camera, info); });
  }
  camera.info_topic = camera.info_sub ? camera.info_sub.getTopic() : "";
  camera.pose_pub = pnh_.advertise<geometry_msgs::PoseStamped>(ns + "target_pose", 10);
  camera.pose_covariance_pub =
      pnh_.advertise<geometry_msgs::PoseWithCovarianceStamped>(ns + "target_pose_with_covariance", 10);
  camera.detection_pub = pnh_.advertise<TargetDetection>(ns + "detection", 10);
  camera.debug_pub = pit_.advertise(ns + "debug_image", 1);
}

void TargetDetectorNode::onCameraInfo(Camera& camera, const sensor_msgs::CameraInfoConstPtr& info) {
  std::lock_guard<std::mutex> lock(camera.info_mutex);
  const std::string previous = camera.info.infoError();
  // A refused one leaves no model: images are counted as camera_info_mismatch until a good one comes.
  if (!camera.info.onCameraInfo(*info, nh_.resolveName(camera.info_sub.getTopic()), settings_.rectified) &&
      camera.info.infoError() != previous) {
    ROS_WARN_STREAM("target_detector: camera_info refused: " << camera.info.infoError());
  }
}

void TargetDetectorNode::refreshModel(Camera& camera) {
  std::lock_guard<std::mutex> lock(camera.info_mutex);
  camera.detector->source() = camera.info;
}

bool TargetDetectorNode::throttled(const ros::Time& stamp) {
  // Image stamps, not wall time, so that bag playback at any speed thins the same images.
  if (!throttle_.skip(stamp.toSec())) return false;
  ++status_.skipped_rate;
  return true;
}

void TargetDetectorNode::onImage(const sensor_msgs::ImageConstPtr& image) {
  {
    std::lock_guard<std::mutex> lock(status_mutex_);
    ++status_.images_received;
    if (throttled(image->header.stamp)) return;
  }
  offer(Frame{image, nullptr, ros::WallTime::now()});
}

void TargetDetectorNode::onStereoImage(const sensor_msgs::ImageConstPtr& image, bool right) {
  {
    std::lock_guard<std::mutex> lock(status_mutex_);
    ++stereo_images_;
  }
  pairer_->add(image, right, ros::Time::now());
}

void TargetDetectorNode::onPair(const sensor_msgs::ImageConstPtr& left, const sensor_msgs::ImageConstPtr& right) {
  {
    std::lock_guard<std::mutex> lock(status_mutex_);
    ++status_.images_received;
    if (throttled(left->header.stamp)) return;
  }
  offer(Frame{left, right, ros::WallTime::now()});
}

void TargetDetectorNode::offer(Frame frame) {
  if (!newest_.put(std::move(frame))) return;
  std::lock_guard<std::mutex> lock(status_mutex_);
  ++status_.dropped;
}

void TargetDetectorNode::work() {
  while (const std::optional<Frame> frame = newest_.take()) {
    if (frame->right) {
      processPair(*frame);
    } else {
      processImage(*frame);
    }
    const double latency = (ros::WallTime::now() - frame->arrived).toSec();
    std::lock_guard<std::mutex> lock(status_mutex_);
    status_.last_latency_s = latency;
    status_.max_latency_s = std::max(status_.max_latency_s, latency);
  }
}

void TargetDetectorNode::problem(uint64_t& counter, const std::string& what) {
  ++counter;
  status_.last_problem = what;
  ROS_WARN_STREAM_THROTTLE(5.0, "target_detector: " << what);
}

bool TargetDetectorNode::usable(const ImageDetection& d) {
  {
    std::lock_guard<std::mutex> lock(status_mutex_);
    switch (d.problem) {
      case ImageProblem::None:
        return true;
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
  }
  publishStatus();
  return false;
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

void TargetDetectorNode::countPair(const StereoDetection& pair) {
  std::lock_guard<std::mutex> lock(status_mutex_);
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
}

void TargetDetectorNode::publish(Camera& camera, const sensor_msgs::ImageConstPtr& image, const ImageDetection& d,
                                 bool publish_pose) {
  const PinholeCamera& model = *camera.detector->source().model();
  std_msgs::Header header = image->header;  // the image's stamp, the camera's optical frame
  header.frame_id = reportedFrame(settings_, camera.name, image->header.frame_id);
  camera.detection_pub.publish(toDetectionMsg(d.detection, header, model));
  if (publish_pose) {
    geometry_msgs::PoseStamped pose;
    pose.header = header;
    pose.pose = toPoseMsg(d.detection.camera_T_target);
    camera.pose_pub.publish(pose);
    if (d.detection.covariance) {
      camera.pose_covariance_pub.publish(
          toPoseWithCovarianceStamped(d.detection.camera_T_target, *d.detection.covariance, header));
    }
  }
  if (camera.debug_pub.getNumSubscribers() > 0) {
    camera.debug_pub.publish(
        cv_bridge::CvImage(image->header, "bgr8", drawDetection(d.gray, d.detection, model, settings_.target))
            .toImageMsg());
  }
}

void TargetDetectorNode::processImage(const Frame& frame) {
  refreshModel(mono_);
  const ImageDetection d = mono_.detector->detect(frame.left, mono_.info_topic);
  if (!usable(d)) return;
  {
    std::lock_guard<std::mutex> lock(status_mutex_);
    countDetection(d.detection);
  }
  publish(mono_, frame.left, d, d.detection.ok());
}

void TargetDetectorNode::processPair(const Frame& frame) {
  refreshModel(left_);
  refreshModel(right_);
  StereoImageDetection d = detectStereoImages(*left_.detector, frame.left, left_.info_topic, *right_.detector,
                                              frame.right, right_.info_topic, settings_.stereo_check);
  const bool left_usable = usable(d.left), right_usable = usable(d.right);
  if (!left_usable || !right_usable) return;
  countPair(d.pair);
  // The debug images and ~detection show the detections as checked (a rejected pair keeps both reasons).
  d.left.detection = d.pair.left;
  d.right.detection = d.pair.right;
  publish(left_, frame.left, d.left, d.pair.ok);
  publish(right_, frame.right, d.right, d.pair.ok);
  std_msgs::Header left_header = frame.left->header, right_header = frame.right->header;
  left_header.frame_id = reportedFrame(settings_, "left", frame.left->header.frame_id);
  right_header.frame_id = reportedFrame(settings_, "right", frame.right->header.frame_id);
  stereo_pub_.publish(toStereoDetectionMsg(d.pair, left_header, right_header, *left_.detector->source().model(),
                                           *right_.detector->source().model()));
}

void TargetDetectorNode::publishStatus() {
  std::lock_guard<std::mutex> lock(status_mutex_);
  status_.header.stamp = ros::Time::now();
  // Every image is in at most one pair; the others found no partner (or still wait for one).
  if (settings_.stereo) status_.unpaired = stereo_images_ - std::min(stereo_images_, 2 * status_.images_received);
  status_pub_.publish(status_);
}

}  // namespace handeye_ata
