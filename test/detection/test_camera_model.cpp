// Camera calibration checks (src/detection/camera_model.cpp): camera_calibration YAML checked field by field before
// camera_calibration_parsers reads it, and camera_info-like arrays. Reading files and building pinhole models:
// test/ros/test_camera_models.cpp.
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
    "distortion_coefficients: {rows: 1, cols: 5, data: [-0.1, 0.01, 0.001, 0.002, 0]}\n"
    "rectification_matrix: {rows: 3, cols: 3, data: [1, 0, 0, 0, 1, 0, 0, 0, 1]}\n"
    "projection_matrix: {rows: 3, cols: 4, data: [600, 0, 320, 0, 0, 610, 240, 0, 0, 0, 1, 0]}\n";

std::string errorOf(const std::string& yaml) {
  return thrownMessage([&] { checkCameraCalibrationYaml(yaml, "cam.yaml"); });
}

std::string replace(std::string s, const std::string& from, const std::string& to) {
  const size_t at = s.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  return s.replace(at, from.size(), to);
}

}  // namespace

TEST(CameraFile, GoodFilePasses) { EXPECT_NO_THROW(checkCameraCalibrationYaml(kGood, "cam.yaml")); }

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
  EXPECT_NE(errorOf(replace(kGood, "data: [1, 0, 0, 0, 1, 0, 0, 0, 1]", "data: [2, 0, 0, 0, 1, 0, 0, 0, 1]"))
                .find("rectification_matrix: not a rotation"),
            std::string::npos);
  // camera_calibration_parsers needs R and P (a single camera: R = I, P = [K | 0]).
  EXPECT_NE(errorOf(replace(kGood, "rectification_matrix: {rows: 3, cols: 3, data: [1, 0, 0, 0, 1, 0, 0, 0, 1]}\n", ""))
                .find("cam.yaml: rectification_matrix: missing"),
            std::string::npos);
  EXPECT_NE(errorOf(replace(kGood, "rows: 3, cols: 4", "rows: 4, cols: 3")).find("projection_matrix: expected 3 x 4"),
            std::string::npos);
  EXPECT_NE(errorOf(kGood + "extra: 1\n").find("extra: unknown key"), std::string::npos);
  EXPECT_NE(
      errorOf(replace(kGood, "data: [-0.1,", "data: [x,")).find("distortion_coefficients.data[0]: expected a number"),
      std::string::npos);
  EXPECT_NE(errorOf("- 1\n").find("not a YAML mapping"), std::string::npos);
}

TEST(CameraInfoArrays, ConvertLikeSensorMsgsCameraInfo) {
  const std::vector<double> K = {500, 0, 320, 0, 500, 240, 0, 0, 1};
  const std::vector<double> zero9(9, 0.0), zero12(12, 0.0);
  // An unset R (all zero) means identity; an unset P means no projection matrix.
  const CameraCalibration a = cameraFromArrays(640, 480, "plumb_bob", {0.1, 0, 0, 0, 0}, K, zero9, zero12, "info");
  EXPECT_TRUE(a.R.isIdentity());
  EXPECT_FALSE(a.has_projection);
  // An uncalibrated camera (K = 0, no distortion model) is refused, naming the source.
  EXPECT_NE(thrownMessage([&] {
              cameraFromArrays(640, 480, "", {}, zero9, zero9, zero12, "/cam/camera_info");
            }).find("/cam/camera_info: K is all zero"),
            std::string::npos);
  EXPECT_THROW(cameraFromArrays(640, 480, "plumb_bob", {}, {1, 2, 3}, zero9, zero12, "info"), HandEyeError);
  // An empty distortion model with no coefficients is a distortion-free camera.
  EXPECT_TRUE(cameraFromArrays(640, 480, "", {}, K, zero9, zero12, "info").D.empty());
}

TEST(CameraFile, WrittenYamlPassesTheCheck) {
  CameraCalibration c;
  c.image_width = 640;
  c.image_height = 480;
  c.K << 600, 0, 319.5, 0, 600, 239.5, 0, 0, 1;
  c.D = {-0.2, 0.05, 0.001, -0.0005, 0.0};
  c.R = expSO3(Eigen::Vector3d(0.01, -0.02, 0.005));
  c.P.leftCols<3>() = c.K;
  c.has_projection = true;
  EXPECT_NO_THROW(checkCameraCalibrationYaml(cameraCalibrationToYaml(c), "written"));
}
