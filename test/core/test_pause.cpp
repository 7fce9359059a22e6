// The robust average of a pause's observations (src/core/pause.cpp): the mean and scatter of agreeing ones, a
// glitch left out wherever it comes in the pause, no sample without a majority, stereo, corners by target point.
#include <gtest/gtest.h>

#include <random>

#include "handeye_ata/core/pause.h"
#include "handeye_ata/core/se3.h"

using namespace handeye_ata;

namespace {

const Eigen::Isometry3d kRobot = makePose(Eigen::Vector3d(0.1, -0.2, 0.3), Eigen::Vector3d(0.4, 0.1, 0.5));
const Eigen::Isometry3d kCamera = makePose(Eigen::Vector3d(0.3, 0.2, -0.1), Eigen::Vector3d(0.01, -0.02, 0.2));
const Eigen::Isometry3d kLeftTRight = makePose(Eigen::Vector3d(0, 0.01, 0), Eigen::Vector3d(0.005, 0, 0));

// Observations of one pose with the camera's jitter: rotation sigma 0.01 rad... per axis of the target frame.
std::vector<Sample> pause(int n, const Vector6d& jitter_sigma, bool stereo, unsigned seed = 3) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> g(0.0, 1.0);
  std::vector<Sample> out;
  for (int i = 0; i < n; ++i) {
    Sample s;
    s.stamp = 10.0 + 0.05 * i;
    s.base_T_effector = kRobot;
    Vector6d e;
    for (int k = 0; k < 6; ++k) e(k) = jitter_sigma(k) * g(rng);
    s.camera_T_target = kCamera * makePose(Eigen::Vector3d(e.head<3>()), Eigen::Vector3d(e.tail<3>()));
    if (stereo) s.camera_right_T_target = kLeftTRight.inverse() * s.camera_T_target;
    out.push_back(s);
  }
  return out;
}

Vector6d jitter(double rotation_rad, double translation_m) {
  Vector6d v;
  v << rotation_rad, rotation_rad, 0.5 * rotation_rad, translation_m, 2 * translation_m, 4 * translation_m;
  return v;
}

}  // namespace

TEST(Pause, SampleIsTheMeanAndItsScatterTheJitter) {
  const Vector6d sigma = jitter(2e-4, 2e-5);
  const std::vector<Sample> obs = pause(400, sigma, false);
  const PauseAverage a = averagePause(obs);
  ASSERT_TRUE(a.ok) << a.reason;
  EXPECT_TRUE(a.disagreeing.empty());
  EXPECT_EQ(a.agreeing, 400);
  EXPECT_EQ(a.sample.observations, 400);
  EXPECT_NEAR(a.sample.stamp, 10.0 + 0.05 * 399 / 2, 1e-9);
  EXPECT_TRUE(a.sample.base_T_effector.isApprox(kRobot, 1e-12));
  // The mean is within a few standard errors of the truth; the scatter is the jitter's covariance.
  const Vector6d e = rightError(kCamera, a.sample.camera_T_target);
  for (int k = 0; k < 6; ++k) EXPECT_LT(std::abs(e(k)), 4.0 * sigma(k) / std::sqrt(400.0)) << k;
  ASSERT_TRUE(a.sample.camera_scatter.has_value());
  for (int k = 0; k < 6; ++k) {
    EXPECT_NEAR(std::sqrt((*a.sample.camera_scatter)(k, k)) / sigma(k), 1.0, 0.12) << k;
  }
  EXPECT_FALSE(a.sample.camera_covariance.has_value());  // the observations had none
  EXPECT_FALSE(a.sample.camera_right_T_target.has_value());
}

TEST(Pause, AGlitchIsLeftOutWhereverItComes) {
  const std::vector<Sample> good = pause(5, jitter(1e-4, 2e-5), false);
  const PauseAverage reference = averagePause(good);
  ASSERT_TRUE(reference.ok);
  for (int where = 0; where <= 5; ++where) {
    std::vector<Sample> obs = good;
    Sample glitch = good[0];
    glitch.camera_T_target = glitch.camera_T_target * makePose(Eigen::Vector3d::Zero(), Eigen::Vector3d(0, 0, 0.01));
    obs.insert(obs.begin() + where, glitch);
    const PauseAverage a = averagePause(obs);
    ASSERT_TRUE(a.ok) << a.reason;
    EXPECT_EQ(a.disagreeing, std::vector<int>{where});
    EXPECT_EQ(a.agreeing, 5);
    // Exactly the average of the good ones.
    EXPECT_TRUE(a.sample.camera_T_target.isApprox(reference.sample.camera_T_target, 1e-12)) << where;
  }
  // A turned detection (the board's pose flipped) is a glitch too.
  std::vector<Sample> obs = good;
  obs[2].camera_T_target = obs[2].camera_T_target * makePose(Eigen::Vector3d(0, 0, M_PI), Eigen::Vector3d::Zero());
  const PauseAverage a = averagePause(obs);
  ASSERT_TRUE(a.ok);
  EXPECT_EQ(a.disagreeing, std::vector<int>{2});
}

TEST(Pause, NoMajorityNoSample) {
  std::vector<Sample> obs = pause(2, jitter(1e-5, 1e-6), false);
  obs[1].camera_T_target.translation().x() += 0.005;
  const PauseAverage a = averagePause(obs);
  EXPECT_FALSE(a.ok);
  EXPECT_EQ(a.disagreeing, (std::vector<int>{0, 1}));
  EXPECT_NE(a.reason.find("largest agreeing group 1 of 2"), std::string::npos) << a.reason;
  // Two that agree are a sample; a single observation is one only when asked for (min_observations 1).
  EXPECT_TRUE(averagePause(pause(2, jitter(1e-5, 1e-6), false)).ok);
  const PauseAverage single = averagePause(pause(1, jitter(1e-5, 1e-6), false));
  EXPECT_FALSE(single.ok);
  EXPECT_NE(single.reason.find("1 agreeing observations in the pause, min_observations is 2"), std::string::npos)
      << single.reason;
  PauseOptions one;
  one.min_observations = 1;
  EXPECT_TRUE(averagePause(pause(1, jitter(1e-5, 1e-6), false), one).ok);
  EXPECT_FALSE(averagePause(pause(1, jitter(1e-5, 1e-6), false), one).sample.camera_scatter.has_value());
  PauseOptions three;
  three.min_observations = 3;
  const PauseAverage short_pause = averagePause(pause(2, jitter(1e-5, 1e-6), false), three);
  EXPECT_FALSE(short_pause.ok);
  EXPECT_TRUE(short_pause.disagreeing.empty());
  EXPECT_NE(short_pause.reason.find("2 agreeing observations in the pause, min_observations is 3"), std::string::npos);
  EXPECT_FALSE(averagePause({}).ok);
}

// What a detector gives when the board comes to rest half-seen: the first still observation of a pause wild in the
// left camera (0.5 m along its z), the right one fine. It is never the sample, and never part of it.
TEST(Pause, AWildFirstObservationIsNeverTheSample) {
  const std::vector<Sample> good = pause(4, jitter(1e-4, 2e-5), true);
  Sample wild = good[0];
  wild.stamp = good[0].stamp - 0.05;
  wild.camera_T_target.translation().z() += 0.5;
  for (int n = 1; n <= 4; ++n) {
    std::vector<Sample> obs = {wild};
    obs.insert(obs.end(), good.begin(), good.begin() + n);
    const PauseAverage a = averagePause(obs);
    if (n == 1) {
      // Two that disagree: no majority, no sample.
      EXPECT_FALSE(a.ok);
      EXPECT_EQ(a.disagreeing, (std::vector<int>{0, 1}));
      continue;
    }
    ASSERT_TRUE(a.ok) << n << ": " << a.reason;
    EXPECT_EQ(a.disagreeing, std::vector<int>{0}) << n;
    EXPECT_EQ(a.sample.observations, n);
    EXPECT_LT(poseError(a.sample.camera_T_target, kCamera).translation, 1e-3) << n;
  }
  // With more agreeing observations asked for than the good ones give, the pause gives nothing.
  PauseOptions three;
  three.min_observations = 3;
  const PauseAverage a = averagePause({wild, good[0], good[1]}, three);
  EXPECT_FALSE(a.ok);
  EXPECT_EQ(a.agreeing, 2);
}

TEST(Pause, StereoObservationsAgreeInBothCameras) {
  std::vector<Sample> obs = pause(6, jitter(1e-4, 2e-5), true);
  // Only the right camera's pose of observation 4 is off.
  *obs[4].camera_right_T_target = *obs[4].camera_right_T_target * makePose(Eigen::Vector3d(0.02, 0, 0), {0, 0, 0});
  const PauseAverage a = averagePause(obs);
  ASSERT_TRUE(a.ok);
  EXPECT_EQ(a.disagreeing, std::vector<int>{4});
  ASSERT_TRUE(a.sample.camera_right_T_target && a.sample.camera_right_scatter);
  EXPECT_LT(poseError(kLeftTRight * *a.sample.camera_right_T_target, a.sample.camera_T_target).translation, 1e-9);
}

TEST(Pause, ACameraNoisierThanTheLimitsKeepsItsObservations) {
  // 0.15 mm jitter along the viewing ray against a 0.5 mm limit (3.3 sigma): the spread widens the final check, so
  // the tails of the jitter are not lost.
  Vector6d sigma;
  sigma << 1e-4, 1e-4, 1e-4, 1e-4, 1e-4, 1.5e-4;
  PauseOptions o;
  o.max_translation_mm = 0.5;
  const PauseAverage a = averagePause(pause(41, sigma, false, 9), o);
  ASSERT_TRUE(a.ok) << a.reason;
  EXPECT_TRUE(a.disagreeing.empty()) << a.disagreeing.size();
}

TEST(Pause, DetectorCovariancesAndCornersAreAveraged) {
  std::vector<Sample> obs = pause(4, jitter(1e-5, 1e-6), true);
  for (size_t i = 0; i < obs.size(); ++i) {
    obs[i].camera_covariance = (1.0 + i) * 1e-8 * Matrix6d::Identity();
    obs[i].camera_right_covariance = 2e-8 * Matrix6d::Identity();
    obs[i].corners = {Eigen::Vector2d(100.0 + i, 200.0), Eigen::Vector2d(300.0, 400.0 - i)};
  }
  // The right camera sees points 3 and 5 in every observation, point 7 in one only.
  for (auto& s : obs) {
    s.corners_right = {Eigen::Vector2d(10, 20), Eigen::Vector2d(30, 40)};
    s.corner_ids_right = {5, 3};
  }
  obs[0].corners_right.push_back(Eigen::Vector2d(50, 60));
  obs[0].corner_ids_right.push_back(7);
  const PauseAverage a = averagePause(obs);
  ASSERT_TRUE(a.ok);
  EXPECT_TRUE(a.sample.camera_covariance->isApprox(2.5e-8 * Matrix6d::Identity()));
  EXPECT_TRUE(a.sample.camera_right_covariance->isApprox(2e-8 * Matrix6d::Identity()));
  ASSERT_EQ(a.sample.corners.size(), 2u);
  EXPECT_TRUE(a.sample.corner_ids.empty());  // whole views stay whole
  EXPECT_TRUE(a.sample.corners[0].isApprox(Eigen::Vector2d(101.5, 200.0)));
  EXPECT_TRUE(a.sample.corners[1].isApprox(Eigen::Vector2d(300.0, 398.5)));
  EXPECT_EQ(a.sample.corner_ids_right, (std::vector<int>{3, 5}));
  EXPECT_TRUE(a.sample.corners_right[0].isApprox(Eigen::Vector2d(30, 40)));
  // One observation without a detector covariance: the sample claims none.
  obs[2].camera_covariance.reset();
  EXPECT_FALSE(averagePause(obs).sample.camera_covariance.has_value());
}
