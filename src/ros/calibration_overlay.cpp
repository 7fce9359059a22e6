#include "handeye_ata/ros/calibration_overlay.h"

#include <cv_bridge/cv_bridge.h>
#include <tf2/exceptions.h>

#include <system_error>

#include "handeye_ata/core/error.h"
#include "handeye_ata/core/se3.h"
#include "handeye_ata/core/text.h"
#include "handeye_ata/detection/overlay.h"
#include "handeye_ata/pipeline/validation.h"
#include "handeye_ata/ros/conversions.h"

namespace handeye_ata {

namespace {

template <typename T>
T param(const ros::NodeHandle& pnh, const std::string& name, const T& fallback) {
  T value;
  return pnh.getParam(name, value) ? value : fallback;
}

double nonNegative(const ros::NodeHandle& pnh, const std::string& name, double fallback) {
  const double v = param(pnh, name, fallback);
  if (!(v >= 0.0)) throw HandEyeError(pnh.resolveName(name) + ": must not be negative");
  return v;
}

std::string fileName(const std::string& path) { return std::filesystem::path(path).filename().string(); }

}  // namespace

CalibrationOverlayNode::CalibrationOverlayNode(ros::NodeHandle nh, ros::NodeHandle pnh)
    : nh_(nh),
      pnh_(pnh),
      listener_(tf_),
      it_(nh),
      pit_(pnh),
      image_sub_(it_, "image", param(pnh, "queue_size", 10),
                 image_transport::TransportHints("raw", ros::TransportHints(), pnh)),
      detection_sub_(nh, "detection", param(pnh, "queue_size", 10)) {
  calibration_file_ = param<std::string>(pnh_, "calibration_file", "");
  if (calibration_file_.empty()) {
    throw HandEyeError(pnh_.resolveName("calibration_file") + ": required (a handeye_ata result file)");
  }
  reload_period_s_ = nonNegative(pnh_, "reload_period_s", 1.0);
  tf_wait_s_ = nonNegative(pnh_, "tf_wait_s", 0.5);
  base_frame_param_ = normalizedFrame(param<std::string>(pnh_, "robot_base_frame", ""));
  effector_frame_param_ = normalizedFrame(param<std::string>(pnh_, "robot_effector_frame", ""));
  camera_frame_param_ = normalizedFrame(param<std::string>(pnh_, "camera_frame", ""));
  predicted_frame_ = normalizedFrame(param<std::string>(pnh_, "predicted_target_frame", "target_predicted"));
  detected_frame_ = normalizedFrame(param<std::string>(pnh_, "detected_target_frame", "target_detected"));
  rectified_ = param(pnh_, "rectified", false);
  const int queue = param(pnh_, "queue_size", 10);
  if (queue < 1) throw HandEyeError(pnh_.resolveName("queue_size") + ": must be at least 1");
  const std::string target_file = param<std::string>(pnh_, "target_file", "");
  if (!target_file.empty()) target_ = loadTarget(target_file);
  const std::string camera_file = param<std::string>(pnh_, "camera_file", "");
  if (!camera_file.empty()) {
    camera_.setFile(camera_file, rectified_);
  } else {
    info_sub_ = nh_.subscribe("camera_info", 1, &CalibrationOverlayNode::onCameraInfo, this);
    info_topic_ = info_sub_.getTopic();
  }

  overlay_pub_ = pit_.advertise("overlay", 1);
  reprojection_pub_ = pnh_.advertise<ReprojectionError>("reprojection", 20);
  sync_ = std::make_unique<message_filters::TimeSynchronizer<sensor_msgs::Image, TargetDetection>>(
      image_sub_, detection_sub_, queue);
  sync_->registerCallback(&CalibrationOverlayNode::onPair, this);
  reloadCalibration();
  timer_ = nh_.createWallTimer(ros::WallDuration(0.05), &CalibrationOverlayNode::onTimer, this);
  ROS_INFO_STREAM("handeye_overlay: calibration " << calibration_file_ << ", images " << nh_.resolveName("image")
                                                  << ", detections " << nh_.resolveName("detection"));
}

std::string CalibrationOverlayNode::imageFrame(const sensor_msgs::Image& image) const {
  return camera_frame_param_.empty() ? normalizedFrame(image.header.frame_id) : camera_frame_param_;
}

void CalibrationOverlayNode::onCameraInfo(const sensor_msgs::CameraInfoConstPtr& info) {
  const std::string previous = camera_.infoError();
  if (!camera_.onCameraInfo(*info, info_topic_, rectified_) && camera_.infoError() != previous) {
    ROS_WARN_STREAM("handeye_overlay: camera_info refused: " << camera_.infoError());
  }
}

void CalibrationOverlayNode::onPair(const sensor_msgs::ImageConstPtr& image, const TargetDetectionConstPtr& detection) {
  pending_.push_back({image, detection, ros::WallTime::now()});
  processPending();
}

void CalibrationOverlayNode::onTimer(const ros::WallTimerEvent&) {
  if ((ros::WallTime::now() - last_reload_check_).toSec() >= reload_period_s_) reloadCalibration();
  processPending();
}

void CalibrationOverlayNode::reloadCalibration() {
  last_reload_check_ = ros::WallTime::now();
  std::error_code ec;
  const auto mtime = std::filesystem::last_write_time(calibration_file_, ec);
  if (ec) {
    const std::string problem = "no calibration yet: " + calibration_file_ + " (" + ec.message() + ")";
    if (problem != calibration_problem_) ROS_WARN_STREAM("handeye_overlay: " << problem);
    calibration_problem_ = problem;
    calibration_.reset();
    return;
  }
  if (calibration_ && mtime == calibration_mtime_) return;
  if (!calibration_ && mtime == calibration_mtime_ && !calibration_problem_.empty()) return;  // still the bad one
  calibration_mtime_ = mtime;
  try {
    ResultFile r = loadResult(calibration_file_);
    if (!r.anchor_T_target) throw HandEyeError(calibration_file_ + ": target: missing (needed for the prediction)");
    for (std::string* frame : {&r.parent_frame, &r.child_frame, &r.child_frame_right, &r.anchor_frame}) {
      *frame = normalizedFrame(*frame);
    }
    calibration_ = r;
    calibration_problem_.clear();
    ROS_INFO_STREAM("handeye_overlay: calibration " << r.parent_frame << " -> " << r.child_frame << " (" << r.method
                                                    << " + " << r.refine << ", " << r.samples_used << " samples) from "
                                                    << calibration_file_);
    if (!predicted_frame_.empty()) {
      static_broadcaster_.sendTransform(
          toTransformStamped(*r.anchor_T_target, r.anchor_frame, predicted_frame_, ros::Time::now()));
    }
  } catch (const HandEyeError& e) {
    // A half-written or foreign file: keep none rather than an old one, and say why.
    calibration_.reset();
    calibration_problem_ = e.what();
    ROS_WARN_STREAM("handeye_overlay: calibration refused: " << e.what());
  }
}

void CalibrationOverlayNode::processPending() {
  while (!pending_.empty()) {
    const Pending& p = pending_.front();
    std::string base, effector;
    if (calibration_) {
      const bool eih = calibration_->setup == Setup::EyeInHand;
      base = !base_frame_param_.empty() ? base_frame_param_
                                        : (eih ? calibration_->anchor_frame : calibration_->parent_frame);
      effector = !effector_frame_param_.empty() ? effector_frame_param_
                                                : (eih ? calibration_->parent_frame : calibration_->anchor_frame);
    }
    if (!calibration_) {
      process(p, std::nullopt, calibration_problem_);
    } else {
      std::string error;
      if (tf_.canTransform(base, effector, p.image->header.stamp, &error)) {
        process(p, toIsometry(tf_.lookupTransform(base, effector, p.image->header.stamp).transform), "");
      } else if ((ros::WallTime::now() - p.arrival).toSec() >= tf_wait_s_) {
        process(p, std::nullopt, "no robot pose " + base + " -> " + effector + " at the image stamp: " + error);
      } else {
        return;  // wait for TF; later images wait behind this one (they are processed in order)
      }
    }
    pending_.pop_front();
  }
}

void CalibrationOverlayNode::process(const Pending& p, const std::optional<Eigen::Isometry3d>& base_T_effector,
                                     std::string problem) {
  const TargetDetection& det = *p.detection;
  ReprojectionError msg;
  msg.header = p.image->header;
  msg.calibration_file = calibration_file_;
  msg.has_detection = det.ok;

  std::vector<cv::Point2d> detected;
  std::vector<cv::Point3d> points;
  if (det.ok && det.image_points.size() == det.target_points.size()) {
    for (const auto& q : det.image_points) detected.emplace_back(q.x, q.y);
    for (const auto& q : det.target_points) points.emplace_back(q.x, q.y, q.z);
    msg.detected_pose = det.pose;
    if (!detected_frame_.empty()) {
      broadcaster_.sendTransform(
          toTransformStamped(toIsometry(det.pose), imageFrame(*p.image), detected_frame_, p.image->header.stamp));
    }
  } else if (target_) {
    points = allTargetPoints(*target_);
  }

  Reprojection r;
  std::optional<Eigen::Isometry3d> predicted;
  if (problem.empty() && !camera_.model()) {
    problem = !camera_.infoError().empty() ? camera_.infoError() : "no camera_info received yet on " + info_topic_;
  }
  if (problem.empty() && base_T_effector) {
    const std::optional<Eigen::Isometry3d> parent_T_frame = parentTFrame(imageFrame(*p.image), &problem);
    if (parent_T_frame) {
      // Eq. 30 with the result's target pose.
      predicted = predictCameraTTarget(calibration_->setup, *base_T_effector,
                                       TrainedModel{*parent_T_frame, *calibration_->anchor_T_target, std::nullopt});
      r = reprojection(points, detected, *predicted, *camera_.model());
      msg.has_prediction = true;
      msg.predicted_pose = toPoseMsg(*predicted);
      msg.corners = static_cast<uint32_t>(r.points > 0 ? r.points : r.predicted.size());
      msg.rms_px = r.rms_px;
      msg.mean_px = r.mean_px;
      msg.max_px = r.max_px;
      if (det.ok) {
        // The detected pose against the predicted one: for a sample's image, the distance of its implied target
        // pose from the result's target pose.
        const Eigen::Isometry3d d = predicted->inverse() * toIsometry(det.pose);
        msg.rotation_deg = rotationAngle(d.linear()) * kRadToDeg;
        msg.translation_mm = d.translation().norm() * 1000.0;
      }
    }
  }
  if (!det.ok) problem = problem.empty() ? "target not detected: " + det.reason : problem;
  msg.problem = problem;
  reprojection_pub_.publish(msg);

  publishOverlay(p, msg, r, detected);
}

std::optional<Eigen::Isometry3d> CalibrationOverlayNode::parentTFrame(const std::string& frame, std::string* problem) {
  // The image's own camera: the calibrated one, the right one of a stereo result, or another camera through TF
  // from the calibrated one.
  if (frame == calibration_->child_frame_right && calibration_->parent_T_child_right) {
    return *calibration_->parent_T_child_right;
  }
  if (frame == calibration_->child_frame) return calibration_->parent_T_child;
  std::string error;
  if (tf_.canTransform(calibration_->child_frame, frame, ros::Time(0), &error)) {
    return calibration_->parent_T_child *
           toIsometry(tf_.lookupTransform(calibration_->child_frame, frame, ros::Time(0)).transform);
  }
  *problem = "image frame " + frame + " is not the calibrated " + calibration_->child_frame +
             " and not connected to it in TF: " + error;
  return std::nullopt;
}

void CalibrationOverlayNode::publishOverlay(const Pending& p, const ReprojectionError& msg, const Reprojection& r,
                                            const std::vector<cv::Point2d>& detected) {
  if (overlay_pub_.getNumSubscribers() == 0) return;
  const bool detected_ok = p.detection->ok;
  cv_bridge::CvImageConstPtr image;
  try {
    image = cv_bridge::toCvShare(p.image, "bgr8");
  } catch (const std::exception& e) {
    ROS_WARN_STREAM_THROTTLE(5.0, "handeye_overlay: image encoding '" << p.image->encoding << "': " << e.what());
    return;
  }
  std::vector<std::string> lines;
  if (msg.has_prediction && detected_ok) {
    lines.push_back("predicted x vs detected o: RMS " + formatFixed(r.rms_px, 2) + " px, max " +
                    formatFixed(r.max_px, 2) + " px");
    lines.push_back(std::to_string(r.points) + " corners; target off by " + formatFixed(msg.rotation_deg, 3) +
                    " deg, " + formatFixed(msg.translation_mm, 3) + " mm");
  } else if (msg.has_prediction) {
    lines.push_back("predicted (red x); " + msg.problem);
  } else {
    lines.push_back(msg.problem);
  }
  if (calibration_) {
    lines.push_back(fileName(calibration_file_) + ": " + calibration_->method + " + " + calibration_->refine + ", " +
                    std::to_string(calibration_->samples_used) + " samples");
  }
  overlay_pub_.publish(
      cv_bridge::CvImage(p.image->header, "bgr8", drawOverlay(image->image, detected, r.predicted, lines))
          .toImageMsg());
}

}  // namespace handeye_ata
