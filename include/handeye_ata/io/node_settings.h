// Settings of the calibration node and of handeye_from_bag, read from one YAML mapping so that both read
// them the same way (config/handeye_calibrator.yaml documents every key). The node turns its private
// ROS parameters into this mapping; handeye_from_bag reads the same files directly.
#pragma once

#include <optional>
#include <string>

#include "handeye_ata/core/pairing.h"
#include "handeye_ata/core/time_offset.h"
#include "handeye_ata/core/types.h"
#include "handeye_ata/io/next_pose_settings.h"
#include "handeye_ata/pipeline/calibration.h"

namespace handeye_ata {

/// Where a pose stream comes from: a topic (PoseStamped or TransformStamped) or the TF tree.
enum class PoseSource { Topic, Tf };
std::string toString(PoseSource source);

struct NodeSettings {
  NodeSettings() { frames.camera_right.clear(); }
  Setup setup = Setup::EyeInHand;
  Frames frames;  // camera_right empty = mono

  PoseSource robot_source = PoseSource::Tf;      // tf: robot_base -> robot_effector from TF
  std::string robot_pose_topic = "robot_pose";   // when robot_source is topic
  PoseSource target_source = PoseSource::Topic;  // tf: camera -> target from TF (aruco_ros, apriltag_ros)
  std::string target_pose_topic = "target_pose";
  std::string target_pose_right_topic;  // empty = mono
  // The stereo extrinsic from the calibration's rectification (core/rectification.h): both cameras' camera_info.
  std::string camera_info_topic;        // left camera_info (its R)
  std::string camera_right_info_topic;  // right camera_info (its R and P)
  double stereo_baseline_m = 0.0;       // last resort: right camera at [b, 0, 0] in the left; 0 = unset
  bool check_robot_pose_frame = true;   // warn when a robot pose message's frame_id is not robot_base
  bool transform_target_poses = false;  // a target pose in another frame than the camera's: false = rejected,
                                        // true = brought into the camera frame through TF at its stamp

  PairingOptions pairing;
  // The camera-robot time offset (core/time_offset.h): pairing.time_offset_s, or `auto`, the last estimate: at
  // start-up the one in the file the user names (time_offset_file) or, resuming its own session, the node's own
  // result_file (resolveTimeOffset); then every estimate the node (or handeye_from_bag, of its bag) makes.
  bool time_offset_auto = false;
  std::string time_offset_file;         // resolved; empty = none named
  bool estimate_time_offset = false;    // estimate it from the streams (node: on /compute_handeye; bag: the bag)
  double time_offset_history_s = 60.0;  // the node keeps this many seconds of both streams for it
  TimeOffsetOptions time_offset;        // max_offset_s = the time_offset_max_s key

  std::string samples_file;  // resolved (sessionPath)
  std::string result_file;   // resolved
  bool resume = false;
  bool publish_tf = true;
  double status_rate_hz = 2.0;
  double take_timeout_s = 2.0;
  // The compute service: absolute, relative (to the node's namespace) or ~private (easy_handeye's layout).
  std::string compute_service = "/compute_handeye";

  CalibrationOptions solver;   // solver_config file, then the `solver` mapping on top
  NextPoseSettings next_pose;  // the next-best-pose suggestion (io/next_pose_settings.h)

  bool stereo() const { return !target_pose_right_topic.empty() && !frames.camera_right.empty(); }
  /// The setup and frames a session's samples file carries.
  SampleSet sessionHeader() const;
};

/// Applies the keys of `yaml_text` (a mapping) on top of `base`. Unknown keys and invalid values throw
/// HandEyeError "SOURCE: KEY: reason". File paths are resolved with sessionPath().
NodeSettings parseNodeSettings(const std::string& yaml_text, const std::string& source,
                               const NodeSettings& base = NodeSettings());

/// time_offset_s: auto at start-up: sets settings->pairing.time_offset_s to the estimate in time_offset_file when the
/// user named one; else, when `own_session` (the node resuming its own session, resume: true), to the estimate in its
/// result_file; else to 0: a result file another session left behind is never read. 0 too when the file has no
/// estimate or cannot be read. Returns a line saying where the offset came from; "" when the offset is not auto.
std::string resolveTimeOffset(NodeSettings* settings, bool own_session);

/// Parses "key=value" (the value as YAML) into a one-key mapping for parseNodeSettings.
std::string keyValueToYaml(const std::string& assignment);

}  // namespace handeye_ata
