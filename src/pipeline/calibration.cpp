#include "handeye_ata/pipeline/calibration.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <sstream>

#include "handeye_ata/core/error.h"
#include "handeye_ata/core/projection.h"
#include "handeye_ata/core/se3.h"
#include "handeye_ata/core/text.h"
#include "handeye_ata/pipeline/fit.h"
#include "handeye_ata/pipeline/next_pose.h"

namespace handeye_ata {

namespace {

void checkPose(const Eigen::Isometry3d& T, const std::string& what, double tolerance) {
  if (!isFinite(T)) throw HandEyeError(what + " has a NaN or infinite value");
  if (T.translation().stableNorm() > kMaxTranslationM) {
    std::ostringstream s;
    s << what << " translation of " << T.translation().stableNorm() << " m is beyond the " << kMaxTranslationM
      << " m a pose may have" << unitsHint(T.translation().stableNorm());
    throw HandEyeError(s.str());
  }
  const Eigen::Matrix3d R = T.linear();
  if (!isRotation(R, tolerance)) {
    const double orth = (R.transpose() * R - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
    throw HandEyeError(what + " rotation is not orthonormal (max |R^T R - I| = " + std::to_string(orth) +
                       ", det = " + std::to_string(R.determinant()) + ")");
  }
}
// Every corner finite and, when the camera model knows its image size, inside that image.
void checkCorners(const std::vector<Eigen::Vector2d>& corners, const std::optional<CameraModel>& camera,
                  const std::string& what, const char* model) {
  for (size_t k = 0; k < corners.size(); ++k) {
    const Eigen::Vector2d& c = corners[k];
    const std::string pixel = "(" + formatFixed(c.x(), 1) + ", " + formatFixed(c.y(), 1) + ")";
    if (!c.allFinite()) throw HandEyeError(what + "[" + std::to_string(k) + "] is not finite");
    if (!camera || camera->width <= 0 || camera->height <= 0) continue;
    // Pixel centres run from 0 to size - 1; a detected corner lies within half a pixel of them.
    if (c.x() < -0.5 || c.y() < -0.5 || c.x() > camera->width - 0.5 || c.y() > camera->height - 0.5) {
      throw HandEyeError(what + "[" + std::to_string(k) + "] = " + pixel + " lies outside the " +
                         std::to_string(camera->width) + " x " + std::to_string(camera->height) + " image of " + model +
                         ": the camera model does not fit these images");
    }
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
    case Refinement::None:
      return "none";
    case Refinement::Motion:
      return "motion";
    case Refinement::Pose:
      return "pose";
    case Refinement::Reprojection:
      return "reprojection";
    case Refinement::Auto:
      return "auto";
  }
  return "none";
}

Refinement parseRefinement(const std::string& text) {
  if (text == "none") return Refinement::None;
  if (text == "motion") return Refinement::Motion;
  if (text == "pose") return Refinement::Pose;
  if (text == "reprojection") return Refinement::Reprojection;
  if (text == "auto") return Refinement::Auto;
  throw HandEyeError("unknown refinement '" + text + "' (expected auto, none, motion, pose or reprojection)");
}

std::string toString(CameraModelMode mode) {
  switch (mode) {
    case CameraModelMode::Auto:
      return "auto";
    case CameraModelMode::On:
      return "on";
    case CameraModelMode::Off:
      return "off";
  }
  return "auto";
}

CameraModelMode parseCameraModelMode(const std::string& text) {
  if (text == "auto") return CameraModelMode::Auto;
  if (text == "on") return CameraModelMode::On;
  if (text == "off") return CameraModelMode::Off;
  throw HandEyeError("unknown refine_camera_model '" + text + "' (expected auto, on or off)");
}

RefinedCamera describeRefinedCamera(const CameraModel& given, const CameraModel& refined,
                                    const std::optional<Eigen::Matrix<double, 6, 1>>& sigma) {
  RefinedCamera c;
  c.given = given;
  c.refined = refined;
  c.sigma = sigma;
  c.corner_shifts_px = cornerShifts(given, refined);
  c.max_corner_shift_px = 0.0;
  for (double d : c.corner_shifts_px) {
    c.max_corner_shift_px =
        std::max(c.max_corner_shift_px, std::isnan(d) ? std::numeric_limits<double>::infinity() : d);
  }
  return c;
}

std::string toString(StereoMode mode) {
  switch (mode) {
    case StereoMode::Auto:
      return "auto";
    case StereoMode::On:
      return "on";
    case StereoMode::Off:
      return "off";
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
    for (const bool right : {false, true}) {
      const std::vector<Eigen::Vector2d>& corners = right ? s.corners_right : s.corners;
      for (size_t k = 0; k < corners.size(); ++k) {
        if (!corners[k].allFinite()) {
          throw HandEyeError(id + ": " + (right ? "corners_right" : "corners") + "[" + std::to_string(k) +
                             "] is not finite (a target point behind the camera?)");
        }
      }
      const std::string problem = cornersProblem(set, s, right);
      if (!problem.empty()) throw HandEyeError(id + ": " + (right ? "right camera: " : "") + problem);
    }
    if (!s.corners_right.empty() && !s.camera_right_T_target) {
      throw HandEyeError(id + ": right-camera corners without a right-camera pose");
    }
    checkCorners(s.corners, set.camera_info, id + ": corners", "camera_info");
    checkCorners(s.corners_right, set.camera_info_right, id + ": corners_right", "camera_info_right");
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

namespace {

// What the motions say about the accuracy, for the configured noise: reasons a result would be poor or fair (rotation
// axes spread, rotation range against the rotation noise, amplification of the translation noise).
struct MotionReasons {
  std::vector<std::string> poor, fair;
};

MotionReasons motionReasons(const MotionDiagnostics& d, const NoiseSigmas& s) {
  MotionReasons m;
  if (d.axis_spread_deg < 10.0) {
    m.poor.push_back("rotation axes span only one direction (spread " + formatFixed(d.axis_spread_deg, 1) +
                     " deg): rotate about at least two different axes");
  } else if (d.axis_spread_deg < 25.0) {
    m.fair.push_back("rotation axes spread only " + formatFixed(d.axis_spread_deg, 1) +
                     " deg: rotate about more different axes");
  }
  // A motion's rotation axis is known to about (rotation noise of a motion) / (its angle).
  const double theta = d.median_rotation_deg;
  const double motion_noise_deg = std::sqrt(2.0) * std::hypot(s.robot_rotation_deg, s.camera_rotation_deg);
  const double axis_error_deg = theta > 0.0 ? motion_noise_deg / (theta / kRadToDeg) : 180.0;
  const std::string range = "rotation range " + formatFixed(theta, 1) + " deg (median motion)";
  if (axis_error_deg > 5.0) {
    m.poor.push_back(range + " is small for " + formatFixed(motion_noise_deg, 2) +
                     " deg rotation noise: each axis is uncertain by about " +
                     formatFixed(std::min(axis_error_deg, 90.0), 0) + " deg; rotate more between samples");
  } else if (axis_error_deg > 2.0) {
    m.fair.push_back(range + " against " + formatFixed(motion_noise_deg, 2) +
                     " deg rotation noise leaves each axis uncertain by about " + formatFixed(axis_error_deg, 1) +
                     " deg");
  }
  // The translation comes from (R_A - I) t_X = ..., whose smallest non-zero singular value is 2 sin(theta/2).
  const double gain = theta > 0.0 ? 1.0 / (2.0 * std::sin(0.5 * theta / kRadToDeg)) : 1e9;
  const double noise_mm = std::hypot(s.robot_translation_m, s.camera_translation_m) * 1000.0;
  if (gain > 10.0) {
    m.poor.push_back(range + " is small for " + formatFixed(noise_mm, 2) +
                     " mm translation noise: it is amplified about " + formatFixed(std::min(gain, 1e4), 0) +
                     "x in the hand-eye translation");
  } else if (gain > 4.0) {
    m.fair.push_back(range + " amplifies the " + formatFixed(noise_mm, 2) + " mm translation noise about " +
                     formatFixed(gain, 1) + "x in the hand-eye translation");
  }
  return m;
}

std::string joined(const std::vector<std::string>& parts) {
  std::string out;
  for (const auto& p : parts) out += (out.empty() ? "" : "; ") + p;
  return out;
}

std::string motionsSummary(const MotionDiagnostics& d) {
  return "motions rotate " + formatFixed(d.median_rotation_deg, 1) + " deg (median, largest " +
         formatFixed(d.max_rotation_deg, 1) + ") about axes spread " + formatFixed(d.axis_spread_deg, 1) + " deg";
}

}  // namespace

std::string motionVerdict(const MotionDiagnostics& d, const NoiseSigmas& s, const std::optional<Uncertainty>& u,
                          const AccuracyGoal& goal) {
  const MotionReasons m = motionReasons(d, s);
  if (!u) {  // no prediction: the motions alone
    if (!m.poor.empty()) return "poor: " + joined(m.poor) + (m.fair.empty() ? "" : "; " + joined(m.fair));
    if (!m.fair.empty()) return "fair: " + joined(m.fair);
    return "good: " + motionsSummary(d);
  }
  // The predicted 1-sigma against the goal decides; the motions explain a prediction that misses it.
  const double r = u->sigma_rotation_deg.maxCoeff(), t = u->sigma_translation_mm.maxCoeff();
  const double miss = std::max(r / goal.rotation_deg, t / goal.translation_mm);
  const std::string predicted =
      "predicted 1-sigma " + formatFixed(r, 3) + " deg, " + formatFixed(t, 2) + " mm (largest axis)";
  const std::string against = " the goal of " + formatSignificant(goal.rotation_deg, 3) + " deg / " +
                              formatSignificant(goal.translation_mm, 3) + " mm";
  if (miss <= 1.0) return "good: " + predicted + " meets" + against + "; " + motionsSummary(d);
  std::vector<std::string> why = m.poor;
  why.insert(why.end(), m.fair.begin(), m.fair.end());
  const std::string because = why.empty() ? "the samples' noise limits it (robot " +
                                                formatSignificant(s.robot_rotation_deg, 2) + " deg / " +
                                                formatSignificant(1000.0 * s.robot_translation_m, 2) + " mm, camera " +
                                                formatSignificant(s.camera_rotation_deg, 2) + " deg / " +
                                                formatSignificant(1000.0 * s.camera_translation_m, 2) +
                                                " mm): take more samples, or improve the detection"
                                          : joined(why);
  return std::string(miss <= 3.0 ? "fair: " : "poor: ") + predicted + " misses" + against + " (" +
         formatFixed(miss, 1) + "x); " + because;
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
  // Poses are refused beyond kMaxTranslationM at load; a result beyond it is no calibration either.
  for (const auto& [T, what] :
       {std::pair{&r.parent_T_camera, "hand-eye transform"}, std::pair{&r.anchor_T_target, "target pose"}}) {
    if (T->translation().norm() > kMaxTranslationM) {
      throw HandEyeError(r.method + " + " + toString(r.refine) + " gave a " + what + " " +
                         formatFixed(T->translation().norm(), 0) + " m away, beyond the " +
                         formatFixed(kMaxTranslationM, 0) + " m a pose may have (degenerate samples?); no result");
    }
  }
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

// What the steps of calibrate() share.
struct Job {
  const SampleSet& set;
  const CalibrationOptions& options;
  CalibrationResult result;
  std::vector<std::string> warnings;
  std::optional<StereoModel> stereo;
  Consensus consensus;
  Fit fit;
  std::optional<Validation> validated;  // the Eq. 30 cross-validation of `fit` as it is, when already run
};

CalibrationResult resultHeader(const SampleSet& set, const CalibrationOptions& options) {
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
  return result;
}

// Mono or stereo (Algorithm 2), and where the extrinsic comes from.
void chooseCameras(Job* job) {
  const SampleSet& set = job->set;
  int with_right = 0, first_without = -1;
  for (size_t i = 0; i < set.samples.size(); ++i) {
    if (set.samples[i].camera_right_T_target) {
      ++with_right;
    } else if (first_without < 0) {
      first_without = static_cast<int>(i);
    }
  }
  const bool all_right = with_right == static_cast<int>(set.samples.size());
  const StereoMode mode = job->options.stereo;
  if (mode == StereoMode::On && !all_right) {
    throw HandEyeError("stereo on: sample " + std::to_string(first_without) +
                       " has no right-camera pose (camera_right); every sample needs one");
  }
  if (mode == StereoMode::Auto && with_right > 0 && !all_right) {
    job->warnings.push_back("stereo auto: " + std::to_string(set.samples.size() - with_right) + " of " +
                            std::to_string(set.samples.size()) +
                            " samples have no right-camera pose, so only the left camera is used");
  }
  job->result.stereo = mode != StereoMode::Off && all_right;
  if (!job->result.stereo) return;
  StereoModel m;
  m.from_file = set.left_T_right.has_value();
  if (m.from_file) m.left_T_right = *set.left_T_right;
  job->stereo = m;
  job->result.stereo_extrinsic_source = m.from_file ? "samples file" : "estimated from the samples";
  job->result.child_frame_right = set.frames.camera_right;
}

// The consensus step: the samples whose motions disagree with the rest are left out.
void runConsensus(Job* job) {
  const SampleSet& set = job->set;
  const CalibrationOptions& options = job->options;
  std::vector<Eigen::Isometry3d> anchor_T_parent, camera_T_target;
  for (const auto& s : set.samples) {
    anchor_T_parent.push_back(anchorTParent(set.setup, s.base_T_effector));
    camera_T_target.push_back(s.camera_T_target);
  }
  const std::vector<Eigen::Isometry3d> extrinsics =
      job->stereo ? perSampleExtrinsics(set, allIndices(set.samples.size())) : std::vector<Eigen::Isometry3d>();
  job->consensus = findConsensus(set.setup, anchor_T_parent, camera_T_target, extrinsics, options.refinement.sigmas,
                                 options.outliers, options.motions);
  const Consensus& c = job->consensus;
  job->result.consensus_note = c.note;
  job->result.consensus_noise_units = c.median_noise_units;
  for (int i : c.outliers) {
    job->result.rejected.push_back(
        {i, c.rotation_deg[static_cast<size_t>(i)], c.translation_mm[static_cast<size_t>(i)]});
  }
  if (!job->result.rejected.empty()) {
    std::string list;
    for (const auto& r : job->result.rejected) list += (list.empty() ? "" : ", ") + std::to_string(r.index);
    job->warnings.push_back(std::to_string(job->result.rejected.size()) + " of " + std::to_string(set.samples.size()) +
                            " samples disagree with the others and were left out (samples " + list + ")");
  }
  job->result.samples_used = static_cast<int>(c.inliers.size());
}

// The given extrinsic against the samples (a wrong one must not pass silently).
void checkGivenExtrinsic(Job* job) {
  if (!job->stereo || !job->stereo->from_file) return;
  const NoiseSigmas& s = job->options.refinement.sigmas;
  const StereoExtrinsicEstimate implied =
      estimateStereoExtrinsic(perSampleExtrinsics(job->set, job->consensus.inliers));
  job->result.stereo_check = checkStereoExtrinsic(job->stereo->left_T_right, implied, s.stereo_rotation_deg,
                                                  s.stereo_translation_m, job->options.stereo_check_threshold);
  const StereoCheck& c = *job->result.stereo_check;
  if (c.consistent) return;
  job->warnings.push_back(
      "stereo extrinsic disagrees with the samples: their left and right camera poses imply a left_T_right " +
      formatFixed(c.translation_mm, 2) + " mm / " + formatFixed(c.rotation_deg, 2) +
      " deg from the samples file's `stereo` block (expected within " +
      formatFixed(c.threshold * c.expected_translation_mm, 2) + " mm / " +
      formatFixed(c.threshold * c.expected_rotation_deg, 2) +
      " deg): check the stereo calibration, or remove the `stereo` block to estimate it from the samples");
}

// The settings of the calibration on every sample kept: the refinement with Auto resolved.
FitSettings mainFitSettings(Job* job) {
  FitSettings settings;
  settings.refine = resolveRefinement(job->set, job->consensus.inliers, job->options.refine);
  settings.camera_model = job->options.refine_camera_model == CameraModelMode::On;
  const SampleSet& set = job->set;
  if (job->options.refine == Refinement::Auto && settings.refine == Refinement::Pose) {
    bool some_corners = false;
    for (const auto& s : set.samples) some_corners |= !s.corners.empty();
    if (some_corners && (!set.camera_info || set.target_points.empty())) {
      job->warnings.push_back(
          "the samples have corners but the samples file has no camera_info or target_points: "
          "the reprojection refinement needs both, so the pose refinement was used");
    }
  }
  return settings;
}

bool isSplitPair(const NoiseEstimate::Pair& p) {
  auto same = [&](NoiseGroup a, NoiseGroup b) { return (p.a == a && p.b == b) || (p.a == b && p.b == a); };
  return same(NoiseGroup::RobotRotation, NoiseGroup::CameraRotation) ||
         same(NoiseGroup::RobotRotation, NoiseGroup::CameraRotationNormal) ||
         same(NoiseGroup::RobotTranslation, NoiseGroup::CameraTranslation) ||
         same(NoiseGroup::RobotTranslation, NoiseGroup::CameraTranslationAxial);
}

double mahalanobis(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b, const Matrix6d& covariance) {
  Vector6d d;
  d << logSO3(a.linear() * b.linear().transpose()), a.translation() - b.translation();
  const Eigen::LDLT<Matrix6d> ldlt(covariance);
  return std::sqrt(std::max(0.0, d.dot(ldlt.solve(d))));
}

// Where the noise estimate cannot tell robot from camera noise of one kind, the split of their combined
// variance is chosen by the Eq. 30 held-out prediction error, unless it does not change the result.
void chooseInseparableSplits(Job* job) {
  if (!job->fit.refined || job->fit.refined->noise.mode == SigmaMode::Fixed) return;
  const CalibrationOptions& options = job->options;
  const std::vector<int>& use = job->consensus.inliers;
  // A copy: a refit replaces the fit the list is in. One split per robot group (a plain camera's two halves of
  // one kind may both look like it).
  const std::vector<NoiseEstimate::Pair> pairs = job->fit.refined->noise.inseparable;
  std::vector<NoiseGroup> done;
  for (const NoiseEstimate::Pair& pair : pairs) {
    if (!isSplitPair(pair) || options.split_shares.empty() || !job->fit.refined->covariance) continue;
    const NoiseGroup robot =
        pair.a == NoiseGroup::RobotRotation || pair.a == NoiseGroup::RobotTranslation ? pair.a : pair.b;
    const NoiseGroup camera = robot == pair.a ? pair.b : pair.a;
    if (std::find(done.begin(), done.end(), robot) != done.end()) continue;
    done.push_back(robot);
    // The held-out choice is among splits of one robot and one camera sigma: where the camera's noise of this
    // kind is estimated as two (PnP's terms), its shape comes from the data and the split stays as estimated.
    const NoiseEstimate& noise = job->fit.refined->noise;
    const auto partner = pnpPartner(camera);
    if (partner && noise[*partner].present && noise[*partner].merged_into != camera) {
      job->result.noise.notes.push_back(toString(robot) + " / " + toString(camera) +
                                        ": the camera's noise of this kind is estimated in two parts (PnP's terms); "
                                        "their split with the robot's is kept as estimated");
      continue;
    }
    const NoiseSigmas estimated = job->fit.refined->sigmas;
    auto split = [&](double share) { return splitVariance(estimated, robot, camera, share); };
    const auto [lo, hi] = std::minmax_element(options.split_shares.begin(), options.split_shares.end());
    const Fit fit_lo = refitWithSigmas(job->set, use, job->stereo, options, job->fit, split(*lo), false);
    const Fit fit_hi = refitWithSigmas(job->set, use, job->stereo, options, job->fit, split(*hi), false);
    const double effect = mahalanobis(fit_lo.parent_T_camera, fit_hi.parent_T_camera, *job->fit.refined->covariance);
    const std::string names = toString(robot) + " / " + toString(camera);
    if (effect < options.split_effect_sigmas || !options.validation.enabled) {
      job->result.noise.notes.push_back(names + ": their split moves the hand-eye transform by " +
                                        formatFixed(effect, 2) + " of its sigmas between " + formatFixed(100 * *lo, 0) +
                                        " % and " + formatFixed(100 * *hi, 0) + " % robot; " +
                                        (options.validation.enabled ? "it does not matter, kept as estimated"
                                                                    : "kept as estimated (validation off)"));
      continue;
    }
    double best_score = std::numeric_limits<double>::infinity(), best_share = -1.0;
    std::optional<Validation> reference;
    for (double share : options.split_shares) {
      const NoiseSigmas candidate = split(share);
      const SubsetCalibration refit = [&](const std::vector<int>& train) {
        FitSettings settings = settingsOf(job->fit);
        settings.fixed_sigmas = candidate;
        settings.covariance = false;
        return fitSamples(job->set, train, job->stereo, options, settings, nullptr).trained();
      };
      const Validation v = crossValidate(job->set, use, refit, options.validation);
      if (!reference) reference = v;
      const double score = predictionScore(v, *reference);
      if (score < best_score) {
        best_score = score;
        best_share = share;
      }
    }
    job->fit = refitWithSigmas(job->set, use, job->stereo, options, job->fit, split(best_share), true);
    job->validated.reset();
    job->result.noise.notes.push_back(names + ": split chosen by the Eq. 30 cross-validation among robot shares of " +
                                      formatList(options.split_shares, 2) + ": " + formatFixed(best_share, 2) +
                                      " (it moves the hand-eye transform by " + formatFixed(effect, 2) + " sigmas)");
  }
}

// The fit's answer, its uncertainty and its noise model into the result.
void takeFit(Job* job) {
  const Fit& fit = job->fit;
  CalibrationResult& result = job->result;
  result.refine = fit.refine;
  result.motions = fit.motions.stats;
  result.solver_iterations = fit.solved.iterations;
  result.solver_converged = fit.solved.converged;
  result.parent_T_camera = fit.parent_T_camera;
  result.anchor_T_target = fit.anchor_T_target;
  if (!fit.refined) return;
  const RefineOutput& r = *fit.refined;
  if (fit.camera && r.camera && job->set.camera_info) {
    result.camera = describeRefinedCamera(*job->set.camera_info, *fit.camera, r.camera->sigma);
  }
  if (fit.camera_right && r.camera_right && job->set.camera_info_right) {
    result.camera_right = describeRefinedCamera(*job->set.camera_info_right, *fit.camera_right, r.camera_right->sigma);
  }
  if (r.covariance) result.uncertainty = makeUncertainty(*r.covariance, r.reduced_chi2);
  if (job->stereo && r.covariance) {
    // The motion refinement keeps the extrinsic fixed; the pose refinement estimates it jointly.
    const Matrix6d right = r.covariance_right
                               ? *r.covariance_right
                               : rightHandEyeCovariance(r.parent_T_camera, *fit.left_T_right, *r.covariance,
                                                        Matrix6d::Zero(), Matrix6d::Zero());
    result.uncertainty_right = makeUncertainty(right, r.reduced_chi2);
  }
  result.refine_iterations = r.iterations;
  result.refine_initial_cost = r.initial_cost;
  result.refine_final_cost = r.final_cost;
  if (fit.refine == Refinement::Pose || fit.refine == Refinement::Reprojection) {
    std::vector<std::string> notes = std::move(result.noise.notes);
    result.sigmas = r.sigmas;
    result.noise = r.noise;
    result.noise.notes.insert(result.noise.notes.end(), notes.begin(), notes.end());
  }
}

void fillResiduals(Job* job) {
  CalibrationResult& result = job->result;
  const std::vector<int>& use = job->consensus.inliers;
  result.residuals = sampleResiduals(job->set, use, result.parent_T_camera);
  rms(result.residuals, &result.rms_rotation_deg, &result.rms_translation_mm);
  if (!job->stereo) return;
  result.left_T_right = job->fit.left_T_right;
  result.parent_T_camera_right = result.parent_T_camera * *job->fit.left_T_right;
  // Against the calibrated target pose, so that an extrinsic error shows even where it shifts every sample alike.
  result.residuals_right =
      sampleResiduals(job->set, use, result.parent_T_camera, job->fit.left_T_right, result.anchor_T_target);
  rms(result.residuals_right, &result.rms_right_rotation_deg, &result.rms_right_translation_mm);
}

// The calibration of a fold for the Eq. 30 cross-validation: `refine`, with the sigmas `fit` estimated on every
// sample (the pose and reprojection refinements) as they are.
SubsetCalibration refitter(const Job* job, Refinement refine, const Fit& fit) {
  std::optional<NoiseSigmas> sigmas;
  if ((refine == Refinement::Pose || refine == Refinement::Reprojection) && fit.refined) sigmas = fit.refined->sigmas;
  const bool camera_model = refine == Refinement::Reprojection && fit.camera_model;
  return [job, refine, sigmas, camera_model](const std::vector<int>& train) {
    FitSettings settings;
    settings.refine = refine;
    settings.covariance = false;
    settings.fixed_sigmas = sigmas;
    settings.camera_model = camera_model;
    return fitSamples(job->set, train, job->stereo, job->options, settings, nullptr).trained();
  };
}

// A validation judged on its geometric errors only (rotation and translation, Eq. 30), its pixels left out.
Validation withoutPixels(Validation v) {
  for (SamplePrediction& p : v.predictions) p.pixels.reset();
  v.mean_pixels.reset();
  v.median_pixels.reset();
  v.max_pixels.reset();
  return v;
}

// The comparison of a PredictionCheck from the two cross-validations: in pixels where both have them, else (or
// with `geometric`) in rotation and translation.
PredictionCheck judge(const std::string& name, Validation validation, const std::string& alternative_name,
                      Validation alternative, const CalibrationOptions& options, bool geometric = false) {
  PredictionCheck c;
  c.name = name;
  c.alternative_name = alternative_name;
  const auto compared = [geometric](const Validation& v) { return geometric ? withoutPixels(v) : v; };
  const Validation a = compared(validation), b = compared(alternative);
  c.score = predictionScore(a, b);
  c.difference_sigmas = predictionDifference(a, b);
  c.kept = !(c.score > 1.0 + options.never_worse_margin && c.difference_sigmas > options.never_worse_sigmas);
  c.validation = std::move(validation);
  c.alternative = std::move(alternative);
  return c;
}

// A check's outcome: the fit kept with its own held-out validation, or the alternative with the alternative's.
void settle(Job* job, const PredictionCheck& c, Fit* alternative) {
  if (c.kept) {
    job->validated = c.validation;
    return;
  }
  job->fit = std::move(*alternative);
  job->validated = c.alternative;
}

// The file's camera model kept, but the one refined on every sample far from it in its own uncertainty: held-out images
// may not show a focal error (where every view sees the target from about one distance, the hand-eye translation along
// the optical axis takes it up), so the user hears of it.
void warnAboutAFarCameraModel(Job* job, const Fit& refined) {
  if (!refined.refined || !refined.refined->camera || !refined.refined->camera->sigma || !job->set.camera_info) return;
  const EstimatedCamera& e = *refined.refined->camera;
  const Intrinsics file = intrinsicsOf(*job->set.camera_info), fitted = intrinsicsOf(e.model);
  const Eigen::Matrix<double, 6, 1> d =
      (Eigen::Matrix<double, 6, 1>() << fitted.fx - file.fx, fitted.fy - file.fy, fitted.cx - file.cx,
       fitted.cy - file.cy, fitted.k1 - file.k1, fitted.k2 - file.k2)
          .finished();
  double worst = 0.0;
  for (int k = 0; k < 6; ++k) {
    const double sigma = (*e.sigma)(k);
    if (sigma > 0.0) worst = std::max(worst, std::abs(d(k)) / sigma);
  }
  const std::array<double, 4> shifts = cornerShifts(*job->set.camera_info, e.model);
  const double shift = *std::max_element(shifts.begin(), shifts.end());
  const CalibrationOptions& o = job->options;
  if (!(worst > o.camera_model_warning_sigmas) || !(shift > o.camera_model_warning_px)) return;
  job->warnings.push_back(
      "the camera model refined with the hand-eye transform is " + formatFixed(worst, 1) +
      " of its sigmas from the camera file's (fx " + formatFixed(fitted.fx, 1) + " against " + formatFixed(file.fx, 1) +
      " px, it moves the image's corners by up to " + formatFixed(shift, 1) +
      " px) but does not predict held-out images better, so the file's is used: if the camera was refocused or its "
      "file lacks distortion, check it (refine_camera_model: on, or calibrate the camera again); views from several "
      "distances let held-out images tell");
}

// refine_camera_model auto with the reprojection refinement: the camera models estimated with the hand-eye transform
// are used only when they predict held-out images (Eq. 30 in pixels, each fold's own estimate of the models) better
// than the file's by the check's margin and beyond the folds' chance (PredictionCheck, the file's model the one kept
// unless it predicts worse). Where the file's model is right the extra freedom only fits the training images' noise,
// and the file's model stays.
void checkCameraModelRefinement(Job* job) {
  const CalibrationOptions& options = job->options;
  const std::vector<int>& use = job->consensus.inliers;
  if (options.refine_camera_model != CameraModelMode::Auto || !options.refinement.camera_model.any() ||
      !options.validation.enabled || job->fit.refine != Refinement::Reprojection || job->fit.camera_model ||
      !job->fit.refined || static_cast<int>(use.size()) < options.never_worse_min_samples) {
    return;
  }
  FitSettings settings = settingsOf(job->fit);
  settings.camera_model = true;
  Fit refined;
  try {
    refined = fitSamples(job->set, use, job->stereo, options, settings, nullptr);
  } catch (const HandEyeError& e) {
    job->warnings.push_back(std::string("the camera model could not be refined, the file's is used: ") + e.what());
    return;
  }
  PredictionCheck c =
      judge("file_model",
            job->validated ? *job->validated
                           : crossValidate(job->set, use, refitter(job, job->fit.refine, job->fit), options.validation),
            "refined_model", crossValidate(job->set, use, refitter(job, refined.refine, refined), options.validation),
            options);
  const std::string ratio = formatFixed(1.0 / c.score, 3) + " of the file's (" + predictionSummary(c.alternative) +
                            " against " + predictionSummary(c.validation) + ")";
  if (c.kept) {
    c.reason =
        "kept the camera file's model: the camera model refined with the hand-eye transform predicts held-out "
        "images at " +
        ratio + ", not better by more than " + formatFixed(100 * options.never_worse_margin, 0) + " % and " +
        formatFixed(options.never_worse_sigmas, 1) + " standard errors";
  } else {
    c.reason = "refined the camera model with the hand-eye transform: it predicts held-out images at " + ratio +
               ", better by " + formatFixed(c.difference_sigmas, 1) + " standard errors";
  }
  if (c.kept) warnAboutAFarCameraModel(job, refined);
  settle(job, c, &refined);
  job->result.camera_model_check = std::move(c);
}

// refine auto with corners: the pose refinement instead of the reprojection one when the latter predicts
// held-out samples worse beyond the folds' chance (PredictionCheck).
void checkReprojectionAgainstPose(Job* job) {
  const CalibrationOptions& options = job->options;
  const std::vector<int>& use = job->consensus.inliers;
  if (!options.reprojection_check || !options.validation.enabled || options.refine != Refinement::Auto ||
      job->fit.refine != Refinement::Reprojection || !job->fit.refined ||
      static_cast<int>(use.size()) < options.never_worse_min_samples) {
    return;
  }
  FitSettings settings;
  settings.refine = Refinement::Pose;
  Fit pose = fitSamples(job->set, use, job->stereo, options, settings, nullptr);
  PredictionCheck c =
      judge("reprojection",
            job->validated
                ? *job->validated
                : crossValidate(job->set, use, refitter(job, Refinement::Reprojection, job->fit), options.validation),
            "pose", crossValidate(job->set, use, refitter(job, Refinement::Pose, pose), options.validation), options);
  const std::string ratio = formatFixed(c.score, 3) + " of the pose refinement's (" + predictionSummary(c.validation) +
                            " against " + predictionSummary(c.alternative) + ")";
  if (c.kept) {
    c.reason = "kept the reprojection refinement: it predicts held-out samples at " + ratio;
  } else {
    c.reason = "used the pose refinement: the reprojection refinement predicts held-out samples at " + ratio +
               ", worse by more than " + formatFixed(100 * options.never_worse_margin, 0) + " % and " +
               formatFixed(c.difference_sigmas, 1) + " standard errors";
    job->warnings.push_back(c.reason +
                            ": something besides the corners' noise moves the target's pose in the images (lens "
                            "distortion the camera model lacks, a board that is not flat, blur)");
  }
  settle(job, c, &pose);
  job->result.refinement_check = std::move(c);
}

// Plain camera poses with noise kept in PnP's terms: the model with one camera sigma per kind instead when the PnP
// groups predict held-out samples worse beyond the folds' chance (PredictionCheck).
void checkCameraNoiseModel(Job* job) {
  const CalibrationOptions& options = job->options;
  const std::vector<int>& use = job->consensus.inliers;
  if (!options.camera_noise_check || !options.validation.enabled || !job->fit.refined ||
      job->fit.refined->noise.mode == SigmaMode::Fixed ||
      options.refinement.noise.camera_model != CameraNoiseModel::Pnp ||
      static_cast<int>(use.size()) < options.never_worse_min_samples) {
    return;
  }
  const NoiseEstimate& noise = job->fit.refined->noise;
  bool apart = false;
  for (const NoiseGroup g : {NoiseGroup::CameraRotationNormal, NoiseGroup::CameraTranslationAxial})
    apart |= noise[g].present && !noise[g].merged_into;
  if (!apart) return;  // every pair merged: the isotropic model already
  CalibrationOptions isotropic = options;
  isotropic.refinement.noise.camera_model = CameraNoiseModel::Isotropic;
  Fit alternative = fitSamples(job->set, use, job->stereo, isotropic, settingsOf(job->fit), nullptr);
  PredictionCheck c = judge(
      "pnp",
      job->validated ? *job->validated
                     : crossValidate(job->set, use, refitter(job, job->fit.refine, job->fit), options.validation),
      "isotropic", crossValidate(job->set, use, refitter(job, alternative.refine, alternative), options.validation),
      options, true);
  // Judged in rotation and translation, never in pixels: the two models differ in how they weigh the target's
  // distance along the optical axis, which moves its image hardly at all, so the pixels cannot see what the PnP
  // groups give up there, while the hand-eye transform's translation (Eq. 27) counts it like any other direction.
  // The PnP groups are extra freedom of the noise model: they give way as soon as they predict worse by more than
  // camera_noise_check_sigmas standard errors, whatever the margin (where the data have PnP's noise their gain
  // is in the accuracy more than in the held-out error, which the held-out pose's own noise dominates).
  c.kept = !(c.score > 1.0 && c.difference_sigmas > options.camera_noise_check_sigmas);
  const std::string ratio = formatFixed(c.score, 3) + " of one sigma per kind's in rotation and translation (" +
                            predictionSummary(c.validation) + " against " + predictionSummary(c.alternative) + ")";
  c.reason = c.kept ? "kept the camera noise in PnP's terms: it predicts held-out samples at " + ratio
                    : "used one camera sigma per kind: the camera noise in PnP's terms predicts held-out samples at " +
                          ratio + ", worse by " + formatFixed(c.difference_sigmas, 1) + " standard errors (more than " +
                          formatFixed(options.camera_noise_check_sigmas, 1) + ")";
  settle(job, c, &alternative);
  job->result.camera_noise_check = std::move(c);
}

// Eq. 30 cross-validation of the result, the folds refitting with the sigmas estimated on every sample; then
// the refined result against the closed-form one it started from (never worse than the start).
void crossValidateResult(Job* job) {
  const CalibrationOptions& options = job->options;
  if (!options.validation.enabled) return;
  const std::vector<int>& use = job->consensus.inliers;
  const Fit& fit = job->fit;
  job->result.validation = job->validated
                               ? *job->validated
                               : crossValidate(job->set, use, refitter(job, fit.refine, fit), options.validation);
  if (!options.never_worse || fit.refine == Refinement::None ||
      static_cast<int>(use.size()) < options.never_worse_min_samples) {
    return;
  }

  PredictionCheck c =
      judge("refined", *job->result.validation, "closed_form",
            crossValidate(job->set, use, refitter(job, Refinement::None, fit), options.validation), options);
  const std::string refined = toString(fit.refine) + " refinement";
  const std::string ratio = formatFixed(c.score, 3) + " of the closed form's (" + predictionSummary(c.validation) +
                            " against " + predictionSummary(c.alternative) + ")";
  if (c.kept) {
    c.reason = "kept the " + refined + ": it predicts held-out samples at " + ratio;
  } else {
    c.reason = "kept " + options.method + " alone: the " + refined + " predicts held-out samples at " + ratio +
               ", worse by more than " + formatFixed(100 * options.never_worse_margin, 0) + " % and " +
               formatFixed(c.difference_sigmas, 1) + " standard errors";
    CalibrationResult& result = job->result;
    result.parent_T_camera = fit.closed_form;
    result.camera.reset();
    result.camera_right.reset();
    PoseData data;
    data.setup = job->set.setup;
    for (int i : use) {
      data.base_T_effector.push_back(job->set.samples[static_cast<size_t>(i)].base_T_effector);
      data.camera_T_target.push_back(job->set.samples[static_cast<size_t>(i)].camera_T_target);
    }
    result.anchor_T_target = estimateAnchorTTarget(data, result.parent_T_camera);
    // Its uncertainty: the refinement's, widened by how far the two answers are apart (the refined one is within
    // its own covariance of the truth, the closed form within that plus their distance).
    auto widened = [](const std::optional<Uncertainty>& u, const Eigen::Isometry3d& kept,
                      const Eigen::Isometry3d& refined) {
      if (!u) return u;
      Vector6d d;
      d << logSO3(kept.linear() * refined.linear().transpose()), kept.translation() - refined.translation();
      return std::optional<Uncertainty>(makeUncertainty(u->covariance + d * d.transpose(), u->reduced_chi2));
    };
    result.uncertainty = widened(result.uncertainty, fit.closed_form, fit.parent_T_camera);
    if (job->stereo) {
      result.uncertainty_right = widened(result.uncertainty_right, fit.closed_form * *fit.left_T_right,
                                         fit.parent_T_camera * *fit.left_T_right);
    }
    fillResiduals(job);
    result.validation = c.alternative;
    job->warnings.push_back(c.reason + "; its uncertainty is the refinement's widened by the distance between the two");
  }
  job->result.start_check = c;
}

// Warnings that compare the samples with the noise model: the configured one (fixed sigmas), or what the
// estimate says (auto / prior).
void noiseWarnings(Job* job) {
  const CalibrationOptions& options = job->options;
  const Consensus& c = job->consensus;
  const NoiseEstimate& noise = job->result.noise;
  if (noise.mode == SigmaMode::Fixed || job->result.refine == Refinement::None ||
      job->result.refine == Refinement::Motion) {
    // The pose refinement weighs rotation against translation by the sigmas: say so when the data's balance
    // is far from theirs (the median of a 3-vector norm in its own sigmas is about 1.5 for either kind).
    const double ur = c.median_rotation_units, ut = c.median_translation_units;
    if (job->result.refine == Refinement::Pose && ur > 0.0 && ut > 0.0 && std::max(ur / ut, ut / ur) > 3.0) {
      job->warnings.push_back(
          "the residuals are " + formatFixed(ur, 1) + " rotation sigmas but " + formatFixed(ut, 1) +
          " translation sigmas: the configured sigmas' balance of rotation against translation does "
          "not fit these samples, and the pose refinement weighs them by it; set sigmas that "
          "describe the robot and camera, or `sigmas: auto` (config/calibration.yaml)");
    }
    if (c.median_noise_units > options.outliers.threshold) {
      job->warnings.push_back("the samples disagree with each other about " + formatFixed(c.median_noise_units, 0) +
                              " times more than the configured sigmas allow: check the sigmas, the pairing of robot "
                              "and camera poses, and the frames");
    }
    return;
  }
  // With estimated sigmas: the samples against the prior noise model (the defaults with auto, the given sigmas),
  // naming what the data imply instead; and, for given sigmas, each group the data put far from them.
  const bool given = noise.mode == SigmaMode::Prior;
  const double units = medianNoiseUnits(job->set, job->consensus.inliers, job->result.parent_T_camera,
                                        job->result.anchor_T_target, options.refinement.sigmas);
  if (units > options.outliers.threshold) {
    const NoiseSigmas& e = job->result.sigmas;
    job->warnings.push_back(
        "the samples disagree with each other about " + formatFixed(units, 0) + " times more than " +
        (given ? "the given" : "the default") + " sigmas allow; the noise they imply is robot " +
        formatSignificant(e.robot_rotation_deg, 2) + " deg / " + formatSignificant(1000 * e.robot_translation_m, 2) +
        " mm, camera " + formatSignificant(e.camera_rotation_deg, 2) + " deg / " +
        formatSignificant(1000 * e.camera_translation_m, 2) +
        " mm: if the hardware is better than that, check the pairing of robot and camera poses, "
        "and the frames");
  }
  if (!given) return;
  for (int g = 0; g < kNoiseGroups; ++g) {
    const GroupEstimate& e = noise.groups[static_cast<size_t>(g)];
    if (!e.present || !e.determined || !(e.prior > 0.0)) continue;
    const double ratio = e.sigma / e.prior;
    if (ratio > 3.0 || ratio < 1.0 / 3.0) {
      job->warnings.push_back("the residuals put " + toString(static_cast<NoiseGroup>(g)) + " at " +
                              formatSignificant(e.sigma, 3) + " " + unitOf(static_cast<NoiseGroup>(g)) + ", " +
                              formatFixed(ratio, 1) + " times the given " + formatSignificant(e.prior, 3) +
                              ": the given sigmas do not describe these samples");
    }
  }
}

// Poses visited more than once (RevisitOptions): the pose refinement's covariance widened by what the revisit model
// adds to it, the sandwich of the independent weighting (both linearised at the result, so that the refinement's own
// covariance, which agrees with the model's to a few per cent, keeps its exact value when no pose is revisited). The
// right camera's covariance takes the same widening through the rig (its hand-eye part; the extrinsic's is unchanged).
void revisitUncertainty(Job* job) {
  CalibrationResult& result = job->result;
  const RevisitOptions& o = job->options.revisits;
  if (!result.uncertainty || result.refine != Refinement::Pose || !(o.correlation > 0.0)) return;
  try {
    bool estimated = false;
    DesignState state = designStateFromResult(job->set, result);
    const NextPoseOptions model_options = withRevisitModel(NextPoseOptions(), state, o, true, &estimated);
    const InformationModel model(std::move(state), model_options);
    const int used = static_cast<int>(model.state().samples.size());
    if (model.distinctPoses() == used) return;
    const Matrix6d widening = model.equalWeightCovariance() - model.independentCovariance();
    result.uncertainty = makeUncertainty(result.uncertainty->covariance + widening, result.uncertainty->reduced_chi2);
    if (result.uncertainty_right && result.left_T_right) {
      const Matrix6d right = rightHandEyeCovariance(result.parent_T_camera, *result.left_T_right, widening,
                                                    Matrix6d::Zero(), Matrix6d::Zero());
      result.uncertainty_right =
          makeUncertainty(result.uncertainty_right->covariance + right, result.uncertainty_right->reduced_chi2);
    }
    result.noise.notes.push_back(
        std::to_string(used) + " samples at " + std::to_string(model.distinctPoses()) +
        " distinct poses: the covariance counts a revisit as repeating " +
        formatFixed(100.0 * model_options.revisit_correlation, 0) + " % of its pose's error (revisits: " +
        (estimated ? "estimated from the revisits" : "revisits.correlation, too few revisits to estimate it") + ")");
  } catch (const HandEyeError& e) {
    job->warnings.push_back(std::string("revisits: the covariance is the refinement's as it is: ") + e.what());
  }
}

// Setup mistakes (diagnosis.h): reported, with the verdict and the first warning saying so; the result stays the
// reading as given.
void diagnose(Job* job) {
  CalibrationResult& result = job->result;
  result.diagnosis = diagnoseSetup(job->set, job->options, result);
  if (!result.contradicted()) return;
  const std::string what = describeDiagnosis(result.diagnosis);
  result.diagnostics.verdict = "wrong setup: " + what;
  result.diagnostics.warnings.insert(result.diagnostics.warnings.begin(),
                                     "the samples contradict the setup as given, do not use this result: " + what);
}

}  // namespace

CalibrationResult calibrate(const SampleSet& set, const CalibrationOptions& options) {
  const auto t0 = std::chrono::steady_clock::now();
  validateSamples(set, options.rotation_tolerance);
  findSolver(options.method);  // an unknown method fails before any work
  // A symmetric target's samples in the readings the motions agree with; every step after this sees those.
  SampleSet resolved;
  SymmetryResolution symmetry;
  const bool any_marked = std::any_of(set.samples.begin(), set.samples.end(),
                                      [](const Sample& s) { return s.target_T_turned.has_value(); });
  if (any_marked) {
    resolved = set;
    symmetry = resolveSymmetricReadings(&resolved, options.refinement.sigmas, options.outliers, options.motions);
  }
  const SampleSet& samples = any_marked ? resolved : set;
  Job job{samples, options, resultHeader(samples, options), {}, std::nullopt, Consensus(), Fit(), std::nullopt};
  job.result.symmetry = symmetry;
  chooseCameras(&job);
  runConsensus(&job);
  checkGivenExtrinsic(&job);
  job.fit =
      fitSamples(samples, job.consensus.inliers, job.stereo, options, mainFitSettings(&job), &job.result.diagnostics);
  checkCameraModelRefinement(&job);
  checkReprojectionAgainstPose(&job);
  checkCameraNoiseModel(&job);
  chooseInseparableSplits(&job);
  takeFit(&job);
  fillResiduals(&job);
  revisitUncertainty(&job);
  crossValidateResult(&job);
  noiseWarnings(&job);
  CalibrationResult& result = job.result;
  if (const std::string s = describeSubsampling(result.motions, options.motions.max_pairs); !s.empty()) {
    result.subsampled.push_back(s);
  }
  const Consensus& consensus = job.consensus;
  if (consensus.hypotheses_tried > 0 && consensus.subsets_possible > consensus.hypotheses_tried) {
    result.subsampled.push_back("consensus from " + std::to_string(consensus.hypotheses_tried) + " of the " +
                                std::to_string(consensus.subsets_possible) +
                                " 3-sample hypotheses (drawn with a fixed seed until a clean one is almost certain)");
  }
  result.diagnostics.verdict = motionVerdict(result.diagnostics, result.sigmas, result.uncertainty, options.goal);
  if (!result.solver_converged) {
    job.warnings.push_back(options.method + " stopped at its iteration cap (" +
                           std::to_string(result.solver_iterations) + ") before converging");
  }
  result.diagnostics.warnings.insert(result.diagnostics.warnings.end(), job.warnings.begin(), job.warnings.end());
  checkFiniteResult(result);
  diagnose(&job);
  result.solve_time_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  return result;
}

}  // namespace handeye_ata
