#include "handeye_ata/pipeline/fit.h"

#include <cmath>

#include "handeye_ata/core/error.h"
#include "handeye_ata/core/se3.h"
#include "handeye_ata/core/text.h"
#include "handeye_ata/pipeline/stereo.h"

namespace handeye_ata {

namespace {

const Sample& sampleAt(const SampleSet& set, int i) { return set.samples[static_cast<size_t>(i)]; }

// Ceres reports an unusable start (a cost that is not finite) as -1 iterations.
const RefineOutput& checkRan(const RefineOutput& out, Refinement refine) {
  if (out.iterations < 0 || !std::isfinite(out.final_cost)) {
    throw HandEyeError("the " + toString(refine) + " refinement could not run (" + out.report +
                       "): check the sigmas and the samples' magnitudes");
  }
  return out;
}

std::optional<Eigen::Isometry3d> extrinsicOf(const SampleSet& set, const std::vector<int>& use,
                                             const std::optional<StereoModel>& stereo) {
  if (!stereo) return std::nullopt;
  return stereo->from_file ? stereo->left_T_right : estimateStereoExtrinsic(perSampleExtrinsics(set, use)).left_T_right;
}

PoseData poseDataOf(const SampleSet& set, const std::vector<int>& use, const std::optional<StereoModel>& stereo,
                    const std::optional<Eigen::Isometry3d>& left_T_right) {
  PoseData data;
  data.setup = set.setup;
  bool covariances = false;
  for (int i : use) covariances |= sampleAt(set, i).camera_covariance || sampleAt(set, i).camera_right_covariance;
  for (int i : use) {
    const Sample& s = sampleAt(set, i);
    data.base_T_effector.push_back(s.base_T_effector);
    data.camera_T_target.push_back(s.camera_T_target);
    if (stereo) data.camera_right_T_target.push_back(*s.camera_right_T_target);
    if (covariances) {
      data.camera_covariance.push_back(s.camera_covariance);
      data.camera_right_covariance.push_back(s.camera_right_covariance);
    }
  }
  if (stereo) {
    data.left_T_right = left_T_right;
    data.left_T_right_prior = stereo->from_file;
  }
  return data;
}

ReprojectionData reprojectionDataOf(const SampleSet& set, const std::vector<int>& use, const PoseData& pose) {
  ReprojectionData data;
  data.setup = set.setup;
  data.base_T_effector = pose.base_T_effector;
  data.camera = *set.camera_info;
  for (int i : use) {
    data.corners.push_back(sampleAt(set, i).corners);
    data.points.push_back(cornerTargetPoints(set, sampleAt(set, i)));
  }
  if (pose.left_T_right) {
    data.left_T_right = pose.left_T_right;
    data.left_T_right_prior = pose.left_T_right_prior;
    data.camera_right = set.camera_info_right;
    data.camera_right_T_target = pose.camera_right_T_target;
    data.camera_right_covariance = pose.camera_right_covariance;
    for (int i : use) {
      // Right corners only with the right camera's model; else that camera keeps its pose term.
      const bool right = set.camera_info_right && !sampleAt(set, i).corners_right.empty();
      data.corners_right.push_back(right ? sampleAt(set, i).corners_right : std::vector<Eigen::Vector2d>());
      data.points_right.push_back(right ? cornerTargetPoints(set, sampleAt(set, i), true)
                                        : std::vector<Eigen::Vector3d>());
    }
  }
  return data;
}

RefineOptions refineOptions(const CalibrationOptions& options, const std::optional<NoiseSigmas>& fixed, bool covariance,
                            bool camera_model) {
  RefineOptions ro = options.refinement;
  ro.compute_covariance = ro.compute_covariance && covariance;
  ro.camera_model.estimate = camera_model;
  if (fixed) {
    ro.sigmas = *fixed;
    ro.noise.mode = SigmaMode::Fixed;
  }
  return ro;
}

// The reprojection refinement started from a pose refinement's result, its sigmas the start of its own.
RefineOutput reprojectFrom(const ReprojectionData& base, const RefineOutput& start, const RefineOptions& options) {
  ReprojectionData data = base;
  data.start_base_T_effector = start.base_T_effector;
  data.start_left_T_right = start.left_T_right;
  RefineOptions ro = options;
  if (ro.noise.mode != SigmaMode::Fixed) {
    NoiseSigmas s = start.sigmas;
    s.pixel_px = options.sigmas.pixel_px;
    ro.start_sigmas = s;
  }
  return refineReprojection(data, start.parent_T_camera, start.anchor_T_target, ro);
}

void takeRefined(const RefineOutput& r, Fit* fit) {
  fit->parent_T_camera = r.parent_T_camera;
  fit->anchor_T_target = r.anchor_T_target;
  if (r.left_T_right) fit->left_T_right = r.left_T_right;
  fit->camera.reset();
  fit->camera_right.reset();
  if (r.camera) fit->camera = r.camera->model;
  if (r.camera_right) fit->camera_right = r.camera_right->model;
}

}  // namespace

FitSettings settingsOf(const Fit& fit) {
  FitSettings settings;
  settings.refine = fit.refine;
  settings.camera_model = fit.camera_model;
  return settings;
}

Refinement resolveRefinement(const SampleSet& set, const std::vector<int>& use, Refinement requested) {
  if (requested != Refinement::Auto) return requested;
  if (!set.camera_info || set.target_points.empty()) return Refinement::Pose;
  for (int i : use) {
    if (cornerTargetPoints(set, sampleAt(set, i)).empty()) return Refinement::Pose;
  }
  return Refinement::Reprojection;
}

Fit fitSamples(const SampleSet& set, const std::vector<int>& use, const std::optional<StereoModel>& stereo,
               const CalibrationOptions& options, const FitSettings& settings, MotionDiagnostics* diagnostics) {
  std::vector<Eigen::Isometry3d> anchor_T_parent, camera_T_target, camera_right_T_target;
  for (int i : use) {
    const Sample& s = sampleAt(set, i);
    anchor_T_parent.push_back(anchorTParent(set.setup, s.base_T_effector));
    camera_T_target.push_back(s.camera_T_target);
    if (stereo) camera_right_T_target.push_back(*s.camera_right_T_target);
  }
  const std::optional<Eigen::Isometry3d> left_T_right = extrinsicOf(set, use, stereo);

  Fit fit;
  fit.motions = stereo ? buildStereoMotions(anchor_T_parent, camera_T_target, camera_right_T_target, *left_T_right,
                                            options.motions)
                       : buildMotions(anchor_T_parent, camera_T_target, options.motions);
  const auto& motions = fit.motions.motions;
  if (motions.size() < 2) {
    throw HandEyeError("only " + std::to_string(motions.size()) + " of " +
                       std::to_string(fit.motions.stats.candidates) + " motions are usable (" +
                       std::to_string(fit.motions.stats.left_out_small_rotation) + " rotate less than " +
                       formatFixed(options.motions.min_rotation_deg, 1) + " deg, " +
                       std::to_string(fit.motions.stats.left_out_near_180) + " near 180 deg): need at least 2");
  }
  const MotionDiagnostics d = diagnoseMotions(motions);
  if (d.axis_spread_deg < options.min_axis_spread_deg) {
    throw HandEyeError("all motion rotation axes are parallel (spread " + formatFixed(d.axis_spread_deg, 2) +
                       " deg < " + formatFixed(options.min_axis_spread_deg, 2) +
                       " deg): the rotation about that axis and the translation along it cannot be "
                       "determined; rotate the robot about at least two different axes");
  }
  if (diagnostics) *diagnostics = d;

  SolverOptions solver_options = options.solver;
  if (options.method == "ata" && options.ata_init != "identity") {
    if (options.ata_init == "ata") throw HandEyeError("ata_init must be identity or another method than ata");
    solver_options.initial_camera_T_parent = findSolver(options.ata_init)(motions, solver_options).camera_T_parent;
  }
  fit.solved = findSolver(options.method)(motions, solver_options);
  if (!isFinite(fit.solved.camera_T_parent)) {
    throw HandEyeError(options.method + " produced a non-finite transform (degenerate motions?)");
  }
  fit.closed_form = fit.parent_T_camera = fit.solved.camera_T_parent.inverse();
  fit.left_T_right = left_T_right;

  const PoseData data = poseDataOf(set, use, stereo, left_T_right);
  fit.refine = settings.refine;
  fit.camera_model = settings.camera_model && settings.refine == Refinement::Reprojection;
  const RefineOptions ro = refineOptions(options, settings.fixed_sigmas, settings.covariance, fit.camera_model);
  switch (settings.refine) {
    case Refinement::None:
    case Refinement::Auto:
      fit.refine = Refinement::None;
      fit.anchor_T_target = estimateAnchorTTarget(data, fit.parent_T_camera);
      return fit;
    case Refinement::Motion:
      fit.refined = refineMotion(motions, fit.parent_T_camera, ro);
      checkRan(*fit.refined, Refinement::Motion);
      fit.parent_T_camera = fit.refined->parent_T_camera;
      fit.anchor_T_target = estimateAnchorTTarget(data, fit.parent_T_camera);
      return fit;
    case Refinement::Pose:
      fit.refined = refinePose(data, fit.parent_T_camera, std::nullopt, ro);
      checkRan(*fit.refined, Refinement::Pose);
      takeRefined(*fit.refined, &fit);
      return fit;
    case Refinement::Reprojection: {
      if (!set.camera_info || set.target_points.empty()) {
        throw HandEyeError("refine reprojection needs the samples file's camera_info, target_points and corners");
      }
      for (int i : use) {
        if (cornerTargetPoints(set, sampleAt(set, i)).empty()) {
          const std::string problem = cornersProblem(set, sampleAt(set, i));
          throw HandEyeError("refine reprojection: sample " + std::to_string(i) + ": " +
                             (problem.empty() ? "no corners (every sample needs them)" : problem));
        }
      }
      RefineOptions pose_options = ro;
      pose_options.compute_covariance = false;
      fit.pose_stage = refinePose(data, fit.parent_T_camera, std::nullopt, pose_options);
      checkRan(*fit.pose_stage, Refinement::Pose);
      fit.refined = reprojectFrom(reprojectionDataOf(set, use, data), *fit.pose_stage, ro);
      checkRan(*fit.refined, Refinement::Reprojection);
      takeRefined(*fit.refined, &fit);
      return fit;
    }
  }
  return fit;
}

Fit refitWithSigmas(const SampleSet& set, const std::vector<int>& use, const std::optional<StereoModel>& stereo,
                    const CalibrationOptions& options, const Fit& fit, const NoiseSigmas& sigmas, bool covariance) {
  Fit out = fit;
  PoseData data = poseDataOf(set, use, stereo, extrinsicOf(set, use, stereo));
  const RefineOptions ro = refineOptions(options, sigmas, covariance, fit.camera_model);
  const RefineOutput& last = *fit.refined;
  if (fit.refine == Refinement::Reprojection) {
    out.refined = reprojectFrom(reprojectionDataOf(set, use, data), last, ro);
  } else {
    data.start_base_T_effector = last.base_T_effector;
    data.start_left_T_right = last.left_T_right;
    out.refined = refinePose(data, last.parent_T_camera, last.anchor_T_target, ro);
  }
  checkRan(*out.refined, fit.refine);
  takeRefined(*out.refined, &out);
  return out;
}

}  // namespace handeye_ata
