// Stereo detection: the target in both images of a pair, and a check of the two poses against the stereo
// extrinsic left_T_right (pose of the right camera in the left camera frame, as a samples file's `stereo`).
//
// Consistent pairs satisfy left_T_target == left_T_right * right_T_target; the check measures the difference
// of the two sides as a rotation angle and a translation distance (Eqs. 27-29 of the paper's error measure).
#pragma once

#include <Eigen/Geometry>
#include <optional>
#include <string>

#include "handeye_ata/detection/detector.h"

namespace YAML {
class Node;
}

namespace handeye_ata {

/// Every key of config/target_detector.yaml's `stereo_check:` block, with the same defaults.
struct StereoCheckOptions {
  bool enabled = false;  // check the pair against left_T_right
  Eigen::Isometry3d left_T_right = Eigen::Isometry3d::Identity();
  double max_rotation_deg = 0.5;     // reject pairs whose poses disagree by more than this (deg)
  double max_translation_m = 0.002;  // ... or by more than this (m)
};

/// Reads a `stereo_check:` mapping {enabled, left_T_right: {translation, rotation: [qx, qy, qz, qw]},
/// max_rotation_deg, max_translation_m}; unknown keys and invalid values throw HandEyeError.
StereoCheckOptions parseStereoCheckOptions(const YAML::Node& node, const std::string& source,
                                           const StereoCheckOptions& base = StereoCheckOptions());

struct StereoDetection {
  Detection left, right;
  bool ok = false;       // both detections ok and, when checked, consistent
  std::string reason;    // why not ok
  bool checked = false;  // the consistency check ran (both poses found and the check enabled)
  double rotation_difference_deg = 0.0;
  double translation_difference_m = 0.0;
};

/// Compares left_T_target with left_T_right * right_T_target.
void checkStereoConsistency(StereoDetection& pair, const StereoCheckOptions& options);

/// Detects the target in both images (left and right detectors may be the same object) and checks the pair.
StereoDetection detectStereo(const TargetDetector& left_detector, const cv::Mat& left_image,
                             const PinholeCamera& left_camera, const TargetDetector& right_detector,
                             const cv::Mat& right_image, const PinholeCamera& right_camera,
                             const StereoCheckOptions& options);

}  // namespace handeye_ata
