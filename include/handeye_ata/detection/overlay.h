// What the calibration predicts an image shows: the target corners seen from the predicted target pose (Eq. 30,
// core/validation.h predictCameraTTarget, with the result file's target pose) through the camera model, and their
// distance from the detected corners. handeye_overlay draws and publishes them, so that a user sees at a glance
// whether a calibration is right.
#pragma once

#include <Eigen/Geometry>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "handeye_ata/detection/camera_model.h"
#include "handeye_ata/detection/target.h"

namespace handeye_ata {

/// Every detectable point of the target in the target frame, in the detector's order and ids (chessboard
/// r * cols + c; grid 4 * tag index + k; charuco r * (cols - 1) + c).
std::vector<cv::Point3d> allTargetPoints(const Target& target);

struct Reprojection {
  std::vector<cv::Point2d> predicted;  // pixels of the target points seen from the predicted pose
  int points = 0;                      // compared with detected corners (0 without a detection)
  double rms_px = 0.0, mean_px = 0.0, max_px = 0.0;
};

/// Projects `target_points` from the predicted pose and, when `detected` holds their detected pixels (same order
/// and count), measures the distances.
Reprojection reprojection(const std::vector<cv::Point3d>& target_points, const std::vector<cv::Point2d>& detected,
                          const Eigen::Isometry3d& predicted_camera_T_target, const PinholeCamera& camera);

/// A BGR copy of `image` with the detected corners (green circles), the predicted ones (red crosses), a red line
/// from each detected corner to its prediction, and `lines` of text at the top left.
cv::Mat drawOverlay(const cv::Mat& image, const std::vector<cv::Point2d>& detected,
                    const std::vector<cv::Point2d>& predicted, const std::vector<std::string>& lines);

}  // namespace handeye_ata
