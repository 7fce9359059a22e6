#include "handeye_ata/detection/render.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <mutex>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

#include "handeye_ata/core/error.h"

namespace handeye_ata {

namespace {

// Adds the exact area a rectangle covers in every raster pixel (rectangles of a layout never overlap).
void fillCoverage(cv::Mat& ink, const Rect& r, double x0, double y0, double ppm) {
  const double a0 = (r.x0 - x0) * ppm, a1 = (r.x1 - x0) * ppm, b0 = (r.y0 - y0) * ppm, b1 = (r.y1 - y0) * ppm;
  const int i0 = std::max(0, static_cast<int>(std::floor(a0)));
  const int i1 = std::min(ink.cols, static_cast<int>(std::ceil(a1)));
  const int j0 = std::max(0, static_cast<int>(std::floor(b0)));
  const int j1 = std::min(ink.rows, static_cast<int>(std::ceil(b1)));
  for (int j = j0; j < j1; ++j) {
    const double cy = std::min<double>(j + 1, b1) - std::max<double>(j, b0);
    float* row = ink.ptr<float>(j);
    for (int i = i0; i < i1; ++i) {
      const double cx = std::min<double>(i + 1, a1) - std::max<double>(i, a0);
      row[i] += static_cast<float>(cx * cy);
    }
  }
}

}  // namespace

TargetRenderer::TargetRenderer(const Target& target, const RenderOptions& options)
    : target_(target), options_(options) {
  if (options_.supersample < 1) throw HandEyeError("render: supersample must be at least 1");
  const BoardLayout layout = boardLayout(target_);
  extent_ = layout.extent;
  const double w = extent_.x1 - extent_.x0, h = extent_.y1 - extent_.y0;
  px_per_m_ = options_.board_px_per_m > 0.0 ? options_.board_px_per_m : options_.max_board_px / std::max(w, h);
  const int cols = static_cast<int>(std::ceil(w * px_per_m_)), rows = static_cast<int>(std::ceil(h * px_per_m_));
  if (cols > 32000 || rows > 32000) throw HandEyeError("render: board raster too large; lower board_px_per_m");
  cv::Mat ink(rows, cols, CV_32F, cv::Scalar(0.0));
  for (const Rect& r : layout.black) fillCoverage(ink, r, extent_.x0, extent_.y0, px_per_m_);
  board_ = 1.0 - cv::min(ink, 1.0);
}

// Normalised image coordinates (x, y) of the rays through the supersampled pixels of output rows [r0, r1),
// row-major, NaN where the inverse distortion does not converge (far outside the calibrated field).
std::vector<cv::Point2f> TargetRenderer::rays(const PinholeCamera& camera, int r0, int r1) const {
  const int s = options_.supersample, SW = camera.width * s, SH = (r1 - r0) * s;
  std::vector<cv::Point2d> pixels(static_cast<size_t>(SW) * SH);
  for (int v = 0; v < SH; ++v) {
    for (int u = 0; u < SW; ++u) {
      pixels[static_cast<size_t>(v) * SW + u] = cv::Point2d((u + 0.5) / s - 0.5, r0 + (v + 0.5) / s - 0.5);
    }
  }
  std::vector<cv::Point2f> out(pixels.size());
  const bool distorted = std::any_of(camera.D.begin(), camera.D.end(), [](double d) { return d != 0.0; });
  if (!distorted) {
    const double fx = camera.K(0, 0), fy = camera.K(1, 1), cx = camera.K(0, 2), cy = camera.K(1, 2);
    const double skew = camera.K(0, 1);
    for (size_t k = 0; k < pixels.size(); ++k) {
      const double y = (pixels[k].y - cy) / fy;
      out[k] = cv::Point2f(static_cast<float>((pixels[k].x - cx - skew * y) / fx), static_cast<float>(y));
    }
    return out;
  }
  const cv::Mat K(camera.K), D(camera.D, true);
  std::vector<cv::Point2d> normalised, back;
  cv::undistortPoints(pixels, normalised, K, D, cv::noArray(), cv::noArray(),
                      cv::TermCriteria(cv::TermCriteria::COUNT + cv::TermCriteria::EPS, 100, 1e-12));
  std::vector<cv::Point3d> rays3(normalised.size());
  for (size_t k = 0; k < rays3.size(); ++k) rays3[k] = cv::Point3d(normalised[k].x, normalised[k].y, 1.0);
  cv::projectPoints(rays3, cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0), K, D, back);
  const float nan = std::numeric_limits<float>::quiet_NaN();
  for (size_t k = 0; k < out.size(); ++k) {
    out[k] = cv::norm(back[k] - pixels[k]) < 1e-3
                 ? cv::Point2f(static_cast<float>(normalised[k].x), static_cast<float>(normalised[k].y))
                 : cv::Point2f(nan, nan);
  }
  return out;
}

cv::Mat TargetRenderer::render(const PinholeCamera& camera, const Eigen::Isometry3d& camera_T_target,
                               uint64_t seed) const {
  if (camera.width <= 0 || camera.height <= 0) throw HandEyeError("render: camera size must be positive");
  const int s = options_.supersample;
  const int W = camera.width, H = camera.height, SW = W * s;
  // Ray through normalised image point (x, y, 1) meets the target plane at (X, Y) with
  // [X Y 1]^T ~ M^-1 [x y 1]^T, M = [r1 r2 t] of image_T_target.
  const Eigen::Isometry3d image_T_target = Eigen::Isometry3d(camera.camera_R_image.transpose()) * camera_T_target;
  Eigen::Matrix3d M;
  M.col(0) = image_T_target.linear().col(0);
  M.col(1) = image_T_target.linear().col(1);
  M.col(2) = image_T_target.translation();
  const Eigen::Matrix3d Minv = M.inverse();
  const float outside = -1e6f;
  const double bg = (options_.background - options_.black) / (options_.white - options_.black);

  // The rays depend on the camera only: the last two cameras' (a stereo pair's) are kept, process-wide, for
  // the next images when they fit in memory, which makes a series of views several times faster.
  const size_t samples = static_cast<size_t>(W) * H * s * s;
  std::shared_ptr<const std::vector<cv::Point2f>> cached;
  if (samples <= kMaxCachedRays) {
    static std::mutex mutex;
    static std::vector<RayCache> caches;  // most recently used first
    std::lock_guard<std::mutex> lock(mutex);
    auto it = std::find_if(caches.begin(), caches.end(), [&](const RayCache& c) {
      return c.width == W && c.height == H && c.supersample == s && c.K == camera.K && c.D == camera.D;
    });
    if (it == caches.end()) {
      RayCache c;
      c.width = W;
      c.height = H;
      c.supersample = s;
      c.K = camera.K;
      c.D = camera.D;
      c.rays = std::make_shared<const std::vector<cv::Point2f>>(rays(camera, 0, H));
      caches.insert(caches.begin(), c);
      if (caches.size() > 2) caches.pop_back();
    } else {
      std::rotate(caches.begin(), it, it + 1);
    }
    cached = caches.front().rays;
  }

  cv::Mat level(H, W, CV_32F);
  // Strips of output rows bound the memory the supersampled maps take.
  const int strip = std::max(1, 2000000 / (W * s * s));
  for (int r0 = 0; r0 < H; r0 += strip) {
    const int r1 = std::min(H, r0 + strip), SH = (r1 - r0) * s;
    std::vector<cv::Point2f> own;
    const cv::Point2f* ray;
    if (cached) {
      ray = cached->data() + static_cast<size_t>(r0) * s * SW;
    } else {
      own = rays(camera, r0, r1);
      ray = own.data();
    }
    cv::Mat mapx(SH, SW, CV_32F), mapy(SH, SW, CV_32F);
    for (int v = 0; v < SH; ++v) {
      float* mx = mapx.ptr<float>(v);
      float* my = mapy.ptr<float>(v);
      for (int u = 0; u < SW; ++u) {
        const cv::Point2f& n = ray[static_cast<size_t>(v) * SW + u];
        const Eigen::Vector3d h = Minv * Eigen::Vector3d(n.x, n.y, 1.0);
        // In front of the camera: the intersection's depth (M * [X Y 1])_z = 1 / h_z must be positive
        // (a NaN ray fails this test too).
        if (!(h.z() > 1e-12)) {
          mx[u] = my[u] = outside;
          continue;
        }
        const double X = h.x() / h.z(), Y = h.y() / h.z();
        mx[u] = static_cast<float>((X - extent_.x0) * px_per_m_ - 0.5);
        my[u] = static_cast<float>((Y - extent_.y0) * px_per_m_ - 0.5);
      }
    }
    cv::Mat sampled, averaged;
    cv::remap(board_, sampled, mapx, mapy, cv::INTER_LINEAR, cv::BORDER_CONSTANT, cv::Scalar(bg));
    cv::resize(sampled, averaged, cv::Size(W, r1 - r0), 0, 0, cv::INTER_AREA);
    averaged.copyTo(level.rowRange(r0, r1));
  }
  cv::Mat grey = options_.black + level * (options_.white - options_.black);
  if (options_.blur_sigma_px > 0.0) cv::GaussianBlur(grey, grey, cv::Size(0, 0), options_.blur_sigma_px);
  if (options_.noise_sigma > 0.0) {
    cv::Mat noise(H, W, CV_32F);
    cv::RNG rng(seed);
    rng.fill(noise, cv::RNG::NORMAL, 0.0, options_.noise_sigma);
    grey += noise;
  }
  cv::Mat out;
  grey.convertTo(out, CV_8U);
  return out;
}

}  // namespace handeye_ata
