// The plumb_bob projection of src/core/projection.cpp against OpenCV's projectPoints (OpenCV is linked
// into this test only, to check our formula against the reference implementation).
#include <gtest/gtest.h>

#include <opencv2/calib3d.hpp>
#include <random>

#include "handeye_ata/core/projection.h"
#include "test_util.h"

using namespace handeye_ata;

TEST(Projection, MatchesOpenCvProjectPoints) {
  std::mt19937_64 rng(5);
  std::normal_distribution<double> n(0.0, 1.0);
  CameraModel m;
  m.K << 1081.59, 0, 317.249, 0, 1083.49, 245.791, 0, 0, 1;  // projectPoints ignores a skew term
  for (const std::vector<double>& D : {std::vector<double>{-0.223875, 0.164635, 0.000135341, 0.000967829, -0.0108216},
                                       std::vector<double>{0.05, -0.01, 0.002, -0.003}, std::vector<double>{}}) {
    m.D = D;
    for (int trial = 0; trial < 20; ++trial) {
      const Eigen::Isometry3d camera_T_target =
          makePose(Eigen::Vector3d(0.3 * n(rng), 0.3 * n(rng), 0.3 * n(rng)),
                   Eigen::Vector3d(0.05 * n(rng), 0.05 * n(rng), 0.6 + 0.1 * n(rng)));
      std::vector<Eigen::Vector3d> points;
      std::vector<cv::Point3d> cv_points;
      for (int k = 0; k < 12; ++k) {
        points.emplace_back(0.03 * (k % 4), 0.03 * (k / 4), 0.0);
        cv_points.emplace_back(points.back().x(), points.back().y(), points.back().z());
      }
      const Eigen::AngleAxisd aa(camera_T_target.linear());
      const Eigen::Vector3d rv = aa.angle() * aa.axis();
      cv::Mat rvec = (cv::Mat_<double>(3, 1) << rv.x(), rv.y(), rv.z());
      cv::Mat tvec = (cv::Mat_<double>(3, 1) << camera_T_target.translation().x(), camera_T_target.translation().y(),
                      camera_T_target.translation().z());
      cv::Mat K(3, 3, CV_64F);
      for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c) K.at<double>(r, c) = m.K(r, c);
      std::vector<cv::Point2d> expected;
      cv::projectPoints(cv_points, rvec, tvec, K, cv::Mat(D), expected);
      const auto got = projectTarget(m, camera_T_target, points);
      for (size_t k = 0; k < points.size(); ++k) {
        EXPECT_NEAR(got[k].x(), expected[k].x, 1e-6);
        EXPECT_NEAR(got[k].y(), expected[k].y, 1e-6);
      }
    }
  }
}

TEST(Projection, JacobianMatchesFiniteDifferences) {
  CameraModel m;
  m.K << 1081.59, 2.0, 317.249, 0, 1083.49, 245.791, 0, 0, 1;
  for (const std::vector<double>& D :
       {std::vector<double>{-0.223875, 0.164635, 0.000135341, 0.000967829, -0.0108216}, std::vector<double>{}}) {
    m.D = D;
    for (const Eigen::Vector3d& p : {Eigen::Vector3d(0.05, -0.03, 0.4), Eigen::Vector3d(-0.2, 0.1, 0.5)}) {
      Eigen::Matrix<double, 2, 3> J;
      const Eigen::Vector2d u = projectPoint(m, p, &J);
      EXPECT_NEAR((u - projectPoint(m, p)).norm(), 0.0, 1e-12);
      for (int k = 0; k < 3; ++k) {
        const double h = 1e-7;
        Eigen::Vector3d d = Eigen::Vector3d::Zero();
        d(k) = h;
        const Eigen::Vector2d numeric = (projectPoint(m, p + d) - projectPoint(m, p - d)) / (2 * h);
        EXPECT_NEAR(J(0, k), numeric.x(), 1e-4 * (1 + std::abs(numeric.x())));
        EXPECT_NEAR(J(1, k), numeric.y(), 1e-4 * (1 + std::abs(numeric.y())));
      }
    }
  }
}
