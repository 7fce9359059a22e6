// The stereo formulation (Algorithm 2, Eqs. 19-24): the four motion sets, every method on them, both
// refinements with the right camera, the extrinsic estimated or checked, and the stereo mode switch.
#include <gtest/gtest.h>

#include "handeye_ata/core/error.h"
#include "handeye_ata/pipeline/calibration.h"
#include "handeye_ata/pipeline/stereo.h"
#include "handeye_ata/solvers/ata.h"
#include "test_util.h"

using namespace handeye_ata;

namespace {

bool contains(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

bool anyWarning(const CalibrationResult& r, const std::string& part) {
  for (const auto& w : r.diagnostics.warnings)
    if (contains(w, part)) return true;
  return false;
}

// A rig with a rotated right camera, so that an error in the extrinsic's rotation would show.
Eigen::Isometry3d rig() {
  return makePose(Eigen::Vector3d(0.02, -0.05, 0.01), Eigen::Vector3d(0.0045, 0.0003, -0.0002));
}

SyntheticData stereoNoiseFree(handeye_ata::Setup setup, const Eigen::Isometry3d& truth, uint64_t seed, int poses = 8) {
  SyntheticOptions o = test::noiseFreeOptions(setup, truth, poses, seed);
  o.stereo = true;
  o.left_T_right = rig();
  return generateSynthetic(o);
}

SyntheticOptions paperStereo(uint64_t seed, double noise_deg = 0.2, double noise_mm = 0.4) {
  SyntheticOptions o;
  o.num_poses = 10;
  o.motion_rotation_deg = 10.0;
  o.motion_translation_m = 0.01;
  o.robot_noise_rotation_deg = o.camera_noise_rotation_deg = o.stereo_noise_rotation_deg = noise_deg;
  o.robot_noise_translation_m = o.camera_noise_translation_m = o.stereo_noise_translation_m = noise_mm / 1000.0;
  o.stereo = true;
  o.seed = seed;
  return o;
}

CalibrationOptions trueSigmas(double noise_deg = 0.2, double noise_mm = 0.4) {
  CalibrationOptions o;
  o.refinement.sigmas =
      NoiseSigmas{noise_deg, noise_mm / 1000.0, noise_deg, noise_mm / 1000.0, noise_deg, noise_mm / 1000.0}
          .isotropicCamera();
  o.validation.enabled = false;
  return o;
}

struct Parts {
  std::vector<Eigen::Isometry3d> P, L, R;
};
Parts partsOf(const SampleSet& set) {
  Parts p;
  for (const auto& s : set.samples) {
    p.P.push_back(anchorTParent(set.setup, s.base_T_effector));
    p.L.push_back(s.camera_T_target);
    p.R.push_back(*s.camera_right_T_target);
  }
  return p;
}

}  // namespace

TEST(StereoMotions, FourKindsPerPairAllEqualToTheLeftMotionWithoutNoise) {
  const SyntheticData d = stereoNoiseFree(handeye_ata::Setup::EyeInHand, test::farFromIdentity(), 1);
  const Parts p = partsOf(d.samples);
  const MotionSet stereo = buildStereoMotions(p.P, p.L, p.R, d.left_T_right, MotionOptions());
  const MotionSet mono = buildMotions(p.P, p.L, MotionOptions());
  ASSERT_EQ(stereo.motions.size(), 4 * mono.motions.size());
  EXPECT_EQ(stereo.stats.candidates, 4 * 28);
  int kinds[4] = {0, 0, 0, 0};
  for (size_t k = 0; k < stereo.motions.size(); ++k) {
    const Motion& m = stereo.motions[k];
    const Motion& left = mono.motions[k / 4];
    ++kinds[static_cast<int>(m.kind)];
    EXPECT_EQ(m.i, left.i);
    EXPECT_EQ(m.j, left.j);
    EXPECT_POSE_NEAR(m.A, left.A, 1e-12, 1e-12);
    EXPECT_POSE_NEAR(m.B, left.B, 1e-15, 1e-15);
  }
  for (int k : kinds) EXPECT_EQ(k, 28);
}

TEST(StereoMotions, EachKindIsTheRightProductOfCameraPoses) {
  // Eqs. 22-24 written with Z = right_T_left, checked on noisy data where the four differ.
  SyntheticOptions o = paperStereo(3);
  const SyntheticData d = generateSynthetic(o);
  const Parts p = partsOf(d.samples);
  const Eigen::Isometry3d& Zinv = *d.samples.left_T_right;
  const Eigen::Isometry3d Z = Zinv.inverse();
  MotionOptions mo;
  mo.min_rotation_deg = 0.0;
  const MotionSet s = buildStereoMotions(p.P, p.L, p.R, Zinv, mo);
  for (const auto& m : s.motions) {
    const Eigen::Isometry3d A_L = p.L[m.j] * p.L[m.i].inverse();
    const Eigen::Isometry3d A_R = p.R[m.j] * p.R[m.i].inverse();
    const Eigen::Isometry3d A_LR = p.L[m.j] * p.R[m.i].inverse();
    const Eigen::Isometry3d A_RL = p.R[m.j] * p.L[m.i].inverse();
    Eigen::Isometry3d expected;
    switch (m.kind) {
      case MotionKind::Left:
        expected = A_L;
        break;  // Eq. 19
      case MotionKind::Right:
        expected = Zinv * A_R * Z;
        break;  // Eq. 22
      case MotionKind::LeftRight:
        expected = A_LR * Z;
        break;  // Eq. 23
      case MotionKind::RightLeft:
        expected = Zinv * A_RL;
        break;  // Eq. 24
    }
    EXPECT_POSE_NEAR(m.A, expected, 1e-12, 1e-12);
    EXPECT_POSE_NEAR(m.B, p.P[m.j].inverse() * p.P[m.i], 1e-12, 1e-12);
  }
}

TEST(StereoSolvers, NoiseFreeEveryMethodRecoversTheTransformTo1e9) {
  for (const auto& method : solverNames()) {
    for (auto setup : {handeye_ata::Setup::EyeInHand, handeye_ata::Setup::EyeOnBase}) {
      for (bool far : {false, true}) {
        const Eigen::Isometry3d truth = far ? test::farFromIdentity() : test::nearIdentity();
        for (uint64_t seed : {1, 2}) {
          const SyntheticData d = stereoNoiseFree(setup, truth, seed);
          const Parts p = partsOf(d.samples);
          for (Pairing pairing : {Pairing::All, Pairing::Consecutive}) {
            MotionOptions mo;
            mo.pairing = pairing;
            const auto motions = buildStereoMotions(p.P, p.L, p.R, d.left_T_right, mo).motions;
            SolverOptions so;
            so.ata_tolerance = 1e-10;  // see test_solvers.cpp
            const SolverOutput out = findSolver(method)(motions, so);
            EXPECT_POSE_NEAR(out.camera_T_parent.inverse(), truth, 1e-9, 1e-9)
                << method << " " << toString(setup) << (far ? " far" : " near") << " seed " << seed;
          }
        }
      }
    }
  }
}

TEST(StereoCalibration, NoiseFreeEveryMethodAndRefinementIsExactAndReportsTheRightCamera) {
  for (auto setup : {handeye_ata::Setup::EyeInHand, handeye_ata::Setup::EyeOnBase}) {
    const SyntheticData d = stereoNoiseFree(setup, test::farFromIdentity(), 4);
    for (const auto& m : solverNames()) {
      for (Refinement r : {Refinement::None, Refinement::Motion, Refinement::Pose}) {
        CalibrationOptions o;
        o.method = m;
        o.refine = r;
        o.solver.ata_tolerance = 1e-10;
        o.validation.enabled = false;
        const CalibrationResult res = calibrate(d.samples, o);
        ASSERT_TRUE(res.stereo);
        EXPECT_POSE_NEAR(res.parent_T_camera, d.parent_T_camera, 1e-9, 1e-9) << m << " " << toString(r);
        ASSERT_TRUE(res.parent_T_camera_right.has_value());
        EXPECT_POSE_NEAR(*res.parent_T_camera_right, d.parent_T_camera * d.left_T_right, 1e-9, 1e-9);
        EXPECT_EQ(res.child_frame_right, d.samples.frames.camera_right);
        EXPECT_EQ(res.stereo_extrinsic_source, "samples file");
        EXPECT_LT(res.rms_right_translation_mm, 1e-6);
        EXPECT_EQ(res.residuals_right.size(), 8u);
        EXPECT_EQ(res.motions.used, 4 * 28);
      }
    }
  }
}

TEST(StereoMode, AutoOnAndOff) {
  const SyntheticData d = stereoNoiseFree(handeye_ata::Setup::EyeInHand, test::farFromIdentity(), 5);
  CalibrationOptions o;
  o.validation.enabled = false;
  EXPECT_TRUE(calibrate(d.samples, o).stereo);  // auto: every sample has a right-camera pose
  o.stereo = StereoMode::Off;
  const CalibrationResult off = calibrate(d.samples, o);
  EXPECT_FALSE(off.stereo);
  EXPECT_FALSE(off.parent_T_camera_right.has_value());
  EXPECT_EQ(off.motions.used, 28);

  SampleSet partial = d.samples;
  partial.samples[3].camera_right_T_target.reset();
  o.stereo = StereoMode::Auto;
  const CalibrationResult automatic = calibrate(partial, o);
  EXPECT_FALSE(automatic.stereo);
  EXPECT_TRUE(anyWarning(automatic, "1 of 8 samples have no right-camera pose"));
  o.stereo = StereoMode::On;
  try {
    calibrate(partial, o);
    FAIL() << "stereo on without every right-camera pose must fail";
  } catch (const HandEyeError& e) {
    EXPECT_TRUE(contains(e.what(), "sample 3")) << e.what();
  }
  EXPECT_EQ(parseStereoMode("on"), StereoMode::On);
  EXPECT_THROW(parseStereoMode("both"), HandEyeError);
}

TEST(StereoExtrinsic, EstimatedFromTheSamplesWhenTheFileHasNone) {
  SyntheticOptions so = paperStereo(6);
  so.left_T_right = rig();
  SyntheticData d = generateSynthetic(so);
  d.samples.left_T_right.reset();
  CalibrationOptions o = trueSigmas();
  const CalibrationResult r = calibrate(d.samples, o);
  ASSERT_TRUE(r.stereo);
  EXPECT_EQ(r.stereo_extrinsic_source, "estimated from the samples");
  EXPECT_FALSE(r.stereo_check.has_value());
  ASSERT_TRUE(r.left_T_right.has_value());
  // Ten samples with 0.2 deg / 0.4 mm camera noise: the estimate is within a few tenths of the truth.
  EXPECT_POSE_NEAR(*r.left_T_right, rig(), 0.5 * M_PI / 180.0, 0.002);
  // The robust average ignores a sample whose right camera is wildly off.
  std::vector<Eigen::Isometry3d> per_sample;
  for (int k = 0; k < 9; ++k)
    per_sample.push_back(rig() * makePose(Eigen::Vector3d(1e-4 * k, 0, 0), Eigen::Vector3d(0, 1e-5 * k, 0)));
  per_sample.push_back(makePose(Eigen::Vector3d(0.5, 0, 0), Eigen::Vector3d(0.3, 0, 0)));
  const StereoExtrinsicEstimate e = estimateStereoExtrinsic(per_sample);
  EXPECT_EQ(e.left_out, 1);
  EXPECT_POSE_NEAR(e.left_T_right, rig(), 1e-3, 1e-4);
}

TEST(StereoExtrinsic, AWrongExtrinsicIsDetected) {
  for (uint64_t seed : {10, 11, 12}) {
    SyntheticOptions so = paperStereo(seed);
    SyntheticData d = generateSynthetic(so);
    CalibrationOptions o = trueSigmas();
    o.refine = Refinement::None;
    const CalibrationResult good = calibrate(d.samples, o);
    ASSERT_TRUE(good.stereo_check.has_value());
    EXPECT_TRUE(good.stereo_check->consistent) << "seed " << seed;
    EXPECT_FALSE(anyWarning(good, "stereo extrinsic"));

    // A baseline recorded 5 mm too long and 2 deg off.
    d.samples.left_T_right =
        *d.samples.left_T_right * makePose(Eigen::Vector3d(0, 0.035, 0), Eigen::Vector3d(0.005, 0, 0));
    for (Refinement r : {Refinement::None, Refinement::Pose}) {
      o.refine = r;
      const CalibrationResult bad = calibrate(d.samples, o);
      ASSERT_TRUE(bad.stereo_check.has_value());
      EXPECT_FALSE(bad.stereo_check->consistent);
      EXPECT_NEAR(bad.stereo_check->translation_mm, 5.0, 1.5);
      EXPECT_TRUE(anyWarning(bad, "stereo extrinsic disagrees with the samples")) << "seed " << seed;
      if (r == Refinement::None) {
        // Seen through the wrong extrinsic, the right camera's implied target poses scatter far more.
        EXPECT_GT(bad.rms_right_translation_mm, 2.0 * good.rms_right_translation_mm) << "seed " << seed;
      }
    }
  }
}

TEST(StereoExtrinsic, ACorrectNoisyExtrinsicIsNotFlagged) {
  // The stereo block carries the noise its sigmas state: no false alarm over 30 seeded trials.
  int flagged = 0;
  for (uint64_t seed = 300; seed < 330; ++seed) {
    const SyntheticData d = generateSynthetic(paperStereo(seed, 0.05, 0.2));
    CalibrationOptions o = trueSigmas(0.05, 0.2);
    o.refine = Refinement::None;
    flagged += calibrate(d.samples, o).stereo_check->consistent ? 0 : 1;
  }
  EXPECT_EQ(flagged, 0);
}

TEST(StereoRefinePose, FromAtaLandsWhereItLandsFromTheTruth) {
  for (auto setup : {handeye_ata::Setup::EyeInHand, handeye_ata::Setup::EyeOnBase}) {
    for (uint64_t seed : {21, 22}) {
      SyntheticOptions so = paperStereo(seed);
      so.setup = setup;
      so.motion_rotation_deg = 30.0;
      so.motion_translation_m = 0.1;
      const SyntheticData d = generateSynthetic(so);
      const Parts p = partsOf(d.samples);
      PoseData data;
      data.setup = setup;
      for (const auto& s : d.samples.samples) data.base_T_effector.push_back(s.base_T_effector);
      data.camera_T_target = p.L;
      data.camera_right_T_target = p.R;
      data.left_T_right = d.samples.left_T_right;
      RefineOptions ro = trueSigmas().refinement;
      const auto motions = buildStereoMotions(p.P, p.L, p.R, *d.samples.left_T_right, MotionOptions()).motions;
      const Eigen::Isometry3d ata = solveAta(motions, SolverOptions()).camera_T_parent.inverse();
      const RefineOutput from_ata = refinePose(data, ata, std::nullopt, ro);
      const RefineOutput from_truth = refinePose(data, d.parent_T_camera, d.anchor_T_target, ro);
      EXPECT_POSE_NEAR(from_ata.parent_T_camera, from_truth.parent_T_camera, 1e-7, 1e-8) << toString(setup);
      ASSERT_TRUE(from_ata.left_T_right.has_value());
      EXPECT_POSE_NEAR(*from_ata.left_T_right, *from_truth.left_T_right, 1e-7, 1e-8);
      EXPECT_LT(from_ata.final_cost, from_ata.initial_cost);
    }
  }
}

TEST(StereoUncertainty, ShrinksWithMorePosesAndCoversTheRightCamera) {
  for (Refinement which : {Refinement::Motion, Refinement::Pose}) {
    double previous = 1e9, previous_right = 1e9;
    for (int poses : {6, 12, 24}) {
      SyntheticOptions so = paperStereo(77);
      so.num_poses = poses;
      so.motion_rotation_deg = 20.0;
      const SyntheticData d = generateSynthetic(so);
      CalibrationOptions o = trueSigmas();
      o.refine = which;
      const CalibrationResult r = calibrate(d.samples, o);
      ASSERT_TRUE(r.uncertainty.has_value());
      ASSERT_TRUE(r.uncertainty_right.has_value());
      const double trace = r.uncertainty->covariance.trace(), trace_right = r.uncertainty_right->covariance.trace();
      EXPECT_LT(trace, previous) << poses << " poses, " << toString(which);
      EXPECT_LT(trace_right, previous_right) << poses << " poses, " << toString(which);
      previous = trace;
      previous_right = trace_right;
    }
  }
}

TEST(StereoUncertainty, RightCovarianceFollowsFromTheJointOne) {
  // Propagation through parent_T_camera * left_T_right checked against finite differences of the product.
  const Eigen::Isometry3d H = test::farFromIdentity(), E = rig();
  const double h = 1e-7;
  auto perturb = [](const Eigen::Isometry3d& T, const Vector6d& d) {
    Eigen::Isometry3d out = T;
    out.linear() = expSO3(d.head<3>()) * T.linear();
    out.translation() += d.tail<3>();
    return out;
  };
  auto tangent = [](const Eigen::Isometry3d& a, const Eigen::Isometry3d& b) {  // d with a = perturb(b, d)
    Vector6d d;
    d.head<3>() = logSO3(a.linear() * b.linear().transpose());
    d.tail<3>() = a.translation() - b.translation();
    return d;
  };
  Eigen::Matrix<double, 6, 12> J;
  for (int k = 0; k < 12; ++k) {
    Vector6d d = Vector6d::Zero();
    d(k % 6) = h;
    const Eigen::Isometry3d moved = k < 6 ? perturb(H, d) * E : H * perturb(E, d);
    J.col(k) = tangent(moved, H * E) / h;
  }
  Eigen::Matrix<double, 12, 12> C = Eigen::Matrix<double, 12, 12>::Identity();
  C.topRightCorner<6, 6>() = 0.3 * Matrix6d::Identity();
  C.bottomLeftCorner<6, 6>() = 0.3 * Matrix6d::Identity();
  C.bottomRightCorner<6, 6>() *= 0.5;
  const Matrix6d expected = J * C * J.transpose();
  const Matrix6d got =
      rightHandEyeCovariance(H, E, C.topLeftCorner<6, 6>(), C.topRightCorner<6, 6>(), C.bottomRightCorner<6, 6>());
  EXPECT_LT((got - expected).cwiseAbs().maxCoeff(), 1e-5);
}

TEST(StereoAccuracy, StereoBeatsMonoForAta) {
  // Fig. 5's condition (robot and camera noise, calibrated extrinsic): 40 seeded trials, medians, no
  // refinement (the motion sets alone). Measured: stereo / mono = 0.85 (rotation), 0.87 (translation).
  std::vector<double> mono_r, mono_t, stereo_r, stereo_t;
  for (uint64_t seed = 400; seed < 440; ++seed) {
    SyntheticOptions so = paperStereo(seed);
    so.stereo_noise_rotation_deg = so.stereo_noise_translation_m = 0.0;
    const SyntheticData d = generateSynthetic(so);
    CalibrationOptions o = trueSigmas();
    o.refine = Refinement::None;
    o.outliers.reject = false;
    o.stereo = StereoMode::Off;
    const CalibrationResult m = calibrate(d.samples, o);
    o.stereo = StereoMode::On;
    const CalibrationResult s = calibrate(d.samples, o);
    mono_r.push_back(test::rotationDistance(m.parent_T_camera, d.parent_T_camera));
    mono_t.push_back(test::translationDistance(m.parent_T_camera, d.parent_T_camera));
    stereo_r.push_back(test::rotationDistance(s.parent_T_camera, d.parent_T_camera));
    stereo_t.push_back(test::translationDistance(s.parent_T_camera, d.parent_T_camera));
  }
  EXPECT_LT(median(stereo_r), 0.95 * median(mono_r));
  EXPECT_LT(median(stereo_t), 0.95 * median(mono_t));
}
