#include "handeye_ata/detection/camera_model.h"

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <opencv2/calib3d.hpp>
#include <opencv2/core/eigen.hpp>
#include <sstream>

#include "handeye_ata/core/error.h"
#include "handeye_ata/core/se3.h"
#include "handeye_ata/core/yaml_util.h"
#include "yaml_fields.h"

namespace handeye_ata {

using namespace detail;

namespace {

constexpr int kMaxImageSide = 100000;  // pixels

// Checks what a detector relies on; `source` leads the message.
void validate(const CameraCalibration& c, const std::string& source) {
  const std::string where = source + ": ";
  if (c.image_width <= 0 || c.image_height <= 0 || c.image_width > kMaxImageSide || c.image_height > kMaxImageSide) {
    throw HandEyeError(where + "image_width, image_height: must be from 1 to " + std::to_string(kMaxImageSide) +
                       " (got " + std::to_string(c.image_width) + " x " + std::to_string(c.image_height) + ")");
  }
  if (!(c.K(0, 0) > 0.0) || !(c.K(1, 1) > 0.0) || c.K(2, 0) != 0.0 || c.K(2, 1) != 0.0 || c.K(2, 2) != 1.0) {
    throw HandEyeError(where + "camera_matrix: expected [fx, 0, cx, 0, fy, cy, 0, 0, 1] with fx, fy > 0");
  }
  if (c.distortion_model == "plumb_bob") {
    if (!c.D.empty() && c.D.size() != 4 && c.D.size() != 5) {
      throw HandEyeError(where + "distortion_coefficients: plumb_bob takes 5 coefficients (k1, k2, p1, p2, k3), got " +
                         std::to_string(c.D.size()));
    }
  } else if (c.distortion_model == "rational_polynomial") {
    if (c.D.size() != 8) {
      throw HandEyeError(where + "distortion_coefficients: rational_polynomial takes 8 coefficients, got " +
                         std::to_string(c.D.size()));
    }
  } else if (!(c.distortion_model.empty() && c.D.empty())) {
    throw HandEyeError(where + "distortion_model: '" + c.distortion_model +
                       "' is not supported (plumb_bob or rational_polynomial)");
  }
  for (double d : c.D) {
    if (!std::isfinite(d)) throw HandEyeError(where + "distortion_coefficients: not finite");
  }
  if (!isRotation(c.R, 1e-5)) throw HandEyeError(where + "rectification_matrix: not a rotation matrix");
  if (c.has_projection && (!(c.P(0, 0) > 0.0) || !(c.P(1, 1) > 0.0) || c.P(2, 2) != 1.0)) {
    throw HandEyeError(where + "projection_matrix: expected [fx', 0, cx', Tx, 0, fy', cy', Ty, 0, 0, 1, 0]");
  }
}

std::vector<double> matrixField(const YAML::Node& root, const std::string& key, int rows, int cols,
                                const std::string& source) {
  const YAML::Node node = requiredKey(root, key, source);
  const std::string where = source + ": " + key;
  if (!node.IsMap()) throw HandEyeError(where + ": expected {rows, cols, data}");
  checkKeys(node, {"rows", "cols", "data"}, source, key + ".");
  const int r = integer(requiredKey(node, "rows", source, key + "."), where + ".rows");
  const int c = integer(requiredKey(node, "cols", source, key + "."), where + ".cols");
  const std::vector<double> data = numbers(requiredKey(node, "data", source, key + "."), where + ".data");
  if (static_cast<int>(data.size()) != r * c) {
    throw HandEyeError(where + ".data: has " + std::to_string(data.size()) +
                       " numbers, rows x cols = " + std::to_string(r * c));
  }
  if (rows > 0 && (r != rows || c != cols)) {
    throw HandEyeError(where + ": expected " + std::to_string(rows) + " x " + std::to_string(cols) + ", got " +
                       std::to_string(r) + " x " + std::to_string(c));
  }
  return data;
}

template <int R, int C>
Eigen::Matrix<double, R, C> rowMajor(const std::vector<double>& v) {
  Eigen::Matrix<double, R, C> m;
  for (int i = 0; i < R; ++i)
    for (int j = 0; j < C; ++j) m(i, j) = v[i * C + j];
  return m;
}

bool allZero(const std::vector<double>& v) {
  for (double x : v)
    if (x != 0.0) return false;
  return true;
}

void checkCameraNode(const YAML::Node& root, const std::string& source) {
  checkKeys(root,
            {"image_width", "image_height", "camera_name", "camera_matrix", "distortion_model",
             "distortion_coefficients", "rectification_matrix", "projection_matrix"},
            source);
  CameraCalibration c;
  const std::string where = source + ": ";
  c.image_width = integer(requiredKey(root, "image_width", source), where + "image_width");
  c.image_height = integer(requiredKey(root, "image_height", source), where + "image_height");
  if (root["camera_name"]) c.camera_name = text(root["camera_name"], where + "camera_name");
  c.K = rowMajor<3, 3>(matrixField(root, "camera_matrix", 3, 3, source));
  c.distortion_model = text(requiredKey(root, "distortion_model", source), where + "distortion_model");
  c.D = matrixField(root, "distortion_coefficients", 0, 0, source);
  // camera_calibration_parsers needs both (a single camera has R = I and P = [K | 0]).
  c.R = rowMajor<3, 3>(matrixField(root, "rectification_matrix", 3, 3, source));
  const std::vector<double> p = matrixField(root, "projection_matrix", 3, 4, source);
  c.has_projection = !allZero(p);
  c.P = rowMajor<3, 4>(p);
  validate(c, source);
}

}  // namespace

void checkCameraCalibrationYaml(const std::string& yaml_text, const std::string& source) {
  try {
    checkCameraNode(loadMapping(yaml_text, source), source);
  } catch (const YAML::Exception& e) {
    throw HandEyeError(source + ": unexpected structure (" + e.what() + ")");
  }
}

CameraCalibration cameraFromArrays(int width, int height, const std::string& distortion_model,
                                   const std::vector<double>& D, const std::vector<double>& K,
                                   const std::vector<double>& R, const std::vector<double>& P,
                                   const std::string& source) {
  if (K.size() != 9 || R.size() != 9 || P.size() != 12) {
    throw HandEyeError(source + ": K, R, P must have 9, 9, 12 entries");
  }
  CameraCalibration c;
  c.image_width = width;
  c.image_height = height;
  c.distortion_model = distortion_model;
  c.D = D;
  c.K = rowMajor<3, 3>(K);
  if (!allZero(R)) c.R = rowMajor<3, 3>(R);
  c.has_projection = !allZero(P);
  c.P = rowMajor<3, 4>(P);
  // An uncalibrated camera publishes K = 0.
  if (allZero(K)) throw HandEyeError(source + ": K is all zero (camera not calibrated)");
  validate(c, source);
  return c;
}

PinholeCamera makePinholeCamera(int width, int height, double fx, double fy, double cx, double cy,
                                const std::vector<double>& D) {
  PinholeCamera p;
  p.width = width;
  p.height = height;
  p.K = cv::Matx33d(fx, 0, cx, 0, fy, cy, 0, 0, 1);
  p.D = D;
  return p;
}

std::string cameraCalibrationToYaml(const CameraCalibration& c) {
  CameraCalibrationFields f;
  f.camera_name = c.camera_name;
  f.image_width = c.image_width;
  f.image_height = c.image_height;
  f.K = c.K;
  f.distortion_model = c.distortion_model;
  f.D = c.D;
  f.R = c.R;
  if (c.has_projection) f.P = c.P;
  return cameraCalibrationYaml(f);
}

ModelCorners cornersInSampleModel(const PinholeCamera& camera, const std::vector<cv::Point2d>& pixels) {
  ModelCorners out;
  out.model.width = camera.width;
  out.model.height = camera.height;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) out.model.K(r, c) = camera.K(r, c);
  const bool raw = camera.camera_R_image.isIdentity(1e-12);
  const size_t nd = camera.D.size();
  const bool plumb_bob = nd == 0 || nd == 4 || nd == 5;
  if (raw && plumb_bob) {
    out.model.distortion_model = "plumb_bob";
    out.model.D = camera.D;
    for (const auto& p : pixels) out.pixels.emplace_back(p.x, p.y);
    return out;
  }
  out.model.distortion_model = "none";
  if (pixels.empty()) return out;
  cv::Mat R;
  cv::eigen2cv(camera.camera_R_image, R);
  std::vector<cv::Point2d> ideal;
  cv::undistortPoints(pixels, ideal, cv::Mat(camera.K), cv::Mat(camera.D, true), R, cv::Mat(camera.K),
                      cv::TermCriteria(cv::TermCriteria::COUNT + cv::TermCriteria::EPS, 50, 1e-12));
  for (const auto& p : ideal) out.pixels.emplace_back(p.x, p.y);
  return out;
}

}  // namespace handeye_ata
