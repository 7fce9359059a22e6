// Camera models: camera_calibration YAML, camera_info-like arrays, rectified images (src/detection/camera_model.cpp).
#include <gtest/gtest.h>

#include "detection_test_util.h"
#include "handeye_ata/core/error.h"
#include "handeye_ata/detection/camera_model.h"

using namespace handeye_ata;
using namespace handeye_ata::test;

namespace {

const std::string kGood =
    "image_width: 640\nimage_height: 480\ncamera_name: cam\n"
    "camera_matrix: {rows: 3, cols: 3, data: [600, 0, 320, 0, 610, 240, 0, 0, 1]}\n"
    "distortion_model: plumb_bob\n"
    "distortion_coefficients: {rows: 1, cols: 5, data: [-0.1, 0.01, 0.001, 0.002, 0]}\n";

std::string errorOf(const std::string& yaml) {
  return thrownMessage([&] { parseCameraCalibration(yaml, "cam.yaml"); });
}

std::string replace(std::string s, const std::string& from, const std::string& to) {
  const size_t at = s.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  return s.replace(at, from.size(), to);
}

}  // namespace

TEST(CameraFile, TestCameraParses) {
  const CameraCalibration c = loadCameraCalibration(packageDir() + "/test/data/camera_640x480.yaml");
  EXPECT_EQ(c.image_width, 640);
  EXPECT_EQ(c.image_height, 480);
  EXPECT_EQ(c.camera_name, "test_camera");
  EXPECT_DOUBLE_EQ(c.K(0, 0), 600.0);
  EXPECT_DOUBLE_EQ(c.K(0, 2), 319.5);
  ASSERT_EQ(c.D.size(), 5u);
  EXPECT_DOUBLE_EQ(c.D[0], -0.2);
  EXPECT_TRUE(c.has_projection);
  EXPECT_DOUBLE_EQ(c.P(0, 0), 580.0);

  const PinholeCamera raw = pinholeCamera(c, false);
  EXPECT_DOUBLE_EQ(raw.K(1, 1), 600.0);
  EXPECT_EQ(raw.D.size(), 5u);
  const PinholeCamera rect = pinholeCamera(c, true);
  EXPECT_DOUBLE_EQ(rect.K(0, 0), 580.0);
  EXPECT_TRUE(rect.D.empty());
  EXPECT_TRUE(rect.camera_R_image.isIdentity());
}

TEST(CameraFile, OptionalMatricesMayBeLeftOut) {
  const CameraCalibration c = parseCameraCalibration(kGood, "cam.yaml");
  EXPECT_FALSE(c.has_projection);
  EXPECT_TRUE(c.R.isIdentity());
  EXPECT_THROW(pinholeCamera(c, true), HandEyeError);  // rectified needs P
  EXPECT_DOUBLE_EQ(pinholeCamera(c, false).K(1, 1), 610.0);
}

TEST(CameraFile, RoundTripThroughYaml) {
  CameraCalibration c = loadCameraCalibration(packageDir() + "/test/data/camera_640x480.yaml");
  c.R = expSO3(Eigen::Vector3d(0.01, -0.02, 0.005));
  const CameraCalibration back = parseCameraCalibration(cameraCalibrationToYaml(c), "back");
  EXPECT_TRUE(back.K.isApprox(c.K, 1e-12));
  EXPECT_TRUE(back.R.isApprox(c.R, 1e-10));
  EXPECT_TRUE(back.P.isApprox(c.P, 1e-12));
  EXPECT_EQ(back.D, c.D);
  EXPECT_EQ(back.distortion_model, "plumb_bob");
}

TEST(CameraFile, BadFilesNameTheProblem) {
  EXPECT_NE(errorOf(replace(kGood, "image_width: 640\n", "")).find("cam.yaml: image_width: missing"),
            std::string::npos);
  EXPECT_NE(errorOf(replace(kGood, "image_width: 640", "image_width: 0")).find("must be from 1 to 100000"),
            std::string::npos);
  EXPECT_NE(errorOf(replace(kGood, "rows: 3, cols: 3, data: [600, 0, 320, 0, 610, 240, 0, 0, 1]",
                            "rows: 3, cols: 3, data: [600, 0, 320, 0, 610, 240, 0, 0]"))
                .find("camera_matrix.data: has 8 numbers, rows x cols = 9"),
            std::string::npos);
  EXPECT_NE(errorOf(replace(kGood, "rows: 3, cols: 3, data: [600", "rows: 1, cols: 9, data: [600"))
                .find("camera_matrix: expected 3 x 3"),
            std::string::npos);
  EXPECT_NE(errorOf(replace(kGood, "plumb_bob", "equidistant")).find("'equidistant' is not supported"),
            std::string::npos);
  EXPECT_NE(errorOf(replace(kGood, "cols: 5, data: [-0.1, 0.01, 0.001, 0.002, 0]", "cols: 3, data: [-0.1, 0.01, 0]"))
                .find("plumb_bob takes 5 coefficients"),
            std::string::npos);
  EXPECT_NE(errorOf(replace(kGood, "[600, 0, 320", "[-600, 0, 320")).find("camera_matrix: expected"),
            std::string::npos);
  EXPECT_NE(errorOf(kGood + "rectification_matrix: {rows: 3, cols: 3, data: [2, 0, 0, 0, 1, 0, 0, 0, 1]}\n")
                .find("rectification_matrix: not a rotation"),
            std::string::npos);
  EXPECT_NE(errorOf(kGood + "extra: 1\n").find("extra: unknown key"), std::string::npos);
  EXPECT_NE(errorOf(replace(kGood, "data: [-0.1,", "data: [x,"))
                .find("distortion_coefficients.data[0]: expected a number"),
            std::string::npos);
  EXPECT_NE(errorOf("- 1\n").find("not a YAML mapping"), std::string::npos);
  EXPECT_THROW(loadCameraCalibration("/nonexistent/camera.yaml"), HandEyeError);
}

TEST(CameraInfoArrays, ConvertLikeSensorMsgsCameraInfo) {
  const std::vector<double> K = {500, 0, 320, 0, 500, 240, 0, 0, 1};
  const std::vector<double> zero9(9, 0.0), zero12(12, 0.0);
  const std::vector<double> P = {490, 0, 321, -30, 0, 490, 241, 0, 0, 0, 1, 0};
  // An unset R (all zero) means identity; an unset P means no projection matrix.
  const CameraCalibration a = cameraFromArrays(640, 480, "plumb_bob", {0.1, 0, 0, 0, 0}, K, zero9, zero12, "info");
  EXPECT_TRUE(a.R.isIdentity());
  EXPECT_FALSE(a.has_projection);
  EXPECT_THROW(pinholeCamera(a, true), HandEyeError);
  // Rectified: the left 3x3 of P, no distortion, and the image frame turned by R.
  const Eigen::Matrix3d R = expSO3(Eigen::Vector3d(0.0, 0.02, 0.0));
  std::vector<double> r(9);
  for (int i = 0; i < 9; ++i) r[i] = R(i / 3, i % 3);
  const PinholeCamera rect =
      pinholeCamera(cameraFromArrays(640, 480, "plumb_bob", {0.1, 0, 0, 0, 0}, K, r, P, "info"), true);
  EXPECT_DOUBLE_EQ(rect.K(0, 0), 490.0);
  EXPECT_DOUBLE_EQ(rect.K(0, 2), 321.0);
  EXPECT_TRUE(rect.D.empty());
  EXPECT_TRUE(rect.camera_R_image.isApprox(R.transpose(), 1e-12));
  // An uncalibrated camera (K = 0, no distortion model) is refused.
  EXPECT_THROW(cameraFromArrays(640, 480, "", {}, zero9, zero9, zero12, "info"), HandEyeError);
  EXPECT_THROW(cameraFromArrays(640, 480, "plumb_bob", {}, {1, 2, 3}, zero9, zero12, "info"), HandEyeError);
  // An empty distortion model with no coefficients is a distortion-free camera.
  EXPECT_TRUE(pinholeCamera(cameraFromArrays(640, 480, "", {}, K, zero9, zero12, "info"), false).D.empty());
}
