// Synthetic camera images of a target: what tests, the detection benchmark and simulators use to get images
// of the configured board from known poses.
//
// Each output pixel is the box-filtered average of supersample x supersample rays: every ray's pixel goes
// through the inverse camera model (undistortPoints, so lens distortion is exact), meets the target plane
// z = 0, and samples a raster of the printed board (boardLayout, area-exact coverage) bilinearly. Gaussian
// blur and Gaussian intensity noise follow. Pixel centres are at integer coordinates, as in OpenCV.
#pragma once

#include <Eigen/Geometry>
#include <cstdint>
#include <memory>
#include <opencv2/core.hpp>
#include <vector>

#include "handeye_ata/detection/camera_model.h"
#include "handeye_ata/detection/target.h"

namespace handeye_ata {

struct RenderOptions {
  int supersample = 4;          // rays per pixel along each axis
  double board_px_per_m = 0.0;  // raster resolution of the board; 0: the finest max_board_px allows
  int max_board_px = 4096;      // cap on the raster's longer side (memory: 4 bytes per raster pixel)
  double white = 235.0;         // grey level of the paper
  double black = 25.0;          // grey level of the ink
  double background = 120.0;    // grey level around the board
  double blur_sigma_px = 0.0;   // Gaussian blur after sampling (px); 0: none
  double noise_sigma = 0.0;     // Gaussian intensity noise (grey levels); 0: none
};

class TargetRenderer {
 public:
  explicit TargetRenderer(const Target& target, const RenderOptions& options = RenderOptions());

  /// An 8-bit mono image of the target at camera_T_target (target pose in the camera frame, metres) seen
  /// through `camera` (for a rectified PinholeCamera: through the rectified frame). `seed` drives the noise.
  cv::Mat render(const PinholeCamera& camera, const Eigen::Isometry3d& camera_T_target, uint64_t seed = 1) const;

  const Target& target() const { return target_; }
  const RenderOptions& options() const { return options_; }

 private:
  static constexpr size_t kMaxCachedRays = 8u << 20;  // 64 MB of cached rays per camera at most
  std::vector<cv::Point2f> rays(const PinholeCamera& camera, int r0, int r1) const;

  struct RayCache {
    int width = 0, height = 0, supersample = 0;
    cv::Matx33d K;
    std::vector<double> D;
    std::shared_ptr<const std::vector<cv::Point2f>> rays;
  };
  Target target_;
  RenderOptions options_;
  Rect extent_;
  double px_per_m_ = 0.0;
  cv::Mat board_;  // CV_32F, 1 = paper, 0 = ink
};

}  // namespace handeye_ata
