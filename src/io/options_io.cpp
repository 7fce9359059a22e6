#include "handeye_ata/io/options_io.h"

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <fstream>
#include <functional>
#include <map>
#include <sstream>

#include "handeye_ata/core/error.h"
#include "handeye_ata/core/yaml_util.h"

namespace handeye_ata {

namespace {

using Setter = std::function<void(const YAML::Node&, const std::string& key)>;

double number(const YAML::Node& n, const std::string& key, bool positive) {
  return yamlNumber(n, key, positive ? Sign::Positive : Sign::NonNegative);
}

int count(const YAML::Node& n, const std::string& key) {
  const double v = number(n, key, true);
  if (v != std::floor(v)) throw HandEyeError(key + ": expected a whole number");
  return static_cast<int>(v);
}

std::string text(const YAML::Node& n, const std::string& key) { return yamlText(n, key); }

bool flag(const YAML::Node& n, const std::string& key) { return yamlFlag(n, key); }

void apply(const YAML::Node& node, const std::string& prefix, const std::map<std::string, Setter>& setters) {
  if (!node.IsMap()) throw HandEyeError((prefix.empty() ? std::string("document") : prefix) + ": expected a mapping");
  for (const auto& kv : node) {
    const std::string key = kv.first.as<std::string>();
    const std::string full = prefix.empty() ? key : prefix + "." + key;
    const auto it = setters.find(key);
    if (it == setters.end()) throw HandEyeError(full + ": unknown key");
    it->second(kv.second, full);
  }
}

}  // namespace

CalibrationOptions parseCalibrationOptions(const std::string& yaml_text, const std::string& source,
                                           const CalibrationOptions& base) {
  CalibrationOptions o = base;
  const YAML::Node root = loadYaml(yaml_text, source);
  if (root.IsNull()) return o;
  const std::map<std::string, Setter> ata = {
      {"tolerance", [&](const YAML::Node& n, const std::string& k) { o.solver.ata_tolerance = number(n, k, true); }},
      {"stable_iterations",
       [&](const YAML::Node& n, const std::string& k) { o.solver.ata_stable_iterations = count(n, k); }},
      {"max_iterations", [&](const YAML::Node& n, const std::string& k) { o.solver.ata_max_iterations = count(n, k); }},
      {"twist_weight", [&](const YAML::Node& n, const std::string& k) { o.solver.ata_twist_weight = number(n, k, true); }},
      {"weighting",
       [&](const YAML::Node& n, const std::string& k) {
         const std::string v = text(n, k);
         if (v == "residual") o.solver.ata_weighting = AtaWeighting::Residual;
         else if (v == "length_scale") o.solver.ata_weighting = AtaWeighting::LengthScale;
         else throw HandEyeError(k + ": unknown weighting '" + v + "' (expected residual or length_scale)");
       }},
  };
  NoiseSigmas& s = o.refinement.sigmas;
  const std::map<std::string, Setter> sigmas = {
      {"robot_rotation_deg", [&](const YAML::Node& n, const std::string& k) { s.robot_rotation_deg = number(n, k, true); }},
      {"robot_translation_m", [&](const YAML::Node& n, const std::string& k) { s.robot_translation_m = number(n, k, true); }},
      {"camera_rotation_deg", [&](const YAML::Node& n, const std::string& k) { s.camera_rotation_deg = number(n, k, true); }},
      {"camera_translation_m",
       [&](const YAML::Node& n, const std::string& k) { s.camera_translation_m = number(n, k, true); }},
      {"stereo_rotation_deg", [&](const YAML::Node& n, const std::string& k) { s.stereo_rotation_deg = number(n, k, true); }},
      {"stereo_translation_m",
       [&](const YAML::Node& n, const std::string& k) { s.stereo_translation_m = number(n, k, true); }},
      {"camera_covariance_scale",
       [&](const YAML::Node& n, const std::string& k) { s.camera_covariance_scale = number(n, k, true); }},
      {"pixel_px", [&](const YAML::Node& n, const std::string& k) { s.pixel_px = number(n, k, true); }},
  };
  NoiseEstimationOptions& ne = o.refinement.noise;
  const std::map<std::string, Setter> noise_estimation = {
      {"prior_dof", [&](const YAML::Node& n, const std::string& k) { ne.prior_dof = number(n, k, false); }},
      {"max_iterations", [&](const YAML::Node& n, const std::string& k) { ne.max_iterations = count(n, k); }},
      {"tolerance", [&](const YAML::Node& n, const std::string& k) { ne.tolerance = number(n, k, true); }},
      {"max_relative_uncertainty",
       [&](const YAML::Node& n, const std::string& k) { ne.max_relative_uncertainty = number(n, k, true); }},
      {"separability_correlation",
       [&](const YAML::Node& n, const std::string& k) {
         ne.separability_correlation = number(n, k, true);
         if (ne.separability_correlation >= 1.0) throw HandEyeError(k + ": must be below 1");
       }},
      {"split_shares",
       [&](const YAML::Node& n, const std::string& k) {
         if (!n.IsSequence() || n.size() == 0) throw HandEyeError(k + ": expected a list of numbers in (0, 1)");
         o.split_shares.clear();
         for (size_t i = 0; i < n.size(); ++i) {
           const double v = number(n[i], k + "[" + std::to_string(i) + "]", true);
           if (v >= 1.0) throw HandEyeError(k + "[" + std::to_string(i) + "]: must be below 1");
           o.split_shares.push_back(v);
         }
       }},
      {"split_effect_sigmas",
       [&](const YAML::Node& n, const std::string& k) { o.split_effect_sigmas = number(n, k, false); }},
  };
  // `sigmas: auto` (estimate, the defaults as the prior) or a mapping (estimate with it as the prior, or use it
  // as it is with fix_sigmas: true).
  bool sigmas_auto = false, fix_true = false;
  const Setter sigmas_setter = [&](const YAML::Node& n, const std::string& k) {
    if (n.IsScalar()) {
      if (text(n, k) != "auto") throw HandEyeError(k + ": expected auto or a mapping of sigmas");
      s = NoiseSigmas();
      if (!fix_true) o.refinement.noise.mode = SigmaMode::Auto;
      sigmas_auto = true;
      return;
    }
    apply(n, k, sigmas);
    if (o.refinement.noise.mode != SigmaMode::Fixed) o.refinement.noise.mode = SigmaMode::Prior;
  };
  OutlierOptions& out = o.outliers;
  const std::map<std::string, Setter> outliers = {
      {"reject", [&](const YAML::Node& n, const std::string& k) { out.reject = flag(n, k); }},
      {"threshold", [&](const YAML::Node& n, const std::string& k) { out.threshold = number(n, k, true); }},
      {"hypotheses", [&](const YAML::Node& n, const std::string& k) { out.hypotheses = count(n, k); }},
      {"min_samples", [&](const YAML::Node& n, const std::string& k) { out.min_samples = count(n, k); }},
  };
  ValidationOptions& val = o.validation;
  const std::map<std::string, Setter> validation = {
      {"enabled", [&](const YAML::Node& n, const std::string& k) { val.enabled = flag(n, k); }},
      {"max_leave_one_out", [&](const YAML::Node& n, const std::string& k) { val.max_leave_one_out = count(n, k); }},
      {"folds",
       [&](const YAML::Node& n, const std::string& k) {
         val.folds = count(n, k);
         if (val.folds < 2) throw HandEyeError(k + ": must be at least 2");
       }},
  };
  const std::map<std::string, Setter> top = {
      {"method",
       [&](const YAML::Node& n, const std::string& k) {
         o.method = text(n, k);
         try {
           findSolver(o.method);
         } catch (const HandEyeError& e) {
           throw HandEyeError(k + ": " + e.what());
         }
       }},
      {"refine",
       [&](const YAML::Node& n, const std::string& k) {
         try {
           o.refine = parseRefinement(text(n, k));
         } catch (const HandEyeError& e) {
           throw HandEyeError(k + ": " + e.what());
         }
       }},
      {"stereo",
       [&](const YAML::Node& n, const std::string& k) {
         try {
           o.stereo = parseStereoMode(text(n, k));
         } catch (const HandEyeError& e) {
           throw HandEyeError(k + ": " + e.what());
         }
       }},
      {"ata_init", [&](const YAML::Node& n, const std::string& k) { o.ata_init = text(n, k); }},
      {"pairing",
       [&](const YAML::Node& n, const std::string& k) {
         try {
           o.motions.pairing = parsePairing(text(n, k));
         } catch (const HandEyeError& e) {
           throw HandEyeError(k + ": " + e.what());
         }
       }},
      {"min_rotation_deg", [&](const YAML::Node& n, const std::string& k) { o.motions.min_rotation_deg = number(n, k, false); }},
      {"max_rotation_deg", [&](const YAML::Node& n, const std::string& k) { o.motions.max_rotation_deg = number(n, k, true); }},
      {"min_axis_spread_deg", [&](const YAML::Node& n, const std::string& k) { o.min_axis_spread_deg = number(n, k, false); }},
      {"refine_max_iterations",
       [&](const YAML::Node& n, const std::string& k) { o.refinement.max_iterations = count(n, k); }},
      {"ata", [&](const YAML::Node& n, const std::string& k) { apply(n, k, ata); }},
      {"sigmas", sigmas_setter},
      {"fix_sigmas",
       [&](const YAML::Node& n, const std::string& k) {
         fix_true = flag(n, k);
         SigmaMode& mode = o.refinement.noise.mode;
         if (fix_true) mode = SigmaMode::Fixed;
         else if (mode == SigmaMode::Fixed) mode = SigmaMode::Prior;
       }},
      {"noise_estimation", [&](const YAML::Node& n, const std::string& k) { apply(n, k, noise_estimation); }},
      {"never_worse", [&](const YAML::Node& n, const std::string& k) { o.never_worse = flag(n, k); }},
      {"never_worse_margin", [&](const YAML::Node& n, const std::string& k) { o.never_worse_margin = number(n, k, false); }},
      {"never_worse_sigmas", [&](const YAML::Node& n, const std::string& k) { o.never_worse_sigmas = number(n, k, false); }},
      {"pixel_loss",
       [&](const YAML::Node& n, const std::string& k) {
         try {
           o.refinement.pixel_loss = parseRobustLoss(text(n, k));
         } catch (const HandEyeError& e) {
           throw HandEyeError(k + ": " + e.what());
         }
       }},
      {"pixel_loss_scale",
       [&](const YAML::Node& n, const std::string& k) { o.refinement.pixel_loss_scale = number(n, k, true); }},
      {"robust_loss",
       [&](const YAML::Node& n, const std::string& k) {
         try {
           o.refinement.loss = parseRobustLoss(text(n, k));
         } catch (const HandEyeError& e) {
           throw HandEyeError(k + ": " + e.what());
         }
       }},
      {"robust_scale", [&](const YAML::Node& n, const std::string& k) { o.refinement.loss_scale = number(n, k, true); }},
      {"stereo_check_threshold",
       [&](const YAML::Node& n, const std::string& k) { o.stereo_check_threshold = number(n, k, true); }},
      {"outliers", [&](const YAML::Node& n, const std::string& k) { apply(n, k, outliers); }},
      {"validation", [&](const YAML::Node& n, const std::string& k) { apply(n, k, validation); }},
  };
  try {
    apply(root, "", top);
  } catch (const HandEyeError& e) {
    throw HandEyeError(source + ": " + e.what());
  }
  if (sigmas_auto && fix_true) {
    throw HandEyeError(source + ": fix_sigmas: true needs the sigmas mapping, not sigmas: auto");
  }
  if (o.motions.max_rotation_deg <= o.motions.min_rotation_deg) {
    throw HandEyeError(source + ": max_rotation_deg must be above min_rotation_deg");
  }
  return o;
}

CalibrationOptions loadCalibrationOptions(const std::string& path, const CalibrationOptions& base) {
  std::ifstream in(path);
  if (!in) throw HandEyeError(path + ": cannot open");
  std::stringstream ss;
  ss << in.rdbuf();
  return parseCalibrationOptions(ss.str(), path, base);
}

}  // namespace handeye_ata
