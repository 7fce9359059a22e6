// One calibration of a subset of the samples: motions, the method, the refinement (`pose`, or `pose` and then
// `reprojection` started from it). calibrate() runs it on the samples the consensus step kept, and the
// Eq. 30 cross-validation on every fold.
#pragma once

#include <Eigen/Geometry>
#include <optional>
#include <vector>

#include "handeye_ata/core/motions.h"
#include "handeye_ata/core/types.h"
#include "handeye_ata/pipeline/calibration.h"
#include "handeye_ata/solvers/refine.h"
#include "handeye_ata/solvers/solver.h"

namespace handeye_ata {

/// The stereo extrinsic a calibration runs with.
struct StereoModel {
  Eigen::Isometry3d left_T_right = Eigen::Isometry3d::Identity();
  bool from_file = false;  // else estimated from the samples, and re-estimated from any subset
};

struct Fit {
  MotionSet motions;
  SolverOutput solved;
  Refinement refine = Refinement::None;                           // the one that ran
  std::optional<RefineOutput> pose_stage;                         // reprojection: the pose refinement it started from
  std::optional<RefineOutput> refined;                            // the last refinement
  Eigen::Isometry3d closed_form = Eigen::Isometry3d::Identity();  // parent_T_camera of the method alone
  Eigen::Isometry3d parent_T_camera = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d anchor_T_target = Eigen::Isometry3d::Identity();
  std::optional<Eigen::Isometry3d> left_T_right;  // stereo: the one used, or the refinement's estimate
  // reprojection with FitSettings::camera_model: the camera models estimated with it (the right one only for a right
  // camera with corners); unset otherwise.
  bool camera_model = false;
  std::optional<CameraModel> camera, camera_right;
  /// What the Eq. 30 cross-validation predicts with.
  TrainedModel trained() const { return TrainedModel{parent_T_camera, anchor_T_target, camera}; }
};

/// What a fit may do differently from the options.
struct FitSettings {
  Refinement refine = Refinement::Pose;     // resolved: never Auto
  std::optional<NoiseSigmas> fixed_sigmas;  // use these as they are (the folds reuse the whole set's estimate)
  bool covariance = true;
  // reprojection: the camera models' focal lengths, principal points and k1, k2 estimated too
  // (RefineOptions::camera_model, with the prior widths of the options).
  bool camera_model = false;
};

/// The settings that fit `fit` again on other samples: its refinement, and the camera model blocks when it had them.
FitSettings settingsOf(const Fit& fit);

/// `requested`, with Auto resolved: reprojection when the set has a camera model and target points and every
/// sample in `use` has its corners, else pose.
Refinement resolveRefinement(const SampleSet& set, const std::vector<int>& use, Refinement requested);

/// Motions, method and refinement of the samples in `use`; `diagnostics` (optional) receives the motions'.
/// Throws HandEyeError on degenerate motions.
Fit fitSamples(const SampleSet& set, const std::vector<int>& use, const std::optional<StereoModel>& stereo,
               const CalibrationOptions& options, const FitSettings& settings, MotionDiagnostics* diagnostics);

/// The last refinement of `fit` again with `sigmas` as they are, started from its result (robot poses,
/// extrinsic included): what another choice of sigmas would have given on the same samples.
Fit refitWithSigmas(const SampleSet& set, const std::vector<int>& use, const std::optional<StereoModel>& stereo,
                    const CalibrationOptions& options, const Fit& fit, const NoiseSigmas& sigmas, bool covariance);

}  // namespace handeye_ata
