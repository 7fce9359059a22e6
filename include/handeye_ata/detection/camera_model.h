// Camera models for target detection: a ROS camera calibration (the K, D, R, P of a sensor_msgs/CameraInfo or of
// a calibration file, which the ROS layer reads with camera_calibration_parsers and turns into a PinholeCamera with
// image_geometry: ros/camera_models.h), its checks, and the pinhole model PnP uses.
//
// Frames: the camera frame is the camera's optical frame (REP-103: z forward, x right, y down). For
// rectified images the pixels belong to the rectified frame, X_rect = R X_camera (R = rectification
// matrix); detections are still reported in the camera frame, camera_T_target = R^T rect_T_target.
#pragma once

#include <Eigen/Geometry>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "handeye_ata/core/types.h"

namespace handeye_ata {

/// What a ROS camera calibration holds (camera_calibration_parsers' YAML / sensor_msgs/CameraInfo).
struct CameraCalibration {
  std::string camera_name;
  int image_width = 0;
  int image_height = 0;
  std::string distortion_model = "plumb_bob";  // plumb_bob (5 coefficients) or rational_polynomial (8)
  Eigen::Matrix3d K = Eigen::Matrix3d::Identity();
  std::vector<double> D;                            // empty: no distortion
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();  // rectification matrix
  Eigen::Matrix<double, 3, 4> P = Eigen::Matrix<double, 3, 4>::Zero();
  bool has_projection = false;  // P given (and not all zero)
};

/// Checks camera_calibration's YAML (image_width, image_height, camera_matrix, distortion_model,
/// distortion_coefficients, rectification_matrix, projection_matrix, each matrix {rows, cols, data}; camera_name
/// optional) field by field, before camera_calibration_parsers reads it (ros/camera_models.h), which names no field
/// and only asserts on sizes. Throws HandEyeError "SOURCE: KEY: reason".
void checkCameraCalibrationYaml(const std::string& yaml_text, const std::string& source);

/// From camera_info-like arrays (row-major K[9], R[9], P[12]; D of any supported length). An all-zero R
/// means identity and an all-zero P means "no projection matrix", as CameraInfo leaves them when unset.
/// `source` names the data in errors (e.g. the topic).
CameraCalibration cameraFromArrays(int width, int height, const std::string& distortion_model,
                                   const std::vector<double>& D, const std::vector<double>& K,
                                   const std::vector<double>& R, const std::vector<double>& P,
                                   const std::string& source);

/// The pinhole model the detector projects with.
struct PinholeCamera {
  int width = 0;
  int height = 0;
  cv::Matx33d K = cv::Matx33d::eye();
  std::vector<double> D;  // OpenCV order (k1, k2, p1, p2[, k3[, k4, k5, k6]]); empty: none
  /// Rotation of the image's frame in the camera frame: identity for raw images, R^T for rectified ones.
  Eigen::Matrix3d camera_R_image = Eigen::Matrix3d::Identity();
};

/// A pinhole camera from focal lengths and principal point (px), for tests and simulations.
PinholeCamera makePinholeCamera(int width, int height, double fx, double fy, double cx, double cy,
                                const std::vector<double>& D = {});

/// Corners in a camera model a samples file holds (core/types.h CameraModel: pinhole with plumb_bob or no
/// distortion, in the camera's own frame) for corners detected through `camera`: the same pixels and model for raw
/// images with no or plumb_bob distortion (4 or 5 coefficients); otherwise the pixels an undistorted pinhole camera
/// with the same K sees in the camera frame, and that camera (rectified images: the rectification's rotation
/// undone; other distortion models: undistorted), so that the corners and the pose still belong together.
struct ModelCorners {
  CameraModel model;
  std::vector<Eigen::Vector2d> pixels;
};
ModelCorners cornersInSampleModel(const PinholeCamera& camera, const std::vector<cv::Point2d>& pixels);

/// camera_calibration's YAML text of a calibration (what parseCameraCalibration reads).
std::string cameraCalibrationToYaml(const CameraCalibration& calibration);

}  // namespace handeye_ata
