// The synthetic image renderer (src/detection/render.cpp): geometry through the distorted camera, levels,
// noise, determinism.
#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include "detection_test_util.h"
#include "handeye_ata/core/error.h"

using namespace handeye_ata;
using namespace handeye_ata::test;

TEST(Render, SquaresLandWhereTheDistortedCameraProjectsThem) {
  const Target t = smallChessboard();
  const PinholeCamera camera = testCamera();
  RenderOptions o;
  const TargetRenderer renderer(t, o);
  // Off-centre and tilted, so that the lens distortion moves the squares by several pixels.
  const Eigen::Isometry3d T = viewOf(t, Eigen::Vector3d(0.03, 0.02, 0.15), 30.0, 20.0, 10.0);
  const cv::Mat image = renderer.render(camera, T);
  ASSERT_EQ(image.type(), CV_8UC1);
  ASSERT_EQ(image.cols, 640);
  ASSERT_EQ(image.rows, 480);
  const double s = t.square_size;
  int checked = 0;
  for (int j = 0; j <= t.rows; ++j) {
    for (int i = 0; i <= t.cols; ++i) {
      // Centre of square (i, j); black when i + j is even (target.h).
      const std::vector<cv::Point2d> p = projectTargetPoints({cv::Point3d((i - 0.5) * s, (j - 0.5) * s, 0)}, T, camera);
      const int v = image.at<uint8_t>(static_cast<int>(std::lround(p[0].y)), static_cast<int>(std::lround(p[0].x)));
      if ((i + j) % 2 == 0)
        EXPECT_NEAR(v, o.black, 3) << i << "," << j;
      else
        EXPECT_NEAR(v, o.white, 3) << i << "," << j;
      ++checked;
    }
  }
  EXPECT_EQ(checked, 70);
  // Square edges project where the intensity is halfway between ink and paper: within 0.05 px, i.e. 4 grey
  // levels of the edge's slope once a 1 px blur makes the profile smooth enough to interpolate.
  o.blur_sigma_px = 1.0;
  const cv::Mat smooth = TargetRenderer(t, o).render(camera, T);
  for (const cv::Point3d& X :
       {cv::Point3d(2 * s, 2.5 * s, 0), cv::Point3d(5.5 * s, 3 * s, 0), cv::Point3d(0, 4.5 * s, 0)}) {
    const std::vector<cv::Point2d> edge = projectTargetPoints({X}, T, camera);
    cv::Mat v;
    cv::getRectSubPix(smooth, cv::Size(1, 1), cv::Point2f(edge[0]), v, CV_32F);
    EXPECT_NEAR(v.at<float>(0, 0), 0.5 * (o.black + o.white), 4.0) << X;
  }
  // Around the board: background.
  EXPECT_NEAR(image.at<uint8_t>(5, 5), o.background, 1);
}

TEST(Render, NoiseAndBlurAsAskedAndSeeded) {
  const Target t = smallGrid();
  const PinholeCamera camera = testCamera();
  RenderOptions o;
  o.noise_sigma = 4.0;
  const TargetRenderer renderer(t, o);
  const Eigen::Isometry3d T = viewOf(t, Eigen::Vector3d(0, 0, 0.2), 0, 0, 0);
  const cv::Mat a = renderer.render(camera, T, 5), b = renderer.render(camera, T, 5), c = renderer.render(camera, T, 6);
  EXPECT_EQ(cv::norm(a, b, cv::NORM_INF), 0.0);
  EXPECT_GT(cv::norm(a, c, cv::NORM_INF), 0.0);
  cv::Scalar mean, sd;
  cv::meanStdDev(a(cv::Rect(0, 0, 100, 60)), mean, sd);  // background only
  EXPECT_NEAR(mean[0], o.background, 0.5);
  EXPECT_NEAR(sd[0], o.noise_sigma, 0.4);
  o.noise_sigma = 0.0;
  o.blur_sigma_px = 2.0;
  const cv::Mat sharp = TargetRenderer(t, RenderOptions()).render(camera, T);
  const cv::Mat blurred = TargetRenderer(t, o).render(camera, T);
  cv::Mat gs, gb;
  cv::Laplacian(sharp, gs, CV_32F);
  cv::Laplacian(blurred, gb, CV_32F);
  EXPECT_LT(cv::norm(gb), 0.5 * cv::norm(gs));
}

TEST(Render, TargetBehindTheCameraIsNotDrawn) {
  const Target t = smallChessboard();
  const PinholeCamera camera = testCamera();
  const TargetRenderer renderer(t);
  const cv::Mat image = renderer.render(camera, viewOf(t, Eigen::Vector3d(0, 0, -0.2), 0, 0, 0));
  double lo, hi;
  cv::minMaxLoc(image, &lo, &hi);
  EXPECT_EQ(lo, RenderOptions().background);
  EXPECT_EQ(hi, RenderOptions().background);
  EXPECT_THROW(renderer.render(PinholeCamera(), Eigen::Isometry3d::Identity()), HandEyeError);
}
