#include "handeye_ata/io/next_pose_settings.h"

#include <algorithm>
#include <functional>
#include <map>
#include <sstream>

#include "handeye_ata/core/error.h"
#include "handeye_ata/core/se3.h"
#include "handeye_ata/core/yaml_util.h"
#include "handeye_ata/io/sample_store.h"

namespace handeye_ata {

std::string toString(WorkspaceKind kind) {
  switch (kind) {
    case WorkspaceKind::None:
      return "none";
    case WorkspaceKind::Rcm:
      return "rcm";
    case WorkspaceKind::Box:
      return "box";
    case WorkspaceKind::File:
      return "file";
  }
  return "none";
}

namespace {

WorkspaceKind parseWorkspaceKind(const std::string& text, const std::string& field) {
  if (text == "none") return WorkspaceKind::None;
  if (text == "rcm") return WorkspaceKind::Rcm;
  if (text == "box") return WorkspaceKind::Box;
  if (text == "file") return WorkspaceKind::File;
  failField(field, "unknown workspace '" + text + "' (expected none, rcm, box or file)");
}

using Handler = std::function<void(const YAML::Node&, const std::string&)>;

void applyKeys(const YAML::Node& node, const std::string& field, const std::map<std::string, Handler>& keys) {
  if (!node || node.IsNull()) return;
  if (!node.IsMap()) failField(field, "expected a mapping");
  for (const auto& kv : node) {
    const std::string key = kv.first.as<std::string>();
    const auto it = keys.find(key);
    const std::string sub = field + "." + key;
    if (it == keys.end()) failField(sub, "unknown parameter (see config/handeye_calibrator.yaml)");
    it->second(kv.second, sub);
  }
}

Handler positive(double* out) {
  return [out](const YAML::Node& n, const std::string& f) { *out = yamlNumber(n, f, Sign::Positive); };
}
Handler nonNegative(double* out) {
  return [out](const YAML::Node& n, const std::string& f) { *out = yamlNumber(n, f, Sign::NonNegative); };
}
Handler text(std::string* out) {
  return [out](const YAML::Node& n, const std::string& f) {
    *out = yamlText(n, f);
    if (!out->empty()) *out = sessionPath(*out, "");
  };
}

// [yaw deg, pitch deg, insertion mm, roll deg] -> rad, rad, m, rad.
Vector4d jointsFromDegMm(const YAML::Node& n, const std::string& f) {
  Vector4d q = yamlVector<4>(n, f);
  q(0) *= kDegToRad;
  q(1) *= kDegToRad;
  q(2) *= 1e-3;
  q(3) *= kDegToRad;
  return q;
}

}  // namespace

NextPoseSettings parseNextPoseSettings(const YAML::Node& node, const std::string& field, const NextPoseSettings& base) {
  NextPoseSettings s = base;
  NextPoseOptions& o = s.options;
  std::optional<Eigen::Vector3d> box_min, box_max;
  const std::map<std::string, Handler> rcm_keys = {
      {"convention",
       [&](const YAML::Node& n, const std::string& f) {
         try {
           s.chain.convention = parseRcmConvention(yamlText(n, f));
         } catch (const HandEyeError& e) {
           failField(f, e.what());
         }
       }},
      {"lower", [&](const YAML::Node& n, const std::string& f) { s.limits.lower = jointsFromDegMm(n, f); }},
      {"upper", [&](const YAML::Node& n, const std::string& f) { s.limits.upper = jointsFromDegMm(n, f); }},
      {"joint_names",
       [&](const YAML::Node& n, const std::string& f) {
         if (!n.IsSequence() || n.size() != 4) failField(f, "expected 4 names (yaw, pitch, insertion, roll)");
         s.joint_names.clear();
         for (size_t k = 0; k < 4; ++k) s.joint_names.push_back(yamlText(n[k], f + "[" + std::to_string(k) + "]"));
       }},
      {"base_T_rcm", [&](const YAML::Node& n, const std::string& f) { s.chain.base_T_rcm = parsePose(n, f); }},
      {"tip_T_effector", [&](const YAML::Node& n, const std::string& f) { s.chain.tip_T_effector = parsePose(n, f); }},
  };
  const std::map<std::string, Handler> box_keys = {
      {"min", [&](const YAML::Node& n, const std::string& f) { box_min = yamlVector<3>(n, f); }},
      {"max", [&](const YAML::Node& n, const std::string& f) { box_max = yamlVector<3>(n, f); }},
      {"taught_points",
       [&](const YAML::Node& n, const std::string& f) {
         if (!n.IsSequence()) failField(f, "expected a list of [x, y, z] points (m)");
         s.taught_points.clear();
         for (size_t k = 0; k < n.size(); ++k)
           s.taught_points.push_back(yamlVector<3>(n[k], f + "[" + std::to_string(k) + "]"));
       }},
  };
  const std::map<std::string, Handler> keys = {
      {"workspace",
       [&](const YAML::Node& n, const std::string& f) { s.workspace = parseWorkspaceKind(yamlText(n, f), f); }},
      {"criterion",
       [&](const YAML::Node& n, const std::string& f) {
         try {
           o.criterion = parseDesignCriterion(yamlText(n, f));
         } catch (const HandEyeError& e) {
           failField(f, e.what());
         }
       }},
      {"candidates",
       [&](const YAML::Node& n, const std::string& f) {
         const double v = yamlNumber(n, f, Sign::Positive);
         if (v != static_cast<int>(v) || v > 1e6) failField(f, "expected a whole number from 1 to 1000000");
         s.candidates = static_cast<int>(v);
       }},
      {"seed", [&](const YAML::Node& n,
                   const std::string& f) { s.seed = static_cast<int>(yamlNumber(n, f, Sign::NonNegative)); }},
      {"goal_rotation_deg", positive(&o.goal_rotation_deg)},
      {"goal_translation_mm", positive(&o.goal_translation_mm)},
      {"min_gain", nonNegative(&o.min_gain)},
      {"prior_rotation_deg", positive(&o.prior_rotation_deg)},
      {"prior_translation_mm", positive(&o.prior_translation_mm)},
      {"prior_hand_eye", [&](const YAML::Node& n, const std::string& f) { s.prior_hand_eye = parsePose(n, f); }},
      {"margin_px", nonNegative(&o.view.margin_px)},
      {"max_obliquity_deg", positive(&o.view.max_obliquity_deg)},
      {"avoid_rotation_deg", nonNegative(&o.avoid_rotation_deg)},
      {"avoid_translation_mm", nonNegative(&o.avoid_translation_mm)},
      {"rcm", [&](const YAML::Node& n, const std::string& f) { applyKeys(n, f, rcm_keys); }},
      {"box", [&](const YAML::Node& n, const std::string& f) { applyKeys(n, f, box_keys); }},
      {"poses_file", text(&s.poses_file)},
      {"look_at_max_tilt_deg", positive(&s.look_at_max_tilt_deg)},
      {"look_at_max_roll_deg", nonNegative(&s.look_at_max_roll_deg)},
      {"target_file", text(&s.target_file)},
      {"camera_file", text(&s.camera_file)},
      {"camera_right_file", text(&s.camera_right_file)},
  };
  applyKeys(node, field, keys);
  if (box_min || box_max) {
    if (!box_min || !box_max) failField(field + ".box", "give both min and max (m), or taught_points");
    if (!((*box_min).array() < (*box_max).array()).all())
      failField(field + ".box", "min must be below max on every axis");
    s.box = Eigen::AlignedBox3d(*box_min, *box_max);
  }
  for (int k = 0; k < 4; ++k) {
    if (!(s.limits.lower(k) <= s.limits.upper(k))) {
      failField(field + ".rcm", "lower is above upper for joint " + std::to_string(k));
    }
  }
  if (s.workspace == WorkspaceKind::Rcm && s.limits.lower == s.limits.upper) {
    failField(field + ".rcm", "lower and upper joint limits are required by workspace: rcm");
  }
  if (s.workspace == WorkspaceKind::File && s.poses_file.empty())
    failField(field + ".poses_file", "required by workspace: file");
  return s;
}

std::string nextPoseSummary(const NextPoseSettings& settings, size_t file_poses, bool view_checked) {
  const NextPoseOptions& o = settings.options;
  const size_t scored =
      settings.workspace == WorkspaceKind::File ? file_poses : static_cast<size_t>(std::max(0, settings.candidates));
  std::ostringstream out;
  out << "next pose from workspace " << toString(settings.workspace) << ", " << scored
      << (settings.workspace == WorkspaceKind::File ? " candidates read from " + settings.poses_file : " candidates")
      << ", " << toString(o.criterion) << ", goal " << o.goal_rotation_deg << " deg / " << o.goal_translation_mm
      << " mm" << (view_checked ? "" : "; no target_file: the view is not checked");
  return out.str();
}

}  // namespace handeye_ata
