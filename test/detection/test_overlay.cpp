// What handeye_overlay draws and measures (src/detection/overlay.cpp): every target point in the detector's order,
// the distances between predicted and detected corners, and the drawing.
#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include "detection_test_util.h"
#include "handeye_ata/detection/overlay.h"

using namespace handeye_ata;
using namespace handeye_ata::test;

TEST(Overlay, AllTargetPointsAreTheDetectorsPointsOfAFullView) {
  const PinholeCamera camera = testCamera();
  for (const Target& target : {smallChessboard(), smallGrid()}) {
    const Eigen::Isometry3d T = viewOf(target, Eigen::Vector3d(0.0, 0.0, 0.2), 25.0, 30.0, 10.0);
    const TargetRenderer renderer(target, testRenderOptions());
    const Detection d = TargetDetector(target).detect(renderer.render(camera, T, 3), camera);
    ASSERT_TRUE(d.ok()) << d.reason;
    const std::vector<cv::Point3d> all = allTargetPoints(target);
    ASSERT_EQ(all.size(), static_cast<size_t>(target.pointCount()));
    ASSERT_EQ(d.target_points.size(), all.size());
    for (size_t i = 0; i < all.size(); ++i) {
      EXPECT_EQ(d.point_ids[i], static_cast<int>(i));
      EXPECT_NEAR(cv::norm(d.target_points[i] - all[i]), 0.0, 1e-12) << i;
    }
    // The true pose predicts the detected corners to a fraction of a pixel.
    const Reprojection r = reprojection(d.target_points, d.image_points, T, camera);
    EXPECT_EQ(r.points, static_cast<int>(all.size()));
    EXPECT_LT(r.rms_px, 0.3);
    EXPECT_LE(r.mean_px, r.rms_px);
    EXPECT_LE(r.rms_px, r.max_px);
  }
}

TEST(Overlay, DistancesPairPredictedAndDetectedCornersByIndex) {
  const PinholeCamera camera = testCamera();
  const Target target = smallChessboard();
  const Eigen::Isometry3d T = viewOf(target, Eigen::Vector3d(0.01, 0.0, 0.25), 20.0, 0.0, 0.0);
  const std::vector<cv::Point3d> points = allTargetPoints(target);
  std::vector<cv::Point2d> detected = projectTargetPoints(points, T, camera);
  for (auto& p : detected) p += cv::Point2d(3.0, -4.0);            // every corner 5 px from its prediction...
  detected[7] += cv::Point2d(-3.0, 4.0) + cv::Point2d(0.0, 12.0);  // ...but one, 12 px
  const Reprojection r = reprojection(points, detected, T, camera);
  const double n = static_cast<double>(points.size());
  EXPECT_NEAR(r.max_px, 12.0, 1e-9);
  EXPECT_NEAR(r.mean_px, ((n - 1) * 5.0 + 12.0) / n, 1e-9);
  EXPECT_NEAR(r.rms_px, std::sqrt(((n - 1) * 25.0 + 144.0) / n), 1e-9);
  // Without (or with mismatched) detections only the prediction is given.
  const Reprojection alone = reprojection(points, {}, T, camera);
  EXPECT_EQ(alone.points, 0);
  EXPECT_EQ(alone.predicted.size(), points.size());
  EXPECT_EQ(alone.rms_px, 0.0);
}

TEST(Overlay, DrawsDetectedInGreenAndPredictedInRed) {
  const cv::Mat gray(480, 640, CV_8UC1, cv::Scalar(128));
  const std::vector<cv::Point2d> detected = {{100, 100}, {300, 200}};
  const std::vector<cv::Point2d> predicted = {{110, 100}, {300, 230}};
  const cv::Mat out = drawOverlay(gray, detected, predicted, {"a line of text"});
  ASSERT_EQ(out.type(), CV_8UC3);
  ASSERT_EQ(out.size(), gray.size());
  const cv::Vec3b red = out.at<cv::Vec3b>(230, 300), green = out.at<cv::Vec3b>(200, 305);  // a cross's centre, a ring
  EXPECT_GT(red[2], 200);
  EXPECT_LT(red[1], 60);
  EXPECT_GT(green[1], 150);
  EXPECT_LT(green[2], 100);
  EXPECT_EQ(gray.at<uint8_t>(230, 300), 128);  // the input is left alone
}
