// The stereo extrinsic from a pair's rectification (src/core/rectification.cpp) against OpenCV's stereoRectify,
// the computation camera_calibration's cameracalibrator.py runs to write R and P into camera_info (OpenCV is
// linked into this test only).
#include <gtest/gtest.h>

#include <Eigen/Core>
#include <opencv2/calib3d.hpp>
#include <opencv2/core/eigen.hpp>
#include <random>

#include "handeye_ata/core/rectification.h"
#include "handeye_ata/core/se3.h"
#include "test_util.h"

using namespace handeye_ata;

namespace {

constexpr double kDeg = M_PI / 180.0;

struct Pair {
  cv::Matx33d K1, K2;
  std::vector<double> D1, D2;
  cv::Size size;
  Eigen::Isometry3d left_T_right;  // the true extrinsic
};

struct Rectified {
  Eigen::Matrix3d R1, R2;
  Eigen::Matrix<double, 3, 4> P1, P2;
};

// cv::stereoRectify takes the right camera's pose as X_right = R X_left + T (right_T_left).
Rectified rectify(const Pair& pair, int flags, double alpha) {
  const Eigen::Isometry3d right_T_left = pair.left_T_right.inverse();
  cv::Mat R, T;
  cv::eigen2cv(Eigen::Matrix3d(right_T_left.linear()), R);
  cv::eigen2cv(Eigen::Vector3d(right_T_left.translation()), T);
  cv::Mat R1, R2, P1, P2, Q;
  cv::stereoRectify(cv::Mat(pair.K1), pair.D1, cv::Mat(pair.K2), pair.D2, pair.size, R, T, R1, R2, P1, P2, Q, flags,
                    alpha);
  Rectified out;
  cv::cv2eigen(R1, out.R1);
  cv::cv2eigen(R2, out.R2);
  cv::cv2eigen(P1, out.P1);
  cv::cv2eigen(P2, out.P2);
  return out;
}

// The simulator's stereo endoscope (config/simulation/endoscope_*.yaml, camera.left_T_right of ecm.yaml).
Pair endoscope() {
  Pair p;
  p.K1 = cv::Matx33d(521.3, 0, 322.4, 0, 520.6, 241.8, 0, 0, 1);
  p.K2 = cv::Matx33d(519.2, 0, 316.9, 0, 518.9, 238.6, 0, 0, 1);
  p.D1 = {-0.32, 0.14, 0.0006, -0.0004, 0.0};
  p.D2 = {-0.31, 0.13, -0.0005, 0.0003, 0.0};
  p.size = cv::Size(640, 480);
  p.left_T_right = makePose(Eigen::Quaterniond(0.99996, 0.0017, -0.0087, 0.0003).normalized(),
                            Eigen::Vector3d(0.0050, 0.0001, -0.0002));
  return p;
}

::testing::AssertionResult within(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b, double deg, double mm) {
  const PoseError e = poseError(a, b);
  if (e.rotation_rad / kDeg <= deg && e.translation * 1000.0 <= mm) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure() << "off by " << e.rotation_rad / kDeg << " deg, " << e.translation * 1000.0
                                       << " mm (allowed " << deg << " deg, " << mm << " mm)";
}

}  // namespace

TEST(Rectification, EndoscopePairGivesTheTrueExtrinsic) {
  const Pair pair = endoscope();
  for (const double alpha : {-1.0, 0.0, 1.0}) {
    for (const int flags : {static_cast<int>(cv::CALIB_ZERO_DISPARITY), 0}) {
      const Rectified r = rectify(pair, flags, alpha);
      // What a dVRK rig's camera_info holds: the rectification is not the identity.
      EXPECT_GT(rotationAngle(r.R1) / kDeg, 1.0);
      EXPECT_GT(rotationAngle(r.R2) / kDeg, 1.0);
      const auto left_T_right = leftTRightFromRectification(r.R1, r.R2, r.P2);
      ASSERT_TRUE(left_T_right.has_value());
      EXPECT_TRUE(within(*left_T_right, pair.left_T_right, 0.01, 0.01)) << "alpha " << alpha << " flags " << flags;
      // The baseline alone (the pose between the rectified frames) is far off on such a pair.
      Eigen::Isometry3d baseline_only = Eigen::Isometry3d::Identity();
      baseline_only.translation().x() = -r.P2(0, 3) / r.P2(0, 0);
      EXPECT_FALSE(within(baseline_only, pair.left_T_right, 0.5, 1.0));
    }
  }
}

TEST(Rectification, RandomPairsHorizontalAndVertical) {
  std::mt19937_64 rng(11);
  std::normal_distribution<double> n(0.0, 1.0);
  Pair pair = endoscope();
  for (int trial = 0; trial < 40; ++trial) {
    // Baselines of 4-60 mm, mostly along x (horizontal) or along y (vertical), with a few degrees of vergence.
    const bool vertical = trial % 2 == 1;
    const double b = 0.004 + 0.056 * std::abs(n(rng)) / 3.0;
    Eigen::Vector3d t = vertical ? Eigen::Vector3d(0.1 * b * n(rng), b, 0.1 * b * n(rng))
                                 : Eigen::Vector3d(b, 0.1 * b * n(rng), 0.1 * b * n(rng));
    const Eigen::Vector3d w(2.0 * kDeg * n(rng), 2.0 * kDeg * n(rng), 2.0 * kDeg * n(rng));
    pair.left_T_right = makePose(w, t);
    pair.K2 = cv::Matx33d(500 + 40 * n(rng), 0, 320 + 5 * n(rng), 0, 500 + 40 * n(rng), 240 + 5 * n(rng), 0, 0, 1);
    const Rectified r = rectify(pair, trial % 4 < 2 ? cv::CALIB_ZERO_DISPARITY : 0, trial % 3 - 1.0);
    const auto left_T_right = leftTRightFromRectification(r.R1, r.R2, r.P2);
    ASSERT_TRUE(left_T_right.has_value()) << "trial " << trial;
    EXPECT_TRUE(within(*left_T_right, pair.left_T_right, 0.01, 0.01)) << "trial " << trial;
  }
}

TEST(Rectification, UnrectifiedPairIsTheBaseline) {
  Eigen::Matrix<double, 3, 4> P2;
  P2 << 800, 0, 320, -800 * 0.005, 0, 800, 240, 0, 0, 0, 1, 0;
  const auto left_T_right = leftTRightFromRectification(Eigen::Matrix3d::Identity(), Eigen::Matrix3d::Identity(), P2);
  ASSERT_TRUE(left_T_right.has_value());
  EXPECT_POSE_NEAR(*left_T_right, makePose(Eigen::Vector3d::Zero(), Eigen::Vector3d(0.005, 0, 0)), 1e-12, 1e-12);
}

TEST(Rectification, RefusesWhatIsNotACalibratedPair) {
  Eigen::Matrix<double, 3, 4> P2;
  P2 << 800, 0, 320, 0, 0, 800, 240, 0, 0, 0, 1, 0;
  const Eigen::Matrix3d I = Eigen::Matrix3d::Identity();
  std::string why;
  EXPECT_FALSE(leftTRightFromRectification(I, I, P2, &why).has_value());  // a left camera: no baseline
  EXPECT_NE(why.find("no baseline"), std::string::npos) << why;
  P2(0, 3) = -4.0;
  EXPECT_FALSE(leftTRightFromRectification(2.0 * I, I, P2, &why).has_value());
  EXPECT_NE(why.find("left rectification"), std::string::npos) << why;
  EXPECT_FALSE(leftTRightFromRectification(I, -I, P2, &why).has_value());  // a reflection, not a rotation
  EXPECT_NE(why.find("right rectification"), std::string::npos) << why;
  P2(0, 0) = 0.0;  // uncalibrated
  EXPECT_FALSE(leftTRightFromRectification(I, I, P2, &why).has_value());
  EXPECT_NE(why.find("projection matrix"), std::string::npos) << why;
}
