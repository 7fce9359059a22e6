#include "handeye_ata/ros/sample_collector.h"

#include <tf2/exceptions.h>

#include <algorithm>

#include "handeye_ata/core/error.h"
#include "handeye_ata/ros/conversions.h"

namespace handeye_ata {

SampleCollector::SampleCollector(const NodeSettings& settings)
    : settings_(settings),
      pairer_(settings.pairing),
      tf_(ros::Duration(std::max(10.0, settings.pairing.history_s + 1.0))) {}

void SampleCollector::restartTf() {
  tf_.clear();
  for (const auto& kv : statics_) tf_.setTransform(kv.second, "handeye_ata", true);
  last_robot_stamp_ = -1.0;
}

void SampleCollector::followClockJumps() {
  if (pairer_.stats().clock_jumps_back == clock_jumps_seen_) return;
  clock_jumps_seen_ = pairer_.stats().clock_jumps_back;
  restartTf();
}

void SampleCollector::clearBuffers() {
  pairer_.clearBuffers();
  restartTf();
}

void SampleCollector::onTf(const tf2_msgs::TFMessage& message, bool is_static, double now) {
  pairer_.noteClock(now);
  followClockJumps();
  const bool robot_tf = settings_.robot_source == PoseSource::Tf;
  const bool target_tf = settings_.target_source == PoseSource::Tf;
  std::vector<ros::Time> target_stamps;
  for (const auto& t : message.transforms) {
    const StampedPose raw = toStampedPose(t);
    const bool is_target = target_tf && t.child_frame_id == settings_.frames.target;
    if (checkPose(raw, settings_.pairing.quaternion_tolerance, nullptr)) {
      // Kept out of the buffer (tf2 would refuse it too) and counted where it belongs.
      if (is_target) {
        pairer_.addObservation(raw, now);
      } else if (robot_tf) {
        pairer_.addRobotPose(raw);
      }
      continue;
    }
    if (!is_static && pairer_.fromTheFuture(raw.stamp, now)) {
      // Refused and counted under its kind (a target observation, else a robot pose).
      if (is_target) {
        pairer_.addObservation(raw, now);
      } else if (robot_tf) {
        pairer_.addRobotPose(raw, now);
      }
      continue;
    }
    tf_.setTransform(t, "handeye_ata", is_static);
    if (is_static) statics_[t.child_frame_id] = t;
    if (is_target) target_stamps.push_back(t.header.stamp);
  }
  if (robot_tf) {
    try {
      const auto base_T_effector =
          tf_.lookupTransform(settings_.frames.robot_base, settings_.frames.robot_effector, ros::Time(0));
      const double stamp = base_T_effector.header.stamp.toSec();
      if (pairer_.fromTheFuture(stamp, now)) {
        restartTf();  // it came in before the clock had started; it would hide every later transform
      } else if (stamp > last_robot_stamp_ || stamp < last_robot_stamp_ - settings_.pairing.history_s) {
        last_robot_stamp_ = stamp;
        pairer_.addRobotPose(toStampedPose(base_T_effector), now);
      }
      tf_problem_.clear();
    } catch (const tf2::TransformException& e) {
      tf_problem_ = "robot pose " + settings_.frames.robot_base + " -> " + settings_.frames.robot_effector + ": " +
                    e.what();
    }
  }
  for (const ros::Time& stamp : target_stamps) {
    try {
      pairer_.addObservation(
          toStampedPose(tf_.lookupTransform(settings_.frames.camera, settings_.frames.target, stamp)), now);
    } catch (const tf2::TransformException& e) {
      tf_problem_ = "target pose " + settings_.frames.camera + " -> " + settings_.frames.target + ": " + e.what();
    }
  }
}

void SampleCollector::onRobotPose(const StampedPose& base_T_effector, double now) {
  pairer_.addRobotPose(base_T_effector, now);
  followClockJumps();
}

void SampleCollector::onTargetPose(const StampedPose& camera_T_target, bool right, double now) {
  pairer_.addObservation(camera_T_target, now, right);
  followClockJumps();
}

void SampleCollector::onRightCameraInfo(const sensor_msgs::CameraInfo& info) { right_info_ = info; }

std::optional<Eigen::Isometry3d> SampleCollector::stereoExtrinsic(std::string* source) const {
  if (!settings_.stereo()) return std::nullopt;
  try {
    const auto left_T_right =
        tf_.lookupTransform(settings_.frames.camera, settings_.frames.camera_right, ros::Time(0));
    if (source) *source = "tf";
    return toIsometry(left_T_right.transform);
  } catch (const tf2::TransformException&) {
    // Not in TF: try the next source.
  }
  if (right_info_) {
    if (const auto left_T_right = leftTRightFromCameraInfo(*right_info_)) {
      if (source) *source = "camera_info";
      return left_T_right;
    }
  }
  if (settings_.stereo_baseline_m != 0.0) {
    if (source) *source = "parameter";
    Eigen::Isometry3d left_T_right = Eigen::Isometry3d::Identity();
    left_T_right.translation().x() = settings_.stereo_baseline_m;
    return left_T_right;
  }
  return std::nullopt;
}

std::vector<Sample> SampleCollector::process(double now, SampleStore* store, std::string* write_error) {
  const std::vector<Sample> taken = pairer_.update(now, store->samples());
  followClockJumps();
  if (taken.empty()) return taken;
  if (settings_.stereo() && !store->set().left_T_right) {
    std::string source;
    if (const auto left_T_right = stereoExtrinsic(&source)) {
      stereo_source_ = source;
      try {
        store->setStereoExtrinsic(*left_T_right);
      } catch (const HandEyeError& e) {
        if (write_error) *write_error = e.what();
      }
    }
  } else if (store->set().left_T_right && stereo_source_.empty()) {
    stereo_source_ = "samples_file";
  }
  for (const auto& sample : taken) {
    try {
      store->add(sample);
    } catch (const HandEyeError& e) {
      if (write_error) *write_error = e.what();
    }
  }
  return taken;
}

}  // namespace handeye_ata
