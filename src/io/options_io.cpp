#include "handeye_ata/io/options_io.h"

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <sstream>

#include "handeye_ata/core/error.h"
#include "handeye_ata/core/yaml_util.h"

namespace handeye_ata {

namespace {

[[noreturn]] void fail(const std::string& where, const std::string& reason) {
  throw HandEyeError(where + ": " + reason);
}

std::string number(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

std::string raw(const YAML::Node& n) {
  return n.IsScalar() ? n.Scalar() : std::string("a ") + (n.IsMap() ? "mapping" : n.IsSequence() ? "list" : "null");
}

// A closed range, or open at its lower end.
struct Range {
  double min, max;
  bool above_min;  // (min, max] rather than [min, max]
  std::string text() const { return (above_min ? "(" : "[") + number(min) + ", " + number(max) + "]"; }
  bool holds(double v) const { return (above_min ? v > min : v >= min) && v <= max; }
};

double readNumber(const YAML::Node& n, const std::string& where, const Range& range) {
  double v = 0.0;
  try {
    if (!n.IsScalar()) throw YAML::Exception(YAML::Mark::null_mark(), "");
    v = n.as<double>();
  } catch (const YAML::Exception&) {
    fail(where, "expected a number, got " + raw(n));
  }
  if (!std::isfinite(v)) fail(where, "not a finite number (" + raw(n) + ")");
  if (!range.holds(v)) fail(where, "must be in " + range.text() + ", got " + raw(n));
  return v;
}

int readCount(const YAML::Node& n, const std::string& where, const Range& range) {
  const double v = readNumber(n, where, range);
  if (v != std::floor(v)) fail(where, "expected a whole number, got " + raw(n));
  return static_cast<int>(v);
}

bool readFlag(const YAML::Node& n, const std::string& where) {
  try {
    if (n.IsScalar()) return n.as<bool>();
  } catch (const YAML::Exception&) {
  }
  fail(where, "expected true or false, got " + raw(n));
}

std::string readText(const YAML::Node& n, const std::string& where) {
  if (!n.IsScalar()) fail(where, "expected a word, got " + raw(n));
  return n.Scalar();
}

// A list of numbers in `range`: a YAML sequence, or (from the command line) one text of comma-separated numbers.
std::vector<double> readNumbers(const YAML::Node& n, const std::string& where, const Range& range) {
  std::vector<double> out;
  if (n.IsSequence()) {
    for (size_t i = 0; i < n.size(); ++i) out.push_back(readNumber(n[i], where + "[" + std::to_string(i) + "]", range));
  } else if (n.IsScalar()) {
    std::stringstream items(n.Scalar());
    std::string item;
    while (std::getline(items, item, ',')) {
      out.push_back(readNumber(YAML::Node(item), where + "[" + std::to_string(out.size()) + "]", range));
    }
  }
  if (out.empty()) fail(where, "expected a list of numbers in " + range.text() + ", got " + raw(n));
  return out;
}

std::string joined(const std::vector<double>& values) {
  std::string out;
  for (size_t i = 0; i < values.size(); ++i) out += (i ? "," : "") + number(values[i]);
  return out;
}

using DoubleRef = double& (*)(CalibrationOptions&);
using IntRef = int& (*)(CalibrationOptions&);
using BoolRef = bool& (*)(CalibrationOptions&);

OptionSpec real(const char* key, const char* flag, const char* help, DoubleRef ref, Range range) {
  return {key, flag, help + (" " + range.text()),
          [ref, range](const YAML::Node& n, const std::string& w, CalibrationOptions* o) {
            ref(*o) = readNumber(n, w, range);
          },
          [ref](const CalibrationOptions& o) { return number(ref(const_cast<CalibrationOptions&>(o))); }};
}

OptionSpec count(const char* key, const char* flag, const char* help, IntRef ref, Range range) {
  return {key, flag, help + (" " + range.text()),
          [ref, range](const YAML::Node& n, const std::string& w, CalibrationOptions* o) {
            ref(*o) = readCount(n, w, range);
          },
          [ref](const CalibrationOptions& o) { return std::to_string(ref(const_cast<CalibrationOptions&>(o))); }};
}

OptionSpec flag(const char* key, const char* flag, const char* help, BoolRef ref) {
  return {key, flag, help + std::string(" (true | false)"),
          [ref](const YAML::Node& n, const std::string& w, CalibrationOptions* o) { ref(*o) = readFlag(n, w); },
          [ref](const CalibrationOptions& o) {
            return std::string(ref(const_cast<CalibrationOptions&>(o)) ? "true" : "false");
          }};
}

// A noise sigma: giving one makes the estimate start at (and be anchored to) the given values, `sigmas: prior`,
// unless they are fixed.
OptionSpec sigma(const char* key, const char* flag, const char* help, DoubleRef ref, Range range) {
  OptionSpec spec = real(key, flag, help, ref, range);
  const auto set = spec.set;
  spec.set = [set](const YAML::Node& n, const std::string& w, CalibrationOptions* o) {
    set(n, w, o);
    if (o->refinement.noise.mode == SigmaMode::Auto) o->refinement.noise.mode = SigmaMode::Prior;
  };
  return spec;
}

// A camera sigma of all three axes: it sets its PnP partner too (about the target's normal, along the optical
// axis), which its own key, applied after it, may then set apart.
OptionSpec sigmaOfEveryAxis(const char* key, const char* flag, const char* help, DoubleRef ref, DoubleRef partner,
                            Range range) {
  OptionSpec spec = sigma(key, flag, help, ref, range);
  const auto set = spec.set;
  spec.set = [set, ref, partner](const YAML::Node& n, const std::string& w, CalibrationOptions* o) {
    set(n, w, o);
    partner(*o) = ref(*o);
  };
  return spec;
}

OptionSpec afterSiblings(OptionSpec spec) {
  spec.after_siblings = true;
  return spec;
}

// A word turned into a value by `apply`, which throws HandEyeError with the reason for a word it does not know.
OptionSpec word(const char* key, const char* flag, const char* help,
                std::function<void(const std::string&, CalibrationOptions*)> apply,
                std::function<std::string(const CalibrationOptions&)> show) {
  return {key, flag, help,
          [apply](const YAML::Node& n, const std::string& w, CalibrationOptions* o) {
            const std::string text = readText(n, w);
            try {
              apply(text, o);
            } catch (const HandEyeError& e) {
              fail(w, e.what());
            }
          },
          show};
}

// Physical bounds: no sensor is that bad, and beyond them the weights lose their meaning.
// Below the lower bounds the weights 1 / sigma overflow the solver's arithmetic (1e-320 m is a denormal number).
constexpr Range kRotationSigma{1e-6, 90.0, false};     // deg
constexpr Range kTranslationSigma{1e-9, 10.0, false};  // m
constexpr Range kIterations{1.0, 1e7, false};

std::vector<OptionSpec> makeTable() {
  using O = CalibrationOptions;
  return {
      word(
          "method", "method", "ata|idq|tsai|park|daniilidis",
          [](const std::string& v, O* o) {
            findSolver(v);
            o->method = v;
          },
          [](const O& o) { return o.method; }),
      word(
          "refine", "refine",
          "auto|none|motion|pose|reprojection: motion = Eq. 18 over motions, pose = errors-in-variables ML, "
          "reprojection = the same over every corner; auto = reprojection when every sample has corners, else pose",
          [](const std::string& v, O* o) { o->refine = parseRefinement(v); },
          [](const O& o) { return toString(o.refine); }),
      word(
          "stereo", "stereo", "auto|on|off: use the right camera (auto = when every sample has a right pose)",
          [](const std::string& v, O* o) { o->stereo = parseStereoMode(v); },
          [](const O& o) { return toString(o.stereo); }),
      word(
          "ata_init", "ata-init", "ATA's start: identity or another method's name",
          [](const std::string& v, O* o) {
            if (v == "ata") throw HandEyeError("must be identity or another method than ata");
            if (v != "identity") findSolver(v);
            o->ata_init = v;
          },
          [](const O& o) { return o.ata_init; }),
      word(
          "pairing", "pairs", "motions from: all (every pair of samples, up to max_pairs) | consecutive",
          [](const std::string& v, O* o) { o->motions.pairing = parsePairing(v); },
          [](const O& o) { return toString(o.motions.pairing); }),
      count("max_pairs", "max-pairs",
            "most sample pairs formed into motions; above it each sample is paired with max_pairs / samples others "
            "at offsets spread evenly over the recording",
            [](O& o) -> int& { return o.motions.max_pairs; }, {1.0, 1e8, false}),
      real("min_rotation_deg", "min-rotation-deg", "leave out motions rotating less than this, deg",
           [](O& o) -> double& { return o.motions.min_rotation_deg; }, {0.0, 90.0, false}),
      real("max_rotation_deg", "max-rotation-deg", "leave out motions rotating more than this (near 180 deg), deg",
           [](O& o) -> double& { return o.motions.max_rotation_deg; }, {0.0, 180.0, true}),
      real("min_axis_spread_deg", "min-axis-spread-deg", "fail when the rotation axes spread less than this, deg",
           [](O& o) -> double& { return o.min_axis_spread_deg; }, {0.0, 90.0, false}),
      count("refine_max_iterations", "refine-max-iterations", "Ceres iteration cap of either refinement",
            [](O& o) -> int& { return o.refinement.max_iterations; }, {1.0, 1e6, false}),
      word(
          "robust_loss", "robust-loss", "refinement loss: none|huber|cauchy",
          [](const std::string& v, O* o) { o->refinement.loss = parseRobustLoss(v); },
          [](const O& o) { return toString(o.refinement.loss); }),
      real("robust_scale", "robust-scale",
           "where the robust loss stops being quadratic, per residual component (sigmas for pose)",
           [](O& o) -> double& { return o.refinement.loss_scale; }, {0.0, 1e6, true}),
      word(
          "pixel_loss", "pixel-loss", "reprojection refinement: loss on each corner: none|huber|cauchy",
          [](const std::string& v, O* o) { o->refinement.pixel_loss = parseRobustLoss(v); },
          [](const O& o) { return toString(o.refinement.pixel_loss); }),
      real("pixel_loss_scale", "pixel-loss-scale", "reprojection: quadratic up to this many pixel sigmas per axis",
           [](O& o) -> double& { return o.refinement.pixel_loss_scale; }, {0.0, 1e6, true}),
      flag("never_worse", "never-worse",
           "keep the closed-form result when the refined one predicts held-out samples (Eq. 30) worse",
           [](O& o) -> bool& { return o.never_worse; }),
      real("never_worse_margin", "never-worse-margin", "never_worse: worse by more than this fraction...",
           [](O& o) -> double& { return o.never_worse_margin; }, {0.0, 100.0, false}),
      real("never_worse_sigmas", "never-worse-sigmas", "...and by more than this many standard errors",
           [](O& o) -> double& { return o.never_worse_sigmas; }, {0.0, 1e6, false}),
      flag("reprojection_check", "reprojection-check",
           "refine auto with corners: use the pose refinement when it predicts held-out samples better",
           [](O& o) -> bool& { return o.reprojection_check; }),
      word(
          "refine_camera_model", "refine-camera-model",
          "auto|on|off: the reprojection refinement also estimates fx, fy, cx, cy, k1, k2 of the camera models (auto "
          "= when they predict held-out images better by never_worse_margin and never_worse_sigmas)",
          [](const std::string& v, O* o) { o->refine_camera_model = parseCameraModelMode(v); },
          [](const O& o) { return toString(o.refine_camera_model); }),
      real("camera_model_prior.focal_fraction", "camera-prior-focal",
           "refine_camera_model: 1-sigma of the prior on fx, fy at the camera file's, a fraction of them (0 = fixed)",
           [](O& o) -> double& { return o.refinement.camera_model.focal_fraction; }, {0.0, 1.0, false}),
      real("camera_model_prior.principal_point_px", "camera-prior-principal-point",
           "refine_camera_model: 1-sigma of the prior on cx, cy at the camera file's, px (0 = fixed)",
           [](O& o) -> double& { return o.refinement.camera_model.principal_point_px; }, {0.0, 1e4, false}),
      real("camera_model_prior.radial", "camera-prior-radial",
           "refine_camera_model: 1-sigma of the prior on k1, k2 at the camera file's (0 = fixed)",
           [](O& o) -> double& { return o.refinement.camera_model.radial; }, {0.0, 10.0, false}),
      real("camera_model_warning_sigmas", "camera-model-warning-sigmas",
           "refine_camera_model auto, the file's model kept: warn when the refined one is this many of its sigmas off",
           [](O& o) -> double& { return o.camera_model_warning_sigmas; }, {0.0, 1e6, false}),
      real("camera_model_warning_px", "camera-model-warning-px", "...and moves an image corner by more than this, px",
           [](O& o) -> double& { return o.camera_model_warning_px; }, {0.0, 1e6, false}),
      flag("camera_noise_check", "camera-noise-check",
           "camera noise in PnP's terms: use one sigma per kind when it predicts held-out samples better",
           [](O& o) -> bool& { return o.camera_noise_check; }),
      real("camera_noise_check_sigmas", "camera-noise-check-sigmas",
           "...when PnP's terms predict worse by more than this many standard errors",
           [](O& o) -> double& { return o.camera_noise_check_sigmas; }, {0.0, 1e6, false}),
      count("never_worse_min_samples", "never-worse-min-samples",
            "never_worse, reprojection_check and camera_noise_check: skipped with fewer samples",
            [](O& o) -> int& { return o.never_worse_min_samples; }, {3.0, 1e9, false}),
      real("stereo_check_threshold", "stereo-check-threshold",
           "a given stereo extrinsic further than this many expected sigmas from the samples' is reported",
           [](O& o) -> double& { return o.stereo_check_threshold; }, {0.0, 1e6, true}),
      real("revisits.correlation", "revisit-correlation",
           "the share of a sample's error variance a revisit of its pose repeats (0 = independent, 1 = all)",
           [](O& o) -> double& { return o.revisits.correlation; }, {0.0, 1.0, false}),
      real("revisits.repeat_rotation_deg", "revisit-rotation-deg",
           "samples closer than this rotation (deg) and repeat_translation_mm are one pose",
           [](O& o) -> double& { return o.revisits.repeat_rotation_deg; }, {0.0, 180.0, true}),
      real("revisits.repeat_translation_mm", "revisit-translation-mm",
           "samples closer than this translation (mm) and repeat_rotation_deg are one pose",
           [](O& o) -> double& { return o.revisits.repeat_translation_mm; }, {0.0, 1e6, true}),
      real("accuracy_goal.rotation_deg", "goal-rotation-deg",
           "the verdict's goal: predicted 1-sigma of the hand-eye rotation (largest axis), deg",
           [](O& o) -> double& { return o.goal.rotation_deg; }, {0.0, 180.0, true}),
      real("accuracy_goal.translation_mm", "goal-translation-mm",
           "the verdict's goal: predicted 1-sigma of the hand-eye translation (largest axis), mm",
           [](O& o) -> double& { return o.goal.translation_mm; }, {0.0, 1e6, true}),
      flag("diagnosis.enabled", "diagnose",
           "name setup mistakes the samples show (wrong target size, inverted poses, ...)",
           [](O& o) -> bool& { return o.diagnosis.enabled; }),
      real("diagnosis.trigger_noise_units", "diagnosis-trigger",
           "diagnosis: search the re-readings when the samples disagree beyond this many prior sigmas",
           [](O& o) -> double& { return o.diagnosis.trigger_noise_units; }, {0.0, 1e9, false}),
      real("diagnosis.screen_ratio", "diagnosis-screen-ratio",
           "diagnosis: a re-reading is refined when its closed form is this many times closer than as given",
           [](O& o) -> double& { return o.diagnosis.screen_ratio; }, {1.0, 1e9, false}),
      real("diagnosis.margin", "diagnosis-margin",
           "diagnosis: reported when it predicts held-out samples this many times better...",
           [](O& o) -> double& { return o.diagnosis.margin; }, {1.0, 1e9, false}),
      real("diagnosis.sigmas", "diagnosis-sigmas", "...and by more than this many standard errors, sample by sample",
           [](O& o) -> double& { return o.diagnosis.sigmas; }, {0.0, 1e6, false}),
      real("diagnosis.scale_margin", "diagnosis-scale-margin", "target_scale: held-out this many times better...",
           [](O& o) -> double& { return o.diagnosis.scale_margin; }, {1.0, 1e9, false}),
      real("diagnosis.scale_held_out_sigmas", "diagnosis-scale-held-out-sigmas",
           "...by more than this many standard errors",
           [](O& o) -> double& { return o.diagnosis.scale_held_out_sigmas; }, {0.0, 1e6, false}),
      real("diagnosis.plausible_rotation_deg", "diagnosis-plausible-rotation-deg",
           "diagnosis: a re-reading must predict held-out samples within this rotation (median), deg...",
           [](O& o) -> double& { return o.diagnosis.plausible_rotation_deg; }, {0.0, 180.0, true}),
      real("diagnosis.plausible_translation_mm", "diagnosis-plausible-translation-mm",
           "...and this translation (median), mm", [](O& o) -> double& { return o.diagnosis.plausible_translation_mm; },
           {0.0, 1e9, true}),
      real("diagnosis.min_scale_error", "diagnosis-min-scale-error",
           "target_scale: a factor further from 1 than this fraction...",
           [](O& o) -> double& { return o.diagnosis.min_scale_error; }, {0.0, 1e6, false}),
      real("diagnosis.scale_sigmas", "diagnosis-scale-sigmas", "...and than this many of its own 1-sigma",
           [](O& o) -> double& { return o.diagnosis.scale_sigmas; }, {0.0, 1e6, false}),
      real("diagnosis.baseline_sigmas", "diagnosis-baseline-sigmas",
           "target_scale on a stereo rig with a given extrinsic: the baseline its stereo pairs measure off the given "
           "one by min_scale_error and this many of its 1-sigma",
           [](O& o) -> double& { return o.diagnosis.baseline_sigmas; }, {0.0, 1e6, false}),
      real("diagnosis.units_tolerance", "diagnosis-units-tolerance",
           "translation_units: a factor within this fraction (or 2 of its 1-sigma) of a power of ten",
           [](O& o) -> double& { return o.diagnosis.units_tolerance; }, {0.0, 0.5, false}),
      count("diagnosis.max_shift", "diagnosis-max-shift", "pairing_shift: shifts of 1 .. this many samples, both ways",
            [](O& o) -> int& { return o.diagnosis.max_shift; }, {0.0, 1000.0, false}),
      count("diagnosis.screen_max_pairs", "diagnosis-screen-max-pairs", "diagnosis: motions of each closed form",
            [](O& o) -> int& { return o.diagnosis.screen_max_pairs; }, {2.0, 1e8, false}),
      real("diagnosis.min_time_offset_s", "diagnosis-min-time-offset-s",
           "pairing_shift of a moving stream: time offsets beyond this, s",
           [](O& o) -> double& { return o.diagnosis.min_time_offset_s; }, {0.0, 10.0, false}),
      flag("outliers.reject", "reject-outliers", "consensus step: leave out samples that disagree with the rest",
           [](O& o) -> bool& { return o.outliers.reject; }),
      real("outliers.threshold", "outlier-threshold", "consensus: outlier beyond this many median distances",
           [](O& o) -> double& { return o.outliers.threshold; }, {1.0, 1e6, false}),
      count("outliers.hypotheses", "outlier-hypotheses", "consensus: most 3-sample hypotheses tried",
            [](O& o) -> int& { return o.outliers.hypotheses; }, {1.0, 1e7, false}),
      count("outliers.min_samples", "outlier-min-samples", "consensus: skipped with fewer samples",
            [](O& o) -> int& { return o.outliers.min_samples; }, {1.0, 1e9, false}),
      flag("validation.enabled", "validate", "Eq. 30 cross-validation of held-out samples",
           [](O& o) -> bool& { return o.validation.enabled; }),
      count("validation.max_leave_one_out", "validation-max-leave-one-out", "leave-one-out up to this many samples",
            [](O& o) -> int& { return o.validation.max_leave_one_out; }, {1.0, 1e7, false}),
      count("validation.folds", "validation-folds", "k of the k-fold validation above it",
            [](O& o) -> int& { return o.validation.folds; }, {2.0, 1000.0, false}),
      real("ata.tolerance", "ata-tolerance", "ATA convergence tolerance (rad, and relative translation change)",
           [](O& o) -> double& { return o.solver.ata_tolerance; }, {0.0, 1.0, true}),
      count(
          "ata.stable_iterations", "ata-stable-iterations", "ATA: consecutive iterations below it to stop",
          [](O& o) -> int& { return o.solver.ata_stable_iterations; }, kIterations),
      count(
          "ata.max_iterations", "ata-max-iterations", "ATA iteration cap",
          [](O& o) -> int& { return o.solver.ata_max_iterations; }, kIterations),
      word(
          "ata.weighting", "ata-weighting", "ATA's Eq. 16 row weighting: residual|length_scale",
          [](const std::string& v, O* o) {
            if (v == "residual") {
              o->solver.ata_weighting = AtaWeighting::Residual;
            } else if (v == "length_scale") {
              o->solver.ata_weighting = AtaWeighting::LengthScale;
            } else {
              throw HandEyeError("unknown weighting '" + v + "' (expected residual or length_scale)");
            }
          },
          [](const O& o) {
            return std::string(o.solver.ata_weighting == AtaWeighting::Residual ? "residual" : "length_scale");
          }),
      real("ata.twist_weight", "ata-twist-weight", "ATA: extra factor on the Eq. 16 weight",
           [](O& o) -> double& { return o.solver.ata_twist_weight; }, {0.0, 1e6, true}),
      word(
          "sigmas", "sigmas",
          "auto|prior|fixed: estimate the noise from the residuals starting at the built-in sigmas (auto) or at the "
          "given ones (prior), or use the given ones as they are (fixed); giving a sigma alone means prior",
          [](const std::string& v, O* o) {
            if (v != "auto" && v != "prior" && v != "fixed") {
              throw HandEyeError("expected auto, prior, fixed or a mapping of sigmas, got " + v);
            }
            // auto starts at the built-in sigmas, whatever was given before (a node's solver mapping over its
            // solver_config file).
            if (v == "auto") o->refinement.sigmas = NoiseSigmas();
            o->refinement.noise.mode = parseSigmaMode(v);
          },
          [](const O& o) { return toString(o.refinement.noise.mode); }),
      sigma(
          "sigmas.robot_rotation_deg", "sigma-robot-rotation-deg", "pose refinement: robot rotation noise, deg",
          [](O& o) -> double& { return o.refinement.sigmas.robot_rotation_deg; }, kRotationSigma),
      sigma(
          "sigmas.robot_translation_m", "sigma-robot-translation-m", "pose refinement: robot translation noise, m",
          [](O& o) -> double& { return o.refinement.sigmas.robot_translation_m; }, kTranslationSigma),
      sigmaOfEveryAxis(
          "sigmas.camera_rotation_deg", "sigma-camera-rotation-deg",
          "pose refinement: camera rotation noise, deg (about every axis; about the target's in-plane axes when "
          "camera_rotation_normal_deg is given)",
          [](O& o) -> double& { return o.refinement.sigmas.camera_rotation_deg; },
          [](O& o) -> double& { return o.refinement.sigmas.camera_rotation_normal_deg; }, kRotationSigma),
      sigmaOfEveryAxis(
          "sigmas.camera_translation_m", "sigma-camera-translation-m",
          "pose refinement: camera translation noise, m (along every axis; across the optical axis when "
          "camera_translation_axial_m is given)",
          [](O& o) -> double& { return o.refinement.sigmas.camera_translation_m; },
          [](O& o) -> double& { return o.refinement.sigmas.camera_translation_axial_m; }, kTranslationSigma),
      afterSiblings(sigma(
          "sigmas.camera_rotation_normal_deg", "sigma-camera-rotation-normal-deg",
          "pose refinement: camera rotation noise about the target's normal, deg",
          [](O& o) -> double& { return o.refinement.sigmas.camera_rotation_normal_deg; }, kRotationSigma)),
      afterSiblings(sigma(
          "sigmas.camera_translation_axial_m", "sigma-camera-translation-axial-m",
          "pose refinement: camera translation noise along the optical axis, m",
          [](O& o) -> double& { return o.refinement.sigmas.camera_translation_axial_m; }, kTranslationSigma)),
      sigma(
          "sigmas.stereo_rotation_deg", "sigma-stereo-rotation-deg", "stereo extrinsic rotation accuracy, deg",
          [](O& o) -> double& { return o.refinement.sigmas.stereo_rotation_deg; }, kRotationSigma),
      sigma(
          "sigmas.stereo_translation_m", "sigma-stereo-translation-m", "stereo extrinsic translation accuracy, m",
          [](O& o) -> double& { return o.refinement.sigmas.stereo_translation_m; }, kTranslationSigma),
      sigma("sigmas.camera_covariance_scale", "sigma-camera-covariance-scale",
            "factor on the samples' own camera_covariance",
            [](O& o) -> double& { return o.refinement.sigmas.camera_covariance_scale; }, {1e-6, 1e6, false}),
      sigma("sigmas.pixel_px", "sigma-pixel-px", "reprojection refinement: corner noise per image axis, px",
            [](O& o) -> double& { return o.refinement.sigmas.pixel_px; }, {1e-6, 1e4, false}),
      {"fix_sigmas", "fix-sigmas", "use the given sigmas as they are, as sigmas fixed does (true | false)",
       [](const YAML::Node& n, const std::string& w, O* o) {
         SigmaMode& mode = o->refinement.noise.mode;
         if (readFlag(n, w)) {
           mode = SigmaMode::Fixed;
         } else if (mode == SigmaMode::Fixed) {
           mode = SigmaMode::Prior;
         }
       },
       [](const O& o) { return std::string(o.refinement.noise.mode == SigmaMode::Fixed ? "true" : "false"); }},
      real("noise_estimation.prior_dof", "noise-prior-dof",
           "weight of the prior sigmas against a group's redundancy, residual degrees of freedom",
           [](O& o) -> double& { return o.refinement.noise.prior_dof; }, {0.0, 1e9, true}),
      count("noise_estimation.max_iterations", "noise-max-iterations", "variance-component iterations",
            [](O& o) -> int& { return o.refinement.noise.max_iterations; }, {1.0, 1e4, false}),
      real("noise_estimation.tolerance", "noise-tolerance", "stop when no variance changes by more than this fraction",
           [](O& o) -> double& { return o.refinement.noise.tolerance; }, {0.0, 1.0, true}),
      real("noise_estimation.max_relative_uncertainty", "noise-max-relative-uncertainty",
           "a sigma known worse than this (relative 1-sigma) is reported as not determined",
           [](O& o) -> double& { return o.refinement.noise.max_relative_uncertainty; }, {0.0, 1e6, true}),
      real("noise_estimation.separability_correlation", "noise-separability-correlation",
           "two groups whose estimates correlate below -this are not separable",
           [](O& o) -> double& { return o.refinement.noise.separability_correlation; }, {0.0, 0.9999, true}),
      word(
          "noise_estimation.camera_model", "noise-camera-model",
          "pnp|isotropic: plain camera poses' noise estimated in PnP's terms (about the target's normal apart from "
          "its tilt, along the optical axis apart from across it, merged where the data cannot tell them apart), or "
          "one sigma per kind",
          [](const std::string& v, O* o) { o->refinement.noise.camera_model = parseCameraNoiseModel(v); },
          [](const O& o) { return toString(o.refinement.noise.camera_model); }),
      real("noise_estimation.anisotropy_sigmas", "noise-anisotropy-sigmas",
           "pnp: a pair is kept apart only when it departs from equal (on their priors' ratio) in PnP's direction "
           "(more along the optical axis, less about the normal) by this many standard errors or more",
           [](O& o) -> double& { return o.refinement.noise.anisotropy_sigmas; }, {0.0, 1e6, false}),
      {"noise_estimation.split_shares", "noise-split-shares",
       "inseparable robot and camera noise: robot shares of their variance compared by Eq. 30 (comma-separated) "
       "(0, 0.9999]",
       [](const YAML::Node& n, const std::string& w, O* o) {
         o->split_shares = readNumbers(n, w, {0.0, 0.9999, true});
       },
       [](const O& o) { return joined(o.split_shares); }},
      real("noise_estimation.split_effect_sigmas", "noise-split-effect-sigmas",
           "...unless the extreme shares move the result by less than this many of its sigmas",
           [](O& o) -> double& { return o.split_effect_sigmas; }, {0.0, 1e6, false}),
  };
}

const OptionSpec* findSpec(const std::string& key) {
  for (const auto& s : calibrationOptionTable())
    if (s.key == key) return &s;
  return nullptr;
}

bool isSection(const std::string& key) {
  for (const auto& s : calibrationOptionTable())
    if (s.key.rfind(key + ".", 0) == 0) return true;
  return false;
}

void applyMapping(const YAML::Node& node, const std::string& prefix, CalibrationOptions* o) {
  if (!node.IsMap()) fail(prefix.empty() ? std::string("the document") : prefix, "expected a mapping");
  // Two passes: the keys that refine a sibling (OptionSpec::after_siblings) after the others, whatever their order.
  for (const bool second : {false, true}) {
    for (const auto& kv : node) {
      const std::string key = readText(kv.first, prefix.empty() ? std::string("a key") : prefix);
      const std::string full = prefix.empty() ? key : prefix + "." + key;
      const OptionSpec* spec = findSpec(full);
      if (spec && !(kv.second.IsMap() && isSection(full))) {  // `sigmas` is a word or a mapping of sigmas
        if (spec->after_siblings == second) spec->set(kv.second, full, o);
      } else if (isSection(full)) {
        if (!second) applyMapping(kv.second, full, o);
      } else {
        fail(full, "unknown key (config/calibration.yaml lists them all)");
      }
    }
  }
}

}  // namespace

const std::vector<OptionSpec>& calibrationOptionTable() {
  static const std::vector<OptionSpec> table = makeTable();
  return table;
}

void applyOptionText(const OptionSpec& spec, const std::string& text, const std::string& where,
                     CalibrationOptions* options) {
  spec.set(YAML::Node(text), where, options);
}

void checkOptionRelations(const CalibrationOptions& o) {
  if (o.motions.max_rotation_deg <= o.motions.min_rotation_deg) {
    fail("max_rotation_deg", "must be above min_rotation_deg (" + number(o.motions.max_rotation_deg) +
                                 " <= " + number(o.motions.min_rotation_deg) + ")");
  }
}

CalibrationOptions parseCalibrationOptions(const std::string& yaml_text, const std::string& source,
                                           const CalibrationOptions& base) {
  CalibrationOptions o = base;
  const YAML::Node root = loadYaml(yaml_text, source);
  if (root.IsNull()) return o;
  try {
    applyMapping(root, "", &o);
    checkOptionRelations(o);
    // `sigmas: auto` asks for an estimate, fix_sigmas: true for none: a file cannot mean both.
    const YAML::Node words = root["sigmas"], fix = root["fix_sigmas"];
    if (words && words.IsScalar() && words.Scalar() != "fixed" && fix && readFlag(fix, "fix_sigmas")) {
      fail("fix_sigmas", "true needs the sigmas mapping (or sigmas: fixed), not sigmas: " + words.Scalar());
    }
  } catch (const HandEyeError& e) {
    throw HandEyeError(source + ": " + e.what());
  } catch (const YAML::Exception& e) {
    throw HandEyeError(source + ": unexpected structure (" + e.what() + ")");
  }
  return o;
}

CalibrationOptions loadCalibrationOptions(const std::string& path, const CalibrationOptions& base) {
  return parseCalibrationOptions(readTextFile(path, kMaxSettingsFileBytes), path, base);
}

}  // namespace handeye_ata
