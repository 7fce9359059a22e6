// Camera models of the ROS layer (src/ros/camera_models.cpp): calibration files read by camera_calibration_parsers
// (YAML, and INI as cameracalibrator.py writes it and dVRK's gscam launch files load it), pinhole models built by
// image_geometry, and the stereo extrinsic from the two camera_infos of a pair rectified by OpenCV's stereoRectify
// (what cameracalibrator.py writes).
#include <camera_calibration_parsers/parse.h>
#include <gtest/gtest.h>

#include <Eigen/Core>
#include <cstdio>
#include <fstream>
#include <opencv2/calib3d.hpp>
#include <opencv2/core/eigen.hpp>
#include <random>

#include "../common/test_paths.h"
#include "../core/test_util.h"
#include "handeye_ata/core/error.h"
#include "handeye_ata/core/projection.h"
#include "handeye_ata/core/se3.h"
#include "handeye_ata/detection/view_model.h"
#include "handeye_ata/io/yaml_io.h"
#include "handeye_ata/ros/camera_models.h"
#include "handeye_ata/ros/conversions.h"

using namespace handeye_ata;

namespace {

const std::string kPackage = handeye_ata::test::packageDir();
constexpr double kDeg = M_PI / 180.0;

std::string writeFile(const std::string& name, const std::string& text) {
  const std::string path = ::testing::TempDir() + "/" + name;
  std::ofstream(path) << text;
  return path;
}

std::string errorOf(const std::string& path) {
  try {
    readCameraFile(path);
  } catch (const HandEyeError& e) {
    return e.what();
  }
  return "no error";
}

// The camera of test/data/camera_640x480.yaml as cameracalibrator.py's ost.txt (INI) would hold it.
const char* kIni =
    "# oST version 5.0 parameters\n\n\n[image]\n\nwidth\n640\n\nheight\n480\n\n[test_camera]\n\ncamera matrix\n"
    "600.000000 0.000000 319.500000\n0.000000 600.000000 239.500000\n0.000000 0.000000 1.000000\n\n"
    "distortion\n-0.200000 0.050000 0.001000 -0.000500 0.000000\n\nrectification\n"
    "1.000000 0.000000 0.000000\n0.000000 1.000000 0.000000\n0.000000 0.000000 1.000000\n\nprojection\n"
    "580.000000 0.000000 319.500000 0.000000\n0.000000 580.000000 239.500000 0.000000\n"
    "0.000000 0.000000 1.000000 0.000000\n";

sensor_msgs::CameraInfo infoOf(const cv::Matx33d& K, const std::vector<double>& D, const Eigen::Matrix3d& R,
                               const Eigen::Matrix<double, 3, 4>& P) {
  sensor_msgs::CameraInfo info;
  info.width = 640;
  info.height = 480;
  info.distortion_model = "plumb_bob";
  info.D = D;
  for (int i = 0; i < 9; ++i) {
    info.K[i] = K(i / 3, i % 3);
    info.R[i] = R(i / 3, i % 3);
  }
  for (int i = 0; i < 12; ++i) info.P[i] = P(i / 4, i % 4);
  return info;
}

}  // namespace

TEST(CameraFiles, YamlAndIniGiveTheSameCamera) {
  const sensor_msgs::CameraInfo yaml = readCameraFile(kPackage + "/test/data/camera_640x480.yaml");
  const sensor_msgs::CameraInfo ini = readCameraFile(writeFile("test_camera.ini", kIni));
  for (const sensor_msgs::CameraInfo* info : {&yaml, &ini}) {
    EXPECT_EQ(info->width, 640u);
    EXPECT_EQ(info->height, 480u);
    EXPECT_EQ(info->distortion_model, "plumb_bob");
    ASSERT_EQ(info->D.size(), 5u);
    EXPECT_DOUBLE_EQ(info->D[0], -0.2);
    EXPECT_DOUBLE_EQ(info->K[0], 600.0);
    EXPECT_DOUBLE_EQ(info->K[2], 319.5);
    EXPECT_DOUBLE_EQ(info->P[0], 580.0);
  }
  // The pinhole models (image_geometry): raw K and D; rectified: P's 3 x 3, no distortion.
  const PinholeCamera raw = pinholeCamera(ini, false, "ini");
  EXPECT_EQ(raw.width, 640);
  EXPECT_DOUBLE_EQ(raw.K(1, 1), 600.0);
  EXPECT_DOUBLE_EQ(raw.K(0, 2), 319.5);
  const std::vector<double> D = {-0.2, 0.05, 0.001, -0.0005, 0.0};  // detection_test_util.h's testCamera()
  ASSERT_EQ(raw.D.size(), D.size());
  for (size_t i = 0; i < D.size(); ++i) EXPECT_NEAR(raw.D[i], D[i], 1e-15);
  EXPECT_TRUE(raw.camera_R_image.isIdentity());
  const PinholeCamera rect = loadPinholeCamera(kPackage + "/test/data/camera_640x480.yaml", true);
  EXPECT_DOUBLE_EQ(rect.K(0, 0), 580.0);
  EXPECT_TRUE(rect.D.empty());
}

TEST(CameraFiles, RectifiedModelTurnsTheImageFrameByR) {
  sensor_msgs::CameraInfo info = readCameraFile(kPackage + "/test/data/camera_640x480.yaml");
  const Eigen::Matrix3d R = expSO3(Eigen::Vector3d(0.0, 0.02, 0.01));
  for (int i = 0; i < 9; ++i) info.R[i] = R(i / 3, i % 3);
  const PinholeCamera rect = pinholeCamera(info, true, "info");
  EXPECT_TRUE(rect.camera_R_image.isApprox(R.transpose(), 1e-12));
  // A camera_info without R (all zero) is a camera whose images need no rotation; without P, no rectified model.
  info.R.fill(0.0);
  EXPECT_TRUE(pinholeCamera(info, true, "info").camera_R_image.isIdentity());
  info.P.fill(0.0);
  EXPECT_EQ(pinholeCamera(info, false, "info").D.size(), 5u);  // raw images need no P
  EXPECT_THROW(pinholeCamera(info, true, "/cam/camera_info"), HandEyeError);
}

TEST(CameraFiles, WrittenByCameraCalibrationParsersAndReadBack) {
  // What camera_info_manager writes on set_camera_info (camera_calibration_parsers), in both formats.
  sensor_msgs::CameraInfo info = readCameraFile(kPackage + "/test/data/camera_right_640x480.yaml");
  for (const std::string ext : {"yaml", "ini"}) {
    const std::string path = writeFile("written." + ext, "");
    ASSERT_TRUE(camera_calibration_parsers::writeCalibration(path, "right", info)) << ext;
    const sensor_msgs::CameraInfo back = readCameraFile(path);
    for (int i = 0; i < 9; ++i) EXPECT_NEAR(back.K[i], info.K[i], 1e-5) << ext;
    for (int i = 0; i < 12; ++i) EXPECT_NEAR(back.P[i], info.P[i], 1e-5) << ext;
    ASSERT_EQ(back.D.size(), info.D.size()) << ext;
  }
}

TEST(CameraFiles, BadFilesNameTheFileAndTheField) {
  const std::string good = [] {
    std::ifstream in(kPackage + "/test/data/camera_640x480.yaml");
    return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  }();
  auto without = [&](const std::string& from, const std::string& to) {
    std::string s = good;
    const size_t at = s.find(from);
    EXPECT_NE(at, std::string::npos) << from;
    return s.replace(at, from.size(), to);
  };
  const std::string missing = writeFile("missing.yaml", without("image_height: 480\n", ""));
  EXPECT_NE(errorOf(missing).find(missing + ": image_height: missing"), std::string::npos) << errorOf(missing);
  // A size camera_calibration_parsers would only assert on is named before it reads the file.
  const std::string rows =
      writeFile("rows.yaml", without("  rows: 3\n  cols: 3\n  data: [600.0", "  rows: 2\n  cols: 3\n  data: [600.0"));
  EXPECT_NE(errorOf(rows).find("camera_matrix"), std::string::npos) << errorOf(rows);
  const std::string zero = writeFile("zero.yaml", without("data: [600.0, 0.0, 319.5, 0.0, 600.0, 239.5, 0.0, 0.0, 1.0]",
                                                          "data: [0, 0, 0, 0, 0, 0, 0, 0, 0]"));
  EXPECT_NE(errorOf(zero).find(zero + ": camera_matrix"), std::string::npos) << errorOf(zero);
  const std::string ini = writeFile("garbage.ini", "[image]\nwidth\n640\n");
  EXPECT_NE(errorOf(ini).find(ini + ": camera_calibration_parsers cannot read it"), std::string::npos) << errorOf(ini);
  std::string four = kIni;  // a fifth distortion coefficient left out
  four.replace(four.find("0.000000\n\nrectification"), 8, "");
  const std::string odd = writeFile("odd.ini", four);
  EXPECT_NE(errorOf(odd).find("distortion: 4 coefficients"), std::string::npos) << errorOf(odd);
  EXPECT_NE(errorOf(writeFile("camera.txt", kIni)).find("expected .yaml, .yml or .ini"), std::string::npos);
  EXPECT_NE(errorOf("/nonexistent/camera.yaml").find("/nonexistent/camera.yaml: cannot open"), std::string::npos);
}

TEST(StereoFromCameraInfo, PairRectifiedByOpenCvGivesTheTrueExtrinsic) {
  // The simulator's endoscope (config/simulation/endoscope_*.yaml, ecm.yaml's left_T_right), rectified as
  // cameracalibrator.py does: R1, R2 are not the identity.
  const cv::Matx33d K1(521.3, 0, 322.4, 0, 520.6, 241.8, 0, 0, 1), K2(519.2, 0, 316.9, 0, 518.9, 238.6, 0, 0, 1);
  const std::vector<double> D1 = {-0.32, 0.14, 0.0006, -0.0004, 0.0}, D2 = {-0.31, 0.13, -0.0005, 0.0003, 0.0};
  std::mt19937_64 rng(3);
  std::normal_distribution<double> n(0.0, 1.0);
  for (int trial = 0; trial < 10; ++trial) {
    const Eigen::Isometry3d left_T_right =
        trial == 0 ? makePose(Eigen::Quaterniond(0.99996, 0.0017, -0.0087, 0.0003).normalized(),
                              Eigen::Vector3d(0.0050, 0.0001, -0.0002))
                   : makePose(Eigen::Vector3d(2 * kDeg * n(rng), 2 * kDeg * n(rng), 2 * kDeg * n(rng)),
                              Eigen::Vector3d(0.005 + 0.002 * n(rng), 0.0003 * n(rng), 0.0003 * n(rng)));
    const Eigen::Isometry3d right_T_left = left_T_right.inverse();
    cv::Mat R, T, R1, R2, P1, P2, Q;
    cv::eigen2cv(Eigen::Matrix3d(right_T_left.linear()), R);
    cv::eigen2cv(Eigen::Vector3d(right_T_left.translation()), T);
    cv::stereoRectify(cv::Mat(K1), D1, cv::Mat(K2), D2, cv::Size(640, 480), R, T, R1, R2, P1, P2, Q,
                      cv::CALIB_ZERO_DISPARITY, 0.0);
    Eigen::Matrix3d r1, r2;
    Eigen::Matrix<double, 3, 4> p1, p2;
    cv::cv2eigen(R1, r1);
    cv::cv2eigen(R2, r2);
    cv::cv2eigen(P1, p1);
    cv::cv2eigen(P2, p2);
    if (trial == 0) {
      EXPECT_GT(rotationAngle(r1) / kDeg, 2.0);
      EXPECT_GT(rotationAngle(r2) / kDeg, 3.0);
    }
    std::string why;
    const auto got = leftTRightFromCameraInfo(infoOf(K1, D1, r1, p1), infoOf(K2, D2, r2, p2), &why);
    ASSERT_TRUE(got.has_value()) << why;
    const PoseError e = poseError(*got, left_T_right);
    EXPECT_LT(e.rotation_rad / kDeg, 0.01) << "trial " << trial;
    EXPECT_LT(e.translation * 1000.0, 0.01) << "trial " << trial;
    // Left and right swapped: the left camera_info's P has no baseline.
    EXPECT_FALSE(leftTRightFromCameraInfo(infoOf(K2, D2, r2, p2), infoOf(K1, D1, r1, p1), &why).has_value());
    EXPECT_NE(why.find("no baseline"), std::string::npos) << why;
  }
  // An uncalibrated right camera (K = 0) names which camera_info.
  sensor_msgs::CameraInfo left = readCameraFile(kPackage + "/test/data/camera_640x480.yaml"), right = left;
  right.K.fill(0.0);
  std::string why;
  EXPECT_FALSE(leftTRightFromCameraInfo(left, right, &why).has_value());
  EXPECT_NE(why.find("right camera_info"), std::string::npos) << why;
}

TEST(CameraFiles, ARefinedCameraModelWrittenAsCameraInfoReadsBack) {
  // What handeye_calibrate writes for a camera model refined with the hand-eye transform (io/yaml_io.h
  // saveCameraInfo), read by camera_calibration_parsers as any camera file: the same model, its distortion
  // coefficients padded to plumb_bob's five.
  CameraModel model;
  model.width = 1920;
  model.height = 1080;
  model.K << 1357.953, 0.0, 770.591, 0.0, 1358.791, 628.237, 0.0, 0.0, 1.0;
  model.D = {-0.1147, 0.1702, 0.0, 0.0};
  const std::string path = ::testing::TempDir() + "/refined_camera_info.yaml";
  std::remove(path.c_str());
  saveCameraInfo(path, model, "endoscope_left");
  const sensor_msgs::CameraInfo info = readCameraFile(path);
  EXPECT_EQ(info.width, 1920u);
  EXPECT_EQ(info.height, 1080u);
  EXPECT_EQ(info.distortion_model, "plumb_bob");
  const CameraModel back = coreCameraModel(fromCameraInfo(info, path));
  EXPECT_TRUE(back.K.isApprox(model.K, 1e-12)) << back.K;
  ASSERT_EQ(back.D.size(), 5u);
  for (size_t k = 0; k < 4; ++k) EXPECT_DOUBLE_EQ(back.D[k], model.D[k]);
  EXPECT_DOUBLE_EQ(back.D[4], 0.0);
  for (double d : cornerShifts(model, back)) EXPECT_NEAR(d, 0.0, 1e-5);  // the unprojection's tolerance
  std::string name;
  sensor_msgs::CameraInfo parsed;
  ASSERT_TRUE(camera_calibration_parsers::readCalibration(path, name, parsed));
  EXPECT_EQ(name, "endoscope_left");
  // A model that cannot be used is refused, naming it, and nothing is written.
  CameraModel bad = model;
  bad.K(0, 0) = -1.0;
  const std::string bad_path = ::testing::TempDir() + "/refused_camera_info.yaml";
  std::remove(bad_path.c_str());
  EXPECT_THROW(saveCameraInfo(bad_path, bad, "camera"), HandEyeError);
  EXPECT_FALSE(std::ifstream(bad_path).good());
}
