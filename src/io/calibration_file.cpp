#include "handeye_ata/io/calibration_file.h"

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <sstream>

#include "handeye_ata/core/error.h"
#include "handeye_ata/core/se3.h"
#include "handeye_ata/core/yaml_util.h"

namespace handeye_ata {

namespace {

std::string frameName(const YAML::Node& params, const std::string& prefix, std::initializer_list<const char*> keys) {
  for (const char* key : keys) {
    if (params[key] && params[key].IsScalar() && !params[key].as<std::string>().empty()) {
      return params[key].as<std::string>();
    }
  }
  throw HandEyeError(prefix + *keys.begin() + ": missing");
}

double number(const YAML::Node& map, const char* key, const std::string& field) {
  if (!map[key]) throw HandEyeError(field + "." + key + ": missing");
  try {
    const double v = map[key].as<double>();
    if (!std::isfinite(v)) throw HandEyeError(field + "." + key + ": not a finite number");
    return v;
  } catch (const YAML::Exception&) {
    throw HandEyeError(field + "." + key + ": expected a number");
  }
}

}  // namespace

ResultFile parseEasyHandeye(const std::string& yaml_text, const std::string& source) {
  const YAML::Node root = loadYamlMapping(yaml_text, source);
  try {
    // 0.3.0 and later keep the calibration parameters in a `parameters` mapping; before, at the top level.
    const bool nested = root["parameters"] && root["parameters"].IsMap();
    const YAML::Node params = nested ? root["parameters"] : root;
    const std::string prefix = nested ? "parameters." : "";
    if (!params["eye_on_hand"]) throw HandEyeError(prefix + "eye_on_hand: missing");
    bool eye_on_hand;
    try {
      eye_on_hand = params["eye_on_hand"].as<bool>();
    } catch (const YAML::Exception&) {
      throw HandEyeError(prefix + "eye_on_hand: expected true or false");
    }
    ResultFile r;
    r.setup = eye_on_hand ? Setup::EyeInHand : Setup::EyeOnBase;
    // The oldest releases (package handeyecalibration) named the frames tool_frame, base_link_frame and
    // optical_origin_frame.
    r.parent_frame = eye_on_hand ? frameName(params, prefix, {"robot_effector_frame", "tool_frame"})
                                 : frameName(params, prefix, {"robot_base_frame", "base_link_frame"});
    r.child_frame = frameName(params, prefix, {"tracking_base_frame", "optical_origin_frame"});
    const YAML::Node tr = root["transformation"];
    if (!tr || !tr.IsMap()) throw HandEyeError("transformation: missing (expected {x, y, z, qx, qy, qz, qw})");
    const Eigen::Vector3d t(number(tr, "x", "transformation"), number(tr, "y", "transformation"),
                            number(tr, "z", "transformation"));
    const Eigen::Vector4d q(number(tr, "qx", "transformation"), number(tr, "qy", "transformation"),
                            number(tr, "qz", "transformation"), number(tr, "qw", "transformation"));
    if (t.stableNorm() > kMaxTranslationM) {
      std::ostringstream s;
      s << "transformation: translation of " << t.stableNorm() << " m is beyond the " << kMaxTranslationM
        << " m a pose may have";
      throw HandEyeError(s.str());
    }
    if (std::abs(q.norm() - 1.0) > kQuaternionNormTolerance) {
      std::ostringstream s;
      s << "transformation: quaternion [qx, qy, qz, qw] has norm " << q.norm() << ", not 1 (tolerance "
        << kQuaternionNormTolerance << ")";
      throw HandEyeError(s.str());
    }
    r.parent_T_child = makePose(Eigen::Quaterniond(q(3), q(0), q(1), q(2)), t);
    r.method = "easy_handeye";
    return r;
  } catch (const HandEyeError& e) {
    throw HandEyeError(source + ": " + e.what());
  } catch (const YAML::Exception& e) {
    throw HandEyeError(source + ": unexpected structure (" + e.what() + ")");
  }
}

ResultFile parseEasyHandeye2(const std::string& yaml_text, const std::string& source) {
  const YAML::Node root = loadYamlMapping(yaml_text, source);
  try {
    const YAML::Node params = root["parameters"];
    if (!params || !params.IsMap()) throw HandEyeError("parameters: missing (expected a mapping)");
    if (!params["calibration_type"] || !params["calibration_type"].IsScalar()) {
      throw HandEyeError("parameters.calibration_type: missing (expected eye_in_hand or eye_on_base)");
    }
    const std::string type = params["calibration_type"].as<std::string>();
    if (type != "eye_in_hand" && type != "eye_on_base") {
      throw HandEyeError("parameters.calibration_type: '" + type + "' (expected eye_in_hand or eye_on_base)");
    }
    ResultFile r;
    r.setup = type == "eye_in_hand" ? Setup::EyeInHand : Setup::EyeOnBase;
    r.parent_frame =
        frameName(params, "parameters.", {r.setup == Setup::EyeInHand ? "robot_effector_frame" : "robot_base_frame"});
    r.child_frame = frameName(params, "parameters.", {"tracking_base_frame"});
    const YAML::Node tf = root["transform"];
    if (!tf || !tf.IsMap()) throw HandEyeError("transform: missing (expected {translation, rotation})");
    const YAML::Node tr = tf["translation"], rot = tf["rotation"];
    if (!tr || !tr.IsMap()) throw HandEyeError("transform.translation: missing (expected {x, y, z})");
    if (!rot || !rot.IsMap()) throw HandEyeError("transform.rotation: missing (expected {x, y, z, w})");
    const Eigen::Vector3d t(number(tr, "x", "transform.translation"), number(tr, "y", "transform.translation"),
                            number(tr, "z", "transform.translation"));
    const Eigen::Vector4d q(number(rot, "x", "transform.rotation"), number(rot, "y", "transform.rotation"),
                            number(rot, "z", "transform.rotation"), number(rot, "w", "transform.rotation"));
    if (std::abs(q.norm() - 1.0) > kQuaternionNormTolerance) {
      std::ostringstream s;
      s << "transform.rotation: quaternion [x, y, z, w] has norm " << q.norm() << ", not 1 (tolerance "
        << kQuaternionNormTolerance << ")";
      throw HandEyeError(s.str());
    }
    r.parent_T_child = makePose(Eigen::Quaterniond(q(3), q(0), q(1), q(2)), t);
    r.method = "easy_handeye2";
    return r;
  } catch (const HandEyeError& e) {
    throw HandEyeError(source + ": " + e.what());
  }
}

ResultFile parseDeployedCalibration(const std::string& yaml_text, const std::string& source) {
  const YAML::Node root = loadYamlMapping(yaml_text, source);
  if (root["format"]) return parseResult(yaml_text, source);
  if (root["transformation"]) return parseEasyHandeye(yaml_text, source);
  if (root["transform"] && root["parameters"]) return parseEasyHandeye2(yaml_text, source);
  throw HandEyeError(source +
                     ": neither a handeye_ata result (no 'format' key), an easy_handeye calibration "
                     "(no 'transformation' key) nor an easy_handeye2 .calib file (no 'transform' and 'parameters')");
}

ResultFile loadDeployedCalibration(const std::string& path) {
  return parseDeployedCalibration(readTextFile(path, kMaxDataFileBytes), path);
}

}  // namespace handeye_ata
