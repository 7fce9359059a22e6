// Camera models from the files and messages ROS cameras use: calibration files read by camera_calibration_parsers
// (YAML, and the INI files cameracalibrator.py writes and dVRK's gscam launch files load), pinhole models built by
// image_geometry from a sensor_msgs/CameraInfo, and a stereo pair's extrinsic from its two camera_infos.
//
// Frames: a camera's optical frame (REP-103); its rectified frame is X_rect = R X_camera (R = camera_info's R).
#pragma once

#include <sensor_msgs/CameraInfo.h>

#include <Eigen/Geometry>
#include <optional>
#include <string>

#include "handeye_ata/detection/camera_model.h"

namespace handeye_ata {

/// Reads a camera calibration file with camera_calibration_parsers, the reader gscam and camera_info_manager use
/// (the format by the extension: .yaml / .yml, or .ini). Throws HandEyeError "PATH: FIELD: reason": a YAML file is
/// checked field by field first (checkCameraCalibrationYaml; camera_calibration_parsers names no field and only
/// asserts on matrix sizes), an INI file the library cannot parse is refused as a whole, and what either gives is
/// checked as a camera_info is (fromCameraInfo).
sensor_msgs::CameraInfo readCameraFile(const std::string& path);

/// The detector's pinhole model from a camera_info, built with image_geometry::PinholeCameraModel after the
/// checks of fromCameraInfo (`source` names the data in errors). rectified = false: raw images, K and D.
/// rectified = true: rectified images, the left 3 x 3 of P, no distortion, and R (each camera's pose is reported in
/// its own frame, so P's Tx, Ty are not used). Throws HandEyeError.
PinholeCamera pinholeCamera(const sensor_msgs::CameraInfo& info, bool rectified, const std::string& source);
/// readCameraFile, then pinholeCamera.
PinholeCamera loadPinholeCamera(const std::string& path, bool rectified);

/// The stereo extrinsic (pose of the right camera in the left camera frame, both unrectified optical frames) of a
/// calibrated pair from its camera_infos: R of each (image_geometry's rotationMatrix) and the right P
/// (core/rectification.h). nullopt with *why set when they hold no calibrated pair (the right P has no baseline,
/// an R is not a rotation, K is zero).
std::optional<Eigen::Isometry3d> leftTRightFromCameraInfo(const sensor_msgs::CameraInfo& left,
                                                          const sensor_msgs::CameraInfo& right,
                                                          std::string* why = nullptr);

}  // namespace handeye_ata
