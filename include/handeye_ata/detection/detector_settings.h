// The target_detector node's settings (config/target_detector.yaml documents every key), read by one parser so
// that the node (its private parameters, converted to YAML) and handeye_from_bag (the same file, for images in
// a bag) detect the same targets in the same images.
#pragma once

#include <string>

#include "handeye_ata/detection/detector.h"
#include "handeye_ata/detection/stereo.h"
#include "handeye_ata/detection/target.h"

namespace YAML {
class Node;
}

namespace handeye_ata {

enum class StereoSync { Approximate, Exact };

struct DetectorSettings {
  std::string target_file;  // required
  Target target;            // loaded from target_file
  DetectorOptions detection;
  StereoCheckOptions stereo_check;
  bool stereo = false;
  bool rectified = false;
  std::string camera_file, left_camera_file, right_camera_file;  // "" = from camera_info
  // The optical frame the poses are reported in; "" = the image's frame_id (a leading '/' dropped). A stereo
  // rig whose channels share one frame_id (gscam's "/decklink_frame") needs both set.
  std::string camera_frame, left_camera_frame, right_camera_frame;
  StereoSync sync = StereoSync::Approximate;
  int sync_queue_size = 10;
  double sync_max_interval_s = 0.005;  // approximate: largest stamp difference in a pair; 0 = no limit
  double max_rate_hz = 0.0;            // 0 = every image
  double status_rate_hz = 1.0;
};

/// Reads the keys of config/target_detector.yaml from a mapping (other top-level keys, such as
/// image_transport's, are left alone; unknown keys inside detection and stereo_check are errors) and loads
/// the target file. Throws HandEyeError "SOURCE: KEY: reason".
DetectorSettings parseDetectorSettings(const YAML::Node& params, const std::string& source);

/// The frame a detection in an image of `camera` ("" mono, "left", "right") is reported in: the configured
/// camera_frame / left_camera_frame / right_camera_frame, else the image's frame_id, normalised (core/types.h).
std::string reportedFrame(const DetectorSettings& settings, const std::string& camera, const std::string& image_frame);

/// Thins images by their stamps to at most max_rate_hz (the node's max_rate_hz), so that a bag played at any
/// speed, and handeye_from_bag reading it, skip the same images. A stamp going back (a bag restarting) starts
/// over.
class StampThrottle {
 public:
  explicit StampThrottle(double max_rate_hz = 0.0) : max_rate_hz_(max_rate_hz) {}
  /// True when the image of this stamp (seconds) is to be skipped.
  bool skip(double stamp);

 private:
  double max_rate_hz_;
  double last_ = -1.0;
  bool started_ = false;
};

}  // namespace handeye_ata
