#include "handeye_ata/detection/stereo.h"

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <sstream>

#include "handeye_ata/core/error.h"
#include "handeye_ata/core/se3.h"
#include "handeye_ata/core/yaml_util.h"
#include "yaml_fields.h"

namespace handeye_ata {

using namespace detail;

StereoCheckOptions parseStereoCheckOptions(const YAML::Node& node, const std::string& source,
                                           const StereoCheckOptions& base) {
  StereoCheckOptions o = base;
  if (!node || node.IsNull()) return o;
  if (!node.IsMap()) throw HandEyeError(source + ": stereo_check: expected a mapping");
  checkKeys(node, {"enabled", "left_T_right", "max_rotation_deg", "max_translation_m"}, source, "stereo_check.");
  const auto where = [&](const char* k) { return source + ": stereo_check." + k; };
  if (node["enabled"]) o.enabled = boolean(node["enabled"], where("enabled"));
  if (node["left_T_right"]) {
    try {
      o.left_T_right = parsePose(node["left_T_right"], "stereo_check.left_T_right");
    } catch (const HandEyeError& e) {
      throw HandEyeError(source + ": " + e.what());
    }
  } else if (o.enabled && !base.enabled) {
    throw HandEyeError(where("left_T_right") + ": missing (the check needs the stereo extrinsic)");
  }
  if (node["max_rotation_deg"]) {
    o.max_rotation_deg = positiveNumber(node["max_rotation_deg"], where("max_rotation_deg"));
  }
  if (node["max_translation_m"]) {
    o.max_translation_m = positiveNumber(node["max_translation_m"], where("max_translation_m"));
  }
  return o;
}

void checkStereoConsistency(StereoDetection& pair, const StereoCheckOptions& options) {
  pair.checked = false;
  if (!pair.left.ok() || !pair.right.ok()) {
    pair.ok = false;
    pair.reason = !pair.left.ok() ? "left: " + pair.left.reason : "right: " + pair.right.reason;
    return;
  }
  pair.ok = true;
  pair.reason.clear();
  if (!options.enabled) return;
  pair.checked = true;
  const PoseError e = poseError(pair.left.camera_T_target, options.left_T_right * pair.right.camera_T_target);
  pair.rotation_difference_deg = e.rotation_rad * kRadToDeg;
  pair.translation_difference_m = e.translation;
  if (pair.rotation_difference_deg > options.max_rotation_deg ||
      pair.translation_difference_m > options.max_translation_m) {
    std::ostringstream s;
    s.setf(std::ios::fixed);
    s.precision(3);
    s << "stereo poses disagree by " << pair.rotation_difference_deg << " deg and "
      << pair.translation_difference_m * 1000.0 << " mm (limits " << options.max_rotation_deg << " deg, "
      << options.max_translation_m * 1000.0 << " mm): wrong extrinsic, unsynchronised pair or bad detection";
    pair.ok = false;
    pair.reason = s.str();
  }
}

StereoDetection detectStereo(const TargetDetector& left_detector, const cv::Mat& left_image,
                             const PinholeCamera& left_camera, const TargetDetector& right_detector,
                             const cv::Mat& right_image, const PinholeCamera& right_camera,
                             const StereoCheckOptions& options) {
  StereoDetection pair;
  pair.left = left_detector.detect(left_image, left_camera);
  pair.right = right_detector.detect(right_image, right_camera);
  checkStereoConsistency(pair, options);
  return pair;
}

}  // namespace handeye_ata
