#include "handeye_ata/ros/next_pose_advisor.h"

#include <geometry_msgs/PoseStamped.h>
#include <visualization_msgs/Marker.h>

#include <cstdio>

#include "handeye_ata/core/error.h"
#include "handeye_ata/core/text.h"
#include "handeye_ata/detection/view_model.h"
#include "handeye_ata/ros/camera_models.h"
#include "handeye_ata/ros/conversions.h"

namespace handeye_ata {

namespace {

CameraModel cameraFromFile(const std::string& path) {
  return coreCameraModel(fromCameraInfo(readCameraFile(path), path));
}

std::string sigmaText(const Eigen::Vector3d& rotation_deg, const Eigen::Vector3d& translation_mm) {
  return formatFixed(rotation_deg.maxCoeff(), 3) + " deg, " + formatFixed(translation_mm.maxCoeff(), 3) + " mm";
}

}  // namespace

NextPoseAdvisor::NextPoseAdvisor(ros::NodeHandle nh, ros::NodeHandle pnh, const NodeSettings& settings,
                                 PoseSource current_pose)
    : nh_(nh), pnh_(pnh), settings_(settings), current_pose_(std::move(current_pose)) {
  if (!enabled()) return;
  const NextPoseSettings& n = settings_.next_pose;
  if (!n.target_file.empty()) outline_ = targetOutline(loadTarget(n.target_file));
  if (!n.camera_file.empty()) state_.left = cameraFromFile(n.camera_file);
  if (!n.camera_right_file.empty()) state_.right = cameraFromFile(n.camera_right_file);
  state_.taught = n.taught_points;
  if (n.workspace == WorkspaceKind::File) {
    try {
      file_candidates_ = loadCandidatesFile(n.poses_file);
    } catch (const HandEyeError& e) {
      ROS_ERROR_STREAM("handeye_calibrator: next pose: " << e.what());
    }
  }

  ros::NodeHandle qnh(nh_), qpnh(pnh_);
  qnh.setCallbackQueue(&queue_);
  qpnh.setCallbackQueue(&queue_);
  if (outline_ && !state_.left && !settings_.camera_info_topic.empty()) {
    subscribers_.push_back(qnh.subscribe<sensor_msgs::CameraInfo>(
        settings_.camera_info_topic, 1,
        [this](const sensor_msgs::CameraInfo::ConstPtr& m) { onCameraInfo(m, false); }));
  }
  if (outline_ && !state_.right && !settings_.camera_right_info_topic.empty()) {
    subscribers_.push_back(qnh.subscribe<sensor_msgs::CameraInfo>(
        settings_.camera_right_info_topic, 1,
        [this](const sensor_msgs::CameraInfo::ConstPtr& m) { onCameraInfo(m, true); }));
  }
  pose_pub_ = pnh_.advertise<geometry_msgs::PoseStamped>("next_pose", 1, true);
  marker_pub_ = pnh_.advertise<visualization_msgs::Marker>("next_pose_marker", 1, true);
  services_.push_back(qpnh.advertiseService("suggest_next_pose", &NextPoseAdvisor::onSuggest, this));
  services_.push_back(qpnh.advertiseService("teach_corner", &NextPoseAdvisor::onTeachCorner, this));
  timer_ = qnh.createWallTimer(ros::WallDuration(0.2), &NextPoseAdvisor::onTimer, this);
  spinner_ = std::make_unique<ros::AsyncSpinner>(1, &queue_);
  spinner_->start();
  ROS_INFO_STREAM("handeye_calibrator: " << nextPoseSummary(n, file_candidates_ ? file_candidates_->size() : 0,
                                                            outline_.has_value()));
}

NextPoseAdvisor::~NextPoseAdvisor() {
  if (spinner_) spinner_->stop();
}

void NextPoseAdvisor::update(const SampleSet& set) {
  if (!enabled()) return;
  std::lock_guard<std::mutex> lock(mutex_);
  state_.set = set;
  stale_ = true;
}

void NextPoseAdvisor::reset(const SampleSet& set) {
  if (!enabled()) return;
  std::lock_guard<std::mutex> lock(mutex_);
  state_.set = set;
  state_.avoid.clear();
  stale_ = true;
}

void NextPoseAdvisor::noSampleAt(const Eigen::Isometry3d& base_T_effector) {
  if (!enabled()) return;
  std::lock_guard<std::mutex> lock(mutex_);
  state_.avoid.push_back(base_T_effector);
  stale_ = true;
}

namespace {

// Whether the samples a result was computed from are still where it saw them (not removed, reset or reloaded).
bool resultStillApplies(const SampleSet& set, const std::vector<double>& stamps) {
  if (stamps.size() > set.samples.size()) return false;
  for (size_t i = 0; i < stamps.size(); ++i) {
    if (set.samples[i].stamp != stamps[i]) return false;
  }
  return true;
}

}  // namespace

void NextPoseAdvisor::onCameraInfo(const sensor_msgs::CameraInfo::ConstPtr& msg, bool right) {
  try {
    const CameraModel m =
        coreCameraModel(fromCameraInfo(*msg, right ? settings_.camera_right_info_topic : settings_.camera_info_topic));
    std::lock_guard<std::mutex> lock(mutex_);
    (right ? state_.right : state_.left) = m;
  } catch (const HandEyeError& e) {
    ROS_WARN_STREAM_THROTTLE(10.0, "handeye_calibrator: next pose: " << e.what());
  }
}

std::optional<Suggestion> NextPoseAdvisor::compute(const State& st, std::string* error) const {
  const NextPoseSettings& n = settings_.next_pose;
  try {
    const bool stereo = settings_.stereo();
    std::optional<DesignState> design;
    const bool calibrated = st.result && resultStillApplies(st.set, st.result_stamps);
    if (calibrated) {
      design = designStateFromResult(st.set, *st.result);
    } else {
      design = designStateFromGuess(st.set, n.prior_hand_eye, settings_.solver.refinement.sigmas,
                                    stereo && !st.set.samples.empty() && st.set.samples[0].camera_right_T_target);
    }
    // Revisits scored by the model the calibration's covariance uses: its rho estimated from the revisits when a
    // calibration places the samples' target poses and there are enough of them, else the configured one.
    const NextPoseOptions options = withRevisitModel(n.options, *design, settings_.solver.revisits, calibrated);
    const InformationModel model(*design, options);
    std::optional<Eigen::AlignedBox3d> box = n.box;
    if (!st.taught.empty() || (n.workspace == WorkspaceKind::Box && !box)) box = taughtBox(st.taught);
    std::mt19937_64 rng(static_cast<uint64_t>(n.seed) + st.set.samples.size());
    std::vector<Candidate> candidates;
    switch (n.workspace) {
      case WorkspaceKind::Rcm:
        candidates = sampleRcmCandidates(n.chain, n.limits, box, n.candidates, rng);
        break;
      case WorkspaceKind::Box:
        candidates = sampleLookAtCandidates(model, *box, outline_ ? outline_->centre : Eigen::Vector3d::Zero(),
                                            n.candidates, n.look_at_max_tilt_deg, n.look_at_max_roll_deg, rng);
        break;
      case WorkspaceKind::File:
        candidates = file_candidates_ ? *file_candidates_ : loadCandidatesFile(n.poses_file);
        break;
      case WorkspaceKind::None:
        return std::nullopt;
    }
    std::optional<ViewModel> view;
    if (outline_) {
      if (!st.left)
        throw HandEyeError("next pose: waiting for the camera model (camera_info or next_pose.camera_file)");
      if (stereo && design->left_T_right && !st.right) {
        throw HandEyeError(
            "next pose: waiting for the right camera model (camera_info or next_pose.camera_right_file)");
      }
      view = ViewModel{*st.left, st.right, *outline_};
    }
    return suggestNextPose(model, candidates, view, st.avoid);
  } catch (const HandEyeError& e) {
    *error = e.what();
    return std::nullopt;
  }
}

std::string NextPoseAdvisor::hint(const Suggestion& s, const std::optional<Eigen::Isometry3d>& current) const {
  const NextPoseSettings& n = settings_.next_pose;
  const std::string after =
      "; predicted 1-sigma " + sigmaText(s.sigma_rotation_deg_after, s.sigma_translation_mm_after) + " (now " +
      sigmaText(s.sigma_rotation_deg_now, s.sigma_translation_mm_now) + ")" +
      (s.revisit
           ? "; a revisit of a sampled pose, worth " + formatFixed(100.0 * s.revisit_weight, 0) + " % of a new one"
           : "");
  if (s.goal_reached)
    return "goal reached (1-sigma " + sigmaText(s.sigma_rotation_deg_now, s.sigma_translation_mm_now) + ")";
  if (!current) return "go to the suggested pose (~next_pose; the robot's pose is not known yet)" + after;
  std::vector<double> from;
  std::vector<std::string> names = {"yaw", "pitch", "insertion", "roll"};
  if (s.candidate.joints.size() == 4) {
    const Vector4d seed(s.candidate.joints[0], s.candidate.joints[1], s.candidate.joints[2], s.candidate.joints[3]);
    const Vector4d q = n.chain.inverse(*current, seed);
    from.assign(q.data(), q.data() + 4);
  }
  return describeMove(*current, s.candidate.base_T_effector, from, s.candidate.joints, names,
                      {false, false, true, false}) +
         after;
}

void NextPoseAdvisor::publish(const Suggestion& s) {
  const ros::Time now = ros::Time::now();
  const geometry_msgs::PoseStamped pose = toPoseStamped(s.candidate.base_T_effector, settings_.frames.robot_base, now);
  pose_pub_.publish(pose);
  // A ghost frustum of the camera at the suggested pose, 2 cm deep, in the base frame.
  std::optional<CalibrationResult> result;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    result = state_.result;
  }
  const Eigen::Isometry3d parent_T_camera =
      s.from_result && result ? result->parent_T_camera : settings_.next_pose.prior_hand_eye;
  const Eigen::Isometry3d base_T_camera = s.candidate.base_T_effector * parent_T_camera;
  visualization_msgs::Marker m;
  m.header = pose.header;
  m.ns = "next_pose";
  m.id = 0;
  m.type = visualization_msgs::Marker::LINE_LIST;
  m.action = visualization_msgs::Marker::ADD;
  m.pose.orientation.w = 1.0;
  m.scale.x = 0.0005;
  m.color.r = 0.2f;
  m.color.g = 0.8f;
  m.color.b = 1.0f;
  m.color.a = 0.8f;
  const double d = 0.02, w = 0.4 * d, h = 0.3 * d;
  const Eigen::Vector3d apex = base_T_camera.translation();
  std::vector<Eigen::Vector3d> c;
  for (const auto& corner :
       {Eigen::Vector3d(-w, -h, d), Eigen::Vector3d(w, -h, d), Eigen::Vector3d(w, h, d), Eigen::Vector3d(-w, h, d)}) {
    c.push_back(base_T_camera * corner);
  }
  auto point = [](const Eigen::Vector3d& v) {
    geometry_msgs::Point p;
    p.x = v.x();
    p.y = v.y();
    p.z = v.z();
    return p;
  };
  for (size_t k = 0; k < 4; ++k) {
    m.points.push_back(point(apex));
    m.points.push_back(point(c[k]));
    m.points.push_back(point(c[k]));
    m.points.push_back(point(c[(k + 1) % 4]));
  }
  marker_pub_.publish(m);
}

std::optional<Suggestion> NextPoseAdvisor::computeAndKeep(const State& state, std::string* error) {
  std::optional<Suggestion> s = compute(state, error);
  std::lock_guard<std::mutex> lock(mutex_);
  last_ = s;
  last_error_ = *error;
  return s;
}

void NextPoseAdvisor::onTimer(const ros::WallTimerEvent&) {
  State st;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (!stale_) return;
    stale_ = false;
    st = state_;
  }
  std::string error;
  const std::optional<Suggestion> s = computeAndKeep(st, &error);
  if (s) publish(*s);
}

void NextPoseAdvisor::fillCompute(const SampleSet& set, const CalibrationResult& result,
                                  ComputeHandEye::Response* res) {
  if (!enabled()) return;
  State st;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    state_.set = set;
    state_.result = result;
    state_.result_stamps.clear();
    for (const Sample& sample : set.samples) state_.result_stamps.push_back(sample.stamp);
    st = state_;
    stale_ = false;  // computed here
  }
  std::string error;
  const std::optional<Suggestion> s = computeAndKeep(st, &error);
  if (!s) {
    res->next_pose_hint = "no next pose: " + error;
    return;
  }
  publish(*s);
  res->more_samples_help = s->more_samples_help;
  res->next_pose_gain = s->gain;
  res->next_pose_hint = hint(*s, current_pose_ ? current_pose_() : std::nullopt);
}

void NextPoseAdvisor::fillStatus(const std::optional<Eigen::Isometry3d>& current, Status* status) const {
  if (!enabled()) return;
  std::lock_guard<std::mutex> lock(mutex_);
  if (!last_) {
    status->next_pose_hint = last_error_.empty() ? "" : "no next pose: " + last_error_;
    return;
  }
  status->next_pose_hint = hint(*last_, current);
  for (int k = 0; k < 3; ++k) {
    status->predicted_sigma_rotation_deg[k] = last_->sigma_rotation_deg_after(k);
    status->predicted_sigma_translation_mm[k] = last_->sigma_translation_mm_after(k);
  }
  status->next_pose_gain = last_->gain;
}

bool NextPoseAdvisor::onSuggest(SuggestNextPose::Request&, SuggestNextPose::Response& res) {
  if (!enabled()) {
    res.success = false;
    res.message = "no next_pose workspace is configured (next_pose.workspace: none)";
    return true;
  }
  const std::optional<Eigen::Isometry3d> current = current_pose_ ? current_pose_() : std::nullopt;
  State st;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    st = state_;
  }
  std::string error;
  const std::optional<Suggestion> s = computeAndKeep(st, &error);
  if (!s) {
    res.success = false;
    res.message = error;
    return true;
  }
  publish(*s);
  res.success = true;
  res.pose = toPoseStamped(s->candidate.base_T_effector, settings_.frames.robot_base, ros::Time::now());
  res.joint_positions = s->candidate.joints;
  if (!s->candidate.joints.empty()) {
    res.joint_names = settings_.next_pose.joint_names;
    if (res.joint_names.size() != res.joint_positions.size()) {
      res.joint_names.clear();
      for (size_t k = 0; k < res.joint_positions.size(); ++k) res.joint_names.push_back(kEcmJointNames[k % 4]);
    }
  }
  res.hint = hint(*s, current);
  for (int k = 0; k < 3; ++k) {
    res.sigma_rotation_deg[k] = s->sigma_rotation_deg_now(k);
    res.sigma_translation_mm[k] = s->sigma_translation_mm_now(k);
    res.sigma_rotation_deg_after[k] = s->sigma_rotation_deg_after(k);
    res.sigma_translation_mm_after[k] = s->sigma_translation_mm_after(k);
  }
  res.gain = s->gain;
  res.goal_reached = s->goal_reached;
  res.more_samples_help = s->more_samples_help;
  res.from_result = s->from_result;
  res.candidates = s->candidates;
  res.in_view = s->in_view;
  res.avoided = s->avoided;
  res.distinct_poses = s->distinct_poses;
  res.revisit = s->revisit;
  res.revisit_weight = s->revisit_weight;
  res.message = res.hint;  // "goal reached (1-sigma ...)" when it is
  return true;
}

bool NextPoseAdvisor::onTeachCorner(std_srvs::Trigger::Request&, std_srvs::Trigger::Response& res) {
  const std::optional<Eigen::Isometry3d> current = current_pose_ ? current_pose_() : std::nullopt;
  if (!current) {
    res.success = false;
    res.message = "no robot pose received yet: cannot teach a corner";
    return true;
  }
  std::lock_guard<std::mutex> lock(mutex_);
  state_.taught.push_back(current->translation());
  stale_ = true;
  const Eigen::Vector3d p = current->translation() * 1000.0;
  const size_t n = state_.taught.size();
  res.success = true;
  res.message = "corner " + std::to_string(n) + " taught at [" + formatFixed(p.x(), 1) + ", " + formatFixed(p.y(), 1) +
                ", " + formatFixed(p.z(), 1) + "] mm in " + settings_.frames.robot_base + "; " + std::to_string(n) +
                (n == 1 ? " corner" : " corners") + (n < 4 ? " (at least 4 are needed)" : "");
  return true;
}

}  // namespace handeye_ata
