#include "handeye_ata/pipeline/calibration.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <sstream>

#include "handeye_ata/core/error.h"
#include "handeye_ata/core/projection.h"
#include "handeye_ata/core/se3.h"
#include "handeye_ata/core/text.h"

namespace handeye_ata {

namespace {

void checkPose(const Eigen::Isometry3d& T, const std::string& what, double tolerance) {
  if (!isFinite(T)) throw HandEyeError(what + " has a NaN or infinite value");
  if (T.translation().stableNorm() > kMaxTranslationM) {
    std::ostringstream s;
    s << what << " translation of " << T.translation().stableNorm() << " m is beyond the " << kMaxTranslationM
      << " m a pose may have";
    throw HandEyeError(s.str());
  }
  const Eigen::Matrix3d R = T.linear();
  if (!isRotation(R, tolerance)) {
    const double orth = (R.transpose() * R - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
    throw HandEyeError(what + " rotation is not orthonormal (max |R^T R - I| = " + std::to_string(orth) +
                       ", det = " + std::to_string(R.determinant()) + ")");
  }
}
Uncertainty makeUncertainty(const Matrix6d& covariance, double reduced_chi2) {
  Uncertainty u;
  u.covariance = covariance;
  u.reduced_chi2 = reduced_chi2;
  for (int k = 0; k < 3; ++k) {
    u.sigma_rotation_deg(k) = std::sqrt(std::max(0.0, covariance(k, k))) * kRadToDeg;
    u.sigma_translation_mm(k) = std::sqrt(std::max(0.0, covariance(3 + k, 3 + k))) * 1000.0;
  }
  return u;
}

}  // namespace

std::string toString(Refinement refinement) {
  switch (refinement) {
    case Refinement::None: return "none";
    case Refinement::Motion: return "motion";
    case Refinement::Pose: return "pose";
  }
  return "none";
}

Refinement parseRefinement(const std::string& text) {
  if (text == "none") return Refinement::None;
  if (text == "motion") return Refinement::Motion;
  if (text == "pose") return Refinement::Pose;
  throw HandEyeError("unknown refinement '" + text + "' (expected none, motion or pose)");
}

std::string toString(StereoMode mode) {
  switch (mode) {
    case StereoMode::Auto: return "auto";
    case StereoMode::On: return "on";
    case StereoMode::Off: return "off";
  }
  return "auto";
}

StereoMode parseStereoMode(const std::string& text) {
  if (text == "auto") return StereoMode::Auto;
  if (text == "on") return StereoMode::On;
  if (text == "off") return StereoMode::Off;
  throw HandEyeError("unknown stereo mode '" + text + "' (expected auto, on or off)");
}

void validateSamples(const SampleSet& set, double rotation_tolerance) {
  const size_t n = set.samples.size();
  if (n < 3) {
    throw HandEyeError("need at least 3 samples (2 motions), got " + std::to_string(n));
  }
  for (size_t i = 0; i < n; ++i) {
    const Sample& s = set.samples[i];
    const std::string id = "sample " + std::to_string(i);
    checkPose(s.base_T_effector, id + ": robot pose", rotation_tolerance);
    checkPose(s.camera_T_target, id + ": camera pose", rotation_tolerance);
    if (s.camera_right_T_target) checkPose(*s.camera_right_T_target, id + ": right camera pose", rotation_tolerance);
    for (const auto* corners : {&s.corners, &s.corners_right}) {
      for (size_t k = 0; k < corners->size(); ++k) {
        if (!(*corners)[k].allFinite()) {
          throw HandEyeError(id + ": " + (corners == &s.corners ? "corners" : "corners_right") + "[" +
                             std::to_string(k) + "] is not finite (a target point behind the camera?)");
        }
      }
      if (!corners->empty() && corners->size() != set.target_points.size()) {
        throw HandEyeError(id + ": " + std::to_string(corners->size()) + (corners == &s.corners ? "" : " right") +
                           " corners for " + std::to_string(set.target_points.size()) + " target points");
      }
    }
    if (!s.corners_right.empty() && !s.camera_right_T_target) {
      throw HandEyeError(id + ": right-camera corners without a right-camera pose");
    }
    if (s.camera_covariance && !isCovariance(*s.camera_covariance)) {
      throw HandEyeError(id + ": camera_covariance is not a symmetric positive definite 6x6 matrix");
    }
    if (s.camera_right_covariance && !isCovariance(*s.camera_right_covariance)) {
      throw HandEyeError(id + ": camera_right_covariance is not a symmetric positive definite 6x6 matrix");
    }
  }
  for (size_t k = 0; k < set.target_points.size(); ++k) {
    if (!set.target_points[k].allFinite() || set.target_points[k].norm() > kMaxTranslationM) {
      throw HandEyeError("target point " + std::to_string(k) + " is not finite or beyond " +
                         formatFixed(kMaxTranslationM, 0) + " m");
    }
  }
  if (set.left_T_right) checkPose(*set.left_T_right, "stereo extrinsic", rotation_tolerance);
  if (set.camera_info) checkCameraModel(*set.camera_info, "camera_info");
  if (set.camera_info_right) checkCameraModel(*set.camera_info_right, "camera_info_right");
}

std::string motionVerdict(const MotionDiagnostics& d, const NoiseSigmas& s, const std::optional<Uncertainty>& u) {
  std::vector<std::string> poor, fair;
  if (d.axis_spread_deg < 10.0) {
    poor.push_back("rotation axes span only one direction (spread " + formatFixed(d.axis_spread_deg, 1) +
                   " deg): rotate about at least two different axes");
  } else if (d.axis_spread_deg < 25.0) {
    fair.push_back("rotation axes spread only " + formatFixed(d.axis_spread_deg, 1) +
                   " deg: rotate about more different axes");
  }
  // A motion's rotation axis is known to about (rotation noise of a motion) / (its angle).
  const double theta = d.median_rotation_deg;
  const double motion_noise_deg = std::sqrt(2.0) * std::hypot(s.robot_rotation_deg, s.camera_rotation_deg);
  const double axis_error_deg = theta > 0.0 ? motion_noise_deg / (theta / kRadToDeg) : 180.0;
  const std::string range = "rotation range " + formatFixed(theta, 1) + " deg (median motion)";
  if (axis_error_deg > 5.0) {
    poor.push_back(range + " is small for " + formatFixed(motion_noise_deg, 2) +
                   " deg rotation noise: each axis is uncertain by about " +
                   formatFixed(std::min(axis_error_deg, 90.0), 0) + " deg; rotate more between samples");
  } else if (axis_error_deg > 2.0) {
    fair.push_back(range + " against " + formatFixed(motion_noise_deg, 2) +
                   " deg rotation noise leaves each axis uncertain by about " + formatFixed(axis_error_deg, 1) +
                   " deg");
  }
  // The translation comes from (R_A - I) t_X = ..., whose smallest non-zero singular value is 2 sin(theta/2).
  const double gain = theta > 0.0 ? 1.0 / (2.0 * std::sin(0.5 * theta / kRadToDeg)) : 1e9;
  const double noise_mm = std::hypot(s.robot_translation_m, s.camera_translation_m) * 1000.0;
  if (gain > 10.0) {
    poor.push_back(range + " is small for " + formatFixed(noise_mm, 2) +
                   " mm translation noise: it is amplified about " + formatFixed(std::min(gain, 1e4), 0) +
                   "x in the hand-eye translation");
  } else if (gain > 4.0) {
    fair.push_back(range + " amplifies the " + formatFixed(noise_mm, 2) + " mm translation noise about " +
                   formatFixed(gain, 1) + "x in the hand-eye translation");
  }
  std::string v;
  if (!poor.empty()) {
    v = "poor: " + poor[0];
    for (size_t k = 1; k < poor.size(); ++k) v += "; " + poor[k];
    for (const auto& f : fair) v += "; " + f;
  } else if (!fair.empty()) {
    v = "fair: " + fair[0];
    for (size_t k = 1; k < fair.size(); ++k) v += "; " + fair[k];
  } else {
    v = "good: motions rotate " + formatFixed(theta, 1) + " deg (median, largest " +
        formatFixed(d.max_rotation_deg, 1) + ") about axes spread " + formatFixed(d.axis_spread_deg, 1) + " deg";
  }
  if (u) {
    v += "; predicted 1-sigma " + formatFixed(u->sigma_rotation_deg.maxCoeff(), 3) + " deg, " +
         formatFixed(u->sigma_translation_mm.maxCoeff(), 2) + " mm (largest axis)";
  }
  return v;
}

std::vector<SampleResidual> sampleResiduals(const SampleSet& set, const std::vector<int>& use,
                                            const Eigen::Isometry3d& parent_T_camera,
                                            const std::optional<Eigen::Isometry3d>& left_T_right,
                                            const std::optional<Eigen::Isometry3d>& anchor_T_target) {
  std::vector<Eigen::Isometry3d> implied;
  for (int i : use) {
    const Sample& s = set.samples[static_cast<size_t>(i)];
    const Eigen::Isometry3d camera_T_target =
        left_T_right ? Eigen::Isometry3d(*left_T_right * *s.camera_right_T_target) : s.camera_T_target;
    implied.push_back(anchorTParent(set.setup, s.base_T_effector) * parent_T_camera * camera_T_target);
  }
  const Eigen::Isometry3d mean = anchor_T_target ? *anchor_T_target : meanPose(implied);
  std::vector<SampleResidual> out;
  for (size_t k = 0; k < implied.size(); ++k) {
    const Eigen::Isometry3d d = mean.inverse() * implied[k];
    SampleResidual r;
    r.index = use[k];
    r.rotation_deg = rotationAngle(d.linear()) * kRadToDeg;
    r.translation_mm = d.translation().norm() * 1000.0;
    out.push_back(r);
  }
  return out;
}

namespace {

void rms(const std::vector<SampleResidual>& residuals, double* rotation_deg, double* translation_mm) {
  double sr = 0.0, st = 0.0;
  for (const auto& r : residuals) {
    sr += r.rotation_deg * r.rotation_deg;
    st += r.translation_mm * r.translation_mm;
  }
  const double n = std::max<size_t>(1, residuals.size());
  *rotation_deg = std::sqrt(sr / n);
  *translation_mm = std::sqrt(st / n);
}

// A result with a NaN or infinite figure is refused rather than reported or written.
void checkFiniteResult(const CalibrationResult& r) {
  const auto fail = [&](const std::string& what) {
    throw HandEyeError(r.method + " + " + toString(r.refine) + " gave a non-finite " + what +
                       " (samples of extreme magnitudes?); no result");
  };
  const auto residuals = [&](const std::vector<SampleResidual>& v, const char* what) {
    for (const auto& x : v)
      if (!std::isfinite(x.rotation_deg) || !std::isfinite(x.translation_mm)) fail(what);
  };
  const auto uncertainty = [&](const std::optional<Uncertainty>& u, const char* what) {
    if (u && (!u->covariance.allFinite() || !std::isfinite(u->reduced_chi2))) fail(what);
  };
  if (!isFinite(r.parent_T_camera)) fail("hand-eye transform");
  if (!isFinite(r.anchor_T_target)) fail("target pose");
  if (r.parent_T_camera_right && !isFinite(*r.parent_T_camera_right)) fail("right camera transform");
  if (r.left_T_right && !isFinite(*r.left_T_right)) fail("stereo extrinsic");
  residuals(r.residuals, "residual");
  residuals(r.residuals_right, "right camera residual");
  for (double v : {r.rms_rotation_deg, r.rms_translation_mm, r.rms_right_rotation_deg, r.rms_right_translation_mm})
    if (!std::isfinite(v)) fail("residual RMS");
  uncertainty(r.uncertainty, "uncertainty");
  uncertainty(r.uncertainty_right, "right camera uncertainty");
  if (r.validation) {
    const Validation& v = *r.validation;
    for (double x : {v.mean_rotation_deg, v.median_rotation_deg, v.max_rotation_deg, v.mean_translation_mm,
                     v.median_translation_mm, v.max_translation_mm})
      if (!std::isfinite(x)) fail("validation error");
  }
  for (const auto& x : r.rejected)
    if (!std::isfinite(x.rotation_deg) || !std::isfinite(x.translation_mm)) fail("consensus distance");
}

std::vector<int> allIndices(size_t n) {
  std::vector<int> v(n);
  for (size_t i = 0; i < n; ++i) v[i] = static_cast<int>(i);
  return v;
}

// The stereo extrinsic a calibration runs with.
struct StereoModel {
  Eigen::Isometry3d left_T_right = Eigen::Isometry3d::Identity();
  bool from_file = false;  // else estimated from the samples, and re-estimated from any subset
};

// One calibration of the samples in `use`: motions, solver, refinement.
struct Fit {
  MotionSet motions;
  SolverOutput solved;
  std::optional<RefineOutput> refined;
  Eigen::Isometry3d parent_T_camera = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d anchor_T_target = Eigen::Isometry3d::Identity();
  std::optional<Eigen::Isometry3d> left_T_right;  // stereo: the one used, or the refinement's estimate
};

Fit fitSamples(const SampleSet& set, const std::vector<int>& use, const std::optional<StereoModel>& stereo_model,
               const CalibrationOptions& options, bool covariance, MotionDiagnostics* diagnostics) {
  std::vector<Eigen::Isometry3d> anchor_T_parent, camera_T_target, camera_right_T_target;
  PoseData data;
  data.setup = set.setup;
  for (int i : use) {
    const Sample& s = set.samples[static_cast<size_t>(i)];
    anchor_T_parent.push_back(anchorTParent(set.setup, s.base_T_effector));
    camera_T_target.push_back(s.camera_T_target);
    data.base_T_effector.push_back(s.base_T_effector);
    if (stereo_model) camera_right_T_target.push_back(*s.camera_right_T_target);
  }
  data.camera_T_target = camera_T_target;

  std::optional<Eigen::Isometry3d> left_T_right;
  if (stereo_model) {
    left_T_right = stereo_model->from_file ? stereo_model->left_T_right
                                           : estimateStereoExtrinsic(perSampleExtrinsics(set, use)).left_T_right;
    data.camera_right_T_target = camera_right_T_target;
    data.left_T_right = left_T_right;
    data.left_T_right_prior = stereo_model->from_file;
  }

  Fit fit;
  fit.motions = stereo_model ? buildStereoMotions(anchor_T_parent, camera_T_target, camera_right_T_target,
                                                  *left_T_right, options.motions)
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
  fit.parent_T_camera = fit.solved.camera_T_parent.inverse();
  fit.left_T_right = left_T_right;

  if (options.refine != Refinement::None) {
    RefineOptions ro = options.refinement;
    ro.compute_covariance = ro.compute_covariance && covariance;
    fit.refined = options.refine == Refinement::Motion ? refineMotion(motions, fit.parent_T_camera, ro)
                                                       : refinePose(data, fit.parent_T_camera, std::nullopt, ro);
    // Ceres reports an unusable start (a cost that is not finite) as -1 iterations.
    if (fit.refined->iterations < 0 || !std::isfinite(fit.refined->final_cost)) {
      throw HandEyeError("the " + toString(options.refine) + " refinement could not run (" + fit.refined->report +
                         "): check the sigmas and the samples' magnitudes");
    }
    fit.parent_T_camera = fit.refined->parent_T_camera;
    if (fit.refined->left_T_right) fit.left_T_right = fit.refined->left_T_right;
  }
  fit.anchor_T_target = options.refine == Refinement::Pose ? fit.refined->anchor_T_target
                                                           : estimateAnchorTTarget(data, fit.parent_T_camera);
  return fit;
}

}  // namespace

CalibrationResult calibrate(const SampleSet& set, const CalibrationOptions& options) {
  const auto t0 = std::chrono::steady_clock::now();
  validateSamples(set, options.rotation_tolerance);
  findSolver(options.method);  // an unknown method fails before any work

  CalibrationResult result;
  result.setup = set.setup;
  result.parent_frame = parentFrame(set);
  result.child_frame = set.frames.camera;
  result.anchor_frame = set.setup == Setup::EyeInHand ? set.frames.robot_base : set.frames.robot_effector;
  result.method = options.method;
  result.refine = options.refine;
  result.sigmas = options.refinement.sigmas;
  result.robust_loss = options.refinement.loss;
  result.robust_scale = options.refinement.loss_scale;
  result.samples_total = static_cast<int>(set.samples.size());
  std::vector<std::string> warnings;

  // Mono or stereo (Algorithm 2).
  int with_right = 0, first_without = -1;
  for (size_t i = 0; i < set.samples.size(); ++i) {
    if (set.samples[i].camera_right_T_target) {
      ++with_right;
    } else if (first_without < 0) {
      first_without = static_cast<int>(i);
    }
  }
  const bool all_right = with_right == static_cast<int>(set.samples.size());
  if (options.stereo == StereoMode::On && !all_right) {
    throw HandEyeError("stereo on: sample " + std::to_string(first_without) +
                       " has no right-camera pose (camera_right); every sample needs one");
  }
  if (options.stereo == StereoMode::Auto && with_right > 0 && !all_right) {
    warnings.push_back("stereo auto: " + std::to_string(set.samples.size() - with_right) + " of " +
                       std::to_string(set.samples.size()) + " samples have no right-camera pose, so only the left "
                       "camera is used");
  }
  const bool stereo = options.stereo != StereoMode::Off && all_right;
  result.stereo = stereo;
  std::optional<StereoModel> stereo_model;
  if (stereo) {
    StereoModel m;
    m.from_file = set.left_T_right.has_value();
    result.stereo_extrinsic_source = m.from_file ? "samples file" : "estimated from the samples";
    if (m.from_file) m.left_T_right = *set.left_T_right;
    stereo_model = m;
    result.child_frame_right = set.frames.camera_right;
  }

  // Consensus step.
  std::vector<Eigen::Isometry3d> anchor_T_parent, camera_T_target;
  for (const auto& s : set.samples) {
    anchor_T_parent.push_back(anchorTParent(set.setup, s.base_T_effector));
    camera_T_target.push_back(s.camera_T_target);
  }
  const std::vector<Eigen::Isometry3d> extrinsics =
      stereo ? perSampleExtrinsics(set, allIndices(set.samples.size())) : std::vector<Eigen::Isometry3d>();
  const Consensus consensus = findConsensus(set.setup, anchor_T_parent, camera_T_target, extrinsics, options.refinement.sigmas,
                                            options.outliers, options.motions);
  const std::vector<int>& use = consensus.inliers;
  result.consensus_note = consensus.note;
  result.consensus_noise_units = consensus.median_noise_units;
  // The pose refinement weighs rotation against translation by the sigmas: say so when the data's balance
  // is far from theirs (the median of a 3-vector norm in its own sigmas is about 1.5 for either kind).
  const double ur = consensus.median_rotation_units, ut = consensus.median_translation_units;
  if (options.refine == Refinement::Pose && ur > 0.0 && ut > 0.0 && std::max(ur / ut, ut / ur) > 3.0) {
    warnings.push_back("the residuals are " + formatFixed(ur, 1) + " rotation sigmas but " + formatFixed(ut, 1) +
                       " translation sigmas: the configured sigmas' balance of rotation against translation does "
                       "not fit these samples, and the pose refinement weighs them by it; set sigmas that describe "
                       "the robot and camera (config/calibration.yaml)");
  }
  if (consensus.median_noise_units > options.outliers.threshold) {
    warnings.push_back("the samples disagree with each other about " + formatFixed(consensus.median_noise_units, 0) +
                       " times more than the configured sigmas allow: check the sigmas, the pairing of robot and "
                       "camera poses, and the frames");
  }
  for (int i : consensus.outliers) {
    result.rejected.push_back({i, consensus.rotation_deg[static_cast<size_t>(i)],
                               consensus.translation_mm[static_cast<size_t>(i)]});
  }
  if (!result.rejected.empty()) {
    std::string list;
    for (const auto& r : result.rejected) list += (list.empty() ? "" : ", ") + std::to_string(r.index);
    warnings.push_back(std::to_string(result.rejected.size()) + " of " + std::to_string(set.samples.size()) +
                       " samples disagree with the others and were left out (samples " + list + ")");
  }
  result.samples_used = static_cast<int>(use.size());

  // The given extrinsic against the samples (a wrong one must not pass silently).
  if (stereo && stereo_model->from_file) {
    const StereoExtrinsicEstimate implied = estimateStereoExtrinsic(perSampleExtrinsics(set, use));
    result.stereo_check = checkStereoExtrinsic(stereo_model->left_T_right, implied, options.refinement.sigmas.stereo_rotation_deg,
                                               options.refinement.sigmas.stereo_translation_m,
                                               options.stereo_check_threshold);
    if (!result.stereo_check->consistent) {
      const StereoCheck& c = *result.stereo_check;
      warnings.push_back(
          "stereo extrinsic disagrees with the samples: their left and right camera poses imply a "
          "left_T_right " +
          formatFixed(c.translation_mm, 2) + " mm / " + formatFixed(c.rotation_deg, 2) +
          " deg from the samples file's `stereo` block (expected within " +
          formatFixed(c.threshold * c.expected_translation_mm, 2) + " mm / " +
          formatFixed(c.threshold * c.expected_rotation_deg, 2) +
          " deg): check the stereo calibration, or remove the `stereo` block to estimate it "
          "from the samples");
    }
  }

  const Fit fit = fitSamples(set, use, stereo_model, options, true, &result.diagnostics);
  result.motions = fit.motions.stats;
  result.solver_iterations = fit.solved.iterations;
  result.solver_converged = fit.solved.converged;
  result.parent_T_camera = fit.parent_T_camera;
  result.anchor_T_target = fit.anchor_T_target;
  if (fit.refined) {
    const RefineOutput& r = *fit.refined;
    if (r.covariance) result.uncertainty = makeUncertainty(*r.covariance, r.reduced_chi2);
    if (stereo && r.covariance) {
      // The motion refinement keeps the extrinsic fixed; the pose refinement estimates it jointly.
      const Matrix6d right = r.covariance_right ? *r.covariance_right
                                                : rightHandEyeCovariance(r.parent_T_camera, *fit.left_T_right,
                                                                         *r.covariance, Matrix6d::Zero(), Matrix6d::Zero());
      result.uncertainty_right = makeUncertainty(right, r.reduced_chi2);
    }
    result.refine_iterations = r.iterations;
    result.refine_initial_cost = r.initial_cost;
    result.refine_final_cost = r.final_cost;
  }
  result.residuals = sampleResiduals(set, use, result.parent_T_camera);
  rms(result.residuals, &result.rms_rotation_deg, &result.rms_translation_mm);
  if (stereo) {
    result.left_T_right = fit.left_T_right;
    result.parent_T_camera_right = result.parent_T_camera * *fit.left_T_right;
    // Against the calibrated target pose, so that an extrinsic error shows even where it shifts every
    // sample alike.
    result.residuals_right = sampleResiduals(set, use, result.parent_T_camera, fit.left_T_right, result.anchor_T_target);
    rms(result.residuals_right, &result.rms_right_rotation_deg, &result.rms_right_translation_mm);
  }

  if (options.validation.enabled) {
    const SubsetCalibration refit = [&](const std::vector<int>& train) {
      const Fit f = fitSamples(set, train, stereo_model, options, false, nullptr);
      return TrainedModel{f.parent_T_camera, f.anchor_T_target};
    };
    result.validation = crossValidate(set, use, refit, options.validation);
  }

  if (const std::string s = describeSubsampling(result.motions, options.motions.max_pairs); !s.empty()) {
    result.subsampled.push_back(s);
  }
  if (consensus.hypotheses_tried > 0 && consensus.subsets_possible > consensus.hypotheses_tried) {
    result.subsampled.push_back("consensus from " + std::to_string(consensus.hypotheses_tried) + " of the " +
                                std::to_string(consensus.subsets_possible) +
                                " 3-sample hypotheses (drawn with a fixed seed until a clean one is almost certain)");
  }
  result.diagnostics.verdict = motionVerdict(result.diagnostics, result.sigmas, result.uncertainty);
  if (!result.solver_converged) {
    warnings.push_back(options.method + " stopped at its iteration cap (" + std::to_string(result.solver_iterations) +
                       ") before converging");
  }
  result.diagnostics.warnings.insert(result.diagnostics.warnings.end(), warnings.begin(), warnings.end());
  checkFiniteResult(result);
  result.solve_time_ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  return result;
}

}  // namespace handeye_ata
