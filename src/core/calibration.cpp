#include "handeye_ata/core/calibration.h"

#include <Eigen/Eigenvalues>
#include <chrono>
#include <cmath>
#include <sstream>

#include "handeye_ata/core/error.h"
#include "handeye_ata/core/se3.h"

namespace handeye_ata {

namespace {
constexpr double kRadToDeg = 180.0 / M_PI;

std::string fmt(double v, int precision = 2) {
  std::ostringstream s;
  s.setf(std::ios::fixed);
  s.precision(precision);
  s << v;
  return s.str();
}

void checkPose(const Eigen::Isometry3d& T, const std::string& what, double tolerance) {
  if (!isFinite(T)) throw HandEyeError(what + " has a NaN or infinite value");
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
  }
  if (set.left_T_right) checkPose(*set.left_T_right, "stereo extrinsic", rotation_tolerance);
}

MotionDiagnostics diagnoseMotions(const std::vector<Motion>& motions) {
  MotionDiagnostics d;
  // Scatter of the robot rotation axes weighted by the squared angle (large rotations have reliable
  // axes); sign-free because n n^T = (-n)(-n)^T. The spread is the angle whose sine squared is the ratio
  // of the second to the first principal value.
  Eigen::Matrix3d S = Eigen::Matrix3d::Zero();
  for (const auto& m : motions) {
    const Eigen::Vector3d w = logSO3(m.B.linear());
    S += w * w.transpose();
    d.max_rotation_deg = std::max(d.max_rotation_deg, w.norm() * kRadToDeg);
    d.max_translation_mm = std::max(d.max_translation_mm, m.B.translation().norm() * 1000.0);
  }
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(S);
  const Eigen::Vector3d l = eig.eigenvalues();  // ascending
  if (l(2) > 0.0) {
    d.axis_spread_deg = std::asin(std::min(1.0, std::sqrt(std::max(0.0, l(1) / l(2))))) * kRadToDeg;
  }
  if (d.axis_spread_deg < 10.0) {
    d.warnings.push_back("rotation axes span only one direction (spread " + fmt(d.axis_spread_deg, 1) +
                         " deg): rotate about at least two different axes");
  }
  if (d.max_rotation_deg < 5.0) {
    d.warnings.push_back("largest motion rotation is " + fmt(d.max_rotation_deg, 1) +
                         " deg: small rotations make the translation poorly determined");
  }
  return d;
}

void computeResiduals(const SampleSet& set, const Eigen::Isometry3d& parent_T_camera, CalibrationResult* result) {
  std::vector<Eigen::Isometry3d> estimates;
  for (const auto& s : set.samples) {
    estimates.push_back(anchorTParent(set.setup, s.base_T_effector) * parent_T_camera * s.camera_T_target);
  }
  const Eigen::Isometry3d mean = meanPose(estimates);
  result->residuals.clear();
  double sr = 0.0, st = 0.0;
  for (size_t i = 0; i < estimates.size(); ++i) {
    const Eigen::Isometry3d d = mean.inverse() * estimates[i];
    SampleResidual r;
    r.index = static_cast<int>(i);
    r.rotation_deg = rotationAngle(d.linear()) * kRadToDeg;
    r.translation_mm = d.translation().norm() * 1000.0;
    sr += r.rotation_deg * r.rotation_deg;
    st += r.translation_mm * r.translation_mm;
    result->residuals.push_back(r);
  }
  const double n = std::max<size_t>(1, estimates.size());
  result->rms_rotation_deg = std::sqrt(sr / n);
  result->rms_translation_mm = std::sqrt(st / n);
}

CalibrationResult calibrate(const SampleSet& set, const CalibrationOptions& options) {
  const auto t0 = std::chrono::steady_clock::now();
  validateSamples(set, options.rotation_tolerance);
  const SolverFunction& solve = findSolver(options.method);
  if (options.stereo == StereoMode::On) {
    // The stereo formulation (Eqs. 19-24) is not part of this build yet; say so rather than run mono.
    throw HandEyeError("stereo calibration (--stereo on) is not available yet; use auto or off");
  }

  std::vector<Eigen::Isometry3d> anchor_T_parent, camera_T_target;
  for (const auto& s : set.samples) {
    anchor_T_parent.push_back(anchorTParent(set.setup, s.base_T_effector));
    camera_T_target.push_back(s.camera_T_target);
  }
  const MotionSet motions = buildMotions(anchor_T_parent, camera_T_target, options.motions);

  CalibrationResult result;
  result.setup = set.setup;
  result.parent_frame = parentFrame(set);
  result.child_frame = set.frames.camera;
  result.anchor_frame = set.setup == Setup::EyeInHand ? set.frames.robot_base : set.frames.robot_effector;
  result.method = options.method;
  result.refine = options.refine;
  result.samples_used = static_cast<int>(set.samples.size());
  result.motions = motions.stats;

  if (motions.motions.size() < 2) {
    throw HandEyeError("only " + std::to_string(motions.motions.size()) + " of " +
                       std::to_string(motions.stats.candidates) + " motions are usable (" +
                       std::to_string(motions.stats.left_out_small_rotation) + " rotate less than " +
                       fmt(options.motions.min_rotation_deg, 1) + " deg, " +
                       std::to_string(motions.stats.left_out_near_180) + " near 180 deg): need at least 2");
  }
  result.diagnostics = diagnoseMotions(motions.motions);
  if (result.diagnostics.axis_spread_deg < options.min_axis_spread_deg) {
    throw HandEyeError("all motion rotation axes are parallel (spread " + fmt(result.diagnostics.axis_spread_deg, 2) +
                       " deg < " + fmt(options.min_axis_spread_deg, 2) +
                       " deg): the rotation about that axis and the translation along it cannot be "
                       "determined; rotate the robot about at least two different axes");
  }

  SolverOptions solver_options = options.solver;
  if (options.method == "ata" && options.ata_init != "identity") {
    if (options.ata_init == "ata") throw HandEyeError("ata_init must be identity or another method than ata");
    solver_options.initial_camera_T_parent = findSolver(options.ata_init)(motions.motions, solver_options).camera_T_parent;
  }
  const SolverOutput solved = solve(motions.motions, solver_options);
  if (!isFinite(solved.camera_T_parent)) {
    throw HandEyeError(options.method + " produced a non-finite transform (degenerate motions?)");
  }
  result.solver_iterations = solved.iterations;
  result.solver_converged = solved.converged;
  Eigen::Isometry3d parent_T_camera = solved.camera_T_parent.inverse();

  PoseData data;
  data.setup = set.setup;
  data.base_T_effector.reserve(set.samples.size());
  for (const auto& s : set.samples) data.base_T_effector.push_back(s.base_T_effector);
  data.camera_T_target = camera_T_target;

  if (options.refine != Refinement::None) {
    const RefineOutput refined = options.refine == Refinement::Motion
                                     ? refineMotion(motions.motions, parent_T_camera, options.refinement)
                                     : refinePose(data, parent_T_camera, std::nullopt, options.refinement);
    parent_T_camera = refined.parent_T_camera;
    if (refined.covariance) result.uncertainty = makeUncertainty(*refined.covariance, refined.reduced_chi2);
    result.refine_iterations = refined.iterations;
    result.refine_initial_cost = refined.initial_cost;
    result.refine_final_cost = refined.final_cost;
  }
  result.sigmas = options.refinement.sigmas;
  result.parent_T_camera = parent_T_camera;
  result.anchor_T_target = estimateAnchorTTarget(data, parent_T_camera);
  computeResiduals(set, parent_T_camera, &result);
  if (!result.solver_converged) {
    result.diagnostics.warnings.push_back(options.method + " stopped at its iteration cap (" +
                                          std::to_string(result.solver_iterations) + ") before converging");
  }
  result.solve_time_ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  return result;
}

}  // namespace handeye_ata
