// What the calibration predicts an image shows: the target pose in the camera from the robot pose through the
// hand-eye transform (Eq. 30 of the paper, with the reference averaged over the samples: the result file's
// target pose), its corners projected through the camera model, and their distance from the detected corners.
// handeye_overlay draws and publishes them, so that a user sees at a glance whether a calibration is right.
//
// Frames: camera_T_target = parent_T_camera^-1 * anchor_T_parent^-1 * anchor_T_target (core/types.h), with
// anchor_T_parent = base_T_effector for eye_in_hand and its inverse for eye_on_base.
#pragma once

#include <Eigen/Geometry>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "handeye_ata/core/types.h"
#include "handeye_ata/detection/camera_model.h"
#include "handeye_ata/detection/target.h"

namespace handeye_ata {

/// Eq. 30: the target pose in the camera predicted from a robot pose.
Eigen::Isometry3d predictedCameraTTarget(Setup setup, const Eigen::Isometry3d& base_T_effector,
                                         const Eigen::Isometry3d& parent_T_camera,
                                         const Eigen::Isometry3d& anchor_T_target);

/// Every detectable point of the target in the target frame, in the detector's order and ids (chessboard
/// r * cols + c; grid 4 * tag index + k).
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
