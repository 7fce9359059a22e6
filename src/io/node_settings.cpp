#include "handeye_ata/io/node_settings.h"

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <filesystem>
#include <functional>
#include <map>
#include <sstream>

#include "handeye_ata/core/error.h"
#include "handeye_ata/core/text.h"
#include "handeye_ata/core/yaml_util.h"
#include "handeye_ata/io/options_io.h"
#include "handeye_ata/io/sample_store.h"
#include "handeye_ata/io/yaml_io.h"

namespace handeye_ata {

namespace {

using Setter = std::function<void(const YAML::Node&, const std::string& key)>;

constexpr double kHour = 3600.0;  // s; the longest a time setting may be

// A finite number, positive (or non-negative) and at most `max`.
double number(const YAML::Node& n, const std::string& key, bool allow_zero, double max) {
  const double v = yamlNumber(n, key, allow_zero ? Sign::NonNegative : Sign::Positive);
  if (v > max) {
    std::ostringstream s;
    s << "must be at most " << max << ", got " << v;
    throw HandEyeError(key + ": " + s.str());
  }
  return v;
}

std::string text(const YAML::Node& n, const std::string& key) { return yamlText(n, key); }

bool boolean(const YAML::Node& n, const std::string& key) { return yamlFlag(n, key); }

PoseSource poseSource(const YAML::Node& n, const std::string& key) {
  const std::string v = text(n, key);
  if (v == "tf") return PoseSource::Tf;
  if (v == "topic") return PoseSource::Topic;
  throw HandEyeError(key + ": unknown source '" + v + "' (expected tf or topic)");
}

template <class F>
auto rethrowWithKey(const std::string& key, F f) -> decltype(f()) {
  try {
    return f();
  } catch (const HandEyeError& e) {
    throw HandEyeError(key + ": " + e.what());
  }
}

// Setters of the common kinds: a number (see number()), a string, a frame name, a flag, a whole number from 1 to
// 1000000.
Setter num(double* v, bool allow_zero, double max) {
  return [v, allow_zero, max](const YAML::Node& n, const std::string& k) { *v = number(n, k, allow_zero, max); };
}
Setter str(std::string* v) {
  return [v](const YAML::Node& n, const std::string& k) { *v = text(n, k); };
}
Setter frame(std::string* v) {
  return [v](const YAML::Node& n, const std::string& k) { *v = normalizedFrame(text(n, k)); };
}
Setter flag(bool* v) {
  return [v](const YAML::Node& n, const std::string& k) { *v = boolean(n, k); };
}
Setter count(int* v) {
  return [v](const YAML::Node& n, const std::string& k) {
    const double x = number(n, k, false, 1e6);
    if (x != std::floor(x)) throw HandEyeError(k + ": expected a whole number from 1 to 1000000");
    *v = static_cast<int>(x);
  };
}

// stereo_baseline_m: a finite number of metres within 10 m.
double stereoBaseline(const YAML::Node& n, const std::string& k) {
  double v = 0.0;
  try {
    v = n.as<double>();
  } catch (const YAML::Exception&) {
    throw HandEyeError(k + ": expected a number");
  }
  if (!std::isfinite(v)) throw HandEyeError(k + ": not a finite number");
  if (std::abs(v) > 10.0) throw HandEyeError(k + ": must be within 10 m");
  return v;
}

// time_offset_s: auto, or a finite number of seconds within an hour.
void setTimeOffset(const YAML::Node& n, const std::string& k, NodeSettings* o) {
  o->time_offset_auto = n.IsScalar() && n.Scalar() == "auto";
  if (o->time_offset_auto) return;
  double v = 0.0;
  try {
    v = n.as<double>();
  } catch (const YAML::Exception&) {
    throw HandEyeError(k + ": expected a number (s) or auto");
  }
  if (!std::isfinite(v) || std::abs(v) > kHour) throw HandEyeError(k + ": expected a finite number within +-3600 s");
  o->pairing.time_offset_s = v;
}

// compute_service: a service name, not empty.
std::string serviceName(const YAML::Node& n, const std::string& k) {
  const std::string name = text(n, k);
  if (name.empty() || name == "~" || name == "~/") {
    throw HandEyeError(k + ": empty (expected a service name, e.g. /compute_handeye or ~compute_handeye)");
  }
  return name;
}

// solver: a mapping of solver settings (or nothing).
YAML::Node solverMapping(const YAML::Node& n, const std::string& k) {
  if (!n.IsMap() && !n.IsNull()) throw HandEyeError(k + ": expected a mapping of solver settings");
  return n;
}

// Every parameter of config/handeye_calibrator.yaml, one row each: its key and what reads it into `o`. solver_config
// and solver go aside: they are applied after the other keys.
std::map<std::string, Setter> parameterTable(NodeSettings* o, std::optional<std::string>* solver_config,
                                             std::optional<YAML::Node>* solver) {
  PairingOptions* p = &o->pairing;
  return {
      {"setup", [o](const YAML::Node& n,
                    const std::string& k) { o->setup = rethrowWithKey(k, [&] { return parseSetup(text(n, k)); }); }},
      {"robot_base_frame", frame(&o->frames.robot_base)},
      {"robot_effector_frame", frame(&o->frames.robot_effector)},
      {"camera_frame", frame(&o->frames.camera)},
      {"camera_right_frame", frame(&o->frames.camera_right)},
      {"target_frame", frame(&o->frames.target)},
      {"robot_source", [o](const YAML::Node& n, const std::string& k) { o->robot_source = poseSource(n, k); }},
      {"robot_pose_topic", str(&o->robot_pose_topic)},
      {"target_source", [o](const YAML::Node& n, const std::string& k) { o->target_source = poseSource(n, k); }},
      {"target_pose_topic", str(&o->target_pose_topic)},
      {"target_pose_right_topic", str(&o->target_pose_right_topic)},
      {"camera_info_topic", str(&o->camera_info_topic)},
      {"camera_right_info_topic", str(&o->camera_right_info_topic)},
      {"check_robot_pose_frame", flag(&o->check_robot_pose_frame)},
      {"transform_target_poses", flag(&o->transform_target_poses)},
      {"stereo_baseline_m",
       [o](const YAML::Node& n, const std::string& k) { o->stereo_baseline_m = stereoBaseline(n, k); }},
      {"mode",
       [p](const YAML::Node& n, const std::string& k) {
         p->mode = rethrowWithKey(k, [&] { return parseCaptureMode(text(n, k)); });
       }},
      {"history_s", num(&p->history_s, false, kHour)},
      {"max_gap_s", num(&p->max_gap_s, false, 60.0)},
      {"max_age_s", num(&p->max_age_s, false, kHour)},
      {"max_wait_s", num(&p->max_wait_s, false, kHour)},
      {"max_future_s", num(&p->max_future_s, false, kHour)},
      {"still_window_s", num(&p->still_window_s, true, 60.0)},
      {"still_rotation_deg", num(&p->still_rotation_deg, true, 180.0)},
      {"still_translation_mm", num(&p->still_translation_mm, true, 1e6)},
      {"stereo_tolerance_s", num(&p->stereo_tolerance_s, true, 10.0)},
      {"quaternion_tolerance", num(&p->quaternion_tolerance, false, 1.0)},
      {"auto_min_rotation_deg", num(&p->auto_min_rotation_deg, true, 180.0)},
      {"auto_min_translation_mm", num(&p->auto_min_translation_mm, true, 1e6)},
      {"stereo_check_rotation_deg", num(&p->stereo_check_rotation_deg, true, 180.0)},
      {"stereo_check_translation_mm", num(&p->stereo_check_translation_mm, true, 1e6)},
      {"pause_max_observations", count(&p->pause_max_observations)},
      {"pause_min_observations", count(&p->pause_min_observations)},
      {"pause_window_s", num(&p->pause_window_s, true, kHour)},
      {"pause_max_rotation_deg", num(&p->pause_max_rotation_deg, false, 180.0)},
      {"pause_max_translation_mm", num(&p->pause_max_translation_mm, false, 1e6)},
      {"time_offset_s", [o](const YAML::Node& n, const std::string& k) { setTimeOffset(n, k, o); }},
      {"time_offset_file", str(&o->time_offset_file)},
      {"estimate_time_offset", flag(&o->estimate_time_offset)},
      {"time_offset_history_s", num(&o->time_offset_history_s, false, kHour)},
      {"time_offset_max_s", num(&o->time_offset.max_offset_s, false, 60.0)},
      {"samples_file", str(&o->samples_file)},
      {"result_file", str(&o->result_file)},
      {"resume", flag(&o->resume)},
      {"publish_tf", flag(&o->publish_tf)},
      {"status_rate_hz", num(&o->status_rate_hz, false, 1000.0)},
      {"take_timeout_s", num(&o->take_timeout_s, false, kHour)},
      {"next_pose",
       [o](const YAML::Node& n, const std::string& k) { o->next_pose = parseNextPoseSettings(n, k, o->next_pose); }},
      {"compute_service", [o](const YAML::Node& n, const std::string& k) { o->compute_service = serviceName(n, k); }},
      {"solver_config", [solver_config](const YAML::Node& n, const std::string& k) { *solver_config = text(n, k); }},
      {"solver", [solver](const YAML::Node& n, const std::string& k) { *solver = solverMapping(n, k); }},
  };
}

// What single parameters cannot check: the stereo frame of a right topic, the history against the windows it
// serves, the pause's observation counts.
void checkRelations(const NodeSettings& o) {
  const PairingOptions& p = o.pairing;
  if (!o.target_pose_right_topic.empty() && o.frames.camera_right.empty()) {
    throw HandEyeError("camera_right_frame: required when target_pose_right_topic is set (stereo)");
  }
  if (p.history_s < 2.0 * std::max(p.max_age_s, p.still_window_s)) {
    throw HandEyeError("history_s: must be at least twice max_age_s and still_window_s");
  }
  if (p.pause_min_observations > p.pause_max_observations) {
    throw HandEyeError("pause_min_observations: more than pause_max_observations (" +
                       std::to_string(p.pause_max_observations) + ")");
  }
}

// The keys of `root` applied through the table, then their relations checked; every error names `source`.
void applyParameters(const YAML::Node& root, const std::string& source, const std::map<std::string, Setter>& keys,
                     const NodeSettings& o) {
  try {
    for (const auto& kv : root) {
      const std::string key = kv.first.as<std::string>();
      const auto it = keys.find(key);
      if (it == keys.end()) throw HandEyeError(key + ": unknown parameter (see config/handeye_calibrator.yaml)");
      it->second(kv.second, key);
    }
    checkRelations(o);
  } catch (const HandEyeError& e) {
    throw HandEyeError(source + ": " + e.what());
  } catch (const YAML::Exception& e) {
    throw HandEyeError(source + ": unexpected structure (" + e.what() + ")");
  }
}

// The solver settings: the solver_config file first, the inline `solver` settings on top, whatever their order in
// the mapping.
void applySolverSettings(const std::optional<std::string>& solver_config, const std::optional<YAML::Node>& solver,
                         const std::string& source, NodeSettings* o) {
  if (solver_config && !solver_config->empty()) {
    o->solver = loadCalibrationOptions(sessionPath(*solver_config, ""), o->solver);
  }
  if (solver && solver->IsMap()) {
    o->solver = parseCalibrationOptions(YAML::Dump(*solver), source + ": solver", o->solver);
  }
}

// The files resolved (sessionPath), and what the pairing takes from the other settings.
void resolveFilesAndPairing(NodeSettings* o) {
  o->samples_file = sessionPath(o->samples_file, "samples.yaml");
  o->result_file = sessionPath(o->result_file, "result.yaml");
  if (!o->time_offset_file.empty()) o->time_offset_file = sessionPath(o->time_offset_file, "");
  o->pairing.stereo = o->stereo();
  o->pairing.record_streams_s = o->estimate_time_offset ? o->time_offset_history_s : 0.0;
}

}  // namespace

std::string toString(PoseSource source) { return source == PoseSource::Tf ? "tf" : "topic"; }

SampleSet NodeSettings::sessionHeader() const {
  SampleSet header;
  header.setup = setup;
  header.frames = frames;
  return header;
}

NodeSettings parseNodeSettings(const std::string& yaml_text, const std::string& source, const NodeSettings& base) {
  NodeSettings o = base;
  const YAML::Node root = loadYaml(yaml_text, source);
  if (root.IsNull()) return o;
  if (!root.IsMap()) throw HandEyeError(source + ": expected a mapping of parameters");
  std::optional<std::string> solver_config;
  std::optional<YAML::Node> solver;
  applyParameters(root, source, parameterTable(&o, &solver_config, &solver), o);
  applySolverSettings(solver_config, solver, source, &o);
  resolveFilesAndPairing(&o);
  return o;
}

std::string resolveTimeOffset(NodeSettings* settings, bool own_session) {
  if (!settings->time_offset_auto) return "";
  settings->pairing.time_offset_s = 0.0;
  const std::string zero = "; time offset 0 until an estimate is made";
  const bool named = !settings->time_offset_file.empty();
  if (!named && !own_session) {
    return "time_offset_s auto: no estimate yet (no time_offset_file named; a result file of another session is not "
           "read)" +
           zero;
  }
  const std::string& file = named ? settings->time_offset_file : settings->result_file;
  const std::string which = file + (named ? " (time_offset_file)" : " (this session's result_file: resume)");
  if (!std::filesystem::exists(file))
    return "time_offset_s auto: no estimate yet (" + which + " does not exist)" + zero;
  try {
    const ResultFile r = loadResult(file);
    if (!r.time_offset_s) return "time_offset_s auto: " + which + " holds no time offset estimate" + zero;
    settings->pairing.time_offset_s = *r.time_offset_s;
    return "time_offset_s auto: " + formatFixed(*r.time_offset_s * 1000.0, 2) + " ms" +
           (r.time_offset_sigma_s ? " +- " + formatFixed(*r.time_offset_sigma_s * 1000.0, 2) + " ms" : "") +
           ", the estimate in " + which;
  } catch (const HandEyeError& e) {
    return std::string("time_offset_s auto: ") + e.what() + zero;
  }
}

std::string keyValueToYaml(const std::string& assignment) {
  const size_t eq = assignment.find('=');
  if (eq == std::string::npos || eq == 0) {
    throw HandEyeError("'" + assignment + "': expected KEY=VALUE");
  }
  const YAML::Node value = loadYaml(assignment.substr(eq + 1), "'" + assignment + "'");
  YAML::Node map;
  map[assignment.substr(0, eq)] = value.IsNull() ? YAML::Node(std::string()) : value;
  return YAML::Dump(map);
}

}  // namespace handeye_ata
