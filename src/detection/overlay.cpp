#include "handeye_ata/detection/overlay.h"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

#include "handeye_ata/detection/detector.h"

namespace handeye_ata {

std::vector<cv::Point3d> allTargetPoints(const Target& target) {
  std::vector<cv::Point3d> points;
  if (target.type == TargetType::Charuco) {
    for (int r = 0; r + 1 < target.rows; ++r) {
      for (int c = 0; c + 1 < target.cols; ++c) {
        const Eigen::Vector3d p = charucoCorner(target, c, r);
        points.emplace_back(p.x(), p.y(), p.z());
      }
    }
    return points;
  }
  for (int r = 0; r < target.rows; ++r) {
    for (int c = 0; c < target.cols; ++c) {
      if (target.type == TargetType::Chessboard) {
        const Eigen::Vector3d p = chessboardCorner(target, c, r);
        points.emplace_back(p.x(), p.y(), p.z());
      } else {
        for (int k = 0; k < 4; ++k) {
          const Eigen::Vector3d p = tagCorner(target, c, r, k);
          points.emplace_back(p.x(), p.y(), p.z());
        }
      }
    }
  }
  return points;
}

Reprojection reprojection(const std::vector<cv::Point3d>& target_points, const std::vector<cv::Point2d>& detected,
                          const Eigen::Isometry3d& predicted_camera_T_target, const PinholeCamera& camera) {
  Reprojection r;
  r.predicted = projectTargetPoints(target_points, predicted_camera_T_target, camera);
  if (detected.size() != target_points.size() || detected.empty()) return r;
  double sum = 0.0, sum2 = 0.0;
  for (size_t i = 0; i < detected.size(); ++i) {
    const double d = std::hypot(r.predicted[i].x - detected[i].x, r.predicted[i].y - detected[i].y);
    sum += d;
    sum2 += d * d;
    r.max_px = std::max(r.max_px, d);
  }
  r.points = static_cast<int>(detected.size());
  r.mean_px = sum / r.points;
  r.rms_px = std::sqrt(sum2 / r.points);
  return r;
}

cv::Mat drawOverlay(const cv::Mat& image, const std::vector<cv::Point2d>& detected,
                    const std::vector<cv::Point2d>& predicted, const std::vector<std::string>& lines) {
  cv::Mat out;
  if (image.channels() == 1)
    cv::cvtColor(image, out, cv::COLOR_GRAY2BGR);
  else if (image.channels() == 4)
    cv::cvtColor(image, out, cv::COLOR_BGRA2BGR);
  else
    out = image.clone();
  const double scale = std::max(1.0, out.cols / 640.0);
  const int thick = std::max(1, static_cast<int>(std::lround(scale)));
  const cv::Scalar green(0, 220, 0), red(0, 0, 255), yellow(0, 230, 255);
  const bool paired = detected.size() == predicted.size();
  for (size_t i = 0; i < detected.size(); ++i) {
    cv::circle(out, detected[i], static_cast<int>(5 * scale), green, 2 * thick, cv::LINE_AA);
    if (paired) cv::line(out, detected[i], predicted[i], red, thick, cv::LINE_AA);
  }
  const int arm = static_cast<int>(5 * scale);
  for (const cv::Point2d& p : predicted) {
    if (!std::isfinite(p.x) || !std::isfinite(p.y)) continue;
    cv::line(out, p - cv::Point2d(arm, arm), p + cv::Point2d(arm, arm), red, 2 * thick, cv::LINE_AA);
    cv::line(out, p - cv::Point2d(arm, -arm), p + cv::Point2d(arm, -arm), red, 2 * thick, cv::LINE_AA);
  }
  int y = static_cast<int>(20 * scale);
  for (const std::string& line : lines) {
    // Dark outline under the text so that it reads on any background.
    cv::putText(out, line, cv::Point(static_cast<int>(8 * scale), y), cv::FONT_HERSHEY_SIMPLEX, 0.5 * scale,
                cv::Scalar(0, 0, 0), 3 * thick, cv::LINE_AA);
    cv::putText(out, line, cv::Point(static_cast<int>(8 * scale), y), cv::FONT_HERSHEY_SIMPLEX, 0.5 * scale, yellow,
                thick, cv::LINE_AA);
    y += static_cast<int>(20 * scale);
  }
  return out;
}

}  // namespace handeye_ata
