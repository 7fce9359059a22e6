// Eq. 30 cross-validation (src/core/validation.cpp) and the pixel projection it uses.
#include <gtest/gtest.h>

#include "handeye_ata/core/error.h"
#include "handeye_ata/core/projection.h"
#include "handeye_ata/pipeline/calibration.h"
#include "handeye_ata/pipeline/validation.h"
#include "test_util.h"

using namespace handeye_ata;

namespace {

CalibrationOptions exact() {
  CalibrationOptions o;
  o.solver.ata_tolerance = 1e-10;
  // The pose refinement also where the samples carry corners: the synthetic protocol does not keep the target
  // in view, so its corners are for the pixel errors only.
  o.refine = Refinement::Pose;
  o.outliers.reject = false;
  return o;
}

}  // namespace

TEST(Validation, Eq30WithAnyReferenceSampleIsTheAveragedPrediction) {
  const SyntheticData d = test::noiseFree(handeye_ata::Setup::EyeInHand, test::farFromIdentity(), 6);
  const TrainedModel model{d.parent_T_camera, d.anchor_T_target, std::nullopt};
  const Eigen::Isometry3d X = d.parent_T_camera.inverse();
  const auto& s = d.samples.samples;
  for (size_t j = 0; j < s.size(); ++j) {
    const Eigen::Isometry3d predicted = predictCameraTTarget(d.samples.setup, s[j].base_T_effector, model);
    for (size_t i = 0; i < s.size(); ++i) {
      const Eigen::Isometry3d B = s[j].base_T_effector.inverse() * s[i].base_T_effector;        // Eq. 4
      EXPECT_POSE_NEAR((X * B * X.inverse()) * s[i].camera_T_target, predicted, 1e-12, 1e-12);  // Eq. 30
    }
  }
}

TEST(Validation, NoiseFreeDataIsPredictedExactly) {
  for (auto setup : {handeye_ata::Setup::EyeInHand, handeye_ata::Setup::EyeOnBase}) {
    const SyntheticData d = test::noiseFree(setup, test::farFromIdentity(), 8);
    const CalibrationResult r = calibrate(d.samples, exact());
    ASSERT_TRUE(r.validation.has_value());
    EXPECT_EQ(r.validation->scheme, "leave-one-out");
    EXPECT_EQ(r.validation->folds, 8);
    EXPECT_EQ(r.validation->predictions.size(), 8u);
    EXPECT_LT(r.validation->max_translation_mm, 1e-6);
    EXPECT_LT(r.validation->max_rotation_deg, 1e-6);
    EXPECT_FALSE(r.validation->median_pixels.has_value());
  }
}

TEST(Validation, AHeldOutSampleShowsExactlyItsOwnError) {
  // Sample 4's camera pose is off by 0.5 deg and 2 mm; the fold without it calibrates exactly, so its
  // prediction error is that offset.
  SyntheticData d = test::noiseFree(handeye_ata::Setup::EyeInHand, test::farFromIdentity(), 8);
  const Eigen::Isometry3d offset = makePose(Eigen::Vector3d(0.5 * M_PI / 180.0, 0, 0), Eigen::Vector3d(0, 0.002, 0));
  d.samples.samples[4].camera_T_target = d.samples.samples[4].camera_T_target * offset;
  const CalibrationResult r = calibrate(d.samples, exact());
  ASSERT_TRUE(r.validation.has_value());
  const SamplePrediction& p = r.validation->predictions[4];
  EXPECT_EQ(p.index, 4);
  EXPECT_NEAR(p.rotation_deg, 0.5, 1e-6);
  EXPECT_NEAR(p.translation_mm, 2.0, 1e-5);
  EXPECT_NEAR(r.validation->max_translation_mm, 2.0, 1e-5);
  for (const auto& q : r.validation->predictions) {
    if (q.index != 4) {
      EXPECT_LT(q.translation_mm, 2.0);
    }
  }
}

TEST(Validation, LargeSetsUseKFold) {
  SyntheticOptions o;
  o.num_poses = 30;
  o.robot_noise_rotation_deg = o.camera_noise_rotation_deg = 0.1;
  o.robot_noise_translation_m = o.camera_noise_translation_m = 0.0002;
  const SyntheticData d = generateSynthetic(o);
  CalibrationOptions c;
  c.refine = Refinement::None;
  const CalibrationResult r = calibrate(d.samples, c);
  ASSERT_TRUE(r.validation.has_value());
  EXPECT_EQ(r.validation->scheme, "10-fold");
  EXPECT_EQ(r.validation->folds, 10);
  EXPECT_EQ(r.validation->predictions.size(), 30u);
  EXPECT_GT(r.validation->median_translation_mm, 0.0);
  EXPECT_LE(r.validation->median_translation_mm, r.validation->max_translation_mm);
  c.validation.enabled = false;
  EXPECT_FALSE(calibrate(d.samples, c).validation.has_value());
}

TEST(Validation, PixelErrorsFromTheCameraModel) {
  SyntheticOptions o;
  o.num_poses = 8;
  o.motion_rotation_deg = 20.0;
  o.motion_translation_m = 0.03;
  o.pixels = true;
  o.seed = 4;
  SyntheticData d = generateSynthetic(o);
  ASSERT_TRUE(d.samples.camera_info.has_value());
  ASSERT_EQ(d.samples.target_points.size(), 48u);
  CalibrationResult r = calibrate(d.samples, exact());
  ASSERT_TRUE(r.validation->median_pixels.has_value());
  EXPECT_LT(*r.validation->max_pixels, 0.01);  // the folds stop ATA within its tolerance

  // Sample 2's detected corners are shifted by (3, -4) px: its held-out error is 5 px.
  for (auto& c : d.samples.samples[2].corners) c += Eigen::Vector2d(3.0, -4.0);
  r = calibrate(d.samples, exact());
  EXPECT_NEAR(*r.validation->predictions[2].pixels, 5.0, 0.01);
  EXPECT_NEAR(*r.validation->max_pixels, 5.0, 0.01);

  // A partial view: only the corners it lists by index are compared (the two shifted ones, 5 px; the rest of the
  // target unseen).
  Sample& partial = d.samples.samples[3];
  partial.corners = {partial.corners[7] + Eigen::Vector2d(3.0, -4.0), partial.corners[30] + Eigen::Vector2d(-3.0, 4.0)};
  partial.corner_ids = {7, 30};
  r = calibrate(d.samples, exact());
  EXPECT_NEAR(*r.validation->predictions[3].pixels, 5.0, 0.01);

  // Without corners the reference is the projection by the measured pose.
  for (auto& s : d.samples.samples) {
    s.corners.clear();
    s.corner_ids.clear();
  }
  const Eigen::Isometry3d offset = makePose(Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(0.001, 0, 0));
  d.samples.samples[5].camera_T_target = d.samples.samples[5].camera_T_target * offset;
  r = calibrate(d.samples, exact());
  const SamplePrediction& p = r.validation->predictions[5];
  ASSERT_TRUE(p.pixels.has_value());
  const auto a = projectTarget(*d.samples.camera_info, d.truth[5].camera_T_target, d.samples.target_points);
  const auto b = projectTarget(*d.samples.camera_info, d.samples.samples[5].camera_T_target, d.samples.target_points);
  double sum = 0;
  for (size_t k = 0; k < a.size(); ++k) sum += (a[k] - b[k]).squaredNorm();
  EXPECT_NEAR(*p.pixels, std::sqrt(sum / a.size()), 0.01);
  EXPECT_GT(*p.pixels, 1.0);  // 1 mm at 0.2 m with an 800 px focal length: about 4 px
}

TEST(Validation, FoldsThatCannotCalibrateAreCounted) {
  // Three samples: every leave-one-out fold has 2 samples left, too few to calibrate.
  const SyntheticData d = test::noiseFree(handeye_ata::Setup::EyeInHand, test::farFromIdentity(), 3);
  const CalibrationResult r = calibrate(d.samples, exact());
  ASSERT_TRUE(r.validation.has_value());
  EXPECT_EQ(r.validation->folds, 0);
  EXPECT_EQ(r.validation->failed_folds, 3);
  EXPECT_TRUE(r.validation->predictions.empty());
}

TEST(Projection, PinholeWithoutDistortion) {
  CameraModel m;
  m.K << 500, 0, 320, 0, 400, 240, 0, 0, 1;
  m.D = {};
  const Eigen::Vector2d p = projectPoint(m, Eigen::Vector3d(0.1, -0.2, 2.0));
  EXPECT_NEAR(p.x(), 320 + 500 * 0.05, 1e-12);
  EXPECT_NEAR(p.y(), 240 - 400 * 0.1, 1e-12);
  EXPECT_TRUE(std::isnan(projectPoint(m, Eigen::Vector3d(0, 0, -1)).x()));
  m.D = {0.1, 0.2, 0.3};
  EXPECT_THROW(checkCameraModel(m, "camera_info"), HandEyeError);
  m.D = {};
  m.distortion_model = "equidistant";
  EXPECT_THROW(checkCameraModel(m, "camera_info"), HandEyeError);
}
