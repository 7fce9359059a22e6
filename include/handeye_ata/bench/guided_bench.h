// Guided collection against random poses and easy_handeye's pattern on a simulated RCM arm (the ECM of the
// simulator's ecm profile): how many poses each needs to reach a predicted and an observed 1-sigma.
//
// Every strategy starts at the same pose and sees the same noise (the k-th pose of every strategy draws its kinematic
// and camera noise from one seeded stream): the reported joints are the true ones plus a per-pose joint error, the
// camera poses are the true ones with Eq. 26 noise right-multiplied (left and right independently). A pose whose
// target is out of view of either camera (the truth decides) yields no sample but counts as a pose.
//   guided:      the next-best pose (pipeline/next_pose.h) among `candidates` RCM candidates, from the guess and its
//                prior until a calibration exists, then from the last calibration;
//   random:      joints uniform within the limits, redrawn until the target is in view (a person moving the arm);
//   easy_handeye: its 17 poses around the start (rotations of +-a and +-a/2 about the tip's x, y, z, then
//                translations +-t/2 along x, +-t along y, +t/3 along z) adapted to the RCM: a rotation about the tip's
//                x or y becomes a pivot (yaw, pitch), one about z the roll, a sideways translation the pivot that moves
//                the tip as far, along z the insertion; each pose clipped to the joint limits, then moved back towards
//                the start (by 0.7 at a time) until the target is in view, as a person adapting it would.
// A guided pose that yields no sample is avoided by the later suggestions, as the node does after a failed
// ~take_sample.
// With a workspace (workspace_poses > 0) the arm may go only to a fixed set of that many RCM poses with the target in
// view, drawn once per seed (a file of reachable poses, next_pose workspace file): guided scores all of them, random
// picks one of them uniformly (with replacement) at each pose. With `systematic` every visit of a workspace pose
// repeats the joint and camera errors of its first visit (as a real arm repeats its kinematic error at a pose and the
// camera its view-dependent bias); otherwise each visit draws its own.
// After each pose from the third sample on, the package's calibrate() (ata + pose refinement) gives the predicted
// 1-sigma (its covariance) and the error against the truth.
#pragma once

#include <Eigen/Geometry>
#include <string>

#include "handeye_ata/core/noise.h"
#include "handeye_ata/core/rcm_chain.h"
#include "handeye_ata/core/types.h"
#include "handeye_ata/core/visibility.h"
#include "handeye_ata/pipeline/next_pose.h"

namespace handeye_ata {

struct GuidedScene {
  RcmChain chain;
  JointLimits limits;
  Vector4d start = Vector4d::Zero();
  Vector4d joint_error = Vector4d::Zero();  // 1-sigma per pose: rad, rad, m, rad
  // 1-sigma per pose and axis of an error of the reported effector pose in its own frame, on top of the joints'
  // (an arm whose error is not in its joints alone): rad, m.
  double pose_error_rotation_rad = 0.0;
  double pose_error_translation_m = 0.0;
  Eigen::Isometry3d parent_T_camera = Eigen::Isometry3d::Identity();  // the truth
  Eigen::Isometry3d base_T_target = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d left_T_right = Eigen::Isometry3d::Identity();
  CameraModel left;
  std::optional<CameraModel> right;  // unset: a mono camera
  TargetOutline target;
  double camera_noise_rotation_deg = 0.05;
  double camera_noise_translation_m = 0.0001;
  Eigen::Isometry3d prior_guess = Eigen::Isometry3d::Identity();  // the guessed hand-eye transform
};

struct GuidedBenchOptions {
  int seeds = 50;
  int first_seed = 1;  // seeds first_seed .. first_seed + seeds - 1
  int max_poses = 24;
  int candidates = 1000;
  double easy_handeye_angle_deg = 25.0;  // easy_handeye's defaults
  double easy_handeye_translation_m = 0.1;
  int workspace_poses = 0;  // > 0: the fixed workspace (see the header)
  bool systematic = false;  // each visit of a workspace pose repeats its first visit's errors
  NextPoseOptions next;
  CalibrationOptions calibration;
};

/// Runs the benchmark, writes guided_trials.csv (one row per strategy, seed and pose count) and guided_summary.md into
/// `out_dir`, and prints the summary.
void runGuidedBench(const GuidedScene& scene, const GuidedBenchOptions& options, const std::string& out_dir);

}  // namespace handeye_ata
