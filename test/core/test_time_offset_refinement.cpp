// The time offset refined with the calibration (src/pipeline/time_offset.cpp): the pose refinement's profile
// over the offset, its uncertainty, its errors, and the target spread it is judged by.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "../common/wobble.h"
#include "handeye_ata/core/error.h"
#include "handeye_ata/core/se3.h"
#include "handeye_ata/pipeline/time_offset.h"
#include "test_util.h"

using namespace handeye_ata;
using handeye_ata::test::record;
using handeye_ata::test::Wobble;

namespace {

CalibrationOptions noisyOptions() {
  CalibrationOptions o;
  o.refinement.sigmas.camera_rotation_deg = 0.1;
  o.refinement.sigmas.camera_translation_m = 0.0003;
  o.refinement.sigmas.isotropicCamera();
  o.refinement.sigmas.robot_rotation_deg = 0.01;
  o.refinement.sigmas.robot_translation_m = 0.00005;
  return o;
}

}  // namespace

TEST(EstimateTimeOffset, RefinesTheCorrelationToWithinItsUncertainty) {
  for (const handeye_ata::Setup setup : {Setup::EyeInHand, Setup::EyeOnBase}) {
    for (const double d : {0.03, 0.1}) {
      const auto r = record(Wobble(), setup, d, 100.0, 20.0, 200.0, 30.0, 0.1, 0.3, 17);
      const TimeOffsetEstimate e = estimateTimeOffset(r.robot, r.camera, setup, noisyOptions());
      ASSERT_TRUE(e.sigma_s.has_value()) << toString(setup) << " " << d;
      EXPECT_EQ(e.method, "correlation + pose refinement profile");
      EXPECT_NEAR(e.offset_s, d, 0.001) << toString(setup) << " " << d;
      EXPECT_GT(*e.sigma_s, 1e-6);
      EXPECT_LT(*e.sigma_s, 0.001);
      EXPECT_LT(std::abs(e.offset_s - d), 5.0 * *e.sigma_s) << "sigma " << *e.sigma_s;
      EXPECT_GT(e.refine_samples, 250);
      EXPECT_GT(e.profile.size(), 10u);
      EXPECT_NEAR(e.reduced_chi2, 1.0, 0.3);  // the sigmas are the data's
      EXPECT_LT(e.correlation_time, 1.5);     // independent noise
      EXPECT_TRUE(e.warnings.empty()) << e.warnings.front();
    }
  }
}

TEST(EstimateTimeOffset, TheUncertaintyFollowsTheNoise) {
  const auto quiet = record(Wobble(), Setup::EyeInHand, 0.05, 100.0, 20.0, 200.0, 30.0, 0.05, 0.15, 3);
  const auto loud = record(Wobble(), Setup::EyeInHand, 0.05, 100.0, 20.0, 200.0, 30.0, 0.2, 0.6, 3);
  const double a = *estimateTimeOffset(quiet.robot, quiet.camera, Setup::EyeInHand, noisyOptions()).sigma_s;
  const double b = *estimateTimeOffset(loud.robot, loud.camera, Setup::EyeInHand, noisyOptions()).sigma_s;
  EXPECT_GT(b / a, 2.5);  // 4x the noise: the reduced chi-square scales the sigma with it
  EXPECT_LT(b / a, 6.0);
}

TEST(EstimateTimeOffset, FindsTheMinimumBeyondTheFirstWindow) {
  // A correlation-only start far off (a coarse correlation) still ends at the minimum: the search moves on.
  const auto r = record(Wobble(), Setup::EyeInHand, 0.07, 100.0, 20.0, 200.0, 30.0, 0.1, 0.3, 8);
  TimeOffsetOptions o;
  o.resolution_s = 0.02;
  o.speed_window_s = 0.2;
  o.refine_window_s = 0.004;
  const TimeOffsetEstimate e = estimateTimeOffset(r.robot, r.camera, Setup::EyeInHand, noisyOptions(), o);
  EXPECT_NEAR(e.offset_s, 0.07, 0.001);
}

TEST(EstimateTimeOffset, WithoutRefinementReportsTheCorrelationAndNoSigma) {
  const auto r = record(Wobble(), Setup::EyeInHand, 0.04);
  TimeOffsetOptions o;
  o.refine = false;
  const TimeOffsetEstimate e = estimateTimeOffset(r.robot, r.camera, Setup::EyeInHand, CalibrationOptions(), o);
  EXPECT_EQ(e.method, "correlation");
  EXPECT_FALSE(e.sigma_s.has_value());
  EXPECT_DOUBLE_EQ(e.offset_s, e.correlation.offset_s);
  EXPECT_NEAR(e.offset_s, 0.04, 0.0005);
}

TEST(EstimateTimeOffset, WarnsAtTheEdgeOfTheSearch) {
  const auto r = record(Wobble(), Setup::EyeInHand, 0.35);
  TimeOffsetOptions o;
  o.max_offset_s = 0.2;
  o.refine = false;
  const TimeOffsetEstimate e = estimateTimeOffset(r.robot, r.camera, Setup::EyeInHand, CalibrationOptions(), o);
  ASSERT_FALSE(e.warnings.empty());
  EXPECT_NE(e.warnings.front().find("raise max_offset_s"), std::string::npos) << e.warnings.front();
}

TEST(EstimateTimeOffset, NamesTooFewCameraPosesForTheRefinement) {
  auto r = record(Wobble(), Setup::EyeInHand, 0.04);
  TimeOffsetOptions o;
  o.min_poses = 5;
  o.min_moving_s = 0.1;
  r.camera.resize(9);  // 0.3 s of camera poses: correlated, but too few to refine
  try {
    estimateTimeOffset(r.robot, r.camera, Setup::EyeInHand, CalibrationOptions(), o);
    ADD_FAILURE() << "no error";
  } catch (const HandEyeError& e) {
    EXPECT_NE(std::string(e.what()).find("time offset refinement: only"), std::string::npos) << e.what();
  }
}

TEST(TargetSpread, ShrinksWhenTheOffsetIsCompensated) {
  const auto r = record(Wobble(), Setup::EyeInHand, 0.08, 100.0, 20.0, 200.0, 30.0, 0.05, 0.1);
  const SampleSet before = pairedSet(r.robot, r.camera, Setup::EyeInHand, 0.0, 0.05);
  const SampleSet after = pairedSet(r.robot, r.camera, Setup::EyeInHand, 0.08, 0.05);
  const TargetSpread b = targetSpread(before, r.parent_T_camera), a = targetSpread(after, r.parent_T_camera);
  EXPECT_EQ(a.samples, static_cast<int>(after.samples.size()));
  EXPECT_LT(a.translation_mm, 0.5);
  EXPECT_LT(a.rotation_deg, 0.1);
  EXPECT_GT(b.translation_mm, 5.0 * a.translation_mm);
  EXPECT_GT(b.rotation_deg, 5.0 * a.rotation_deg);
}

TEST(EstimateTimeOffset, CorrelatedCameraErrorsWidenTheUncertainty) {
  // The same session with each camera pose error held for 16 frames (a detector's bias for a view): the reduced
  // chi-square stays, but the poses are no longer independent.
  const auto white = record(Wobble(), Setup::EyeInHand, 0.05, 100.0, 20.0, 200.0, 30.0, 0.1, 0.3, 6);
  auto held = record(Wobble(), Setup::EyeInHand, 0.05, 100.0, 20.0, 200.0, 30.0, 0.0, 0.0, 6);
  const PoseStream exact = held.camera;
  for (size_t k = 0; k < held.camera.size(); ++k) {
    const size_t from = k - k % 16;  // the error of frame `from`, as white has it there
    held.camera[k].pose = exact[k].pose * exact[from].pose.inverse() * white.camera[from].pose;
  }
  const TimeOffsetEstimate a = estimateTimeOffset(white.robot, white.camera, Setup::EyeInHand, noisyOptions());
  const TimeOffsetEstimate b = estimateTimeOffset(held.robot, held.camera, Setup::EyeInHand, noisyOptions());
  ASSERT_TRUE(a.sigma_s && b.sigma_s);
  std::printf("independent: %.3f +- %.3f ms (correlation time %.2f); held: %.3f +- %.3f ms (correlation time %.2f)\n",
              a.offset_s * 1e3, *a.sigma_s * 1e3, a.correlation_time, b.offset_s * 1e3, *b.sigma_s * 1e3,
              b.correlation_time);
  EXPECT_LT(a.correlation_time, 1.5);
  EXPECT_GT(b.correlation_time, 4.0);
  EXPECT_GT(*b.sigma_s, 1.8 * *a.sigma_s);
  EXPECT_LT(std::abs(b.offset_s - 0.05), 4.0 * *b.sigma_s) << "sigma " << *b.sigma_s;
}
