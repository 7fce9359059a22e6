// handeye_calibrate: solve a samples file offline, no ROS master needed.
#include <boost/program_options.hpp>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "command_line.h"
#include "handeye_ata/pipeline/calibration.h"
#include "handeye_ata/core/error.h"
#include "handeye_ata/core/se3.h"
#include "handeye_ata/io/options_io.h"
#include "handeye_ata/io/yaml_io.h"

namespace po = boost::program_options;
using namespace handeye_ata;

namespace {

std::vector<std::string> expandList(const std::string& value, const std::vector<std::string>& all) {
  if (value == "all") return all;
  return {value};
}

void printPose(const char* what, const std::string& child, const std::string& parent, const Eigen::Isometry3d& T) {
  const Eigen::Quaterniond q = canonicalQuaternion(T.linear());
  const Eigen::Vector3d t = T.translation();
  std::printf("%s%s in %s:\n", what, child.c_str(), parent.c_str());
  std::printf("  translation [x, y, z]      = [%.6f, %.6f, %.6f] m\n", t.x(), t.y(), t.z());
  std::printf("  rotation [qx, qy, qz, qw]  = [%.6f, %.6f, %.6f, %.6f]\n", q.x(), q.y(), q.z(), q.w());
}

void printUncertainty(const char* label, const std::string& frame, const Uncertainty& u) {
  std::printf("1-sigma%s (axes of %s): rotation [%.4f, %.4f, %.4f] deg, translation [%.4f, %.4f, %.4f] mm\n", label,
              frame.c_str(), u.sigma_rotation_deg.x(), u.sigma_rotation_deg.y(), u.sigma_rotation_deg.z(),
              u.sigma_translation_mm.x(), u.sigma_translation_mm.y(), u.sigma_translation_mm.z());
}

void printNoise(const CalibrationResult& r) {
  const NoiseEstimate& n = r.noise;
  std::printf("noise (sigmas %s%s):\n", toString(n.mode).c_str(),
              n.mode == SigmaMode::Fixed ? ""
                                         : (", " + std::to_string(n.iterations) + " iterations" +
                                            (n.converged ? "" : ", not converged")).c_str());
  for (int g = 0; g < kNoiseGroups; ++g) {
    const NoiseGroup group = static_cast<NoiseGroup>(g);
    const GroupEstimate& e = n[group];
    if (!e.present) continue;
    const bool length = unitOf(group) == "m";
    const double value = length ? e.sigma * 1000.0 : e.sigma;
    const std::string unit = length ? "mm" : unitOf(group);
    std::string how = n.mode == SigmaMode::Fixed ? "fixed"
                      : std::isfinite(e.relative_uncertainty)
                          ? "+-" + std::to_string(static_cast<int>(std::lround(100.0 * e.relative_uncertainty))) + " %"
                          : "not determined";
    if (!e.note.empty() && e.note != "fixed") how += ", " + e.note;
    std::printf("  %-24s %10.4f %-3s (%s)\n", toString(group).c_str(), value, unit.c_str(), how.c_str());
  }
  for (const auto& note : n.notes) std::printf("  note: %s\n", note.c_str());
}

void printResult(const CalibrationResult& r) {
  std::printf("method %s, refine %s, setup %s, %s\n", r.method.c_str(), toString(r.refine).c_str(),
              toString(r.setup).c_str(), r.stereo ? "stereo (Algorithm 2)" : "mono");
  printPose("pose of ", r.child_frame, r.parent_frame, r.parent_T_camera);
  if (r.parent_T_camera_right) {
    printPose("pose of the right camera ", r.child_frame_right, r.parent_frame, *r.parent_T_camera_right);
    const Eigen::Vector3d t = r.left_T_right->translation();
    std::printf("stereo extrinsic (%s%s): baseline [%.6f, %.6f, %.6f] m\n", r.stereo_extrinsic_source.c_str(),
                r.refine == Refinement::Pose || r.refine == Refinement::Reprojection ? ", refined" : "", t.x(), t.y(),
                t.z());
    if (r.stereo_check) {
      std::printf("stereo extrinsic vs the samples: %.3f mm, %.3f deg (%s)\n", r.stereo_check->translation_mm,
                  r.stereo_check->rotation_deg, r.stereo_check->consistent ? "consistent" : "INCONSISTENT");
    }
  }
  std::printf("samples %d of %d, motions used %d (left out: %d small rotation, %d near 180 deg)\n", r.samples_used,
              r.samples_total, r.motions.used, r.motions.left_out_small_rotation, r.motions.left_out_near_180);
  for (const auto& x : r.rejected) {
    std::printf("rejected sample %d: %.4f deg, %.4f mm from the consensus\n", x.index, x.rotation_deg, x.translation_mm);
  }
  if (!r.consensus_note.empty() && r.consensus_note != "off") std::printf("consensus: %s\n", r.consensus_note.c_str());
  std::printf("residual RMS %.4f deg, %.4f mm; iterations: solver %d, refine %d; %.2f ms\n", r.rms_rotation_deg,
              r.rms_translation_mm, r.solver_iterations, r.refine_iterations, r.solve_time_ms);
  if (r.stereo) {
    std::printf("right camera residual RMS %.4f deg, %.4f mm\n", r.rms_right_rotation_deg, r.rms_right_translation_mm);
  }
  if (r.refine == Refinement::Pose || r.refine == Refinement::Reprojection) printNoise(r);
  if (r.uncertainty) printUncertainty("", r.parent_frame, *r.uncertainty);
  if (r.uncertainty_right) printUncertainty(" right camera", r.parent_frame, *r.uncertainty_right);
  if (r.validation) {
    const Validation& v = *r.validation;
    std::printf("validation (Eq. 30, %s, %d predictions): median %.4f deg, %.4f mm; mean %.4f deg, %.4f mm", v.scheme.c_str(),
                static_cast<int>(v.predictions.size()), v.median_rotation_deg, v.median_translation_mm,
                v.mean_rotation_deg, v.mean_translation_mm);
    if (v.median_pixels) std::printf("; median %.3f px", *v.median_pixels);
    std::printf("\n");
  }
  if (r.start_check) std::printf("never worse than the start: %s\n", r.start_check->reason.c_str());
  std::printf("motion axis spread %.1f deg, largest rotation %.1f deg, largest translation %.1f mm\n",
              r.diagnostics.axis_spread_deg, r.diagnostics.max_rotation_deg, r.diagnostics.max_translation_mm);
  std::printf("verdict: %s\n", r.diagnostics.verdict.c_str());
  for (const auto& w : r.diagnostics.warnings) std::printf("warning: %s\n", w.c_str());
}

}  // namespace

int main(int argc, char** argv) {
  // Built-in defaults; a --config file replaces them, and flags given on the command line win over both.
  const CalibrationOptions defaults;
  CalibrationOptions cli = defaults;
  std::string samples_path, method, refine, pairs, output, truth_path, config_path, stereo, robust_loss, sigma_mode;
  bool reject_outliers = defaults.outliers.reject, validation = defaults.validation.enabled;
  bool never_worse = defaults.never_worse;
  po::options_description desc(
      "handeye_calibrate: hand-eye calibration of a samples file (format handeye_ata/samples-1).\n"
      "Usage: handeye_calibrate --samples FILE [options]\n\nOptions");
  // clang-format off
  desc.add_options()
    ("help,h", "print this help and exit")
    ("samples,s", po::value(&samples_path), "samples file (required)")
    ("config,c", po::value(&config_path), "solver settings file (see config/calibration.yaml); flags override it")
    ("method,m", po::value(&method)->default_value(defaults.method), "ata|idq|tsai|park|daniilidis|all")
    ("refine,r", po::value(&refine)->default_value(toString(defaults.refine)),
     "auto|none|motion|pose|reprojection|all: motion = Eq. 18 over motions, pose = errors-in-variables maximum "
     "likelihood over the poses, reprojection = the same over every corner (needs corners, camera_info and "
     "target_points), auto = reprojection when the samples allow it, else pose")
    ("stereo", po::value(&stereo)->default_value(toString(defaults.stereo)),
     "auto|on|off: use the right camera (auto = when every sample has a right-camera pose)")
    ("pairs,p", po::value(&pairs)->default_value(toString(defaults.motions.pairing)), "motion pairing: consecutive|all")
    ("output,o", po::value(&output),
     "write the result file here (with --method/--refine all: the first row's result)")
    ("ground-truth", po::value(&truth_path),
     "a result file holding the true transform: adds error columns (Eqs. 27-29)")
    ("ata-init", po::value(&cli.ata_init)->default_value(defaults.ata_init), "ATA start: identity or a method name")
    ("ata-tolerance", po::value(&cli.solver.ata_tolerance)->default_value(defaults.solver.ata_tolerance),
     "ATA convergence tolerance")
    ("ata-stable-iterations", po::value(&cli.solver.ata_stable_iterations)->default_value(defaults.solver.ata_stable_iterations),
     "ATA: consecutive iterations below the tolerance to stop")
    ("ata-max-iterations", po::value(&cli.solver.ata_max_iterations)->default_value(defaults.solver.ata_max_iterations),
     "ATA iteration cap")
    ("min-rotation-deg", po::value(&cli.motions.min_rotation_deg)->default_value(defaults.motions.min_rotation_deg),
     "leave out motions rotating less than this")
    ("max-rotation-deg", po::value(&cli.motions.max_rotation_deg)->default_value(defaults.motions.max_rotation_deg),
     "leave out motions rotating more than this (near 180 deg)")
    ("min-axis-spread-deg", po::value(&cli.min_axis_spread_deg)->default_value(defaults.min_axis_spread_deg),
     "fail when the motions' rotation axes spread less than this")
    ("sigmas", po::value(&sigma_mode)->default_value(toString(defaults.refinement.noise.mode)),
     "auto|prior|fixed: estimate the noise from the residuals starting at the defaults (auto) or at the --sigma-* "
     "values (prior), or use the --sigma-* values as they are (fixed); a --sigma-* flag alone means prior")
    ("sigma-robot-rotation-deg", po::value(&cli.refinement.sigmas.robot_rotation_deg)
       ->default_value(defaults.refinement.sigmas.robot_rotation_deg), "pose refinement: robot rotation noise (deg)")
    ("sigma-robot-translation-m", po::value(&cli.refinement.sigmas.robot_translation_m)
       ->default_value(defaults.refinement.sigmas.robot_translation_m), "pose refinement: robot translation noise (m)")
    ("sigma-camera-rotation-deg", po::value(&cli.refinement.sigmas.camera_rotation_deg)
       ->default_value(defaults.refinement.sigmas.camera_rotation_deg), "pose refinement: camera rotation noise (deg)")
    ("sigma-camera-translation-m", po::value(&cli.refinement.sigmas.camera_translation_m)
       ->default_value(defaults.refinement.sigmas.camera_translation_m), "pose refinement: camera translation noise (m)")
    ("sigma-stereo-rotation-deg", po::value(&cli.refinement.sigmas.stereo_rotation_deg)
       ->default_value(defaults.refinement.sigmas.stereo_rotation_deg), "stereo extrinsic rotation accuracy (deg)")
    ("sigma-stereo-translation-m", po::value(&cli.refinement.sigmas.stereo_translation_m)
       ->default_value(defaults.refinement.sigmas.stereo_translation_m), "stereo extrinsic translation accuracy (m)")
    ("sigma-camera-covariance-scale", po::value(&cli.refinement.sigmas.camera_covariance_scale)
       ->default_value(defaults.refinement.sigmas.camera_covariance_scale),
     "factor on the samples' camera_covariance (unitless)")
    ("sigma-pixel-px", po::value(&cli.refinement.sigmas.pixel_px)->default_value(defaults.refinement.sigmas.pixel_px),
     "reprojection refinement: corner noise per image axis (px)")
    ("robust-loss", po::value(&robust_loss)->default_value(toString(defaults.refinement.loss)),
     "refinement loss: none|huber|cauchy")
    ("robust-scale", po::value(&cli.refinement.loss_scale)->default_value(defaults.refinement.loss_scale),
     "where the robust loss stops being quadratic, per residual component (sigmas for pose)")
    ("reject-outliers", po::value(&reject_outliers)->default_value(defaults.outliers.reject),
     "consensus step: leave out samples that disagree with the rest (true|false)")
    ("outlier-threshold", po::value(&cli.outliers.threshold)->default_value(defaults.outliers.threshold),
     "consensus: outlier beyond this many median distances")
    ("validate", po::value(&validation)->default_value(defaults.validation.enabled),
     "Eq. 30 cross-validation of held-out samples (true|false)")
    ("never-worse", po::value(&never_worse)->default_value(defaults.never_worse),
     "keep the closed-form result when the refined one predicts held-out samples worse (true|false)");
  // clang-format on

  po::variables_map vm;
  if (const auto code = tools::parseCommandLine(argc, argv, "handeye_calibrate", desc, vm)) return *code;
  if (samples_path.empty()) return tools::usageError("handeye_calibrate", "--samples FILE is required");

  const auto given = [&](const char* name) { return vm.count(name) && !vm[name].defaulted(); };
  try {
    CalibrationOptions options = config_path.empty() ? defaults : loadCalibrationOptions(config_path);
    if (given("ata-init")) options.ata_init = cli.ata_init;
    if (given("ata-tolerance")) options.solver.ata_tolerance = cli.solver.ata_tolerance;
    if (given("ata-stable-iterations")) options.solver.ata_stable_iterations = cli.solver.ata_stable_iterations;
    if (given("ata-max-iterations")) options.solver.ata_max_iterations = cli.solver.ata_max_iterations;
    if (given("min-rotation-deg")) options.motions.min_rotation_deg = cli.motions.min_rotation_deg;
    if (given("max-rotation-deg")) options.motions.max_rotation_deg = cli.motions.max_rotation_deg;
    if (given("min-axis-spread-deg")) options.min_axis_spread_deg = cli.min_axis_spread_deg;
    NoiseSigmas& sig = options.refinement.sigmas;
    if (given("sigma-robot-rotation-deg")) sig.robot_rotation_deg = cli.refinement.sigmas.robot_rotation_deg;
    if (given("sigma-robot-translation-m")) sig.robot_translation_m = cli.refinement.sigmas.robot_translation_m;
    if (given("sigma-camera-rotation-deg")) sig.camera_rotation_deg = cli.refinement.sigmas.camera_rotation_deg;
    if (given("sigma-camera-translation-m")) sig.camera_translation_m = cli.refinement.sigmas.camera_translation_m;
    if (given("sigma-stereo-rotation-deg")) sig.stereo_rotation_deg = cli.refinement.sigmas.stereo_rotation_deg;
    if (given("sigma-stereo-translation-m")) sig.stereo_translation_m = cli.refinement.sigmas.stereo_translation_m;
    if (given("sigma-camera-covariance-scale")) {
      sig.camera_covariance_scale = cli.refinement.sigmas.camera_covariance_scale;
    }
    if (given("sigma-pixel-px")) sig.pixel_px = cli.refinement.sigmas.pixel_px;
    bool any_sigma = false;
    for (const char* f : {"sigma-robot-rotation-deg", "sigma-robot-translation-m", "sigma-camera-rotation-deg",
                          "sigma-camera-translation-m", "sigma-stereo-rotation-deg", "sigma-stereo-translation-m",
                          "sigma-camera-covariance-scale", "sigma-pixel-px"}) {
      any_sigma |= given(f);
    }
    if (given("sigmas")) {
      options.refinement.noise.mode = parseSigmaMode(sigma_mode);
    } else if (any_sigma && options.refinement.noise.mode == SigmaMode::Auto) {
      options.refinement.noise.mode = SigmaMode::Prior;
    }
    if (given("never-worse")) options.never_worse = never_worse;
    if (given("robust-loss")) options.refinement.loss = parseRobustLoss(robust_loss);
    if (given("robust-scale")) options.refinement.loss_scale = cli.refinement.loss_scale;
    if (given("reject-outliers")) options.outliers.reject = reject_outliers;
    if (given("outlier-threshold")) options.outliers.threshold = cli.outliers.threshold;
    if (given("validate")) options.validation.enabled = validation;
    if (given("pairs") || config_path.empty()) options.motions.pairing = parsePairing(pairs);
    if (given("stereo") || config_path.empty()) options.stereo = parseStereoMode(stereo);
    if (!given("method") && !config_path.empty()) method = options.method;
    if (!given("refine") && !config_path.empty()) refine = toString(options.refine);

    const SampleSet set = loadSamples(samples_path);
    std::optional<ResultFile> truth;
    if (!truth_path.empty()) truth = loadResult(truth_path);

    const std::vector<std::string> methods = expandList(method, solverNames());
    bool corners = set.camera_info && !set.target_points.empty();
    for (const auto& s : set.samples) corners = corners && !s.corners.empty();
    std::vector<std::string> all_refinements = {"none", "motion", "pose"};
    if (corners) all_refinements.push_back("reprojection");
    const std::vector<std::string> refines = expandList(refine, all_refinements);
    for (const auto& m : methods) findSolver(m);
    for (const auto& r : refines) parseRefinement(r);

    if (methods.size() == 1 && refines.size() == 1) {
      options.method = methods[0];
      options.refine = parseRefinement(refines[0]);
      const CalibrationResult result = calibrate(set, options);
      printResult(result);
      if (truth) {
        const PoseError e = poseError(result.parent_T_camera, truth->parent_T_child);
        std::printf("error against ground truth: %.4f deg, %.4f mm\n", e.rotation_rad * kRadToDeg,
                    e.translation * 1000.0);
      }
      if (!output.empty()) {
        saveResult(output, result);
        std::printf("result written to %s\n", output.c_str());
      }
      return 0;
    }

    std::printf("%-11s %-7s %12s %12s", "method", "refine", "rms_rot_deg", "rms_trans_mm");
    if (truth) std::printf(" %12s %12s", "err_rot_deg", "err_trans_mm");
    std::printf(" %11s %10s %4s %6s %9s\n", "val_rot_deg", "val_mm", "rej", "iters", "time_ms");
    bool first = true;
    for (const auto& m : methods) {
      for (const auto& r : refines) {
        options.method = m;
        options.refine = parseRefinement(r);
        std::printf("%-11s %-7s", m.c_str(), r.c_str());
        try {
          const CalibrationResult result = calibrate(set, options);
          std::printf(" %12.4f %12.4f", result.rms_rotation_deg, result.rms_translation_mm);
          if (truth) {
            const PoseError e = poseError(result.parent_T_camera, truth->parent_T_child);
            std::printf(" %12.4f %12.4f", e.rotation_rad * kRadToDeg, e.translation * 1000.0);
          }
          if (result.validation) {
            std::printf(" %11.4f %10.4f", result.validation->median_rotation_deg, result.validation->median_translation_mm);
          } else {
            std::printf(" %11s %10s", "-", "-");
          }
          std::printf(" %4d %6d %9.2f\n", static_cast<int>(result.rejected.size()),
                      result.solver_iterations + result.refine_iterations, result.solve_time_ms);
          if (first && !output.empty()) {
            saveResult(output, result);
            std::printf("  (result of this row written to %s)\n", output.c_str());
          }
        } catch (const HandEyeError& e) {
          std::printf("  failed: %s\n", e.what());
        }
        first = false;
      }
    }
    return 0;
  } catch (const HandEyeError& e) {
    std::cerr << "handeye_calibrate: error: " << e.what() << "\n";
    return 1;
  }
}
