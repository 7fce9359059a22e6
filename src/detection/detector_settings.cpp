#include "handeye_ata/detection/detector_settings.h"

#include <yaml-cpp/yaml.h>

#include "handeye_ata/core/error.h"
#include "handeye_ata/core/types.h"
#include "yaml_fields.h"

namespace handeye_ata {

using namespace detail;

DetectorSettings parseDetectorSettings(const YAML::Node& params, const std::string& source) {
  if (params && !params.IsNull() && !params.IsMap()) throw HandEyeError(source + ": expected a mapping");
  const YAML::Node p = params ? params : YAML::Node(YAML::NodeType::Map);
  const auto where = [&](const char* key) { return source + ": " + key; };
  DetectorSettings s;
  if (p["target_file"]) s.target_file = text(p["target_file"], where("target_file"));
  if (s.target_file.empty()) throw HandEyeError(where("target_file") + ": required (a config/targets/*.yaml)");
  s.target = loadTarget(s.target_file);
  s.detection = parseDetectorOptions(p["detection"], source);
  s.stereo_check = parseStereoCheckOptions(p["stereo_check"], source);
  if (p["stereo"]) s.stereo = boolean(p["stereo"], where("stereo"));
  if (p["rectified"]) s.rectified = boolean(p["rectified"], where("rectified"));
  if (p["camera_file"]) s.camera_file = text(p["camera_file"], where("camera_file"));
  if (p["left_camera_file"]) s.left_camera_file = text(p["left_camera_file"], where("left_camera_file"));
  if (p["right_camera_file"]) s.right_camera_file = text(p["right_camera_file"], where("right_camera_file"));
  for (const auto& [key, value] : {std::pair<const char*, std::string*>{"camera_frame", &s.camera_frame},
                                   {"left_camera_frame", &s.left_camera_frame},
                                   {"right_camera_frame", &s.right_camera_frame}}) {
    if (p[key]) *value = normalizedFrame(text(p[key], where(key)));
  }
  if (p["sync"]) {
    const std::string sync = text(p["sync"], where("sync"));
    if (sync == "exact") {
      s.sync = StereoSync::Exact;
    } else if (sync != "approximate") {
      throw HandEyeError(where("sync") + ": '" + sync + "' (expected approximate or exact)");
    }
  }
  if (p["sync_queue_size"]) {
    s.sync_queue_size = integer(p["sync_queue_size"], where("sync_queue_size"));
    if (s.sync_queue_size < 1 || s.sync_queue_size > 10000) {
      throw HandEyeError(where("sync_queue_size") + ": must be from 1 to 10000");
    }
  }
  if (p["sync_max_interval_s"]) {
    s.sync_max_interval_s = nonNegativeNumber(p["sync_max_interval_s"], where("sync_max_interval_s"));
  }
  if (p["max_rate_hz"]) s.max_rate_hz = nonNegativeNumber(p["max_rate_hz"], where("max_rate_hz"));
  if (p["status_rate_hz"]) s.status_rate_hz = positiveNumber(p["status_rate_hz"], where("status_rate_hz"));
  if (s.status_rate_hz > 1000.0) throw HandEyeError(where("status_rate_hz") + ": must be at most 1000");
  return s;
}

std::string reportedFrame(const DetectorSettings& s, const std::string& camera, const std::string& image_frame) {
  const std::string& configured = camera == "left"    ? s.left_camera_frame
                                  : camera == "right" ? s.right_camera_frame
                                                      : s.camera_frame;
  return configured.empty() ? normalizedFrame(image_frame) : configured;
}

bool StampThrottle::skip(double stamp) {
  if (max_rate_hz_ <= 0.0) return false;
  if (started_ && stamp >= last_ && stamp - last_ < 1.0 / max_rate_hz_) return true;
  last_ = stamp;
  started_ = true;
  return false;
}

}  // namespace handeye_ata
