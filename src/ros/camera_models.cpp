#include "handeye_ata/ros/camera_models.h"

#include <camera_calibration_parsers/parse.h>
#include <image_geometry/pinhole_camera_model.h>

#include <algorithm>
#include <cctype>

#include "handeye_ata/core/error.h"
#include "handeye_ata/core/rectification.h"
#include "handeye_ata/core/yaml_util.h"
#include "handeye_ata/ros/conversions.h"

namespace handeye_ata {

namespace {

std::string lowerExtension(const std::string& path) {
  const size_t dot = path.find_last_of('.');
  const size_t slash = path.find_last_of('/');
  if (dot == std::string::npos || (slash != std::string::npos && dot < slash)) return "";
  std::string ext = path.substr(dot + 1);
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  return ext;
}

// An unset R (all zero, as an uncalibrated camera_info has it) means identity: image_geometry would keep the zeros.
sensor_msgs::CameraInfo withRotation(sensor_msgs::CameraInfo info) {
  if (std::all_of(info.R.begin(), info.R.end(), [](double v) { return v == 0.0; })) {
    info.R = {1, 0, 0, 0, 1, 0, 0, 0, 1};
  }
  return info;
}

image_geometry::PinholeCameraModel modelOf(const sensor_msgs::CameraInfo& info, const std::string& source) {
  image_geometry::PinholeCameraModel model;
  try {
    model.fromCameraInfo(withRotation(info));
  } catch (const std::exception& e) {  // image_geometry::Exception
    throw HandEyeError(source + ": " + e.what());
  }
  return model;
}

}  // namespace

sensor_msgs::CameraInfo readCameraFile(const std::string& path) {
  const std::string ext = lowerExtension(path);
  if (ext != "yaml" && ext != "yml" && ext != "ini") {
    throw HandEyeError(path + ": not a camera calibration file by its name (expected .yaml, .yml or .ini)");
  }
  const std::string text = readTextFile(path);  // "PATH: cannot open (reason)"
  if (ext != "ini") checkCameraCalibrationYaml(text, path);
  std::string camera_name;
  sensor_msgs::CameraInfo info;
  if (!camera_calibration_parsers::readCalibration(path, camera_name, info)) {
    throw HandEyeError(path + (ext == "ini" ? ": camera_calibration_parsers cannot read it as a camera calibration INI "
                                              "file ([image] width, height; a camera section with camera matrix, "
                                              "distortion, rectification, projection, as cameracalibrator.py's "
                                              "ost.txt)"
                                            : ": camera_calibration_parsers cannot read it"));
  }
  if (ext == "ini" && info.distortion_model.empty() && !info.D.empty()) {
    throw HandEyeError(path + ": distortion: " + std::to_string(info.D.size()) +
                       " coefficients (expected 5, plumb_bob, or 8, rational_polynomial)");
  }
  fromCameraInfo(info, path);  // the checks of a camera_info, naming the file
  return info;
}

PinholeCamera pinholeCamera(const sensor_msgs::CameraInfo& info, bool rectified, const std::string& source) {
  const CameraCalibration checked = fromCameraInfo(info, source);
  const image_geometry::PinholeCameraModel model = modelOf(info, source);
  PinholeCamera p;
  p.width = static_cast<int>(info.width);
  p.height = static_cast<int>(info.height);
  if (!rectified) {
    p.K = model.intrinsicMatrix();
    const cv::Mat_<double>& D = model.distortionCoeffs();
    p.D.assign(D.begin(), D.end());
    if (checked.distortion_model == "plumb_bob" && p.D.size() == 4) p.D.push_back(0.0);
    return p;
  }
  if (!checked.has_projection) {
    throw HandEyeError(source + ": rectified images need the projection matrix P, and this camera has none");
  }
  const cv::Matx34d& P = model.projectionMatrix();
  p.K = P.get_minor<3, 3>(0, 0);
  const cv::Matx33d& R = model.rotationMatrix();
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) p.camera_R_image(i, j) = R(j, i);
  return p;
}

PinholeCamera loadPinholeCamera(const std::string& path, bool rectified) {
  return pinholeCamera(readCameraFile(path), rectified, path);
}

std::optional<Eigen::Isometry3d> leftTRightFromCameraInfo(const sensor_msgs::CameraInfo& left,
                                                          const sensor_msgs::CameraInfo& right, std::string* why) {
  image_geometry::PinholeCameraModel l, r;
  try {
    fromCameraInfo(left, "left camera_info");
    fromCameraInfo(right, "right camera_info");
    l = modelOf(left, "left camera_info");
    r = modelOf(right, "right camera_info");
  } catch (const HandEyeError& e) {
    if (why) *why = e.what();
    return std::nullopt;
  }
  Eigen::Matrix3d R1, R2;
  Eigen::Matrix<double, 3, 4> P2;
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) {
      R1(i, j) = l.rotationMatrix()(i, j);
      R2(i, j) = r.rotationMatrix()(i, j);
    }
    for (int j = 0; j < 4; ++j) P2(i, j) = r.projectionMatrix()(i, j);
  }
  return leftTRightFromRectification(R1, R2, P2, why);
}

}  // namespace handeye_ata
