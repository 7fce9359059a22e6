// Loaders for the real hand-eye data sets in the --datasets directory (docs/benchmarks.md says where each comes
// from): each becomes a SampleSet (metres, the frame conventions of core/types.h) with the reference result it is
// compared against. Benchmark code only: the data sets are never copied into the repository.
#pragma once

#include <Eigen/Geometry>
#include <optional>
#include <string>
#include <vector>

#include "handeye_ata/core/pose_stream.h"
#include "handeye_ata/core/types.h"

namespace handeye_ata {
namespace bench {

struct Dataset {
  std::string name;  // tabb_ds1, moveit_samples, camodocal_example, eth_robot_arm
  std::string description;
  SampleSet samples;
  // Reference result, when the data set has one: the hand-eye transform (MoveIt: camera in base) and/or
  // the fixed target pose (Tabb: board in base; camodocal: marker on the effector).
  std::optional<Eigen::Isometry3d> reference_parent_T_camera;
  std::optional<Eigen::Isometry3d> reference_anchor_T_target;
  std::string reference_note;
};

/// Tabb & Ahmad Yousef DS1 (eye_in_hand, 88 poses, mm in the files). With the reference X, Z of
/// transformations.txt as reference_anchor_T_target = X^-1 and reference_parent_T_camera = Z^-1.
Dataset loadTabbDs1(const std::string& dir);

/// Tabb's consistency metrics for A_i X = Z B_i (A = camera_T_board, B = gripper_T_base, X = board_T_base,
/// Z = camera_T_gripper): mean rotation angle of (R_Z R_B)^T (R_A R_X) in degrees and mean squared
/// translation residual |t(A X) - t(Z B)|^2 in mm^2, over every sample.
struct TabbConsistency {
  double rotation_deg = 0.0;
  double translation_mm2 = 0.0;
};
TabbConsistency tabbConsistency(const SampleSet& set, const Eigen::Isometry3d& parent_T_camera,
                                const Eigen::Isometry3d& anchor_T_target);

/// MoveIt Calibration's pose_samples.json (eye_on_base, 50 poses) with its reference camera pose.
Dataset loadMoveitSamples(const std::string& dir);

/// jhu-lcsr handeye_calib_camodocal example (eye_on_base, 42 poses, AR marker on the effector) with the
/// reference ee_link -> marker transform.
Dataset loadCamodocal(const std::string& dir);

/// ETH ASL robot_arm_w_color_camera_real (eye_in_hand, unsynchronised): hand poses interpolated at the
/// camera stamps minus `time_offset_s` (core/pairing.h pairStreams: camera stamp minus hand stamp of the same
/// instant), camera poses outside the hand stream or between hand poses more than `max_gap_s` apart dropped,
/// then every `stride`-th kept.
Dataset loadEthRobotArm(const std::string& dir, int stride, double time_offset_s = 0.0, double max_gap_s = 0.05);

/// The two streams of that data set: the hand in the robot base (base_T_effector) and the camera's target pose
/// (camera_T_target: the file holds the camera in the target frame).
struct EthStreams {
  PoseStream hand, camera;
};
EthStreams loadEthStreams(const std::string& dir);

}  // namespace bench
}  // namespace handeye_ata
