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

TEST(Projection, ModelJacobianMatchesFiniteDifferences) {
  CameraModel m;
  m.K << 1081.59, 2.0, 317.249, 0, 1083.49, 245.791, 0, 0, 1;
  m.D = {-0.223875, 0.164635, 0.000135341, 0.000967829, -0.0108216};
  const Eigen::Vector3d p(0.05, -0.03, 0.4);
  Eigen::Matrix<double, 2, 6> J;
  projectPoint(intrinsicsOf(m), p, nullptr, &J);
  // d(pixel) / d(fx, fy, cx, cy, k1, k2)
  for (int k = 0; k < 6; ++k) {
    const double h = k < 4 ? 1e-4 : 1e-7;
    Intrinsics plus = intrinsicsOf(m), minus = plus;
    double* fields[6][2] = {{&plus.fx, &minus.fx}, {&plus.fy, &minus.fy}, {&plus.cx, &minus.cx},
                            {&plus.cy, &minus.cy}, {&plus.k1, &minus.k1}, {&plus.k2, &minus.k2}};
    *fields[k][0] += h;
    *fields[k][1] -= h;
    const Eigen::Vector2d numeric = (projectPoint(plus, p) - projectPoint(minus, p)) / (2 * h);
    EXPECT_NEAR(J(0, k), numeric.x(), 1e-5 * (1 + std::abs(numeric.x()))) << k;
    EXPECT_NEAR(J(1, k), numeric.y(), 1e-5 * (1 + std::abs(numeric.y()))) << k;
  }
  // The numbers back into a model: the same projection.
  const CameraModel back = withIntrinsics(m, intrinsicsOf(m));
  EXPECT_NEAR((projectPoint(back, p) - projectPoint(m, p)).norm(), 0.0, 1e-12);
}

TEST(Projection, CornerShiftsAreWhereTheOtherModelPutsTheImageCorners) {
  CameraModel given;
  given.width = 640;
  given.height = 480;
  given.K << 800, 0, 320, 0, 800, 240, 0, 0, 1;
  given.D = {-0.1, 0.05, 0.0, 0.0, 0.0};
  for (double d : cornerShifts(given, given)) EXPECT_NEAR(d, 0.0, 1e-6);
  // A pixel's ray back through the model, exactly.
  const std::optional<Eigen::Vector2d> ray = unprojectPixel(given, Eigen::Vector2d(5.0, 470.0));
  ASSERT_TRUE(ray.has_value());
  EXPECT_NEAR((projectPoint(given, Eigen::Vector3d(ray->x(), ray->y(), 1.0)) - Eigen::Vector2d(5.0, 470.0)).norm(), 0.0,
              1e-6);
  // Without distortion, a focal length 3 % longer moves each corner by 3 % of its distance from the principal point.
  CameraModel plain = given, longer = given;
  plain.D.clear();
  longer.D.clear();
  longer.K(0, 0) *= 1.03;
  longer.K(1, 1) *= 1.03;
  const std::array<double, 4> s = cornerShifts(plain, longer);
  EXPECT_NEAR(s[0], 0.03 * Eigen::Vector2d(320, 240).norm(), 1e-6);
  EXPECT_NEAR(s[2], 0.03 * Eigen::Vector2d(319, 239).norm(), 1e-6);
  // An unknown image size: twice the principal point.
  plain.width = plain.height = 0;
  EXPECT_NEAR(cornerShifts(plain, longer)[2], 0.03 * Eigen::Vector2d(320, 240).norm(), 1e-6);
}
