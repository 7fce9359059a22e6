// The calibrator's `next_pose` parameters (config/handeye_calibrator.yaml documents every key): where the arm may go
// (the workspace), how candidates are scored (pipeline/next_pose.h) and what the target must stay in view of.
#pragma once

#include <yaml-cpp/yaml.h>

#include <Eigen/Geometry>
#include <optional>
#include <string>
#include <vector>

#include "handeye_ata/core/rcm_chain.h"
#include "handeye_ata/pipeline/next_pose.h"

namespace handeye_ata {

/// none: no suggestion; rcm: an RCM chain within joint limits (and the box, if any); box: eye_in_hand look-at poses
/// in the box; file: the poses of poses_file.
enum class WorkspaceKind { None, Rcm, Box, File };
std::string toString(WorkspaceKind kind);

struct NextPoseSettings {
  WorkspaceKind workspace = WorkspaceKind::None;
  NextPoseOptions options;
  int candidates = 1000;
  int seed = 1;
  Eigen::Isometry3d prior_hand_eye = Eigen::Isometry3d::Identity();  // parent_T_camera before a calibration
  RcmChain chain;
  JointLimits limits;                          // rad, rad, m, rad
  std::vector<std::string> joint_names;        // as measured_js names them
  std::optional<Eigen::AlignedBox3d> box;      // effector positions in the base frame (m)
  std::vector<Eigen::Vector3d> taught_points;  // corners taught in the parameters (the box is made from them)
  std::string poses_file;                      // workspace file
  double look_at_max_tilt_deg = 10.0;
  double look_at_max_roll_deg = 180.0;
  std::string target_file;  // the target whose view is checked ("" = no view check)
  std::string camera_file;  // camera models: files, or (empty) the camera_info topics
  std::string camera_right_file;
};

/// Applies the keys of the `next_pose` mapping on top of `base`; throws HandEyeError "FIELD: reason" naming the key
/// (unknown keys are errors). Paths are resolved relative to the package when relative.
NextPoseSettings parseNextPoseSettings(const YAML::Node& node, const std::string& field,
                                       const NextPoseSettings& base = NextPoseSettings());

/// The line the calibrator logs when next_pose is on: the workspace, the candidates a suggestion scores (for a file,
/// `file_poses`, the poses read from it, not the `candidates` key, which only the rcm and box workspaces draw), the
/// criterion and the goal; `view_checked` false adds that the target's view is not checked.
std::string nextPoseSummary(const NextPoseSettings& settings, size_t file_poses, bool view_checked);

}  // namespace handeye_ata
