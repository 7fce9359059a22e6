// The calibrator's next-best-pose suggestion (pipeline/next_pose.h) on ROS: it keeps the samples and the last result
// the node hands it, recomputes the suggestion on its own thread when they change, and publishes it as ~next_pose
// (geometry_msgs/PoseStamped of the effector in robot_base_frame, latched) and ~next_pose_marker (a ghost camera
// frustum, visualization_msgs/Marker); ~suggest_next_pose computes it on request, ~teach_corner adds the robot's
// current position to the taught workspace. Parameters: the `next_pose` mapping of config/handeye_calibrator.yaml.
//
// Locking: the node calls update() and the fill*() functions with its own mutex held; the advisor never calls the
// node (currentPose) with its own mutex held.
#pragma once

#include <ros/callback_queue.h>
#include <ros/ros.h>
#include <sensor_msgs/CameraInfo.h>
#include <std_srvs/Trigger.h>

#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <string>

#include "handeye_ata/ComputeHandEye.h"
#include "handeye_ata/Status.h"
#include "handeye_ata/SuggestNextPose.h"
#include "handeye_ata/io/node_settings.h"
#include "handeye_ata/pipeline/next_pose.h"

namespace handeye_ata {

class NextPoseAdvisor {
 public:
  using PoseSource = std::function<std::optional<Eigen::Isometry3d>()>;
  /// `current_pose` gives the robot's latest base_T_effector (it may lock the node). Throws HandEyeError on a bad
  /// target or camera file.
  NextPoseAdvisor(ros::NodeHandle nh, ros::NodeHandle pnh, const NodeSettings& settings, PoseSource current_pose);
  ~NextPoseAdvisor();

  bool enabled() const { return settings_.next_pose.workspace != WorkspaceKind::None; }
  /// New samples: the suggestion is recomputed on the advisor's thread (with the last result given to fillCompute
  /// while the samples it used are still there, else from the guess).
  void update(const SampleSet& set);
  /// ~reset: the samples cleared, and the poses where no sample could be taken forgotten.
  void reset(const SampleSet& set);
  /// ~take_sample found no valid pair at this robot pose: no pose near it is suggested again (next_pose.avoid_*).
  void noSampleAt(const Eigen::Isometry3d& base_T_effector);
  /// Computes the suggestion now (for /compute_handeye's answer) and fills its fields.
  void fillCompute(const SampleSet& set, const CalibrationResult& result, ComputeHandEye::Response* res);
  /// The last suggestion's line, relative to the robot's current pose.
  void fillStatus(const std::optional<Eigen::Isometry3d>& current, Status* status) const;

 private:
  struct State {
    SampleSet set;
    std::optional<CalibrationResult> result;
    std::vector<double> result_stamps;  // the stamps of the samples the result saw, by index
    std::vector<Eigen::Vector3d> taught;
    std::vector<Eigen::Isometry3d> avoid;  // poses where no sample could be taken
    std::optional<CameraModel> left, right;
  };
  // The suggestion for a state, or the reason there is none (in `error`).
  std::optional<Suggestion> compute(const State& state, std::string* error) const;
  // compute(), kept as the last suggestion (or the reason there is none) for ~status.
  std::optional<Suggestion> computeAndKeep(const State& state, std::string* error);
  void publish(const Suggestion& s);
  std::string hint(const Suggestion& s, const std::optional<Eigen::Isometry3d>& current) const;
  void onTimer(const ros::WallTimerEvent&);
  void onCameraInfo(const sensor_msgs::CameraInfo::ConstPtr& msg, bool right);
  bool onSuggest(SuggestNextPose::Request& req, SuggestNextPose::Response& res);
  bool onTeachCorner(std_srvs::Trigger::Request& req, std_srvs::Trigger::Response& res);

  ros::NodeHandle nh_, pnh_;
  NodeSettings settings_;
  PoseSource current_pose_;
  std::optional<TargetOutline> outline_;
  // workspace file: its poses, read once at start-up (read again on each suggestion while that failed).
  std::optional<std::vector<Candidate>> file_candidates_;

  mutable std::mutex mutex_;  // guards the members below
  State state_;
  bool stale_ = false;
  std::optional<Suggestion> last_;
  std::string last_error_;

  ros::Publisher pose_pub_, marker_pub_;
  ros::CallbackQueue queue_;
  std::unique_ptr<ros::AsyncSpinner> spinner_;
  ros::WallTimer timer_;
  std::vector<ros::Subscriber> subscribers_;
  std::vector<ros::ServiceServer> services_;
};

}  // namespace handeye_ata
