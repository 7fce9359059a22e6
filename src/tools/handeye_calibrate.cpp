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

#include "handeye_ata/core/calibration.h"
#include "handeye_ata/core/error.h"
#include "handeye_ata/core/se3.h"
#include "handeye_ata/io/options_io.h"
#include "handeye_ata/io/yaml_io.h"

namespace po = boost::program_options;
using namespace handeye_ata;

namespace {

constexpr double kRadToDeg = 180.0 / M_PI;

std::vector<std::string> expandList(const std::string& value, const std::vector<std::string>& all) {
  if (value == "all") return all;
  return {value};
}

void printResult(const CalibrationResult& r) {
  const Eigen::Quaterniond q = canonicalQuaternion(r.parent_T_camera.linear());
  const Eigen::Vector3d t = r.parent_T_camera.translation();
  std::printf("method %s, refine %s, setup %s\n", r.method.c_str(), toString(r.refine).c_str(),
              toString(r.setup).c_str());
  std::printf("pose of %s in %s:\n", r.child_frame.c_str(), r.parent_frame.c_str());
  std::printf("  translation [x, y, z]      = [%.6f, %.6f, %.6f] m\n", t.x(), t.y(), t.z());
  std::printf("  rotation [qx, qy, qz, qw]  = [%.6f, %.6f, %.6f, %.6f]\n", q.x(), q.y(), q.z(), q.w());
  std::printf("samples %d, motions used %d (left out: %d small rotation, %d near 180 deg)\n", r.samples_used,
              r.motions.used, r.motions.left_out_small_rotation, r.motions.left_out_near_180);
  std::printf("residual RMS %.4f deg, %.4f mm; iterations: solver %d, refine %d; %.2f ms\n", r.rms_rotation_deg,
              r.rms_translation_mm, r.solver_iterations, r.refine_iterations, r.solve_time_ms);
  if (r.uncertainty) {
    const Uncertainty& u = *r.uncertainty;
    std::printf("1-sigma (axes of %s): rotation [%.4f, %.4f, %.4f] deg, translation [%.4f, %.4f, %.4f] mm\n",
                r.parent_frame.c_str(), u.sigma_rotation_deg.x(), u.sigma_rotation_deg.y(), u.sigma_rotation_deg.z(),
                u.sigma_translation_mm.x(), u.sigma_translation_mm.y(), u.sigma_translation_mm.z());
  }
  std::printf("motion axis spread %.1f deg, largest rotation %.1f deg, largest translation %.1f mm\n",
              r.diagnostics.axis_spread_deg, r.diagnostics.max_rotation_deg, r.diagnostics.max_translation_mm);
  for (const auto& w : r.diagnostics.warnings) std::printf("warning: %s\n", w.c_str());
}

}  // namespace

int main(int argc, char** argv) {
  // Built-in defaults; a --config file replaces them, and flags given on the command line win over both.
  const CalibrationOptions defaults;
  CalibrationOptions cli = defaults;
  std::string samples_path, method, refine, pairs, output, truth_path, config_path, stereo;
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
     "none|motion|pose|all: motion = Eq. 18 over motions, pose = errors-in-variables maximum likelihood")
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
    ("sigma-robot-rotation-deg", po::value(&cli.refinement.sigmas.robot_rotation_deg)
       ->default_value(defaults.refinement.sigmas.robot_rotation_deg), "pose refinement: robot rotation noise (deg)")
    ("sigma-robot-translation-m", po::value(&cli.refinement.sigmas.robot_translation_m)
       ->default_value(defaults.refinement.sigmas.robot_translation_m), "pose refinement: robot translation noise (m)")
    ("sigma-camera-rotation-deg", po::value(&cli.refinement.sigmas.camera_rotation_deg)
       ->default_value(defaults.refinement.sigmas.camera_rotation_deg), "pose refinement: camera rotation noise (deg)")
    ("sigma-camera-translation-m", po::value(&cli.refinement.sigmas.camera_translation_m)
       ->default_value(defaults.refinement.sigmas.camera_translation_m), "pose refinement: camera translation noise (m)");
  // clang-format on

  po::variables_map vm;
  try {
    po::store(po::parse_command_line(argc, argv, desc), vm);
    po::notify(vm);
  } catch (const po::error& e) {
    std::cerr << "handeye_calibrate: " << e.what() << " (see --help)\n";
    return 2;
  }
  if (vm.count("help")) {
    std::cout << desc << "\n";
    return 0;
  }
  if (samples_path.empty()) {
    std::cerr << "handeye_calibrate: --samples FILE is required (see --help)\n";
    return 2;
  }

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
    if (given("pairs") || config_path.empty()) options.motions.pairing = parsePairing(pairs);
    if (given("stereo") || config_path.empty()) options.stereo = parseStereoMode(stereo);
    if (!given("method") && !config_path.empty()) method = options.method;
    if (!given("refine") && !config_path.empty()) refine = toString(options.refine);

    const SampleSet set = loadSamples(samples_path);
    std::optional<ResultFile> truth;
    if (!truth_path.empty()) truth = loadResult(truth_path);

    const std::vector<std::string> methods = expandList(method, solverNames());
    const std::vector<std::string> refines = expandList(refine, {"none", "motion", "pose"});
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
    std::printf(" %6s %9s\n", "iters", "time_ms");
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
          std::printf(" %6d %9.2f\n", result.solver_iterations + result.refine_iterations, result.solve_time_ms);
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
