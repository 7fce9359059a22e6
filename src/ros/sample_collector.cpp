#include "handeye_ata/ros/sample_collector.h"

#include <tf2/exceptions.h>

#include <algorithm>
#include <cmath>

#include "handeye_ata/core/error.h"
#include "handeye_ata/ros/conversions.h"

namespace handeye_ata {

SampleCollector::SampleCollector(const NodeSettings& settings)
    : settings_(settings),
      pairer_(settings.pairing),
      tf_(ros::Duration(std::max(10.0, settings.pairing.history_s + 1.0))) {}

void SampleCollector::onTf(const tf2_msgs::TFMessage& message, bool is_static, double now) {
  if (now + 1.0 < last_now_) {
    tf_.clear();
    for (const auto& kv : statics_) tf_.setTransform(kv.second, "handeye_ata", true);
    last_robot_stamp_ = -1.0;
  }
  last_now_ = now;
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
    tf_.setTransform(t, "handeye_ata", is_static);
    if (is_static) statics_[t.child_frame_id] = t;
    if (is_target) target_stamps.push_back(t.header.stamp);
  }
  if (robot_tf) {
    try {
      const auto base_T_effector =
          tf_.lookupTransform(settings_.frames.robot_base, settings_.frames.robot_effector, ros::Time(0));
      const double stamp = base_T_effector.header.stamp.toSec();
      if (stamp > last_robot_stamp_ || stamp < last_robot_stamp_ - settings_.pairing.history_s) {
        last_robot_stamp_ = stamp;
        pairer_.addRobotPose(toStampedPose(base_T_effector));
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

void SampleCollector::onRobotPose(const StampedPose& base_T_effector) { pairer_.addRobotPose(base_T_effector); }

void SampleCollector::onTargetPose(const StampedPose& camera_T_target, bool right, double now) {
  pairer_.addObservation(camera_T_target, now, right);
}

namespace {

bool sameModel(const CameraModel& a, const CameraModel& b) {
  if (a.width != b.width || a.height != b.height || a.distortion_model != b.distortion_model) return false;
  if (!a.K.isApprox(b.K, 1e-12) || a.D.size() != b.D.size()) return false;
  for (size_t k = 0; k < a.D.size(); ++k)
    if (std::abs(a.D[k] - b.D[k]) > 1e-12) return false;
  return true;
}

}  // namespace

void SampleCollector::onTargetMessage(const TargetMessage& message, bool right, double now) {
  if (!message.observation) return;  // a detection that was not accepted
  TargetObservation observation = *message.observation;
  if (message.camera) {
    std::optional<CameraModel>& known = camera_model_[right ? 1 : 0];
    if (!known) known = message.camera;
    if (!sameModel(*known, *message.camera)) {
      corners_problem_ = std::string(right ? "right" : "left") +
                         " camera model changed during the session: corners after the change are not kept";
      observation.corners.clear();
      observation.corner_points.clear();
    }
  }
  pairer_.addObservation(observation, now, right);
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
  if (settings_.stereo()) {
    // The pairing's stereo check compares each pair with the extrinsic the session will use.
    pairer_.setStereoExtrinsic(store->set().left_T_right ? store->set().left_T_right : stereoExtrinsic(nullptr));
  }
  return this->store(pairer_.update(now, store->samples()), store, write_error);
}

std::vector<Sample> SampleCollector::finish(SampleStore* store, std::string* write_error) {
  return this->store(pairer_.endPause(store->samples()), store, write_error);
}

std::vector<Sample> SampleCollector::store(const std::vector<Sample>& taken, SampleStore* store,
                                           std::string* write_error) {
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
  for (Sample sample : taken) {
    // The corners' camera models: the session's first ones are stored; corners of another model are not kept.
    for (const bool right : {false, true}) {
      auto& corners = right ? sample.corners_right : sample.corners;
      auto& ids = right ? sample.corner_ids_right : sample.corner_ids;
      if (corners.empty()) continue;
      const std::optional<CameraModel>& model = camera_model_[right ? 1 : 0];
      const std::optional<CameraModel>& stored = right ? store->set().camera_info_right : store->set().camera_info;
      if (model && stored && !sameModel(*model, *stored)) {
        corners_problem_ = std::string(right ? "right" : "left") +
                           " camera model differs from the samples file's camera_info: corners not kept";
        corners.clear();
        ids.clear();
        continue;
      }
      if (model && !stored) {
        try {
          store->setCameraInfo(*model, right);
        } catch (const HandEyeError& e) {
          if (write_error) *write_error = e.what();
        }
      }
    }
    try {
      store->add(sample, pairer_.targetPoints());
    } catch (const HandEyeError& e) {
      if (write_error) *write_error = e.what();
    }
  }
  return taken;
}

}  // namespace handeye_ata
