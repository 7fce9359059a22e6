// Non-linear refinement of a hand-eye estimate with Ceres, available after any method.
//
//   motion:  Eq. 18 over the motions, sum || (A X)^-1 X B - I4 ||^2, with the translation column divided by
//            the data's length scale (common.h) so that the cost does not depend on the unit.
//   pose:    the errors-in-variables maximum likelihood over absolute poses (../shared/notes/accuracy.md):
//            unknowns are parent_T_camera, anchor_T_target and the true robot pose of every sample;
//            residuals are (measured robot pose vs its unknown true pose) / robot sigmas and
//            (measured camera pose vs predicted) / camera sigmas, each as the rotation vector and the
//            translation of T_true^-1 T_measured, which is the noise model of Eq. 26.
//            Prediction: camera_T_target = parent_T_camera^-1 anchor_T_parent(true)^-1 anchor_T_target.
//
// Frames: parent_T_camera = X^-1 (solver.h); anchor_T_target and anchor_T_parent as in types.h.
#pragma once

#include <Eigen/Geometry>
#include <optional>
#include <string>
#include <vector>

#include "handeye_ata/core/motions.h"
#include "handeye_ata/core/se3.h"
#include "handeye_ata/core/types.h"

namespace handeye_ata {

/// Standard deviations of the pose noise (Eq. 26 model); they weight the `pose` refinement. Defaults
/// are a typical research set-up: robot kinematics worse than a sub-pixel camera pose.
struct NoiseSigmas {
  double robot_rotation_deg = 0.2;
  double robot_translation_m = 0.0005;
  double camera_rotation_deg = 0.1;
  double camera_translation_m = 0.0005;
};

struct RefineOptions {
  NoiseSigmas sigmas;
  int max_iterations = 100;
  bool compute_covariance = true;
};

struct RefineOutput {
  Eigen::Isometry3d parent_T_camera = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d anchor_T_target = Eigen::Isometry3d::Identity();  // `pose` only
  std::vector<Eigen::Isometry3d> base_T_effector;                    // `pose` only: estimated true poses
  double initial_cost = 0.0;
  double final_cost = 0.0;
  int iterations = 0;
  bool converged = false;
  std::string report;  // Ceres' one-line summary
  // Covariance of parent_T_camera (ceres::Covariance) as [rotation vector (rad); translation (m)], both on
  // the parent frame's axes (a perturbation exp(d) * parent_T_camera), scaled by the reduced chi-square
  // 2 cost / (residuals - parameters) so that it follows the observed residuals even when the sigmas are
  // off. Unset when not requested or when the problem is rank deficient there.
  std::optional<Matrix6d> covariance;
  double reduced_chi2 = 0.0;
};

/// Eq. 18 over `motions`, started at parent_T_camera.
RefineOutput refineMotion(const std::vector<Motion>& motions, const Eigen::Isometry3d& parent_T_camera,
                          const RefineOptions& options);

/// The absolute poses the `pose` refinement works on (only the samples to use).
struct PoseData {
  Setup setup = Setup::EyeInHand;
  std::vector<Eigen::Isometry3d> base_T_effector;
  std::vector<Eigen::Isometry3d> camera_T_target;
};

/// Errors-in-variables maximum likelihood, started at parent_T_camera and anchor_T_target (the mean of
/// anchor_T_parent * parent_T_camera * camera_T_target when not given) with the measured robot poses.
RefineOutput refinePose(const PoseData& data, const Eigen::Isometry3d& parent_T_camera,
                        const std::optional<Eigen::Isometry3d>& anchor_T_target, const RefineOptions& options);

/// anchor_T_target estimated from every sample for a given hand-eye transform (the mean pose).
Eigen::Isometry3d estimateAnchorTTarget(const PoseData& data, const Eigen::Isometry3d& parent_T_camera);

}  // namespace handeye_ata
