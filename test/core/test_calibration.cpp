// The calibrate() pipeline: degenerate and invalid input give errors naming the problem; results carry
// their diagnostics; and noisy-data orderings that are statistically safe (fixed seeds, many trials).
#include <gtest/gtest.h>

#include <algorithm>
#include <random>

#include "handeye_ata/core/error.h"
#include "handeye_ata/core/projection.h"
#include "handeye_ata/pipeline/calibration.h"
#include "test_util.h"

using namespace handeye_ata;

namespace {

std::string errorOf(const SampleSet& set, const CalibrationOptions& options = CalibrationOptions()) {
  try {
    calibrate(set, options);
  } catch (const HandEyeError& e) {
    return e.what();
  }
  return "";
}

bool contains(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

SyntheticOptions paperProtocol(uint64_t seed, double noise_deg = 0.2, double noise_mm = 0.4) {
  SyntheticOptions o;
  o.num_poses = 10;
  o.motion_rotation_deg = 10.0;
  o.motion_translation_m = 0.01;
  o.robot_noise_rotation_deg = noise_deg;
  o.robot_noise_translation_m = noise_mm / 1000.0;
  o.camera_noise_rotation_deg = noise_deg;
  o.camera_noise_translation_m = noise_mm / 1000.0;
  o.seed = seed;
  return o;
}

}  // namespace

TEST(Calibration, NoiseFreeEveryMethodAndRefinementIsExact) {
  for (handeye_ata::Setup setup : {handeye_ata::Setup::EyeInHand, handeye_ata::Setup::EyeOnBase}) {
    const SyntheticData d = test::noiseFree(setup, test::farFromIdentity());
    for (const auto& m : solverNames()) {
      for (Refinement r : {Refinement::None, Refinement::Motion, Refinement::Pose}) {
        CalibrationOptions o;
        o.method = m;
        o.refine = r;
        o.solver.ata_tolerance = 1e-10;  // see test_solvers.cpp
        const CalibrationResult res = calibrate(d.samples, o);
        EXPECT_POSE_NEAR(res.parent_T_camera, d.parent_T_camera, 1e-9, 1e-9) << m << " " << toString(r);
        EXPECT_LT(res.rms_translation_mm, 1e-6);
        EXPECT_POSE_NEAR(res.anchor_T_target, d.anchor_T_target, 1e-9, 1e-9);
      }
    }
  }
}

TEST(Calibration, ResultCarriesItsReport) {
  const SyntheticData d = generateSynthetic(paperProtocol(3));
  CalibrationOptions o;
  const CalibrationResult r = calibrate(d.samples, o);
  EXPECT_EQ(r.method, "ata");
  EXPECT_EQ(r.refine, Refinement::Pose);
  EXPECT_EQ(r.samples_used, 10);
  EXPECT_EQ(r.motions.candidates, 45);
  EXPECT_EQ(r.motions.used + r.motions.leftOut(), 45);
  EXPECT_EQ(r.residuals.size(), 10u);
  EXPECT_GT(r.rms_translation_mm, 0.0);
  EXPECT_GT(r.solver_iterations, 0);
  EXPECT_GT(r.refine_iterations, 0);
  EXPECT_GT(r.diagnostics.axis_spread_deg, 30.0);
  EXPECT_EQ(r.parent_frame, d.samples.frames.robot_effector);
  EXPECT_EQ(r.child_frame, d.samples.frames.camera);
  // The reported RMS is the RMS of the per-sample residuals.
  double s = 0.0;
  for (const auto& e : r.residuals) s += e.translation_mm * e.translation_mm;
  EXPECT_NEAR(std::sqrt(s / 10.0), r.rms_translation_mm, 1e-9);
}

TEST(Calibration, AtaInitialisedFromAnotherMethod) {
  const SyntheticData d = generateSynthetic(paperProtocol(4));
  CalibrationOptions a, b;
  a.refine = b.refine = Refinement::None;
  a.solver.ata_tolerance = b.solver.ata_tolerance = 1e-10;
  b.ata_init = "tsai";
  EXPECT_POSE_NEAR(calibrate(d.samples, a).parent_T_camera, calibrate(d.samples, b).parent_T_camera, 1e-7, 1e-7);
  b.ata_init = "nonsense";
  EXPECT_TRUE(contains(errorOf(d.samples, b), "nonsense"));
}

TEST(Calibration, FewerThanThreeSamples) {
  SyntheticData d = test::noiseFree(handeye_ata::Setup::EyeInHand, test::farFromIdentity(), 2);
  EXPECT_TRUE(contains(errorOf(d.samples), "at least 3 samples")) << errorOf(d.samples);
}

TEST(Calibration, ParallelRotationAxes) {
  // Every pose rotates about the same z axis: the rotation about z and the translation along it are unknown.
  SampleSet set;
  const Eigen::Isometry3d X = test::farFromIdentity();
  const Eigen::Isometry3d base_T_target = makePose(Eigen::Vector3d(0.1, 0.2, 0.3), Eigen::Vector3d(0.5, 0.1, 0.2));
  for (int i = 0; i < 6; ++i) {
    Sample s;
    s.base_T_effector = makePose(Eigen::Vector3d(0, 0, 0.3 * i), Eigen::Vector3d(0.05 * i, 0.02 * i * i, 0));
    s.camera_T_target = X.inverse() * s.base_T_effector.inverse() * base_T_target;
    set.samples.push_back(s);
  }
  const std::string e = errorOf(set);
  EXPECT_TRUE(contains(e, "parallel")) << e;
}

TEST(Calibration, NanAndNonOrthonormalPosesNameTheSample) {
  SyntheticData d = test::noiseFree(handeye_ata::Setup::EyeInHand, test::farFromIdentity(), 5);
  SampleSet nan = d.samples;
  nan.samples[3].base_T_effector.translation().x() = std::nan("");
  std::string e = errorOf(nan);
  EXPECT_TRUE(contains(e, "sample 3") && contains(e, "robot") && contains(e, "NaN")) << e;

  SampleSet skewed = d.samples;
  skewed.samples[2].camera_T_target.linear()(0, 1) += 0.01;
  e = errorOf(skewed);
  EXPECT_TRUE(contains(e, "sample 2") && contains(e, "camera") && contains(e, "orthonormal")) << e;

  SampleSet mirrored = d.samples;
  mirrored.samples[1].base_T_effector.linear() *= -1.0;
  e = errorOf(mirrored);
  EXPECT_TRUE(contains(e, "sample 1") && contains(e, "orthonormal")) << e;
}

TEST(Calibration, BadCovariancesAndCornerCountsNameTheSample) {
  SyntheticData d = test::noiseFree(handeye_ata::Setup::EyeInHand, test::farFromIdentity(), 5);
  SampleSet indefinite = d.samples;
  indefinite.samples[4].camera_covariance = Matrix6d::Identity();
  (*indefinite.samples[4].camera_covariance)(2, 2) = -1e-6;
  std::string e = errorOf(indefinite);
  EXPECT_TRUE(contains(e, "sample 4: camera_covariance is not a symmetric positive definite")) << e;

  SampleSet corners = d.samples;
  corners.target_points = {Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitX()};
  corners.samples[2].camera_right_T_target = corners.samples[2].camera_T_target;
  corners.samples[2].corners_right = {Eigen::Vector2d::Zero()};
  e = errorOf(corners);
  EXPECT_TRUE(contains(e, "sample 2: right camera: 1 corners for 2 target_points")) << e;

  // A partial view names its target points by index; an index outside them is refused.
  SampleSet partial = d.samples;
  partial.target_points = {Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitX(), Eigen::Vector3d::UnitY()};
  partial.samples[1].corners = {Eigen::Vector2d::Zero(), Eigen::Vector2d::Ones()};
  partial.samples[1].corner_ids = {2, 0};
  EXPECT_EQ(cornerTargetPoints(partial, partial.samples[1]),
            (std::vector<Eigen::Vector3d>{Eigen::Vector3d::UnitY(), Eigen::Vector3d::Zero()}));
  EXPECT_EQ(errorOf(partial).find("corner"), std::string::npos) << errorOf(partial);
  partial.samples[1].corner_ids = {2, 3};
  e = errorOf(partial);
  EXPECT_TRUE(contains(e, "sample 1: corner_ids[1]: 3 is not a target point (3 target_points)")) << e;
  EXPECT_TRUE(cornerTargetPoints(partial, partial.samples[1]).empty());
}

TEST(Calibration, TooFewUsableMotions) {
  // Three nearly identical poses: every motion rotates less than the minimum angle.
  SampleSet set;
  for (int i = 0; i < 3; ++i) {
    Sample s;
    s.base_T_effector = makePose(Eigen::Vector3d(0.001 * i, 0, 0), Eigen::Vector3d(0.01 * i, 0, 0));
    s.camera_T_target = s.base_T_effector.inverse();
    set.samples.push_back(s);
  }
  const std::string e = errorOf(set);
  EXPECT_TRUE(contains(e, "usable") && contains(e, "rotate less than")) << e;
}

TEST(Calibration, UnknownMethodAndRefinement) {
  const SyntheticData d = test::noiseFree(handeye_ata::Setup::EyeInHand, test::farFromIdentity());
  CalibrationOptions o;
  o.method = "magic";
  EXPECT_TRUE(contains(errorOf(d.samples, o), "magic"));
  EXPECT_THROW(parseRefinement("lm"), HandEyeError);
  EXPECT_EQ(parseRefinement("pose"), Refinement::Pose);
}

TEST(Calibration, SmallMotionRangeIsWarnedAbout) {
  SyntheticOptions so = paperProtocol(5);
  so.motion_rotation_deg = 1.0;
  const SyntheticData d = generateSynthetic(so);
  CalibrationOptions o;
  o.motions.min_rotation_deg = 0.1;
  const CalibrationResult r = calibrate(d.samples, o);
  bool warned = false;
  for (const auto& w : r.diagnostics.warnings) warned |= contains(w, "small rotations");
  EXPECT_TRUE(warned);
}

TEST(Calibration, ErrorGrowsWithNoise) {
  // 30 seeded trials per level; the median error at 10x the noise is far above the low-noise median.
  std::vector<double> low, high;
  for (uint64_t seed = 100; seed < 130; ++seed) {
    for (double level : {0.05, 0.5}) {
      const SyntheticData d = generateSynthetic(paperProtocol(seed, level, 2.0 * level));
      CalibrationOptions o;
      o.refine = Refinement::None;
      const double e = test::translationDistance(calibrate(d.samples, o).parent_T_camera, d.parent_T_camera);
      (level < 0.1 ? low : high).push_back(e);
    }
  }
  EXPECT_GT(median(high), 4.0 * median(low));
}

TEST(Calibration, PoseRefinementImprovesOnAtaAlone) {
  // On the paper's protocol (Eqs. 25-26) the errors-in-variables refinement from ATA
  // reaches the limit, well below ATA alone (0.55 vs 0.76 deg, 6.7 vs 9.8 mm medians). 40 seeded trials.
  std::vector<double> rot_ata, rot_eiv, tr_ata, tr_eiv;
  for (uint64_t seed = 200; seed < 240; ++seed) {
    const SyntheticData d = generateSynthetic(paperProtocol(seed));
    CalibrationOptions o;
    o.refine = Refinement::None;
    const CalibrationResult a = calibrate(d.samples, o);
    o.refine = Refinement::Pose;
    o.refinement.sigmas = NoiseSigmas{0.2, 0.0004, 0.2, 0.0004}.isotropicCamera();
    o.refinement.noise.mode = SigmaMode::Fixed;  // the sigmas the data were drawn with, as they are
    const CalibrationResult p = calibrate(d.samples, o);
    rot_ata.push_back(test::rotationDistance(a.parent_T_camera, d.parent_T_camera));
    rot_eiv.push_back(test::rotationDistance(p.parent_T_camera, d.parent_T_camera));
    tr_ata.push_back(test::translationDistance(a.parent_T_camera, d.parent_T_camera));
    tr_eiv.push_back(test::translationDistance(p.parent_T_camera, d.parent_T_camera));
  }
  EXPECT_LT(median(rot_eiv), median(rot_ata));
  EXPECT_LT(median(tr_eiv), median(tr_ata));
}

TEST(Calibration, RefinedResultsCarryUncertainty) {
  const SyntheticData d = generateSynthetic(paperProtocol(9));
  CalibrationOptions o;
  o.refine = Refinement::None;
  EXPECT_FALSE(calibrate(d.samples, o).uncertainty.has_value());
  for (Refinement r : {Refinement::Motion, Refinement::Pose}) {
    o.refine = r;
    const CalibrationResult res = calibrate(d.samples, o);
    ASSERT_TRUE(res.uncertainty.has_value());
    for (int k = 0; k < 3; ++k) {
      EXPECT_GT(res.uncertainty->sigma_rotation_deg(k), 0.0);
      EXPECT_NEAR(res.uncertainty->sigma_translation_mm(k),
                  1000.0 * std::sqrt(res.uncertainty->covariance(3 + k, 3 + k)), 1e-12);
    }
  }
}

TEST(Verdict, ConstructedCasesGetTheRightWords) {
  NoiseSigmas s;  // 0.2 deg / 0.5 mm robot, 0.1 deg / 0.5 mm camera
  MotionDiagnostics d;
  d.axis_spread_deg = 60.0;
  d.median_rotation_deg = 30.0;
  d.max_rotation_deg = 50.0;
  EXPECT_EQ(motionVerdict(d, s).rfind("good: ", 0), 0u) << motionVerdict(d, s);

  MotionDiagnostics one_axis = d;
  one_axis.axis_spread_deg = 4.0;
  const std::string v1 = motionVerdict(one_axis, s);
  EXPECT_EQ(v1.rfind("poor: ", 0), 0u) << v1;
  EXPECT_TRUE(contains(v1, "only one direction")) << v1;

  // 4 deg motions with 0.5 mm translation noise: 1 / (2 sin 2 deg) = 14x amplification.
  MotionDiagnostics small = d;
  small.median_rotation_deg = 4.0;
  const std::string v2 = motionVerdict(small, s);
  EXPECT_EQ(v2.rfind("poor: ", 0), 0u) << v2;
  EXPECT_TRUE(contains(v2, "rotation range 4.0 deg")) << v2;
  EXPECT_TRUE(contains(v2, "0.71 mm translation noise")) << v2;
  EXPECT_TRUE(contains(v2, "amplified about 14x")) << v2;

  // 10 deg motions: fair (amplification 5.8x).
  MotionDiagnostics medium = d;
  medium.median_rotation_deg = 10.0;
  EXPECT_EQ(motionVerdict(medium, s).rfind("fair: ", 0), 0u) << motionVerdict(medium, s);

  // With noisier robot rotations the same 10 deg leave the axes uncertain: poor.
  NoiseSigmas noisy = s;
  noisy.robot_rotation_deg = 1.0;
  const std::string v3 = motionVerdict(medium, noisy);
  EXPECT_TRUE(contains(v3, "each axis is uncertain by about")) << v3;
  EXPECT_EQ(v3.rfind("poor: ", 0), 0u) << v3;

  Uncertainty u;
  u.sigma_rotation_deg = Eigen::Vector3d(0.01, 0.02, 0.03);
  u.sigma_translation_mm = Eigen::Vector3d(0.1, 0.5, 0.2);
  EXPECT_TRUE(contains(motionVerdict(d, s, u), "predicted 1-sigma 0.030 deg, 0.50 mm")) << motionVerdict(d, s, u);
}

TEST(Verdict, EveryResultCarriesOneThatMatchesItsMotions) {
  SyntheticOptions wide = paperProtocol(11);
  wide.motion_rotation_deg = 30.0;
  wide.motion_translation_m = 0.1;
  const CalibrationResult good = calibrate(generateSynthetic(wide).samples, CalibrationOptions());
  EXPECT_EQ(good.diagnostics.verdict.rfind("good: ", 0), 0u) << good.diagnostics.verdict;
  EXPECT_TRUE(contains(good.diagnostics.verdict, "predicted 1-sigma")) << good.diagnostics.verdict;

  SyntheticOptions tiny = paperProtocol(12);
  tiny.motion_rotation_deg = 1.5;
  CalibrationOptions o;
  o.motions.min_rotation_deg = 0.1;
  const CalibrationResult poor = calibrate(generateSynthetic(tiny).samples, o);
  EXPECT_EQ(poor.diagnostics.verdict.rfind("poor: ", 0), 0u) << poor.diagnostics.verdict;
  EXPECT_TRUE(contains(poor.diagnostics.verdict, "is small for")) << poor.diagnostics.verdict;
}

TEST(Calibration, CornersOutsideTheImageAndAPrincipalPointOffItNameTheField) {
  SyntheticOptions so = test::noiseFreeOptions(
      handeye_ata::Setup::EyeInHand, makePose(Eigen::Vector3d(2.0, -1.2, 0.7), Eigen::Vector3d(0.03, -0.02, 0.05)), 6);
  so.motion_rotation_deg = 2.0;
  so.motion_translation_m = 0.005;
  so.target_distance_m = 0.4;
  so.pixels = true;
  const SyntheticData d = generateSynthetic(so);
  ASSERT_EQ(d.samples.camera_info->width, 640);  // every corner in view
  SampleSet off = d.samples;
  off.samples[3].corners[5] = Eigen::Vector2d(700.2, 20.1);
  std::string e = errorOf(off);
  EXPECT_TRUE(contains(e, "sample 3: corners[5] = (700.2, 20.1) lies outside the 640 x 480 image of camera_info")) << e;
  SampleSet nan = d.samples;
  nan.samples[1].corners[0] = Eigen::Vector2d(NAN, 1.0);
  e = errorOf(nan);
  EXPECT_TRUE(contains(e, "sample 1: corners[0] is not finite")) << e;
  SampleSet model = d.samples;
  model.camera_info->K(0, 2) = 900.0;
  e = errorOf(model);
  EXPECT_TRUE(contains(e, "camera_info.K: principal point (900")) << e;
  EXPECT_TRUE(contains(e, "does not fit the image size")) << e;
}

// Small eye-in-hand motions seen with corners: camera-pose noise of `camera_deg` / `camera_m`, the corners projected
// from the true poses with 0.3 px of their own.
SyntheticOptions cornerSession(int poses, double camera_deg, double camera_m, uint64_t seed = 3) {
  SyntheticOptions so = test::noiseFreeOptions(
      handeye_ata::Setup::EyeInHand, makePose(Eigen::Vector3d(2.0, -1.2, 0.7), Eigen::Vector3d(0.03, -0.02, 0.05)),
      poses, seed);
  so.motion_rotation_deg = 5.0;
  so.motion_translation_m = 0.005;
  so.robot_noise_rotation_deg = 0.05;
  so.robot_noise_translation_m = 0.0002;
  so.camera_noise_rotation_deg = camera_deg;
  so.camera_noise_translation_m = camera_m;
  so.target_distance_m = 0.4;
  so.pixels = true;
  so.pixel_noise_px = 0.3;
  return so;
}

TEST(Calibration, AutoRefinementUsesTheCornersWhenEverySampleHasThem) {
  const SyntheticData d = generateSynthetic(cornerSession(8, 0.1, 0.0005));
  CalibrationOptions o;
  o.validation.enabled = false;
  CalibrationResult r = calibrate(d.samples, o);
  EXPECT_EQ(r.refine, Refinement::Reprojection);
  EXPECT_TRUE(r.noise[NoiseGroup::Pixel].present);
  EXPECT_EQ(r.noise.mode, SigmaMode::Auto);
  ASSERT_TRUE(r.uncertainty.has_value());

  SampleSet partial = d.samples;
  partial.samples[4].corners.clear();
  EXPECT_EQ(calibrate(partial, o).refine, Refinement::Pose);
  SampleSet no_model = d.samples;
  no_model.camera_info.reset();
  r = calibrate(no_model, o);
  EXPECT_EQ(r.refine, Refinement::Pose);
  bool warned = false;
  for (const auto& w : r.diagnostics.warnings) warned |= contains(w, "the samples have corners but");
  EXPECT_TRUE(warned);
  o.refine = Refinement::Reprojection;
  EXPECT_TRUE(contains(errorOf(no_model, o), "refine reprojection needs the samples file's camera_info"));
}

// The corners of a sample as a camera sees them when its pose is off by more than their own noise explains
// (as with lens distortion the camera model lacks): projected from the noisy camera pose, plus `pixel_px`.
SyntheticData posesNoisierThanTheirCorners(int poses, double pixel_px, uint64_t seed) {
  SyntheticOptions so = cornerSession(poses, 0.5, 0.0005, seed);
  so.robot_noise_rotation_deg = 0.02;
  so.robot_noise_translation_m = 0.0001;
  so.target_distance_m = 0.6;
  so.pixel_noise_px = 0.0;  // the corners follow the noisy camera poses exactly
  SyntheticData d = generateSynthetic(so);
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> noise(0.0, pixel_px);
  for (Sample& s : d.samples.samples) {
    for (Eigen::Vector2d& c : s.corners) c += Eigen::Vector2d(noise(rng), noise(rng));
  }
  return d;
}

TEST(Calibration, AutoRefinementTakesThePoseRefinementWhenTheCornersDoNotExplainThePoses) {
  const SyntheticData d = posesNoisierThanTheirCorners(12, 0.1, 5);
  const CalibrationResult r = calibrate(d.samples, CalibrationOptions());
  ASSERT_TRUE(r.refinement_check.has_value());
  const PredictionCheck& c = *r.refinement_check;
  EXPECT_FALSE(c.kept) << c.reason;
  EXPECT_EQ(r.refine, Refinement::Pose);
  EXPECT_GT(c.score, 1.05);
  EXPECT_GT(c.difference_sigmas, 2.0);
  EXPECT_TRUE(contains(c.reason, "used the pose refinement")) << c.reason;
  bool warned = false;
  for (const auto& w : r.diagnostics.warnings) warned |= contains(w, "besides the corners' noise");
  EXPECT_TRUE(warned);
  // The result is the pose refinement's, with its noise model and its cross-validation.
  CalibrationOptions pose;
  pose.refine = Refinement::Pose;
  const CalibrationResult p = calibrate(d.samples, pose);
  EXPECT_POSE_NEAR(r.parent_T_camera, p.parent_T_camera, 1e-9, 1e-9);
  EXPECT_FALSE(r.noise[NoiseGroup::Pixel].present);
  ASSERT_TRUE(r.validation.has_value());
  EXPECT_DOUBLE_EQ(*r.validation->median_pixels, *c.alternative.median_pixels);
  // Asked for by name, or with the check off, the reprojection refinement is what runs.
  CalibrationOptions off;
  off.reprojection_check = false;
  EXPECT_EQ(calibrate(d.samples, off).refine, Refinement::Reprojection);
  CalibrationOptions named;
  named.refine = Refinement::Reprojection;
  const CalibrationResult n = calibrate(d.samples, named);
  EXPECT_EQ(n.refine, Refinement::Reprojection);
  EXPECT_FALSE(n.refinement_check.has_value());
  // The likelihood that describes these samples is also the one nearer the truth (here several times nearer).
  using test::rotationDistance;
  using test::translationDistance;
  EXPECT_LT(2.0 * rotationDistance(r.parent_T_camera, d.parent_T_camera),
            rotationDistance(n.parent_T_camera, d.parent_T_camera));
  EXPECT_LT(2.0 * translationDistance(r.parent_T_camera, d.parent_T_camera),
            translationDistance(n.parent_T_camera, d.parent_T_camera));
}

TEST(Calibration, AutoRefinementKeepsThePixelsWhenTheyExplainThePoses) {
  // Corners with noise of their own only: the pixel likelihood is the right one, and it is kept.
  const SyntheticData d = generateSynthetic(cornerSession(16, 0.0, 0.0));
  const CalibrationResult r = calibrate(d.samples, CalibrationOptions());
  ASSERT_TRUE(r.refinement_check.has_value());
  EXPECT_TRUE(r.refinement_check->kept) << r.refinement_check->reason;
  EXPECT_EQ(r.refine, Refinement::Reprojection);
  EXPECT_TRUE(contains(r.refinement_check->reason, "kept the reprojection refinement"));
  // With fewer samples than never_worse_min_samples neither check runs.
  SampleSet five = d.samples;
  five.samples.resize(5);
  const CalibrationResult few = calibrate(five, CalibrationOptions());
  EXPECT_FALSE(few.refinement_check.has_value());
  EXPECT_FALSE(few.start_check.has_value());
  EXPECT_TRUE(few.validation.has_value());
}

TEST(Calibration, EstimatedSigmasAreReportedAndUsedByTheVerdict) {
  SyntheticOptions so = paperProtocol(31);
  so.num_poses = 20;
  so.robot_noise_rotation_deg = 0.05;
  so.camera_noise_translation_m = 0.002;
  const SyntheticData d = generateSynthetic(so);
  CalibrationOptions o;
  o.validation.enabled = false;
  const CalibrationResult r = calibrate(d.samples, o);
  EXPECT_EQ(r.refine, Refinement::Pose);
  EXPECT_EQ(r.noise.mode, SigmaMode::Auto);
  EXPECT_GT(r.noise.iterations, 0);
  EXPECT_NE(r.sigmas.camera_rotation_deg, NoiseSigmas().camera_rotation_deg);
  EXPECT_EQ(r.diagnostics.verdict, motionVerdict(r.diagnostics, r.sigmas, r.uncertainty));
  // Mono: robot and camera translation noise look alike, and the result says so.
  EXPECT_FALSE(r.noise.inseparable.empty());
  bool split_note = false;
  for (const auto& n : r.noise.notes) split_note |= contains(n, "robot_translation / camera_translation: their split");
  EXPECT_TRUE(split_note);
}

TEST(Calibration, ARefinementThatPredictsWorseGivesWayToTheClosedForm) {
  // The Eq. 18 motion refinement on this set predicts the held-out camera poses worse than ATA alone, beyond
  // the folds' chance: the closed form is kept, both are reported, and its uncertainty is the refinement's
  // widened by their distance.
  SyntheticOptions so = paperProtocol(2);
  so.num_poses = 20;
  so.robot_noise_rotation_deg = 0.3;
  so.camera_noise_rotation_deg = 0.05;
  const SyntheticData d = generateSynthetic(so);
  CalibrationOptions o;
  o.refine = Refinement::None;
  const CalibrationResult ata = calibrate(d.samples, o);
  o.refine = Refinement::Motion;
  o.never_worse_sigmas = 1.0;
  const CalibrationResult r = calibrate(d.samples, o);
  ASSERT_TRUE(r.start_check.has_value());
  EXPECT_FALSE(r.start_check->kept) << r.start_check->reason;
  EXPECT_GT(r.start_check->score, 1.05);
  EXPECT_POSE_NEAR(r.parent_T_camera, ata.parent_T_camera, 1e-12, 1e-12);
  EXPECT_TRUE(contains(r.start_check->reason, "kept ata alone"));
  ASSERT_TRUE(r.uncertainty.has_value());
  o.never_worse = false;
  const CalibrationResult refined = calibrate(d.samples, o);
  EXPECT_GE(r.uncertainty->covariance.trace(), refined.uncertainty->covariance.trace());
  EXPECT_FALSE(refined.start_check.has_value());
}

TEST(Calibration, TheCameraNoiseCheckIsJudgedInRotationAndTranslationNotInPixels) {
  // Plain camera poses with PnP's noise and a camera model with target points (no corners: the pose refinement):
  // the PnP groups against one camera sigma per kind are judged on the held-out rotation and translation errors,
  // which the pixels, blind to the optical axis, would not be; the pixels are still reported.
  SyntheticOptions o = paperProtocol(91, 0.05, 0.1);
  o.num_poses = 30;
  o.robot_noise_rotation_deg = 0.02;
  o.robot_noise_translation_m = 0.00005;
  o.camera_noise_rotation_deg = 0.3;
  o.camera_noise_normal_deg = 0.1;
  o.camera_noise_translation_m = 0.0002;
  o.camera_noise_axial_m = 0.0008;
  SampleSet set = generateSynthetic(o).samples;
  CameraModel camera;
  camera.width = 640;
  camera.height = 480;
  camera.K << 600, 0, 320, 0, 600, 240, 0, 0, 1;
  set.camera_info = camera;
  for (int i = 0; i < 4; ++i) set.target_points.emplace_back(0.02 * (i % 2), 0.02 * (i / 2), 0.0);
  const CalibrationResult r = calibrate(set, CalibrationOptions());
  ASSERT_EQ(r.refine, Refinement::Pose);
  ASSERT_TRUE(r.camera_noise_check.has_value());
  const PredictionCheck& c = *r.camera_noise_check;
  ASSERT_TRUE(c.validation.median_pixels.has_value());
  const double geometric = 0.5 * (c.validation.median_rotation_deg / c.alternative.median_rotation_deg +
                                  c.validation.median_translation_mm / c.alternative.median_translation_mm);
  EXPECT_NEAR(c.score, geometric, 1e-12);
  EXPECT_NE(c.reason.find("in rotation and translation"), std::string::npos) << c.reason;
}

namespace {

// A camera pose fitted to a sample's corners through `camera` (PnP by Gauss-Newton on the package's projection,
// from `start`): what a detector with that camera model reports.
Eigen::Isometry3d fitPoseToCorners(const CameraModel& camera, const std::vector<Eigen::Vector3d>& points,
                                   const std::vector<Eigen::Vector2d>& corners, Eigen::Isometry3d pose) {
  for (int iteration = 0; iteration < 20; ++iteration) {
    Eigen::MatrixXd J(2 * points.size(), 6);
    Eigen::VectorXd r(2 * points.size());
    for (size_t k = 0; k < points.size(); ++k) {
      const Eigen::Vector3d p = pose * points[k];
      Eigen::Matrix<double, 2, 3> dp;
      r.segment<2>(2 * k) = projectPoint(camera, p, &dp) - corners[k];
      // A perturbation exp(w) R, t + dt of the pose moves the point by -[R X]_x w + dt.
      Eigen::Matrix<double, 3, 6> dX;
      dX << -skew(pose.linear() * points[k]), Eigen::Matrix3d::Identity();
      J.middleRows<2>(2 * k) = dp * dX;
    }
    const Vector6d step = -(J.transpose() * J).ldlt().solve(J.transpose() * r);
    pose.linear() = expSO3(step.head<3>()) * pose.linear();
    pose.translation() += step.tail<3>();
    if (step.norm() < 1e-12) break;
  }
  return pose;
}

// The set as a camera with the model `truth` sees it: each sample's corners projected from its true pose through
// `truth` with 0.3 px of noise, and its camera pose fitted to them through `file`, which the set carries as its
// camera_info (a detector with that file).
SampleSet seenThrough(const SyntheticData& d, const CameraModel& truth, const CameraModel& file, uint64_t seed) {
  SampleSet set = d.samples;
  set.camera_info = file;
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> noise(0.0, 0.3);
  for (size_t i = 0; i < set.samples.size(); ++i) {
    Sample& s = set.samples[i];
    s.corners = projectTarget(truth, d.truth[i].camera_T_target, set.target_points);
    for (Eigen::Vector2d& c : s.corners) c += Eigen::Vector2d(noise(rng), noise(rng));
    s.camera_T_target = fitPoseToCorners(file, set.target_points, s.corners, d.truth[i].camera_T_target);
  }
  return set;
}

// A lens with radial distortion only (k1, k2), the image size of `sized` (0 when some corner falls outside it).
CameraModel radialLens(const CameraModel& sized) {
  CameraModel m;
  m.width = sized.width;
  m.height = sized.height;
  m.K << 800.0, 0.0, 320.0, 0.0, 800.0, 240.0, 0.0, 0.0, 1.0;
  m.D = {-0.1, 0.05, 0.0, 0.0, 0.0};
  return m;
}

// The generator's camera with its focal lengths `focal_scale` times the true ones and no distortion: a stale camera
// file.
CameraModel staleModel(const CameraModel& truth, double focal_scale) {
  CameraModel m = truth;
  m.K(0, 0) *= focal_scale;
  m.K(1, 1) *= focal_scale;
  m.D.clear();
  return m;
}

// An eye-in-hand session as one records it to calibrate: the camera aimed at a 24 x 18 cm board from 0.45 m +- the
// spread, tilted up to 35 deg from its normal in any direction, rolled up to 30 deg, the optical axis within 4 cm of
// the board's centre; robot noise 0.05 deg / 0.2 mm.
SyntheticOptions cameraModelSession(uint64_t seed, double distance_spread_m = 0.15, int poses = 14) {
  const Eigen::Isometry3d effector_T_camera =
      makePose(Eigen::Vector3d(2.0, -1.2, 0.7), Eigen::Vector3d(0.03, -0.02, 0.05));
  const Eigen::Isometry3d base_T_target = makePose(Eigen::Vector3d(0.3, -0.2, 0.1), Eigen::Vector3d(0.6, 0.1, 0.2));
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  SyntheticOptions so;
  so.setup = handeye_ata::Setup::EyeInHand;
  so.parent_T_camera = effector_T_camera;
  so.anchor_T_target = base_T_target;
  for (int i = 0; i < poses; ++i) {
    const double tilt = 35.0 / kRadToDeg * std::sqrt(0.5 * (u(rng) + 1.0)), azimuth = M_PI * u(rng);
    const Eigen::Vector3d aim(0.04 * u(rng), 0.04 * u(rng), 0.0);  // where the optical axis meets the board
    const double distance = 0.45 + distance_spread_m * u(rng);
    const Eigen::Vector3d position =
        aim - distance * Eigen::Vector3d(std::sin(tilt) * std::cos(azimuth), std::sin(tilt) * std::sin(azimuth),
                                         std::cos(tilt));
    const Eigen::Vector3d z = (aim - position).normalized();
    const Eigen::Vector3d x0 = Eigen::Vector3d::UnitY().cross(z).normalized();
    Eigen::Matrix3d R;
    R.col(0) = x0;
    R.col(1) = z.cross(x0);
    R.col(2) = z;
    Eigen::Isometry3d target_T_camera = Eigen::Isometry3d::Identity();
    target_T_camera.linear() = R * Eigen::AngleAxisd(30.0 / kRadToDeg * u(rng), Eigen::Vector3d::UnitZ());
    target_T_camera.translation() = position;
    so.base_T_effector.push_back(base_T_target * target_T_camera * effector_T_camera.inverse());
  }
  so.robot_noise_rotation_deg = 0.05;
  so.robot_noise_translation_m = 0.0002;
  so.pixels = true;
  so.target_cols = 9;
  so.target_rows = 7;
  so.target_square_m = 0.03;
  so.seed = seed;
  return so;
}

double medianOf(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.size() % 2 ? v[v.size() / 2] : 0.5 * (v[v.size() / 2 - 1] + v[v.size() / 2]);
}

}  // namespace

TEST(Calibration, AStaleCameraModelIsRefinedWithTheHandEyeTransform) {
  // The camera file's focal lengths 3 % off and its distortion missing: the default estimates the camera model with
  // the hand-eye transform because it predicts held-out images better, and lands where the same pipeline given the
  // true model and told to refine it lands; without it the hand-eye translation is off by the focal error's share of
  // the distance. The price of estimating the model from the same images is measured against the pipeline given the
  // true model (which then keeps it): on these sets about 1.5 times its error in translation, 1.2 in rotation (a focal
  // length known to a pixel moves the target 0.1 % along the optical axis, which the hand-eye translation follows).
  std::vector<double> stale_mm, right_mm, right_refined_mm, off_mm, stale_deg, right_deg;
  using test::rotationDistance;
  using test::translationDistance;
  CalibrationOptions on, off;
  on.refine_camera_model = CameraModelMode::On;
  off.refine_camera_model = CameraModelMode::Off;
  for (uint64_t seed = 1; seed <= 10; ++seed) {
    const SyntheticData d = generateSynthetic(cameraModelSession(seed));
    const CameraModel lens = radialLens(*d.samples.camera_info);
    const CameraModel file = staleModel(lens, 1.03);
    const SampleSet stale = seenThrough(d, lens, file, seed);
    const SampleSet right = seenThrough(d, lens, lens, seed);
    const CalibrationResult r = calibrate(stale, CalibrationOptions());
    ASSERT_TRUE(r.camera_model_check.has_value()) << seed;
    EXPECT_FALSE(r.camera_model_check->kept) << seed << ": " << r.camera_model_check->reason;
    EXPECT_TRUE(contains(r.camera_model_check->reason, "refined the camera model")) << r.camera_model_check->reason;
    ASSERT_TRUE(r.camera.has_value()) << seed;
    EXPECT_EQ(r.refine, Refinement::Reprojection);
    // The refined model is the lens within its reported uncertainty, and the reported displacement of the image's
    // corners is the one the file's error causes there.
    const RefinedCamera& c = *r.camera;
    ASSERT_TRUE(c.sigma.has_value());
    EXPECT_NEAR(c.refined.K(0, 0), lens.K(0, 0), 4.0 * (*c.sigma)(0)) << seed;
    EXPECT_NEAR(c.refined.K(0, 2), lens.K(0, 2), 4.0 * (*c.sigma)(2)) << seed;
    EXPECT_NEAR(c.refined.D[0], lens.D[0], 4.0 * (*c.sigma)(4)) << seed;
    const std::array<double, 4> applied = cornerShifts(file, lens);
    const double applied_max = *std::max_element(applied.begin(), applied.end());
    EXPECT_GT(applied_max, 15.0);
    EXPECT_NEAR(c.max_corner_shift_px, applied_max, 0.1 * applied_max) << seed;
    for (size_t k = 0; k < 4; ++k) EXPECT_NEAR(c.corner_shifts_px[k], applied[k], 0.15 * applied[k]) << seed;
    EXPECT_TRUE(c.given.K.isApprox(file.K));

    const CalibrationResult t = calibrate(right, CalibrationOptions());
    const CalibrationResult t_on = calibrate(right, on);
    const CalibrationResult o = calibrate(stale, off);
    stale_mm.push_back(translationDistance(r.parent_T_camera, d.parent_T_camera));
    right_mm.push_back(translationDistance(t.parent_T_camera, d.parent_T_camera));
    right_refined_mm.push_back(translationDistance(t_on.parent_T_camera, d.parent_T_camera));
    off_mm.push_back(translationDistance(o.parent_T_camera, d.parent_T_camera));
    stale_deg.push_back(rotationDistance(r.parent_T_camera, d.parent_T_camera));
    right_deg.push_back(rotationDistance(t.parent_T_camera, d.parent_T_camera));
  }
  const double stale = medianOf(stale_mm), right = medianOf(right_mm);
  EXPECT_LT(stale, 1.7 * right) << stale << " against " << right;
  EXPECT_LT(medianOf(stale_deg), 1.3 * medianOf(right_deg));
  EXPECT_NEAR(stale / medianOf(right_refined_mm), 1.0, 0.05);
  EXPECT_GT(medianOf(off_mm), 10.0 * stale);
}

TEST(Calibration, ARightCameraModelIsKept) {
  // The camera file is the lens: the camera model refined with the hand-eye transform does not predict held-out
  // images better by the check's margin, so the result is the file's model and carries no refined one.
  for (uint64_t seed = 1; seed <= 10; ++seed) {
    const SyntheticData d = generateSynthetic(cameraModelSession(seed));
    const CameraModel lens = radialLens(*d.samples.camera_info);
    const CalibrationResult r = calibrate(seenThrough(d, lens, lens, seed), CalibrationOptions());
    ASSERT_TRUE(r.camera_model_check.has_value()) << seed;
    EXPECT_TRUE(r.camera_model_check->kept) << seed << ": " << r.camera_model_check->reason;
    EXPECT_TRUE(contains(r.camera_model_check->reason, "kept the camera file's model"));
    EXPECT_FALSE(r.camera.has_value()) << seed;
    for (const auto& w : r.diagnostics.warnings) EXPECT_FALSE(contains(w, "of its sigmas from the camera file's")) << w;
  }
  // Off: no check; on: refined without one.
  const SyntheticData d = generateSynthetic(cameraModelSession(1));
  const CameraModel lens = radialLens(*d.samples.camera_info);
  const SampleSet set = seenThrough(d, lens, lens, 1);
  CalibrationOptions o;
  o.refine_camera_model = CameraModelMode::Off;
  const CalibrationResult off = calibrate(set, o);
  EXPECT_FALSE(off.camera_model_check.has_value());
  EXPECT_FALSE(off.camera.has_value());
  o.refine_camera_model = CameraModelMode::On;
  const CalibrationResult on = calibrate(set, o);
  EXPECT_FALSE(on.camera_model_check.has_value());
  ASSERT_TRUE(on.camera.has_value());
  EXPECT_LT(on.camera->max_corner_shift_px, 3.0);
  EXPECT_THROW(parseCameraModelMode("sometimes"), HandEyeError);
  EXPECT_EQ(parseCameraModelMode(toString(CameraModelMode::Off)), CameraModelMode::Off);
}

TEST(Calibration, AStaleCameraModelTheHeldOutImagesCannotTellIsWarnedAbout) {
  // Every view from one distance: a focal error is taken up by the hand-eye translation along the optical axis and
  // hardly shows in held-out images. Where the check then keeps the file's model, the refined one's distance from it
  // in its own sigmas is said in a warning.
  int kept = 0;
  for (uint64_t seed = 1; seed <= 8; ++seed) {
    const SyntheticData d = generateSynthetic(cameraModelSession(seed, 0.0));
    const CameraModel lens = radialLens(*d.samples.camera_info);
    const CalibrationResult r = calibrate(seenThrough(d, lens, staleModel(lens, 1.03), seed), CalibrationOptions());
    ASSERT_TRUE(r.camera_model_check.has_value());
    bool warned = false;
    for (const auto& w : r.diagnostics.warnings) warned |= contains(w, "of its sigmas from the camera file's");
    if (!r.camera_model_check->kept) continue;
    ++kept;
    EXPECT_TRUE(warned) << seed;
  }
  EXPECT_GT(kept, 0);
}
