// OpenCV's cv::calibrateHandEye on a SampleSet, for side-by-side comparisons in the benchmark only (the
// solver core never links OpenCV). Mono, left camera; OpenCV forms the motions of every pair of poses.
#pragma once

#include <Eigen/Geometry>
#include <optional>
#include <string>
#include <vector>

#include "handeye_ata/core/types.h"

namespace handeye_ata {
namespace bench {

/// "opencv_tsai", "opencv_park", "opencv_horaud", "opencv_andreff", "opencv_daniilidis".
const std::vector<std::string>& opencvMethodNames();

struct OpencvResult {
  std::optional<Eigen::Isometry3d> parent_T_camera;  // unset when OpenCV threw or returned non-finite
  std::string error;                                 // cv::Exception's message
};

/// For eye_on_base the robot poses are passed inverted (effector_T_base), as OpenCV's documentation says
/// for eye-to-hand; the result is then base_T_camera. `indices` selects samples (all when empty).
OpencvResult opencvHandEye(const SampleSet& set, const std::string& method, const std::vector<int>& indices = {});

}  // namespace bench
}  // namespace handeye_ata
