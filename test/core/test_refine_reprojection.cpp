// The image-level refinement (src/solvers/refine_reprojection.cpp): exact on exact corners from a perturbed
// start (mono and stereo), and its pixel noise estimate is the noise the corners were drawn with.
#include <gtest/gtest.h>

#include "handeye_ata/core/error.h"
#include "handeye_ata/core/projection.h"
#include "handeye_ata/core/synthetic.h"
#include "handeye_ata/solvers/refine.h"
#include "test_util.h"

using namespace handeye_ata;

namespace {

SyntheticOptions pixelOptions(Setup setup, bool stereo, uint64_t seed) {
  // A camera a few centimetres from the flange, so that 10 deg robot motions keep the target in view.
  SyntheticOptions o = test::noiseFreeOptions(
      setup, makePose(Eigen::Vector3d(2.0, -1.2, 0.7), Eigen::Vector3d(0.03, -0.02, 0.05)), 12, seed);
  // The target stays in view (eye-on-base: it rides on the effector about half a metre from the flange).
  o.motion_rotation_deg = setup == handeye_ata::Setup::EyeInHand ? 10.0 : 3.0;
  o.motion_translation_m = 0.01;
  o.stereo = stereo;
  o.pixels = true;
  return o;
}

ReprojectionData reprojectionData(const SyntheticData& d) {
  ReprojectionData r;
  r.setup = d.samples.setup;
  r.camera = *d.samples.camera_info;
  for (const auto& s : d.samples.samples) {
    r.base_T_effector.push_back(s.base_T_effector);
    r.corners.push_back(s.corners);
    r.points.push_back(d.samples.target_points);
  }
  if (d.samples.left_T_right) {
    r.left_T_right = d.samples.left_T_right;
    r.camera_right = d.samples.camera_info_right;
    for (const auto& s : d.samples.samples) {
      r.corners_right.push_back(s.corners_right);
      r.points_right.push_back(d.samples.target_points);
      r.camera_right_T_target.push_back(*s.camera_right_T_target);
    }
  }
  return r;
}

}  // namespace

TEST(RefineReprojection, ExactCornersAreRecoveredFromAPerturbedStart) {
  for (handeye_ata::Setup setup : {handeye_ata::Setup::EyeInHand, handeye_ata::Setup::EyeOnBase}) {
    for (bool stereo : {false, true}) {
      const SyntheticData d = generateSynthetic(pixelOptions(setup, stereo, 3));
      ReprojectionData data = reprojectionData(d);
      if (stereo)
        data.start_left_T_right =
            *d.samples.left_T_right * makePose(Eigen::Vector3d(0.002, 0, -0.001), Eigen::Vector3d(0.0003, 0, 0));
      const Eigen::Isometry3d start =
          d.parent_T_camera * makePose(Eigen::Vector3d(0.01, -0.01, 0.005), Eigen::Vector3d(0.002, 0.001, -0.002));
      const RefineOutput out = refineReprojection(
          data, start, d.anchor_T_target * makePose(Eigen::Vector3d(0.003, 0, 0), Eigen::Vector3d(0, 0.001, 0)),
          RefineOptions());
      EXPECT_POSE_NEAR(out.parent_T_camera, d.parent_T_camera, 1e-8, 1e-9) << toString(setup) << " stereo " << stereo;
      EXPECT_POSE_NEAR(out.anchor_T_target, d.anchor_T_target, 1e-8, 1e-9);
      if (stereo) {
        ASSERT_TRUE(out.left_T_right.has_value());
        EXPECT_POSE_NEAR(*out.left_T_right, *d.samples.left_T_right, 1e-8, 1e-9);
      }
    }
  }
}

TEST(RefineReprojection, EstimatesThePixelNoiseAndTheRobotNoise) {
  SyntheticOptions o = pixelOptions(handeye_ata::Setup::EyeInHand, false, 4);
  o.num_poses = 40;
  o.robot_noise_rotation_deg = 0.05;
  o.robot_noise_translation_m = 0.0003;
  o.pixel_noise_px = 0.3;
  const SyntheticData d = generateSynthetic(o);
  const ReprojectionData data = reprojectionData(d);
  const RefineOutput out = refineReprojection(data, d.parent_T_camera, d.anchor_T_target, RefineOptions());
  const GroupEstimate& px = out.noise[NoiseGroup::Pixel];
  ASSERT_TRUE(px.present);
  EXPECT_TRUE(px.determined);
  EXPECT_NEAR(px.sigma, 0.3, 0.03);
  const GroupEstimate& rr = out.noise[NoiseGroup::RobotRotation];
  EXPECT_NEAR(rr.sigma / 0.05, 1.0, std::max(0.2, 3.0 * rr.relative_uncertainty));
  ASSERT_TRUE(out.covariance.has_value());
}

TEST(RefineReprojection, RejectsCornerListsThatDoNotMatchTheTarget) {
  const SyntheticData d = generateSynthetic(pixelOptions(handeye_ata::Setup::EyeInHand, false, 5));
  ReprojectionData data = reprojectionData(d);
  data.corners[2].pop_back();
  try {
    refineReprojection(data, d.parent_T_camera, d.anchor_T_target, RefineOptions());
    FAIL() << "no error";
  } catch (const HandEyeError& e) {
    EXPECT_NE(std::string(e.what()).find("sample 2"), std::string::npos) << e.what();
  }
}

TEST(RefineReprojection, EstimatesTheCameraModelWithTheHandEyeTransform) {
  // Exact corners of the generator's lens, refined from a camera file with the focal lengths 2 % long, the principal
  // point 6 px off and k1, k2 at 0: the model's blocks find the lens (their priors pull by far less than a pixel's
  // worth here), and the hand-eye transform with them.
  SyntheticOptions o = pixelOptions(handeye_ata::Setup::EyeInHand, false, 6);
  o.num_poses = 20;
  const SyntheticData d = generateSynthetic(o);
  ReprojectionData data = reprojectionData(d);
  const CameraModel lens = data.camera;
  data.camera.K(0, 0) *= 1.02;
  data.camera.K(1, 1) *= 1.02;
  data.camera.K(0, 2) += 6.0;
  data.camera.D[0] = data.camera.D[1] = 0.0;
  RefineOptions options;
  const RefineOutput fixed = refineReprojection(data, d.parent_T_camera, d.anchor_T_target, options);
  EXPECT_FALSE(fixed.camera.has_value());
  options.camera_model.estimate = true;
  const RefineOutput out = refineReprojection(data, d.parent_T_camera, d.anchor_T_target, options);
  ASSERT_TRUE(out.camera.has_value());
  const CameraModel& m = out.camera->model;
  EXPECT_NEAR(m.K(0, 0), lens.K(0, 0), 0.5);
  EXPECT_NEAR(m.K(1, 1), lens.K(1, 1), 0.5);
  EXPECT_NEAR(m.K(0, 2), lens.K(0, 2), 0.5);
  EXPECT_NEAR(m.D[0], lens.D[0], 0.01);
  EXPECT_DOUBLE_EQ(m.D[2], lens.D[2]);  // tangential terms stay as in the file
  EXPECT_LT(test::translationDistance(out.parent_T_camera, d.parent_T_camera),
            0.1 * test::translationDistance(fixed.parent_T_camera, d.parent_T_camera));
  for (const auto& pixel : {Eigen::Vector2d(0, 0), Eigen::Vector2d(639, 479)}) {
    const auto ray = unprojectPixel(lens, pixel);
    ASSERT_TRUE(ray.has_value());
    EXPECT_LT((projectPoint(m, Eigen::Vector3d(ray->x(), ray->y(), 1.0)) - pixel).norm(), 1.0);
  }
  // A prior width that is no number is refused, naming it.
  options.camera_model.radial = -1.0;
  EXPECT_THROW(refineReprojection(data, d.parent_T_camera, d.anchor_T_target, options), HandEyeError);
}

TEST(RefineReprojection, EstimatesBothCameraModelsOfAStereoPair) {
  // Exact corners of both cameras, the files' focal lengths 1 % long (left) and short (right): each camera's blocks
  // find its own lens, with the extrinsic.
  SyntheticOptions o = pixelOptions(handeye_ata::Setup::EyeInHand, true, 7);
  o.num_poses = 20;
  const SyntheticData d = generateSynthetic(o);
  ReprojectionData data = reprojectionData(d);
  const CameraModel lens = data.camera;
  data.camera.K(0, 0) *= 1.01;
  data.camera_right->K(1, 1) *= 0.99;
  RefineOptions options;
  options.camera_model.estimate = true;
  const RefineOutput out = refineReprojection(data, d.parent_T_camera, d.anchor_T_target, options);
  ASSERT_TRUE(out.camera.has_value());
  ASSERT_TRUE(out.camera_right.has_value());
  EXPECT_NEAR(out.camera->model.K(0, 0), lens.K(0, 0), 0.5);
  EXPECT_NEAR(out.camera_right->model.K(1, 1), lens.K(1, 1), 0.5);
  ASSERT_TRUE(out.left_T_right.has_value());
  EXPECT_POSE_NEAR(*out.left_T_right, *d.samples.left_T_right, 1e-3, 1e-4);
}
