#include "handeye_ata/ros/sample_collector.h"

#include <tf2/exceptions.h>

#include <algorithm>
#include <cmath>

#include "handeye_ata/core/error.h"
#include "handeye_ata/core/text.h"
#include "handeye_ata/ros/camera_models.h"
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
    const bool is_target = target_tf && normalizedFrame(t.child_frame_id) == settings_.frames.target;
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
    tf_.setTransform(t, "handeye_ata", is_static);  // tf2 drops a leading '/' of both frames itself
    if (is_static) statics_[normalizedFrame(t.child_frame_id)] = t;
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
      robot_tf_problem_.clear();
    } catch (const tf2::TransformException& e) {
      robot_tf_problem_ = "robot pose " + settings_.frames.robot_base + " -> " + settings_.frames.robot_effector +
                          " from TF: " + e.what();
    }
  }
  for (const ros::Time& stamp : target_stamps) {
    try {
      pairer_.addObservation(
          toStampedPose(tf_.lookupTransform(settings_.frames.camera, settings_.frames.target, stamp)), now);
      target_tf_problem_.clear();
    } catch (const tf2::TransformException& e) {
      target_tf_problem_ =
          "target pose " + settings_.frames.camera + " -> " + settings_.frames.target + " from TF: " + e.what();
    }
  }
}

void SampleCollector::onRobotPose(const StampedPose& base_T_effector, double now) {
  pairer_.noteClock(now);
  followClockJumps();
  const std::string& frame = base_T_effector.frame_id;
  if (settings_.check_robot_pose_frame && !frame.empty() && frame != settings_.frames.robot_base) {
    robot_frame_problem_ = "robot poses on " + settings_.robot_pose_topic + " are in frame " + frame +
                           ", not robot_base_frame " + settings_.frames.robot_base +
                           ": the samples (and the result's "
                           "target pose) are then relative to " +
                           frame + " under the name " + settings_.frames.robot_base + "; set robot_base_frame to " +
                           frame + " or use a topic in " + settings_.frames.robot_base;
  } else if (frame == settings_.frames.robot_base) {
    robot_frame_problem_.clear();
  }
  pairer_.addRobotPose(base_T_effector, now);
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

void SampleCollector::onTargetPose(const StampedPose& frame_T_target, bool right, double now) {
  TargetMessage message;
  message.recognised = true;
  message.observation = TargetObservation();
  message.observation->pose = frame_T_target;
  onTargetMessage(message, right, now);
}

void SampleCollector::onTargetMessage(const TargetMessage& message, bool right, double now) {
  pairer_.noteClock(now);
  followClockJumps();
  if (!message.observation) return;  // a detection that was not accepted
  TargetObservation observation = *message.observation;
  const StampedPose& frame_T_target = observation.pose;
  const std::string& camera = right ? settings_.frames.camera_right : settings_.frames.camera;
  const std::string& frame = frame_T_target.frame_id;
  if (!frame.empty() && frame != camera) {
    const std::string which =
        std::string(right ? "right " : "") + "target pose at " + formatFixed(frame_T_target.stamp, 3);
    if (!settings_.transform_target_poses) {
      pairer_.rejectObservation(Rejection::WrongFrame,
                                which + " is in frame " + frame + ", not the camera frame " + camera +
                                    " (set transform_target_poses to bring it into the camera frame through TF)",
                                right);
      return;
    }
    Eigen::Isometry3d F_T_target;
    if (checkPose(frame_T_target, settings_.pairing.quaternion_tolerance, &F_T_target)) {
      pairer_.addObservation(frame_T_target, now, right);  // rejected there, under its reason
      return;
    }
    try {
      const Eigen::Isometry3d camera_T_frame =
          toIsometry(tf_.lookupTransform(camera, frame, ros::Time(frame_T_target.stamp)).transform);
      const Eigen::Isometry3d camera_T_target = camera_T_frame * F_T_target;
      observation.pose.frame_id = camera;
      observation.pose.translation = camera_T_target.translation();
      const Eigen::Quaterniond q(camera_T_target.linear());
      observation.pose.rotation_xyzw = Eigen::Vector4d(q.x(), q.y(), q.z(), q.w());
      target_tf_problem_.clear();
    } catch (const tf2::TransformException& e) {
      target_tf_problem_ = "target pose " + camera + " -> " + frame + " from TF: " + e.what();
      pairer_.rejectObservation(Rejection::WrongFrame, which + " in frame " + frame + ": " + target_tf_problem_, right);
      return;
    }
    // The covariance (the error right-multiplied) does not change with the frame the pose is given in; the corners
    // belong to the detector's camera frame, which is not this one.
    observation.corners.clear();
    observation.corner_points.clear();
  } else if (message.camera) {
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

void SampleCollector::onCameraInfo(const sensor_msgs::CameraInfo& info, bool right) {
  (right ? right_info_ : left_info_) = info;
  if (!left_info_ || !right_info_) return;
  std::string why;
  info_left_T_right_ = leftTRightFromCameraInfo(*left_info_, *right_info_, &why);
  camera_info_problem_ = info_left_T_right_ ? "" : "no stereo extrinsic from the camera_info pair: " + why;
}

std::string SampleCollector::tfProblem() const {
  if (robot_tf_problem_.empty() || target_tf_problem_.empty()) return robot_tf_problem_ + target_tf_problem_;
  return robot_tf_problem_ + "; " + target_tf_problem_;
}

std::vector<std::string> SampleCollector::problems() const {
  std::vector<std::string> out;
  for (const std::string* p :
       {&robot_tf_problem_, &target_tf_problem_, &robot_frame_problem_, &camera_info_problem_, &corners_problem_}) {
    if (!p->empty()) out.push_back(*p);
  }
  const std::string sources = "TF " + settings_.frames.camera + " -> " + settings_.frames.camera_right +
                              ", the camera_info pair or stereo_baseline_m";
  if (pairer_.pausesWaiting() > 0) {
    // No count in the text: the log repeats a problem whenever its text changes.
    out.push_back("the pauses ended so far wait for the stereo extrinsic (" + sources +
                  ") to check their left and right poses before they become samples");
  }
  if (const int n = pairer_.stats().stereo_unchecked) {
    out.push_back(std::to_string(n) + (n == 1 ? " sample was" : " samples were") +
                  " averaged without the stereo check: the input ended before the stereo extrinsic came (" + sources +
                  ")");
  }
  return out;
}

std::optional<Eigen::Isometry3d> SampleCollector::stereoExtrinsic(std::string* source) const {
  if (!settings_.stereo()) return std::nullopt;
  try {
    const auto left_T_right = tf_.lookupTransform(settings_.frames.camera, settings_.frames.camera_right, ros::Time(0));
    if (source) *source = "tf";
    return toIsometry(left_T_right.transform);
  } catch (const tf2::TransformException&) {
    // Not in TF: try the next source.
  }
  if (info_left_T_right_) {
    if (source) *source = "camera_info";
    return info_left_T_right_;
  }
  if (settings_.stereo_baseline_m != 0.0) {
    if (source) *source = "parameter";
    Eigen::Isometry3d left_T_right = Eigen::Isometry3d::Identity();
    left_T_right.translation().x() = settings_.stereo_baseline_m;
    return left_T_right;
  }
  return std::nullopt;
}

void SampleCollector::syncStereoExtrinsic(const SampleStore& store) {
  // The pairing's stereo check compares each pair with the extrinsic the session will use.
  if (settings_.stereo()) {
    pairer_.setStereoExtrinsic(store.set().left_T_right ? store.set().left_T_right : stereoExtrinsic(nullptr));
  }
}

std::vector<Sample> SampleCollector::process(double now, SampleStore* store, std::string* write_error) {
  syncStereoExtrinsic(*store);
  const std::vector<Sample> taken = pairer_.update(now, store->samples());
  followClockJumps();
  return this->store(taken, store, write_error);
}

std::vector<Sample> SampleCollector::finish(SampleStore* store, std::string* write_error) {
  syncStereoExtrinsic(*store);
  return this->store(pairer_.finish(store->samples()), store, write_error);
}

void SampleCollector::storeStereoExtrinsic(SampleStore* store, std::string* write_error) {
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
}

void SampleCollector::keepCornersOfSessionModel(bool right, Sample* sample, SampleStore* store,
                                                std::string* write_error) {
  auto& corners = right ? sample->corners_right : sample->corners;
  auto& ids = right ? sample->corner_ids_right : sample->corner_ids;
  if (corners.empty()) return;
  const std::optional<CameraModel>& model = camera_model_[right ? 1 : 0];
  const std::optional<CameraModel>& stored = right ? store->set().camera_info_right : store->set().camera_info;
  if (model && stored && !sameModel(*model, *stored)) {
    corners_problem_ = std::string(right ? "right" : "left") +
                       " camera model differs from the samples file's camera_info: corners not kept";
    corners.clear();
    ids.clear();
    return;
  }
  if (model && !stored) {
    try {
      store->setCameraInfo(*model, right);
    } catch (const HandEyeError& e) {
      if (write_error) *write_error = e.what();
    }
  }
}

std::vector<Sample> SampleCollector::store(const std::vector<Sample>& taken, SampleStore* store,
                                           std::string* write_error) {
  if (taken.empty()) return taken;
  storeStereoExtrinsic(store, write_error);
  for (Sample sample : taken) {
    // The corners' camera models: the session's first ones are stored; corners of another model are not kept.
    for (const bool right : {false, true}) keepCornersOfSessionModel(right, &sample, store, write_error);
    try {
      store->add(sample, pairer_.targetPoints());
    } catch (const HandEyeError& e) {
      if (write_error) *write_error = e.what();
    }
  }
  return taken;
}

}  // namespace handeye_ata
