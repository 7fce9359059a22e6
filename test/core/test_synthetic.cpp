#include <gtest/gtest.h>

#include "handeye_ata/core/synthetic.h"
#include "test_util.h"

using namespace handeye_ata;

TEST(Synthetic, SameSeedSameData) {
  SyntheticOptions o;
  o.robot_noise_rotation_deg = 0.5;
  o.camera_noise_translation_m = 0.001;
  o.seed = 42;
  const SyntheticData a = generateSynthetic(o), b = generateSynthetic(o);
  ASSERT_EQ(a.samples.samples.size(), b.samples.samples.size());
  for (size_t i = 0; i < a.samples.samples.size(); ++i) {
    EXPECT_EQ(a.samples.samples[i].base_T_effector.matrix(), b.samples.samples[i].base_T_effector.matrix());
    EXPECT_EQ(a.samples.samples[i].camera_T_target.matrix(), b.samples.samples[i].camera_T_target.matrix());
  }
  o.seed = 43;
  const SyntheticData c = generateSynthetic(o);
  EXPECT_NE(a.samples.samples[0].base_T_effector.matrix(), c.samples.samples[0].base_T_effector.matrix());
}

TEST(Synthetic, NoiseFreeSamplesFollowEq25) {
  for (handeye_ata::Setup setup : {handeye_ata::Setup::EyeInHand, handeye_ata::Setup::EyeOnBase}) {
    SyntheticOptions o;
    o.setup = setup;
    o.stereo = true;
    const SyntheticData d = generateSynthetic(o);
    for (const auto& s : d.samples.samples) {
      const Eigen::Isometry3d predicted =
          anchorTParent(setup, s.base_T_effector) * d.parent_T_camera * s.camera_T_target;
      EXPECT_POSE_NEAR(predicted, d.anchor_T_target, 1e-12, 1e-12);
      ASSERT_TRUE(s.camera_right_T_target.has_value());
      EXPECT_POSE_NEAR(d.left_T_right * *s.camera_right_T_target, s.camera_T_target, 1e-12, 1e-12);
    }
  }
}

TEST(Synthetic, NoiseHasTheRequestedSpread) {
  // Eq. 26 right-multiplies N(0, sigma) noise: each component of T_true^-1 T_noisy has std sigma.
  SyntheticOptions o;
  o.num_poses = 4000;
  o.robot_noise_rotation_deg = 0.5;
  o.robot_noise_translation_m = 0.002;
  o.camera_noise_rotation_deg = 0.1;
  o.camera_noise_translation_m = 0.0005;
  const SyntheticData d = generateSynthetic(o);
  double rr = 0, rt = 0, cr = 0, ct = 0;
  for (size_t i = 0; i < d.truth.size(); ++i) {
    const Eigen::Isometry3d nr = d.truth[i].base_T_effector.inverse() * d.samples.samples[i].base_T_effector;
    const Eigen::Isometry3d nc = d.truth[i].camera_T_target.inverse() * d.samples.samples[i].camera_T_target;
    rr += logSO3(nr.linear()).squaredNorm();
    rt += nr.translation().squaredNorm();
    cr += logSO3(nc.linear()).squaredNorm();
    ct += nc.translation().squaredNorm();
  }
  const double n = 3.0 * d.truth.size();
  EXPECT_NEAR(std::sqrt(rr / n), 0.5 * M_PI / 180.0, 0.05 * 0.5 * M_PI / 180.0);
  EXPECT_NEAR(std::sqrt(rt / n), 0.002, 0.05 * 0.002);
  EXPECT_NEAR(std::sqrt(cr / n), 0.1 * M_PI / 180.0, 0.05 * 0.1 * M_PI / 180.0);
  EXPECT_NEAR(std::sqrt(ct / n), 0.0005, 0.05 * 0.0005);
}

TEST(Synthetic, MotionRangeControlsThePoseSpread) {
  SyntheticOptions o;
  o.num_poses = 2000;
  o.motion_rotation_deg = 3.0;
  const SyntheticData d = generateSynthetic(o);
  std::vector<Eigen::Isometry3d> poses;
  for (const auto& s : d.truth) poses.push_back(s.base_T_effector);
  const Eigen::Isometry3d centre = meanPose(poses);
  double sum = 0.0;
  for (const auto& p : poses) sum += logSO3((centre.inverse() * p).linear()).squaredNorm();
  const double per_axis = std::sqrt(sum / (3.0 * poses.size())) * 180.0 / M_PI;
  EXPECT_NEAR(per_axis, 3.0, 0.2);
}

TEST(Synthetic, PnpCameraNoiseHasItsSpreadOnTheCameraAndTargetAxes) {
  // Translation noise on the camera's axes, 4 times along the optical axis; rotation noise about the target's
  // axes, a third about its normal.
  SyntheticOptions o;
  o.num_poses = 4000;
  o.camera_noise_rotation_deg = 0.3;
  o.camera_noise_normal_deg = 0.1;
  o.camera_noise_translation_m = 0.0002;
  o.camera_noise_axial_m = 0.0008;
  const SyntheticData d = generateSynthetic(o);
  Eigen::Vector3d w2 = Eigen::Vector3d::Zero(), t2 = Eigen::Vector3d::Zero();
  for (size_t i = 0; i < d.truth.size(); ++i) {
    const Eigen::Isometry3d& truth = d.truth[i].camera_T_target;
    const Eigen::Isometry3d& noisy = d.samples.samples[i].camera_T_target;
    w2 += logSO3(truth.linear().transpose() * noisy.linear()).cwiseAbs2();
    t2 += (noisy.translation() - truth.translation()).cwiseAbs2();
  }
  const double n = static_cast<double>(d.truth.size());
  const Eigen::Vector3d w = (w2 / n).cwiseSqrt() / kDegToRad, t = (t2 / n).cwiseSqrt();
  for (int k = 0; k < 2; ++k) {
    EXPECT_NEAR(w(k), 0.3, 0.05 * 0.3);
    EXPECT_NEAR(t(k), 0.0002, 0.05 * 0.0002);
  }
  EXPECT_NEAR(w(2), 0.1, 0.05 * 0.1);
  EXPECT_NEAR(t(2), 0.0008, 0.05 * 0.0008);
}

TEST(Synthetic, RemoteCentrePosesPivotAboutOnePoint) {
  // Every shaft (the effector's z axis through its origin) passes through the remote centre, insertion behind
  // the effector; a wrong sample's robot pose is another draw of the same motions.
  SyntheticOptions o;
  o.num_poses = 20;
  o.remote_centre = true;
  o.rcm_insertion_m = 0.12;
  o.motion_rotation_deg = 15.0;
  o.motion_translation_m = 0.02;
  o.corrupted = 3;
  const SyntheticData d = generateSynthetic(o);
  // The centre from the first two shafts: the point of the first at the distance where they meet.
  std::vector<Eigen::Isometry3d> poses;
  for (const auto& s : d.truth) poses.push_back(s.base_T_effector);
  for (int i : d.corrupted) poses.push_back(d.samples.samples[static_cast<size_t>(i)].base_T_effector);
  const auto axis = [](const Eigen::Isometry3d& T) { return Eigen::Vector3d(T.linear().col(2)); };
  const Eigen::Vector3d p0 = poses[0].translation(), p1 = poses[1].translation(), u = axis(poses[0]),
                        v = axis(poses[1]);
  // Closest points of the two lines p0 + a u and p1 + b v.
  const Eigen::Vector3d w0 = p0 - p1;
  const double b = u.dot(v), den = 1.0 - b * b;
  const double a = (b * v.dot(w0) - u.dot(w0)) / den;
  const Eigen::Vector3d centre = p0 + a * u;
  double spread = 0.0, insertion = 0.0;
  for (const auto& T : poses) {
    const Eigen::Vector3d to_centre = centre - T.translation();
    spread = std::max(spread, (to_centre - to_centre.dot(axis(T)) * axis(T)).norm());
    insertion += -to_centre.dot(axis(T)) / poses.size();
  }
  EXPECT_LT(spread, 1e-9);
  EXPECT_NEAR(insertion, 0.12, 3.0 * 0.02 / std::sqrt(static_cast<double>(poses.size())));
}
