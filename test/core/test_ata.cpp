// ATA (Algorithm 1): convergence from any start, the convergence controls, and unit invariance.
#include <gtest/gtest.h>

#include <algorithm>

#include "handeye_ata/solvers/ata.h"
#include "test_util.h"

using namespace handeye_ata;

using test::noisy;

TEST(Ata, ConvergesToTheSameAnswerFromIdentityAndFromEveryOtherMethod) {
  for (bool far : {false, true}) {
    for (uint64_t seed : {11, 12, 13}) {
      const SyntheticData d =
          noisy(handeye_ata::Setup::EyeInHand, far ? test::farFromIdentity() : test::nearIdentity(), seed);
      const auto motions = test::motionsOf(d.samples);
      SolverOptions options;
      options.ata_tolerance = 1e-10;  // tight, so that "the same answer" can be checked tightly
      const SolverOutput from_identity = solveAta(motions, options);
      ASSERT_TRUE(from_identity.converged);
      for (const auto& m : solverNames()) {
        if (m == "ata") continue;
        SolverOptions o = options;
        o.initial_camera_T_parent = findSolver(m)(motions, options).camera_T_parent;
        const SolverOutput from_other = solveAta(motions, o);
        EXPECT_TRUE(from_other.converged) << m;
        EXPECT_POSE_NEAR(from_other.camera_T_parent, from_identity.camera_T_parent, 1e-7, 1e-7)
            << "start " << m << ", seed " << seed << (far ? " far" : " near");
      }
    }
  }
}

TEST(Ata, DefaultToleranceStopsAfterTheConfiguredStableIterations) {
  const SyntheticData d = noisy(handeye_ata::Setup::EyeInHand, test::farFromIdentity(), 21);
  const auto motions = test::motionsOf(d.samples);
  SolverOptions o;
  const SolverOutput a = solveAta(motions, o);
  EXPECT_TRUE(a.converged);
  EXPECT_GE(a.iterations, o.ata_stable_iterations);
  o.ata_stable_iterations = 40;
  const SolverOutput b = solveAta(motions, o);
  EXPECT_EQ(b.iterations, a.iterations + 20);  // each extra stable iteration is one more iteration
  EXPECT_POSE_NEAR(a.camera_T_parent, b.camera_T_parent, 1e-4, 1e-5);
}

TEST(Ata, IterationCapIsReportedAsNotConverged) {
  const SyntheticData d = noisy(handeye_ata::Setup::EyeInHand, test::farFromIdentity(), 22);
  SolverOptions o;
  o.ata_max_iterations = 3;
  const SolverOutput out = solveAta(test::motionsOf(d.samples), o);
  EXPECT_FALSE(out.converged);
  EXPECT_EQ(out.iterations, 3);
}

TEST(Ata, ResultDoesNotDependOnTheLengthUnit) {
  // The same data in metres and in millimetres: the rotation must be identical and the translation
  // scaled by 1000 (the toolbox's unweighted stacking fails this).
  const SyntheticData d = noisy(handeye_ata::Setup::EyeInHand, test::farFromIdentity(), 31);
  auto metres = test::motionsOf(d.samples);
  auto millimetres = metres;
  for (auto& m : millimetres) {
    m.A.translation() *= 1000.0;
    m.B.translation() *= 1000.0;
  }
  for (AtaWeighting weighting : {AtaWeighting::Residual, AtaWeighting::LengthScale}) {
    SolverOptions o;
    o.ata_weighting = weighting;
    const SolverOutput a = solveAta(metres, o);
    const SolverOutput b = solveAta(millimetres, o);
    EXPECT_LT(test::rotationDistance(a.camera_T_parent, b.camera_T_parent), 1e-9);
    EXPECT_LT((a.camera_T_parent.translation() * 1000.0 - b.camera_T_parent.translation()).norm(), 1e-6);
    EXPECT_EQ(a.iterations, b.iterations);
  }
}

TEST(Ata, ResidualWeightingBeatsLengthScaleWeightingOnSmallMotions) {
  // The paper's protocol (10 deg / 10 mm motion range): measured medians 0.65 vs 1.51 deg over 60 trials
  // (the benchmark); here 40 seeded trials.
  std::vector<double> residual, length;
  for (uint64_t seed = 300; seed < 340; ++seed) {
    const auto motions = test::motionsOf(noisy(handeye_ata::Setup::EyeInHand, test::farFromIdentity(), seed).samples);
    const Eigen::Isometry3d truth = test::farFromIdentity().inverse();
    SolverOptions o;
    residual.push_back(test::rotationDistance(solveAta(motions, o).camera_T_parent, truth));
    o.ata_weighting = AtaWeighting::LengthScale;
    length.push_back(test::rotationDistance(solveAta(motions, o).camera_T_parent, truth));
  }
  std::sort(residual.begin(), residual.end());
  std::sort(length.begin(), length.end());
  EXPECT_LT(residual[20], 0.8 * length[20]);
}

TEST(Ata, TwistRowsChangeTheRotation) {
  // Eq. 16 is part of the rotation step: weighting it differently must change the (noisy) answer.
  const SyntheticData d = noisy(handeye_ata::Setup::EyeInHand, test::farFromIdentity(), 41);
  const auto motions = test::motionsOf(d.samples);
  SolverOptions heavy;
  heavy.ata_twist_weight = 10.0;
  const SolverOutput a = solveAta(motions, SolverOptions());
  const SolverOutput b = solveAta(motions, heavy);
  EXPECT_GT(test::rotationDistance(a.camera_T_parent, b.camera_T_parent), 1e-6);
}

TEST(Ata, CameraFarFromTheParentDoesNotLeadToAWrongFixedPoint) {
  // Eye-on-base with the camera 1.5 m from the base and noisy camera rotations (like camodocal's example):
  // a first rotation step that used Eq. 16 at t_X = 0 landed ~175 deg off in 10 of 30 seeds (reproduced by
  // passing the identity as an explicit start); the default start (Eq. 9 first) must not.
  int wrong_default = 0, wrong_explicit_identity = 0;
  for (uint64_t seed = 1; seed <= 30; ++seed) {
    SyntheticOptions o;
    o.setup = handeye_ata::Setup::EyeOnBase;
    o.num_poses = 20;
    o.motion_rotation_deg = 30.0;
    o.motion_translation_m = 0.1;
    o.parent_T_camera = makePose(Eigen::Vector3d(1.2, -2.0, 0.4), Eigen::Vector3d(1.5, 0.0, 0.45));
    o.robot_noise_rotation_deg = 0.5;
    o.camera_noise_rotation_deg = 2.0;
    o.robot_noise_translation_m = 0.001;
    o.camera_noise_translation_m = 0.005;
    o.seed = seed;
    const SyntheticData d = generateSynthetic(o);
    const auto motions = test::motionsOf(d.samples);
    const double e =
        test::rotationDistance(solveAta(motions, SolverOptions()).camera_T_parent.inverse(), d.parent_T_camera);
    SolverOptions identity;
    identity.initial_camera_T_parent = Eigen::Isometry3d::Identity();
    const double e_identity =
        test::rotationDistance(solveAta(motions, identity).camera_T_parent.inverse(), d.parent_T_camera);
    wrong_default += e > 10.0 * M_PI / 180.0 ? 1 : 0;
    wrong_explicit_identity += e_identity > 10.0 * M_PI / 180.0 ? 1 : 0;
  }
  EXPECT_EQ(wrong_default, 0);
  EXPECT_GT(wrong_explicit_identity, 0);  // the case is a real trap, not a harmless one
}
