// handeye_calibrate: solve a samples file offline, no ROS master needed.
#include <boost/program_options.hpp>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <map>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "command_line.h"
#include "handeye_ata/core/error.h"
#include "handeye_ata/core/se3.h"
#include "handeye_ata/core/text.h"
#include "handeye_ata/io/options_io.h"
#include "handeye_ata/io/yaml_io.h"
#include "handeye_ata/pipeline/calibration.h"
#include "quiet_logging.h"

namespace po = boost::program_options;
using namespace handeye_ata;

namespace {

constexpr const char* kProgram = "handeye_calibrate";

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
  std::printf(
      "noise (sigmas %s%s):\n", toString(n.mode).c_str(),
      n.mode == SigmaMode::Fixed
          ? ""
          : (", " + std::to_string(n.iterations) + " iterations" + (n.converged ? "" : ", not converged")).c_str());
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

// The setup mistakes the samples show, with the evidence and the fix (or what the search did).
void printRefinedCamera(const char* which, const RefinedCamera& c) {
  const Eigen::Matrix3d& K = c.refined.K;
  const auto d = [&](size_t k) { return k < c.refined.D.size() ? c.refined.D[k] : 0.0; };
  std::printf(
      "%scamera model refined with the hand-eye transform: fx %.2f, fy %.2f, cx %.2f, cy %.2f px, k1 %.4f, "
      "k2 %.4f (file: fx %.2f, fy %.2f, cx %.2f, cy %.2f); it moves the image corners by up to %.2f px\n",
      which, K(0, 0), K(1, 1), K(0, 2), K(1, 2), d(0), d(1), c.given.K(0, 0), c.given.K(1, 1), c.given.K(0, 2),
      c.given.K(1, 2), c.max_corner_shift_px);
}

void printDiagnosis(const Diagnosis& d) {
  if (d.causes.empty() && !d.note.empty()) std::printf("setup diagnosis: no mistake found; %s\n", d.note.c_str());
  for (const DiagnosedCause& c : d.causes) {
    std::string also;
    for (const auto& a : c.same_as) also += " or " + a;
    std::printf("DIAGNOSIS: %s%s: %s\n", c.cause.c_str(), also.c_str(), c.summary.c_str());
    const auto figures = [](const std::vector<Figure>& f) {
      std::string out;
      for (const Figure& x : f) out += (out.empty() ? "" : ", ") + x.first + " " + formatSignificant(x.second, 4);
      return out;
    };
    std::printf("  as given:  %s\n  re-read:   %s\n", figures(c.given).c_str(), figures(c.reread).c_str());
    for (const auto& f : c.fix) std::printf("  fix: %s\n", f.c_str());
  }
}

// Exit code 3 and one line on stderr when the samples contradict the setup (the result, when written, says so).
int contradictionExit(const CalibrationResult& r, const std::string& output) {
  if (!r.contradicted()) return 0;
  std::cerr << kProgram << ": the samples contradict the setup: " << tools::oneLine(describeDiagnosis(r.diagnosis))
            << (output.empty() ? "" : " (the result written to " + output + " is marked so: do not use it)") << "\n";
  return 3;
}

// The checks by Eq. 30 that chose between two results, and the camera models refined with the hand-eye transform.
void printChecks(const CalibrationResult& r) {
  if (r.camera_model_check) std::printf("camera model: %s\n", r.camera_model_check->reason.c_str());
  for (const auto* c : {&r.camera, &r.camera_right}) {
    if (!*c) continue;
    printRefinedCamera(c == &r.camera ? "" : "right ", **c);
  }
  if (r.refinement_check) std::printf("pixels against poses: %s\n", r.refinement_check->reason.c_str());
  if (r.start_check) std::printf("never worse than the start: %s\n", r.start_check->reason.c_str());
  if (r.camera_noise_check) std::printf("camera noise model: %s\n", r.camera_noise_check->reason.c_str());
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
  for (const auto& s : r.subsampled) std::printf("subsampled: %s\n", s.c_str());
  for (const auto& x : r.rejected) {
    std::printf("rejected sample %d: %.4f deg, %.4f mm from the consensus\n", x.index, x.rotation_deg,
                x.translation_mm);
  }
  if (!r.consensus_note.empty() && r.consensus_note != "off") std::printf("consensus: %s\n", r.consensus_note.c_str());
  if (!r.symmetry.note.empty()) std::printf("symmetric target: %s\n", r.symmetry.note.c_str());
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
    std::printf("validation (Eq. 30, %s, %d predictions): median %.4f deg, %.4f mm; mean %.4f deg, %.4f mm",
                v.scheme.c_str(), static_cast<int>(v.predictions.size()), v.median_rotation_deg,
                v.median_translation_mm, v.mean_rotation_deg, v.mean_translation_mm);
    if (v.median_pixels) std::printf("; median %.3f px", *v.median_pixels);
    std::printf("\n");
  }
  printChecks(r);
  std::printf("motion axis spread %.1f deg, largest rotation %.1f deg, largest translation %.1f mm\n",
              r.diagnostics.axis_spread_deg, r.diagnostics.max_rotation_deg, r.diagnostics.max_translation_mm);
  std::printf("verdict: %s\n", r.diagnostics.verdict.c_str());
  for (const auto& w : r.diagnostics.warnings) std::printf("warning: %s\n", w.c_str());
  printDiagnosis(r.diagnosis);
}

// Short names of the most used settings' flags.
const std::map<std::string, std::string> kShortFlags = {{"method", "m"}, {"refine", "r"}, {"pairs", "p"}};

// --method and --refine also take `all`: every method (refinement), one row each.
std::string flagHelp(const OptionSpec& spec, const CalibrationOptions& defaults) {
  std::string help = spec.help;
  if (spec.key == "method") help += "|all (one row per method)";
  if (spec.key == "refine") help += "; all: one row per refinement";
  return help + " (default " + spec.show(defaults) + ")";
}

// The calibration of every method x refinement row; the first row that succeeds is written to `output`. Returns
// the exit code: 3 when the samples contradict the setup of that row (an error, 1, when every row failed).
int runTable(const SampleSet& set, CalibrationOptions options, const std::vector<std::string>& methods,
             const std::vector<std::string>& refines, const std::optional<ResultFile>& truth,
             const std::string& output) {
  std::printf("%-11s %-7s %12s %12s", "method", "refine", "rms_rot_deg", "rms_trans_mm");
  if (truth) std::printf(" %12s %12s", "err_rot_deg", "err_trans_mm");
  std::printf(" %11s %10s %4s %6s %9s\n", "val_rot_deg", "val_mm", "rej", "iters", "time_ms");
  int succeeded = 0, first_exit = 0;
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
          std::printf(" %11.4f %10.4f", result.validation->median_rotation_deg,
                      result.validation->median_translation_mm);
        } else {
          std::printf(" %11s %10s", "-", "-");
        }
        std::printf(" %4d %6d %9.2f\n", static_cast<int>(result.rejected.size()),
                    result.solver_iterations + result.refine_iterations, result.solve_time_ms);
        if (succeeded++ == 0) {
          if (!output.empty()) {
            saveResult(output, result);
            std::printf("  (result of this row written to %s)\n", output.c_str());
          }
          printDiagnosis(result.diagnosis);
          first_exit = contradictionExit(result, output);
        }
      } catch (const HandEyeError& e) {
        std::printf("  failed: %s\n", tools::oneLine(e.what()).c_str());
      }
    }
  }
  if (succeeded == 0) throw HandEyeError("every row failed (reasons above); nothing written");
  return first_exit;
}

constexpr const char* kUsage =
    "handeye_calibrate: hand-eye calibration of a samples file (format handeye_ata/samples-1).\n"
    "Usage: handeye_calibrate --samples FILE [options]\n"
    "Exit status: 0 calibrated; 1 bad input; 2 bad command line; 3 the samples contradict the setup (a wrong\n"
    "target size, inverted poses, the setup swapped, a shifted pairing, swapped cameras: printed with its fix;\n"
    "--output is still written, its `diagnosis` list saying so)\n\nOptions";

// The command line's own options (the solver settings are in the variables map).
struct Arguments {
  std::string samples_path, output, truth_path, config_path;
  bool verbose = false;
};

void addOptions(const CalibrationOptions& defaults, po::options_description* desc, Arguments* a) {
  // clang-format off
  desc->add_options()
    ("help,h", "print this help and exit")
    ("samples,s", po::value(&a->samples_path), "samples file (required)")
    ("config,c", po::value(&a->config_path), "solver settings file (see config/calibration.yaml); flags override it")
    ("output,o", po::value(&a->output), "write the result file here (with --method/--refine all: the first row that succeeds)")
    ("ground-truth", po::value(&a->truth_path), "a result file holding the true transform: adds error columns (Eqs. 27-29)")
    ("verbose", po::bool_switch(&a->verbose), "let the libraries (Ceres, glog) print their messages");
  // clang-format on
  // Every solver setting of config/calibration.yaml, from the one table (io/options_io.h).
  for (const OptionSpec& spec : calibrationOptionTable()) {
    const auto s = kShortFlags.find(spec.flag);
    const std::string name = spec.flag + (s == kShortFlags.end() ? "" : "," + s->second);
    desc->add_options()(name.c_str(), po::value<std::string>(), flagHelp(spec, defaults).c_str());
  }
}

// The solver settings' flags given, on top of `options`; --method and --refine `all` go to `method` and `refine`
// as they are. The usage error's exit code, or nullopt.
std::optional<int> applyFlags(const po::variables_map& vm, CalibrationOptions* options, std::string* method,
                              std::string* refine) {
  // The flags in the table's order, --sigmas last: a --sigma-* value alone makes the noise estimate start at the
  // given sigmas (prior), and --sigmas, when given, says what to do with them whatever its place on the line.
  std::vector<const OptionSpec*> given;
  for (const OptionSpec& spec : calibrationOptionTable()) {
    if (vm.count(spec.flag) && spec.key != "sigmas") given.push_back(&spec);
  }
  for (const OptionSpec& spec : calibrationOptionTable()) {
    if (vm.count(spec.flag) && spec.key == "sigmas") given.push_back(&spec);
  }
  for (const OptionSpec* flag : given) {
    const OptionSpec& spec = *flag;
    const std::string text = vm[spec.flag].as<std::string>();
    if ((spec.key == "method" || spec.key == "refine") && text == "all") {
      (spec.key == "method" ? *method : *refine) = text;
      continue;
    }
    try {
      applyOptionText(spec, text, "--" + spec.flag, options);
    } catch (const HandEyeError& e) {
      return tools::usageError(kProgram, e.what());
    }
    if (spec.key == "method") *method = options->method;
    if (spec.key == "refine") *refine = toString(options->refine);
  }
  if (options->motions.max_rotation_deg <= options->motions.min_rotation_deg) {
    std::ostringstream s;
    s << "--max-rotation-deg: " << options->motions.max_rotation_deg << " must be above --min-rotation-deg ("
      << options->motions.min_rotation_deg << ")";
    return tools::usageError(kProgram, s.str());
  }
  return std::nullopt;
}

// What `--refine all` means for these samples: it adds the reprojection refinement when every sample has corners
// for it.
std::vector<std::string> allRefinements(const SampleSet& set) {
  bool corners = set.camera_info && !set.target_points.empty();
  for (const auto& s : set.samples) corners = corners && !s.corners.empty();
  std::vector<std::string> all_refinements = {"none", "motion", "pose"};
  if (corners) all_refinements.push_back("reprojection");
  return all_refinements;
}

// One calibration, printed (with its error against the ground truth) and written to `output`; returns the exit
// code (3 when the samples contradict the setup).
int runOne(const SampleSet& set, const CalibrationOptions& options, const std::optional<ResultFile>& truth,
           const std::string& samples_path, const std::string& output) {
  CalibrationResult result;
  try {
    result = calibrate(set, options);
  } catch (const HandEyeError& e) {
    throw HandEyeError(samples_path + ": " + e.what());
  }
  printResult(result);
  if (truth) {
    const PoseError e = poseError(result.parent_T_camera, truth->parent_T_child);
    std::printf("error against ground truth: %.4f deg, %.4f mm\n", e.rotation_rad * kRadToDeg, e.translation * 1000.0);
  }
  if (!output.empty()) {
    saveResultAndCameraInfo(output, &result);
    for (const auto* c : {&result.camera, &result.camera_right}) {
      if (*c) std::printf("refined camera model written to %s\n", (*c)->written_to.c_str());
    }
    std::printf("result written to %s%s\n", output.c_str(), result.contradicted() ? " (marked: diagnosis)" : "");
  }
  return contradictionExit(result, output);
}

int run(int argc, char** argv) {
  // Built-in defaults; a --config file replaces them, and flags given on the command line win over both.
  const CalibrationOptions defaults;
  Arguments a;
  po::options_description desc(kUsage);
  addOptions(defaults, &desc, &a);
  po::variables_map vm;
  if (const auto code = tools::parseCommandLine(argc, argv, kProgram, desc, vm)) return *code;
  if (a.samples_path.empty()) return tools::usageError(kProgram, "--samples FILE is required");
  tools::quietLibraryLogging(argv[0], a.verbose);

  CalibrationOptions options = a.config_path.empty() ? defaults : loadCalibrationOptions(a.config_path);
  std::string method = options.method, refine = toString(options.refine);
  if (const auto code = applyFlags(vm, &options, &method, &refine)) return *code;

  const SampleSet set = loadSamples(a.samples_path);
  std::optional<ResultFile> truth;
  if (!a.truth_path.empty()) truth = loadResult(a.truth_path);
  const std::vector<std::string> methods = expandList(method, solverNames());
  const std::vector<std::string> refines = expandList(refine, allRefinements(set));
  // What goes wrong from here on is about the samples: the error names their file.
  try {
    if (methods.size() > 1 || refines.size() > 1) return runTable(set, options, methods, refines, truth, a.output);
  } catch (const HandEyeError& e) {
    throw HandEyeError(a.samples_path + ": " + e.what());
  }
  options.method = methods[0];
  options.refine = parseRefinement(refines[0]);
  return runOne(set, options, truth, a.samples_path, a.output);
}

}  // namespace

int main(int argc, char** argv) {
  return tools::runMain(kProgram, [&] { return run(argc, argv); });
}
