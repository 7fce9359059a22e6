// The consensus step (src/core/consensus.cpp) and the robust loss: corrupted samples are found and left
// out, clean data keeps every sample, and the answer with 20 % wrong poses stays close to the clean one.
#include <gtest/gtest.h>

#include <algorithm>

#include "handeye_ata/core/error.h"
#include "handeye_ata/pipeline/calibration.h"
#include "handeye_ata/pipeline/consensus.h"
#include "test_util.h"

using namespace handeye_ata;

namespace {

SyntheticOptions protocol(uint64_t seed, int poses, double motion_deg, double motion_m, bool stereo = false) {
  SyntheticOptions o;
  o.num_poses = poses;
  o.motion_rotation_deg = motion_deg;
  o.motion_translation_m = motion_m;
  o.robot_noise_rotation_deg = o.camera_noise_rotation_deg = o.stereo_noise_rotation_deg = 0.2;
  o.robot_noise_translation_m = o.camera_noise_translation_m = o.stereo_noise_translation_m = 0.0004;
  o.stereo = stereo;
  o.seed = seed;
  return o;
}

CalibrationOptions options() {
  CalibrationOptions o;
  o.refinement.sigmas = NoiseSigmas{0.2, 0.0004, 0.2, 0.0004, 0.2, 0.0004}.isotropicCamera();
  o.validation.enabled = false;
  return o;
}

std::vector<int> rejectedIndices(const CalibrationResult& r) {
  std::vector<int> v;
  for (const auto& x : r.rejected) v.push_back(x.index);
  return v;
}

}  // namespace

TEST(Consensus, TwentyPercentWrongPosesStayWithinTwiceTheCleanError) {
  // The requirement, for mono and stereo: 20 samples, 4 with a wrong robot pose. Medians over 20
  // seeded trials of the error with the corrupted set against the same set before corruption.
  for (bool stereo : {false, true}) {
    std::vector<double> clean_r, clean_t, bad_r, bad_t;
    int exact = 0;
    for (uint64_t seed = 1; seed <= 20; ++seed) {
      SyntheticOptions so = protocol(seed, 20, 10.0, 0.01, stereo);
      const SyntheticData clean = generateSynthetic(so);
      so.corrupted = 4;
      const SyntheticData bad = generateSynthetic(so);
      ASSERT_EQ(bad.corrupted.size(), 4u);
      const CalibrationResult rc = calibrate(clean.samples, options());
      const CalibrationResult rb = calibrate(bad.samples, options());
      EXPECT_TRUE(rc.rejected.empty()) << "seed " << seed;
      exact += rejectedIndices(rb) == bad.corrupted ? 1 : 0;
      EXPECT_EQ(rb.samples_used + static_cast<int>(rb.rejected.size()), 20);
      for (const auto& x : rb.rejected) EXPECT_GT(x.translation_mm + x.rotation_deg, 0.0);
      clean_r.push_back(test::rotationDistance(rc.parent_T_camera, clean.parent_T_camera));
      clean_t.push_back(test::translationDistance(rc.parent_T_camera, clean.parent_T_camera));
      bad_r.push_back(test::rotationDistance(rb.parent_T_camera, clean.parent_T_camera));
      bad_t.push_back(test::translationDistance(rb.parent_T_camera, clean.parent_T_camera));
    }
    EXPECT_GE(exact, 18) << (stereo ? "stereo" : "mono");
    EXPECT_LT(median(bad_r), 2.0 * median(clean_r)) << (stereo ? "stereo" : "mono");
    EXPECT_LT(median(bad_t), 2.0 * median(clean_t)) << (stereo ? "stereo" : "mono");
  }
}

TEST(Consensus, WithoutItTheWrongPosesDoRealDamage) {
  // The same corrupted sets with the step switched off: the error is several times the clean one, so the
  // test above measures the step, not a harmless corruption.
  std::vector<double> clean_t, off_t;
  for (uint64_t seed = 1; seed <= 10; ++seed) {
    SyntheticOptions so = protocol(seed, 20, 10.0, 0.01);
    const SyntheticData clean = generateSynthetic(so);
    so.corrupted = 4;
    const SyntheticData bad = generateSynthetic(so);
    CalibrationOptions o = options();
    clean_t.push_back(test::translationDistance(calibrate(clean.samples, o).parent_T_camera, clean.parent_T_camera));
    o.outliers.reject = false;
    off_t.push_back(test::translationDistance(calibrate(bad.samples, o).parent_T_camera, clean.parent_T_camera));
  }
  EXPECT_GT(median(off_t), 3.0 * median(clean_t));
}

TEST(Consensus, CleanDataKeepsEverySample) {
  // No false rejection over 4 protocols x 2 setups x 25 seeds (paper, wide, many poses, few poses).
  struct P {
    int poses;
    double deg, m;
  };
  int rejected = 0, runs = 0;
  for (const P p : {P{10, 10.0, 0.01}, P{10, 30.0, 0.2}, P{40, 30.0, 0.2}, P{7, 10.0, 0.01}}) {
    for (auto setup : {handeye_ata::Setup::EyeInHand, handeye_ata::Setup::EyeOnBase}) {
      for (uint64_t seed = 1; seed <= 25; ++seed) {
        SyntheticOptions so = protocol(seed, p.poses, p.deg, p.m);
        so.setup = setup;
        const SyntheticData d = generateSynthetic(so);
        std::vector<Eigen::Isometry3d> P, C;
        for (const auto& s : d.samples.samples) {
          P.push_back(anchorTParent(setup, s.base_T_effector));
          C.push_back(s.camera_T_target);
        }
        const Consensus c =
            findConsensus(setup, P, C, {}, options().refinement.sigmas, OutlierOptions(), MotionOptions());
        EXPECT_TRUE(c.applied);
        rejected += static_cast<int>(c.outliers.size());
        ++runs;
      }
    }
  }
  EXPECT_EQ(rejected, 0) << "over " << runs << " clean data sets";
}

TEST(Consensus, CleanDataWithTheRightSigmasRaisesNoDisagreementWarning) {
  for (uint64_t seed = 1; seed <= 10; ++seed) {
    const CalibrationResult r = calibrate(generateSynthetic(protocol(seed, 12, 20.0, 0.05)).samples, options());
    EXPECT_LT(r.consensus_noise_units, 3.0);
    for (const auto& w : r.diagnostics.warnings) EXPECT_EQ(w.find("disagree"), std::string::npos) << w;
  }
}

TEST(Consensus, NoiseUnitsFollowTheCameraNoiseInPnpTerms) {
  // Camera noise 8 times along the optical axis: in units of the true sigmas (PnP's terms) the implied target poses
  // sit about 1.5 units from the truth, as an isotropic noise of the sigmas that describe it would (the median of a
  // 3-vector's norm in its own sigmas); in units of the sideways sigma alone they would look several times too far.
  for (auto setup : {handeye_ata::Setup::EyeInHand, handeye_ata::Setup::EyeOnBase}) {
    SyntheticOptions so = protocol(7, 40, 20.0, 0.1);
    so.setup = setup;
    so.robot_noise_rotation_deg = 0.01;
    so.robot_noise_translation_m = 0.00005;
    so.camera_noise_rotation_deg = 0.2;
    so.camera_noise_normal_deg = 0.05;
    so.camera_noise_translation_m = 0.0002;
    so.camera_noise_axial_m = 0.0016;
    const SyntheticData d = generateSynthetic(so);
    NoiseSigmas truth;
    truth.robot_rotation_deg = so.robot_noise_rotation_deg;
    truth.robot_translation_m = so.robot_noise_translation_m;
    truth.camera_rotation_deg = so.camera_noise_rotation_deg;
    truth.camera_rotation_normal_deg = *so.camera_noise_normal_deg;
    truth.camera_translation_m = so.camera_noise_translation_m;
    truth.camera_translation_axial_m = *so.camera_noise_axial_m;
    std::vector<int> all(40);
    for (int i = 0; i < 40; ++i) all[static_cast<size_t>(i)] = i;
    const double units = medianNoiseUnits(d.samples, all, d.parent_T_camera, d.anchor_T_target, truth);
    EXPECT_GT(units, 1.1);
    EXPECT_LT(units, 2.2);
    NoiseSigmas sideways = truth;
    sideways.isotropicCamera();
    EXPECT_GT(medianNoiseUnits(d.samples, all, d.parent_T_camera, d.anchor_T_target, sideways), 3.0);
    // Clean samples of that noise keep every sample with the true sigmas.
    std::vector<Eigen::Isometry3d> P, C;
    for (const auto& s : d.samples.samples) {
      P.push_back(anchorTParent(setup, s.base_T_effector));
      C.push_back(s.camera_T_target);
    }
    EXPECT_TRUE(findConsensus(setup, P, C, {}, truth, OutlierOptions(), MotionOptions()).outliers.empty());
  }
}

TEST(Consensus, NoiseFreeDataIsNeverSplit) {
  const SyntheticData d = test::noiseFree(handeye_ata::Setup::EyeInHand, test::farFromIdentity(), 12);
  const CalibrationResult r = calibrate(d.samples, CalibrationOptions());
  EXPECT_TRUE(r.rejected.empty());
  EXPECT_EQ(r.samples_used, 12);
}

TEST(Consensus, AWrongRightCameraPoseIsFound) {
  SyntheticData d = generateSynthetic(protocol(5, 12, 10.0, 0.01, true));
  d.samples.samples[7].camera_right_T_target =
      *d.samples.samples[7].camera_right_T_target * makePose(Eigen::Vector3d(0.1, 0, 0), Eigen::Vector3d(0, 0.02, 0));
  const CalibrationResult r = calibrate(d.samples, options());
  EXPECT_EQ(rejectedIndices(r), std::vector<int>{7});
}

TEST(Consensus, NoMajorityMeansNothingIsRejected) {
  // 6 of 10 samples wrong: there is no consensus to trust, and the step says so instead of guessing.
  SyntheticOptions so = protocol(8, 10, 10.0, 0.01);
  so.corrupted = 6;
  const SyntheticData d = generateSynthetic(so);
  const CalibrationResult r = calibrate(d.samples, options());
  // With most samples wrong, the least-median model's median distance is a wrong one's, so no sample stands
  // out from it: nothing is rejected, every sample is used, and the result warns that they disagree far
  // beyond their sigmas.
  EXPECT_TRUE(r.rejected.empty()) << r.rejected.size() << " rejected; note: " << r.consensus_note;
  EXPECT_EQ(r.samples_used, 10);
  bool warned = false;
  for (const auto& w : r.diagnostics.warnings) warned |= w.find("disagree with each other") != std::string::npos;
  EXPECT_TRUE(warned) << "the result must say that the samples disagree";
}

TEST(Consensus, TooFewSamplesSkipTheStep) {
  const SyntheticData d = generateSynthetic(protocol(9, 5, 10.0, 0.01));
  const CalibrationResult r = calibrate(d.samples, options());
  EXPECT_TRUE(r.rejected.empty());
  EXPECT_NE(r.consensus_note.find("too few"), std::string::npos) << r.consensus_note;
}

TEST(RobustLoss, BoundsThePullOfAnOutlierWithoutTheConsensusStep) {
  // Consensus off, one wrong robot pose in 15: Huber and Cauchy in the pose refinement land closer to the
  // truth than least squares (medians over 15 seeded trials).
  std::vector<double> none_t, huber_t, cauchy_t;
  for (uint64_t seed = 30; seed < 45; ++seed) {
    SyntheticOptions so = protocol(seed, 15, 20.0, 0.05);
    so.corrupted = 1;
    const SyntheticData d = generateSynthetic(so);
    CalibrationOptions o = options();
    o.outliers.reject = false;
    // The loss is under test, not the camera's noise model: one sigma per kind, as the data were drawn (the PnP
    // groups give a wrong sample's pull other rows to go into, and least squares lands 20 % closer with them).
    o.refinement.noise.camera_model = CameraNoiseModel::Isotropic;
    o.refinement.loss = RobustLoss::None;
    none_t.push_back(test::translationDistance(calibrate(d.samples, o).parent_T_camera, d.parent_T_camera));
    o.refinement.loss = RobustLoss::Huber;
    huber_t.push_back(test::translationDistance(calibrate(d.samples, o).parent_T_camera, d.parent_T_camera));
    o.refinement.loss = RobustLoss::Cauchy;
    cauchy_t.push_back(test::translationDistance(calibrate(d.samples, o).parent_T_camera, d.parent_T_camera));
  }
  EXPECT_LT(median(huber_t), 0.8 * median(none_t));
  EXPECT_LT(median(cauchy_t), 0.8 * median(none_t));
  EXPECT_EQ(parseRobustLoss("huber"), RobustLoss::Huber);
  EXPECT_THROW(parseRobustLoss("tukey"), HandEyeError);
}

TEST(RobustLoss, LeavesCleanNoiseFreeDataExact) {
  const SyntheticData d = test::noiseFree(handeye_ata::Setup::EyeOnBase, test::farFromIdentity());
  for (Refinement r : {Refinement::Motion, Refinement::Pose}) {
    for (RobustLoss loss : {RobustLoss::Huber, RobustLoss::Cauchy}) {
      CalibrationOptions o;
      o.refine = r;
      o.refinement.loss = loss;
      o.solver.ata_tolerance = 1e-10;
      EXPECT_POSE_NEAR(calibrate(d.samples, o).parent_T_camera, d.parent_T_camera, 1e-9, 1e-9);
    }
  }
}
