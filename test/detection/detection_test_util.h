// Helpers shared by the detection tests: the test camera and targets, and views of a target from known poses.
#pragma once

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <functional>
#include <random>
#include <string>

#include "../common/test_paths.h"
#include "handeye_ata/core/error.h"
#include "handeye_ata/core/se3.h"
#include "handeye_ata/detection/camera_model.h"
#include "handeye_ata/detection/detector.h"
#include "handeye_ata/detection/render.h"
#include "handeye_ata/detection/target.h"

namespace handeye_ata {
namespace test {

/// The camera of test/data/camera_640x480.yaml: f = 600 px, barrel distortion k1 = -0.2 (the ROS layer reads that
/// file, test/ros/test_camera_models.cpp checks it gives this camera).
inline PinholeCamera testCamera() {
  return makePinholeCamera(640, 480, 600.0, 600.0, 319.5, 239.5, {-0.2, 0.05, 0.001, -0.0005, 0.0});
}

/// config/targets/chessboard_9x6_8mm.yaml and apriltag_grid_4x3_12mm.yaml.
inline Target smallChessboard() { return loadTarget(packageDir() + "/config/targets/chessboard_9x6_8mm.yaml"); }
inline Target smallGrid() { return loadTarget(packageDir() + "/config/targets/apriltag_grid_4x3_12mm.yaml"); }
/// config/targets/charuco_5x7_8mm.yaml.
inline Target smallCharuco() { return loadTarget(packageDir() + "/config/targets/charuco_5x7_8mm.yaml"); }

/// Centre of the printed pattern in the target frame.
inline Eigen::Vector3d patternCentre(const Target& target) {
  const Rect e = boardLayout(target).extent;
  return Eigen::Vector3d(0.5 * (e.x0 + e.x1), 0.5 * (e.y0 + e.y1), 0.0);
}

/// The target seen with its pattern centre at `centre_in_camera`, tilted by `tilt_deg` about the in-plane
/// axis at angle `axis_deg`, and turned by `roll_deg` about its normal.
inline Eigen::Isometry3d viewOf(const Target& target, const Eigen::Vector3d& centre_in_camera, double tilt_deg,
                                double axis_deg, double roll_deg) {
  const double d2r = M_PI / 180.0;
  const Eigen::Vector3d axis(std::cos(axis_deg * d2r), std::sin(axis_deg * d2r), 0.0);
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = (Eigen::AngleAxisd(tilt_deg * d2r, axis) * Eigen::AngleAxisd(roll_deg * d2r, Eigen::Vector3d::UnitZ()))
                   .toRotationMatrix();
  T.translation() = centre_in_camera - T.linear() * patternCentre(target);
  return T;
}

/// True when the whole printed pattern (with its quiet zone) projects inside the image with `margin` px.
inline bool patternInView(const Target& target, const Eigen::Isometry3d& camera_T_target, const PinholeCamera& camera,
                          double margin = 5.0) {
  const Rect e = boardLayout(target).extent;
  std::vector<cv::Point3d> outline;
  for (int k = 0; k <= 10; ++k) {
    const double a = k / 10.0;
    outline.emplace_back(e.x0 + a * (e.x1 - e.x0), e.y0, 0.0);
    outline.emplace_back(e.x0 + a * (e.x1 - e.x0), e.y1, 0.0);
    outline.emplace_back(e.x0, e.y0 + a * (e.y1 - e.y0), 0.0);
    outline.emplace_back(e.x1, e.y0 + a * (e.y1 - e.y0), 0.0);
  }
  for (const auto& p : projectTargetPoints(outline, camera_T_target, camera)) {
    if (p.x < margin || p.y < margin || p.x > camera.width - 1 - margin || p.y > camera.height - 1 - margin) {
      return false;
    }
  }
  return (camera_T_target * patternCentre(target)).z() > 0.0;
}

/// The image conditions of the accuracy tests ("1 px noise"): Gaussian blur of sigma 1 px (optics) and
/// Gaussian intensity noise of 2 grey levels on a 210-level contrast.
inline RenderOptions testRenderOptions() {
  RenderOptions o;
  o.blur_sigma_px = 1.0;
  o.noise_sigma = 2.0;
  return o;
}

inline double deg(double rad) { return rad * 180.0 / M_PI; }

/// The message of the HandEyeError `f` throws ("" when it throws none).
inline std::string thrownMessage(const std::function<void()>& f) {
  try {
    f();
  } catch (const HandEyeError& e) {
    return e.what();
  }
  return "";
}

}  // namespace test
}  // namespace handeye_ata
