// Helpers shared by the core tests: random poses and noise-free data with a known answer.
#pragma once

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <random>
#include <vector>

#include "handeye_ata/core/motions.h"
#include "handeye_ata/core/se3.h"
#include "handeye_ata/core/synthetic.h"

namespace handeye_ata {
namespace test {

inline Eigen::Isometry3d randomPose(std::mt19937_64& rng, double max_angle = M_PI, double translation_sigma = 0.3) {
  std::normal_distribution<double> n(0.0, 1.0);
  std::uniform_real_distribution<double> u(0.0, max_angle);
  Eigen::Vector3d axis(n(rng), n(rng), n(rng));
  axis.normalize();
  return makePose(Eigen::Vector3d(axis * u(rng)),
                  Eigen::Vector3d(translation_sigma * Eigen::Vector3d(n(rng), n(rng), n(rng))));
}

inline double rotationDistance(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b) {
  return poseError(a, b).rotation_rad;
}
inline double translationDistance(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b) {
  return poseError(a, b).translation;
}

inline ::testing::AssertionResult posesNear(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b, double rot_tol,
                                            double trans_tol) {
  const double r = rotationDistance(a, b), t = translationDistance(a, b);
  if (r < rot_tol && t < trans_tol) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure() << "poses differ by " << r << " rad (tolerance " << rot_tol << ") and " << t
                                       << " (tolerance " << trans_tol << ")";
}

/// EXPECT that two poses agree within a rotation (rad) and a translation tolerance; accepts << messages.
#define EXPECT_POSE_NEAR(a, b, rot_tol, trans_tol) \
  EXPECT_TRUE(::handeye_ata::test::posesNear((a), (b), (rot_tol), (trans_tol)))

/// Options of noise-free synthetic data with a wide motion range (30 deg, 0.2 m per axis).
inline SyntheticOptions noiseFreeOptions(Setup setup, const Eigen::Isometry3d& parent_T_camera, int poses = 8,
                                         uint64_t seed = 3) {
  SyntheticOptions o;
  o.setup = setup;
  o.num_poses = poses;
  o.motion_rotation_deg = 30.0;
  o.motion_translation_m = 0.2;
  o.parent_T_camera = parent_T_camera;
  o.seed = seed;
  return o;
}

inline SyntheticData noiseFree(Setup setup, const Eigen::Isometry3d& parent_T_camera, int poses = 8,
                               uint64_t seed = 3) {
  return generateSynthetic(noiseFreeOptions(setup, parent_T_camera, poses, seed));
}

/// The noisy set several tests share: 10 poses, the default motion range, 0.2 deg / 0.4 mm on the robot
/// and on the camera (the paper's Fig. 6 noise level).
inline SyntheticData noisy(Setup setup, const Eigen::Isometry3d& parent_T_camera, uint64_t seed) {
  SyntheticOptions o;
  o.setup = setup;
  o.num_poses = 10;
  o.parent_T_camera = parent_T_camera;
  o.robot_noise_rotation_deg = o.camera_noise_rotation_deg = 0.2;
  o.robot_noise_translation_m = o.camera_noise_translation_m = 0.0004;
  o.seed = seed;
  return generateSynthetic(o);
}

/// Left motions of a synthetic data set (all pairs, default filters).
inline std::vector<Motion> motionsOf(const SampleSet& set, Pairing pairing = Pairing::All) {
  std::vector<Eigen::Isometry3d> P, C;
  for (const auto& s : set.samples) {
    P.push_back(anchorTParent(set.setup, s.base_T_effector));
    C.push_back(s.camera_T_target);
  }
  MotionOptions mo;
  mo.pairing = pairing;
  return buildMotions(P, C, mo).motions;
}

/// A hand-eye transform close to the identity and one far from it.
inline Eigen::Isometry3d nearIdentity() {
  return makePose(Eigen::Vector3d(0.01, -0.02, 0.015), Eigen::Vector3d(0.002, -0.001, 0.003));
}
inline Eigen::Isometry3d farFromIdentity() {
  return makePose(Eigen::Vector3d(2.0, -1.2, 0.7), Eigen::Vector3d(0.12, -0.35, 0.48));
}

}  // namespace test
}  // namespace handeye_ata
