#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <fstream>
#include <regex>
#include <set>

#include "../common/test_paths.h"
#include "handeye_ata/core/error.h"
#include "handeye_ata/io/options_io.h"

using namespace handeye_ata;

namespace {
std::string errorOf(const std::string& text) {
  try {
    parseCalibrationOptions(text, "opts.yaml");
  } catch (const HandEyeError& e) {
    return e.what();
  }
  return "";
}
}  // namespace

TEST(OptionsFile, ShippedConfigHoldsTheBuiltInDefaults) {
  const CalibrationOptions d;
  const CalibrationOptions o = loadCalibrationOptions(handeye_ata::test::packageDir() + "/config/calibration.yaml");
  EXPECT_EQ(o.method, d.method);
  EXPECT_EQ(o.refine, d.refine);
  EXPECT_EQ(o.stereo, d.stereo);
  EXPECT_EQ(o.ata_init, d.ata_init);
  EXPECT_EQ(o.motions.pairing, d.motions.pairing);
  EXPECT_EQ(o.motions.max_pairs, d.motions.max_pairs);
  EXPECT_EQ(o.motions.min_rotation_deg, d.motions.min_rotation_deg);
  EXPECT_EQ(o.motions.max_rotation_deg, d.motions.max_rotation_deg);
  EXPECT_EQ(o.min_axis_spread_deg, d.min_axis_spread_deg);
  EXPECT_EQ(o.solver.ata_tolerance, d.solver.ata_tolerance);
  EXPECT_EQ(o.solver.ata_stable_iterations, d.solver.ata_stable_iterations);
  EXPECT_EQ(o.solver.ata_max_iterations, d.solver.ata_max_iterations);
  EXPECT_EQ(o.solver.ata_weighting, d.solver.ata_weighting);
  EXPECT_EQ(o.solver.ata_twist_weight, d.solver.ata_twist_weight);
  EXPECT_EQ(o.refinement.max_iterations, d.refinement.max_iterations);
  EXPECT_EQ(o.refinement.sigmas.robot_rotation_deg, d.refinement.sigmas.robot_rotation_deg);
  EXPECT_EQ(o.refinement.sigmas.robot_translation_m, d.refinement.sigmas.robot_translation_m);
  EXPECT_EQ(o.refinement.sigmas.camera_rotation_deg, d.refinement.sigmas.camera_rotation_deg);
  EXPECT_EQ(o.refinement.sigmas.camera_translation_m, d.refinement.sigmas.camera_translation_m);
  EXPECT_EQ(o.refinement.sigmas.stereo_rotation_deg, d.refinement.sigmas.stereo_rotation_deg);
  EXPECT_EQ(o.refinement.sigmas.stereo_translation_m, d.refinement.sigmas.stereo_translation_m);
  EXPECT_EQ(o.refinement.loss, d.refinement.loss);
  EXPECT_EQ(o.refinement.loss_scale, d.refinement.loss_scale);
  EXPECT_EQ(o.stereo_check_threshold, d.stereo_check_threshold);
  EXPECT_EQ(o.outliers.reject, d.outliers.reject);
  EXPECT_EQ(o.outliers.threshold, d.outliers.threshold);
  EXPECT_EQ(o.outliers.hypotheses, d.outliers.hypotheses);
  EXPECT_EQ(o.outliers.min_samples, d.outliers.min_samples);
  EXPECT_EQ(o.validation.enabled, d.validation.enabled);
  EXPECT_EQ(o.validation.max_leave_one_out, d.validation.max_leave_one_out);
  EXPECT_EQ(o.validation.folds, d.validation.folds);
  EXPECT_EQ(o.goal.rotation_deg, d.goal.rotation_deg);
  EXPECT_EQ(o.goal.translation_mm, d.goal.translation_mm);
  EXPECT_EQ(o.diagnosis.enabled, d.diagnosis.enabled);
  EXPECT_EQ(o.diagnosis.trigger_noise_units, d.diagnosis.trigger_noise_units);
  EXPECT_EQ(o.diagnosis.screen_ratio, d.diagnosis.screen_ratio);
  EXPECT_EQ(o.diagnosis.margin, d.diagnosis.margin);
  EXPECT_EQ(o.diagnosis.sigmas, d.diagnosis.sigmas);
  EXPECT_EQ(o.diagnosis.scale_margin, d.diagnosis.scale_margin);
  EXPECT_EQ(o.diagnosis.scale_held_out_sigmas, d.diagnosis.scale_held_out_sigmas);
  EXPECT_EQ(o.diagnosis.plausible_rotation_deg, d.diagnosis.plausible_rotation_deg);
  EXPECT_EQ(o.diagnosis.plausible_translation_mm, d.diagnosis.plausible_translation_mm);
  EXPECT_EQ(o.diagnosis.min_scale_error, d.diagnosis.min_scale_error);
  EXPECT_EQ(o.diagnosis.scale_sigmas, d.diagnosis.scale_sigmas);
  EXPECT_EQ(o.diagnosis.units_tolerance, d.diagnosis.units_tolerance);
  EXPECT_EQ(o.diagnosis.max_shift, d.diagnosis.max_shift);
  EXPECT_EQ(o.diagnosis.screen_max_pairs, d.diagnosis.screen_max_pairs);
  EXPECT_EQ(o.diagnosis.min_time_offset_s, d.diagnosis.min_time_offset_s);
}

TEST(OptionsFile, StereoRobustnessAndValidationKeys) {
  const CalibrationOptions o = parseCalibrationOptions(
      "robust_loss: cauchy\nrobust_scale: 2.5\nstereo_check_threshold: 8\n"
      "outliers: {reject: false, threshold: 6, hypotheses: 50, min_samples: 10}\n"
      "validation: {enabled: false, max_leave_one_out: 5, folds: 4}\n"
      "sigmas: {stereo_rotation_deg: 0.1, stereo_translation_m: 0.0003}\n",
      "x");
  EXPECT_EQ(o.refinement.loss, RobustLoss::Cauchy);
  EXPECT_EQ(o.refinement.loss_scale, 2.5);
  EXPECT_EQ(o.stereo_check_threshold, 8.0);
  EXPECT_FALSE(o.outliers.reject);
  EXPECT_EQ(o.outliers.threshold, 6.0);
  EXPECT_EQ(o.outliers.hypotheses, 50);
  EXPECT_EQ(o.outliers.min_samples, 10);
  EXPECT_FALSE(o.validation.enabled);
  EXPECT_EQ(o.validation.max_leave_one_out, 5);
  EXPECT_EQ(o.validation.folds, 4);
  EXPECT_EQ(o.refinement.sigmas.stereo_rotation_deg, 0.1);
  EXPECT_EQ(o.refinement.sigmas.stereo_translation_m, 0.0003);
  EXPECT_NE(errorOf("robust_loss: tukey\n").find("robust_loss: unknown robust loss 'tukey'"), std::string::npos);
  EXPECT_NE(errorOf("outliers: {reject: maybe}\n").find("outliers.reject: expected true or false"), std::string::npos);
  EXPECT_NE(errorOf("outliers: {thresold: 3}\n").find("outliers.thresold: unknown key"), std::string::npos);
  EXPECT_NE(errorOf("validation: {folds: 1}\n").find("validation.folds: must be in [2, 1000], got 1"),
            std::string::npos);
  EXPECT_NE(errorOf("sigmas: {stereo_translation_m: 0}\n").find("must be in [1e-09, 10], got 0"), std::string::npos);
}

TEST(OptionsFile, KeysOverrideTheBase) {
  const CalibrationOptions o = parseCalibrationOptions(
      "method: tsai\nrefine: motion\npairing: consecutive\nata: {tolerance: 1.0e-6, weighting: length_scale}\n"
      "sigmas: {robot_translation_m: 0.002}\n",
      "x");
  EXPECT_EQ(o.method, "tsai");
  EXPECT_EQ(o.refine, Refinement::Motion);
  EXPECT_EQ(o.motions.pairing, Pairing::Consecutive);
  EXPECT_EQ(o.solver.ata_tolerance, 1e-6);
  EXPECT_EQ(o.solver.ata_weighting, AtaWeighting::LengthScale);
  EXPECT_EQ(o.refinement.sigmas.robot_translation_m, 0.002);
  EXPECT_EQ(o.refinement.sigmas.camera_translation_m, CalibrationOptions().refinement.sigmas.camera_translation_m);
  EXPECT_EQ(parseCalibrationOptions("", "empty").method, "ata");
}

TEST(OptionsFile, TyposAndBadValuesAreErrors) {
  EXPECT_NE(errorOf("metod: ata\n").find("opts.yaml: metod: unknown key"), std::string::npos);
  EXPECT_NE(errorOf("ata: {tolerence: 1}\n").find("ata.tolerence: unknown key"), std::string::npos);
  EXPECT_NE(errorOf("method: magic\n").find("method: unknown method 'magic'"), std::string::npos);
  EXPECT_NE(errorOf("refine: lm\n").find("refine: unknown refinement"), std::string::npos);
  EXPECT_NE(errorOf("stereo: maybe\n").find("stereo: unknown stereo mode 'maybe'"), std::string::npos);
  EXPECT_NE(
      errorOf("sigmas: {robot_rotation_deg: -1}\n").find("sigmas.robot_rotation_deg: must be in [1e-06, 90], got -1"),
      std::string::npos);
  EXPECT_NE(errorOf("ata: {stable_iterations: 2.5}\n").find("whole number"), std::string::npos);
  EXPECT_NE(errorOf("min_rotation_deg: ten\n").find("expected a number"), std::string::npos);
  EXPECT_NE(errorOf("min_rotation_deg: 50\nmax_rotation_deg: 40\n").find("above min_rotation_deg"), std::string::npos);
  EXPECT_NE(errorOf("[1, 2]\n").find("expected a mapping"), std::string::npos);
}

TEST(OptionsFile, SigmasAutoAMappingAsThePriorOrFixed) {
  EXPECT_EQ(CalibrationOptions().refinement.noise.mode, SigmaMode::Auto);
  EXPECT_EQ(CalibrationOptions().refine, Refinement::Auto);
  CalibrationOptions o = parseCalibrationOptions("sigmas: auto\n", "x");
  EXPECT_EQ(o.refinement.noise.mode, SigmaMode::Auto);
  o = parseCalibrationOptions("sigmas: {robot_rotation_deg: 0.05, pixel_px: 0.3}\n", "x");
  EXPECT_EQ(o.refinement.noise.mode, SigmaMode::Prior);
  EXPECT_EQ(o.refinement.sigmas.robot_rotation_deg, 0.05);
  EXPECT_EQ(o.refinement.sigmas.pixel_px, 0.3);
  o = parseCalibrationOptions("fix_sigmas: true\nsigmas: {camera_covariance_scale: 2}\n", "x");
  EXPECT_EQ(o.refinement.noise.mode, SigmaMode::Fixed);
  EXPECT_EQ(o.refinement.sigmas.camera_covariance_scale, 2.0);
  // A later `sigmas: auto` (a node's solver mapping over its solver_config file) returns to the defaults.
  o = parseCalibrationOptions("sigmas: auto\n", "y", parseCalibrationOptions("sigmas: {robot_rotation_deg: 1}\n", "x"));
  EXPECT_EQ(o.refinement.noise.mode, SigmaMode::Auto);
  EXPECT_EQ(o.refinement.sigmas.robot_rotation_deg, NoiseSigmas().robot_rotation_deg);
  o = parseCalibrationOptions(
      "noise_estimation: {prior_dof: 4, max_iterations: 12, tolerance: 0.02, max_relative_uncertainty: 0.3,\n"
      "  separability_correlation: 0.8, split_shares: [0.2, 0.8], split_effect_sigmas: 0.5}\n"
      "refine: reprojection\npixel_loss: cauchy\npixel_loss_scale: 2\nnever_worse: false\nnever_worse_margin: 0.1\n"
      "never_worse_sigmas: 3\n",
      "x");
  EXPECT_EQ(o.refinement.noise.prior_dof, 4.0);
  EXPECT_EQ(o.refinement.noise.max_iterations, 12);
  EXPECT_EQ(o.refinement.noise.tolerance, 0.02);
  EXPECT_EQ(o.refinement.noise.max_relative_uncertainty, 0.3);
  EXPECT_EQ(o.refinement.noise.separability_correlation, 0.8);
  EXPECT_EQ(o.split_shares, (std::vector<double>{0.2, 0.8}));
  EXPECT_EQ(o.split_effect_sigmas, 0.5);
  EXPECT_EQ(o.refine, Refinement::Reprojection);
  EXPECT_EQ(o.refinement.pixel_loss, RobustLoss::Cauchy);
  EXPECT_EQ(o.refinement.pixel_loss_scale, 2.0);
  EXPECT_FALSE(o.never_worse);
  EXPECT_EQ(o.never_worse_margin, 0.1);
  EXPECT_EQ(o.never_worse_sigmas, 3.0);
  EXPECT_NE(errorOf("sigmas: manual\n").find("sigmas: expected auto, prior, fixed or a mapping"), std::string::npos);
  EXPECT_NE(errorOf("sigmas: auto\nfix_sigmas: true\n").find("fix_sigmas: true needs the sigmas mapping"),
            std::string::npos);
  EXPECT_NE(errorOf("sigmas: {pixel: 1}\n").find("sigmas.pixel: unknown key"), std::string::npos);
  EXPECT_NE(errorOf("noise_estimation: {split_shares: [0.5, 1.5]}\n").find("split_shares[1]: must be in (0, 0.9999]"),
            std::string::npos);
  EXPECT_NE(errorOf("pixel_loss: l1\n").find("pixel_loss: unknown robust loss"), std::string::npos);
}

TEST(OptionsFile, EveryNumberHasARangeAndMustBeFinite) {
  // The values an adversarial run found accepted: a negative iteration cap, NaN thresholds and tolerances.
  EXPECT_EQ(errorOf("ata: {max_iterations: -5}\n"), "opts.yaml: ata.max_iterations: must be in [1, 1e+07], got -5");
  EXPECT_EQ(errorOf("min_rotation_deg: .nan\n"), "opts.yaml: min_rotation_deg: not a finite number (.nan)");
  EXPECT_EQ(errorOf("outliers: {threshold: .nan}\n"), "opts.yaml: outliers.threshold: not a finite number (.nan)");
  EXPECT_EQ(errorOf("ata: {tolerance: .inf}\n"), "opts.yaml: ata.tolerance: not a finite number (.inf)");
  EXPECT_EQ(errorOf("robust_scale: -.inf\n"), "opts.yaml: robust_scale: not a finite number (-.inf)");
  EXPECT_EQ(errorOf("max_rotation_deg: 181\n"), "opts.yaml: max_rotation_deg: must be in (0, 180], got 181");
  EXPECT_EQ(errorOf("max_pairs: 0\n"), "opts.yaml: max_pairs: must be in [1, 1e+08], got 0");
  EXPECT_EQ(errorOf("ata: {tolerance: [1]}\n"), "opts.yaml: ata.tolerance: expected a number, got a list");
  EXPECT_EQ(errorOf("ata: 3\n"), "opts.yaml: ata: expected a mapping");
  EXPECT_EQ(errorOf("ata_init: ata\n"), "opts.yaml: ata_init: must be identity or another method than ata");
  // What yaml-cpp would take silently: a key twice (the first would win), a key that is not text.
  EXPECT_EQ(errorOf("setup: 1\nmethod: tsai\nmethod: ata\n").find("opts.yaml: line 3: duplicate key 'method'"), 0u);
  EXPECT_EQ(errorOf("? [a]\n: 1\n"), "opts.yaml: line 1: a key must be plain text, not a list");
}

TEST(OptionTable, CoversEveryKeyOfTheShippedFileOnceWithAFlag) {
  // Every key of config/calibration.yaml is in the table (the file loads), and the table has no key twice and
  // no flag twice.
  std::set<std::string> keys, flags;
  for (const OptionSpec& spec : calibrationOptionTable()) {
    EXPECT_TRUE(keys.insert(spec.key).second) << spec.key;
    EXPECT_TRUE(flags.insert(spec.flag).second) << spec.flag;
    EXPECT_FALSE(spec.help.empty()) << spec.key;
    // The default shown by --help reads back to the default.
    CalibrationOptions o;
    applyOptionText(spec, spec.show(CalibrationOptions()), "--" + spec.flag, &o);
    EXPECT_EQ(spec.show(o), spec.show(CalibrationOptions())) << spec.key;
  }
  // ... and the shipped file documents every key of the table: the keys it sets, and under `sigmas: auto` the
  // mapping's keys, shown commented out ("#  robot_rotation_deg: 0.2").
  const std::string path = handeye_ata::test::packageDir() + "/config/calibration.yaml";
  const YAML::Node file = YAML::LoadFile(path);
  std::set<std::string> documented;
  for (const auto& kv : file) {
    const std::string key = kv.first.Scalar();
    if (kv.second.IsMap()) {
      for (const auto& sub : kv.second) documented.insert(key + "." + sub.first.Scalar());
    } else {
      documented.insert(key);
    }
  }
  std::ifstream text(path);
  std::string line, section;
  while (std::getline(text, line)) {
    if (!line.empty() && line[0] != '#' && line[0] != ' ') section = line.substr(0, line.find(':'));
    const std::smatch m = [&] {
      std::smatch r;
      std::regex_search(line, r, std::regex("^#  ([a-z_]+): "));
      return r;
    }();
    if (section == "sigmas" && !m.empty()) documented.insert("sigmas." + m[1].str());
  }
  EXPECT_EQ(documented, keys);
}

TEST(OptionTable, CommandLineTextIsCheckedLikeTheFile) {
  const auto flagError = [](const std::string& flag, const std::string& text) -> std::string {
    for (const OptionSpec& spec : calibrationOptionTable()) {
      if (spec.flag != flag) continue;
      CalibrationOptions o;
      try {
        applyOptionText(spec, text, "--" + flag, &o);
      } catch (const HandEyeError& e) {
        return e.what();
      }
      return "";
    }
    return "no such flag";
  };
  EXPECT_EQ(flagError("ata-max-iterations", "-5"), "--ata-max-iterations: must be in [1, 1e+07], got -5");
  EXPECT_EQ(flagError("min-rotation-deg", "nan"), "--min-rotation-deg: expected a number, got nan");
  EXPECT_EQ(flagError("outlier-threshold", "1e400"), "--outlier-threshold: expected a number, got 1e400");
  EXPECT_EQ(flagError("ata-tolerance", ".nan"), "--ata-tolerance: not a finite number (.nan)");
  EXPECT_EQ(flagError("robust-scale", "2.5"), "");
  EXPECT_EQ(flagError("method", "magic").rfind("--method: unknown method 'magic'", 0), 0u);
  EXPECT_EQ(flagError("reject-outliers", "maybe"), "--reject-outliers: expected true or false, got maybe");
  CalibrationOptions o;
  for (const OptionSpec& spec : calibrationOptionTable()) {
    if (spec.flag == "ata-max-iterations") applyOptionText(spec, "50", "--ata-max-iterations", &o);
  }
  EXPECT_EQ(o.solver.ata_max_iterations, 50);
}

TEST(OptionsFile, CameraSigmasOfEveryAxisAndInPnpTerms) {
  // camera_rotation_deg alone is the sigma about every axis; camera_rotation_normal_deg refines it whatever their
  // order in the file; the same for the translation along the optical axis.
  CalibrationOptions o = parseCalibrationOptions("sigmas:\n  camera_rotation_deg: 0.3\n", "a.yaml");
  EXPECT_DOUBLE_EQ(o.refinement.sigmas.camera_rotation_deg, 0.3);
  EXPECT_DOUBLE_EQ(o.refinement.sigmas.camera_rotation_normal_deg, 0.3);
  EXPECT_EQ(o.refinement.noise.mode, SigmaMode::Prior);
  o = parseCalibrationOptions(
      "sigmas:\n  camera_translation_axial_m: 0.002\n  camera_translation_m: 0.0005\n"
      "  camera_rotation_normal_deg: 0.02\n  camera_rotation_deg: 0.1\n",
      "b.yaml");
  EXPECT_DOUBLE_EQ(o.refinement.sigmas.camera_translation_m, 0.0005);
  EXPECT_DOUBLE_EQ(o.refinement.sigmas.camera_translation_axial_m, 0.002);
  EXPECT_DOUBLE_EQ(o.refinement.sigmas.camera_rotation_deg, 0.1);
  EXPECT_DOUBLE_EQ(o.refinement.sigmas.camera_rotation_normal_deg, 0.02);
  o = parseCalibrationOptions("noise_estimation:\n  camera_model: isotropic\n  anisotropy_sigmas: 2\n", "c.yaml");
  EXPECT_EQ(o.refinement.noise.camera_model, CameraNoiseModel::Isotropic);
  EXPECT_DOUBLE_EQ(o.refinement.noise.anisotropy_sigmas, 2.0);
  try {
    parseCalibrationOptions("noise_estimation:\n  camera_model: ellipsoid\n", "d.yaml");
    FAIL() << "an unknown camera noise model was accepted";
  } catch (const HandEyeError& e) {
    EXPECT_EQ(
        std::string(e.what()),
        "d.yaml: noise_estimation.camera_model: unknown camera noise model 'ellipsoid' (expected pnp or isotropic)");
  }
}

TEST(OptionsFile, TheCameraModelRefinementAndItsPriors) {
  const CalibrationOptions o = parseCalibrationOptions(
      "refine_camera_model: on\ncamera_model_prior: {focal_fraction: 0.02, principal_point_px: 4, radial: 0}\n", "x");
  EXPECT_EQ(o.refine_camera_model, CameraModelMode::On);
  EXPECT_EQ(o.refinement.camera_model.focal_fraction, 0.02);
  EXPECT_EQ(o.refinement.camera_model.principal_point_px, 4.0);
  EXPECT_EQ(o.refinement.camera_model.radial, 0.0);
  EXPECT_EQ(CalibrationOptions().refine_camera_model, CameraModelMode::Auto);
  EXPECT_NE(errorOf("refine_camera_model: sometimes\n").find("refine_camera_model: unknown refine_camera_model"),
            std::string::npos);
  EXPECT_NE(errorOf("camera_model_prior: {focal_fraction: -0.1}\n").find("camera_model_prior.focal_fraction: must be"),
            std::string::npos);
}
