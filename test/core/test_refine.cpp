// The two Ceres refinements: they lower their cost, keep an exact answer, and the errors-in-variables
// refinement lands on the same minimum from ATA as from the truth.
#include "handeye_ata/solvers/refine.h"

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>

#include "handeye_ata/pipeline/calibration.h"

#include "handeye_ata/core/error.h"
#include <memory>

#include "handeye_ata/solvers/ata.h"
#include "handeye_ata/solvers/ceres_pose.h"
#include "handeye_ata/solvers/pose_costs.h"
#include "handeye_ata/solvers/tsai.h"
#include "test_util.h"

using namespace handeye_ata;

namespace {

SyntheticData noisy(handeye_ata::Setup setup, uint64_t seed) { return test::noisy(setup, test::farFromIdentity(), seed); }

PoseData poseData(const SampleSet& set) {
  PoseData p;
  p.setup = set.setup;
  for (const auto& s : set.samples) {
    p.base_T_effector.push_back(s.base_T_effector);
    p.camera_T_target.push_back(s.camera_T_target);
  }
  return p;
}

RefineOptions trueSigmas() {
  RefineOptions o;
  o.sigmas.robot_rotation_deg = 0.2;
  o.sigmas.robot_translation_m = 0.0004;
  o.sigmas.camera_rotation_deg = 0.2;
  o.sigmas.camera_translation_m = 0.0004;
  return o;
}

}  // namespace

TEST(PoseCosts, InverseLeftJacobianInvertsTheLeftJacobian) {
  // Both sides of the series branch (1e-4) and up to near pi.
  for (double angle : {1e-8, 5e-5, 0.99e-4, 1.01e-4, 1e-2, 1.0, 2.5, 3.1}) {
    const Eigen::Vector3d w = Eigen::Vector3d(0.3, -0.8, 0.5).normalized() * angle;
    const Eigen::Matrix3d product = leftJacobianSO3(w) * pose_costs::inverseLeftJacobianSO3(w);
    EXPECT_LT((product - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff(), 1e-10) << "angle " << angle;
  }
}

TEST(RefineMotion, LowersTheCostOfEq18) {
  for (handeye_ata::Setup setup : {handeye_ata::Setup::EyeInHand, handeye_ata::Setup::EyeOnBase}) {
    const SyntheticData d = noisy(setup, 5);
    const auto motions = test::motionsOf(d.samples);
    const Eigen::Isometry3d start = solveTsai(motions, SolverOptions()).camera_T_parent.inverse();
    const RefineOutput out = refineMotion(motions, start, RefineOptions());
    EXPECT_LT(out.final_cost, out.initial_cost);
    EXPECT_GT(out.iterations, 0);
  }
}

TEST(RefinePose, LowersItsCost) {
  for (handeye_ata::Setup setup : {handeye_ata::Setup::EyeInHand, handeye_ata::Setup::EyeOnBase}) {
    const SyntheticData d = noisy(setup, 6);
    const auto motions = test::motionsOf(d.samples);
    const Eigen::Isometry3d start = solveAta(motions, SolverOptions()).camera_T_parent.inverse();
    const RefineOutput out = refinePose(poseData(d.samples), start, std::nullopt, trueSigmas());
    EXPECT_LT(out.final_cost, 0.9 * out.initial_cost) << toString(setup);
    EXPECT_EQ(out.base_T_effector.size(), d.samples.samples.size());
  }
}

TEST(Refine, NoiseFreeDataStaysExact) {
  for (handeye_ata::Setup setup : {handeye_ata::Setup::EyeInHand, handeye_ata::Setup::EyeOnBase}) {
    const SyntheticData d = test::noiseFree(setup, test::farFromIdentity());
    const auto motions = test::motionsOf(d.samples);
    const RefineOutput m = refineMotion(motions, d.parent_T_camera, RefineOptions());
    EXPECT_POSE_NEAR(m.parent_T_camera, d.parent_T_camera, 1e-9, 1e-9);
    const RefineOutput p = refinePose(poseData(d.samples), d.parent_T_camera, std::nullopt, RefineOptions());
    EXPECT_POSE_NEAR(p.parent_T_camera, d.parent_T_camera, 1e-9, 1e-9);
    EXPECT_POSE_NEAR(p.anchor_T_target, d.anchor_T_target, 1e-9, 1e-9);
  }
}

TEST(Refine, NoiseFreeDataIsRecoveredFromAPerturbedStart) {
  for (handeye_ata::Setup setup : {handeye_ata::Setup::EyeInHand, handeye_ata::Setup::EyeOnBase}) {
    const SyntheticData d = test::noiseFree(setup, test::farFromIdentity());
    const Eigen::Isometry3d start =
        d.parent_T_camera * makePose(Eigen::Vector3d(0.02, -0.03, 0.01), Eigen::Vector3d(0.01, 0.005, -0.01));
    const RefineOutput m = refineMotion(test::motionsOf(d.samples), start, RefineOptions());
    EXPECT_POSE_NEAR(m.parent_T_camera, d.parent_T_camera, 1e-9, 1e-9) << toString(setup);
    const RefineOutput p = refinePose(poseData(d.samples), start, std::nullopt, RefineOptions());
    EXPECT_POSE_NEAR(p.parent_T_camera, d.parent_T_camera, 1e-9, 1e-9) << toString(setup);
  }
}

TEST(RefinePose, FromAtaLandsWhereItLandsFromTheTruth) {
  // What makes it the accuracy limit: started from ATA it reaches the minimum it reaches from the ground truth.
  for (handeye_ata::Setup setup : {handeye_ata::Setup::EyeInHand, handeye_ata::Setup::EyeOnBase}) {
    for (uint64_t seed : {7, 8, 9}) {
      const SyntheticData d = noisy(setup, seed);
      const PoseData data = poseData(d.samples);
      const Eigen::Isometry3d ata = solveAta(test::motionsOf(d.samples), SolverOptions()).camera_T_parent.inverse();
      const RefineOutput from_ata = refinePose(data, ata, std::nullopt, trueSigmas());
      const RefineOutput from_truth = refinePose(data, d.parent_T_camera, d.anchor_T_target, trueSigmas());
      EXPECT_POSE_NEAR(from_ata.parent_T_camera, from_truth.parent_T_camera, 1e-7, 1e-8)
          << toString(setup) << " seed " << seed;
      EXPECT_NEAR(from_ata.final_cost, from_truth.final_cost, 1e-6 * from_truth.final_cost);
    }
  }
}

TEST(RefinePose, RejectsBadSigmasAndTooFewSamples) {
  const SyntheticData d = noisy(handeye_ata::Setup::EyeInHand, 10);
  RefineOptions bad = trueSigmas();
  bad.sigmas.camera_translation_m = 0.0;
  EXPECT_THROW(refinePose(poseData(d.samples), d.parent_T_camera, std::nullopt, bad), HandEyeError);
  PoseData two = poseData(d.samples);
  two.base_T_effector.resize(2);
  two.camera_T_target.resize(2);
  EXPECT_THROW(refinePose(two, d.parent_T_camera, std::nullopt, trueSigmas()), HandEyeError);
}

TEST(RefineCovariance, IsSymmetricPositiveAndShrinksWithMorePoses) {
  for (Refinement which : {Refinement::Motion, Refinement::Pose}) {
    double previous = 1e9;
    for (int poses : {6, 12, 24}) {
      SyntheticOptions o;
      o.num_poses = poses;
      o.parent_T_camera = test::farFromIdentity();
      o.robot_noise_rotation_deg = o.camera_noise_rotation_deg = 0.2;
      o.robot_noise_translation_m = o.camera_noise_translation_m = 0.0004;
      o.seed = 77;
      const SyntheticData d = generateSynthetic(o);
      const auto motions = test::motionsOf(d.samples);
      const Eigen::Isometry3d start = solveAta(motions, SolverOptions()).camera_T_parent.inverse();
      const RefineOutput out = which == Refinement::Motion
                                   ? refineMotion(motions, start, trueSigmas())
                                   : refinePose(poseData(d.samples), start, std::nullopt, trueSigmas());
      ASSERT_TRUE(out.covariance.has_value());
      const Matrix6d& C = *out.covariance;
      EXPECT_LT((C - C.transpose()).cwiseAbs().maxCoeff(), 1e-12 * C.cwiseAbs().maxCoeff());
      EXPECT_GT(Eigen::SelfAdjointEigenSolver<Matrix6d>(C).eigenvalues().minCoeff(), 0.0);
      const double trace = C.trace();
      EXPECT_LT(trace, previous) << poses << " poses, refinement " << static_cast<int>(which);
      previous = trace;
    }
  }
}

TEST(RefineCovariance, PoseSigmasMatchTheObservedErrorSpread) {
  // With the true noise sigmas, the predicted 1-sigma per axis matches the spread of the actual error over
  // 60 seeded trials: the covariance is calibrated, not just a number.
  double predicted_r = 0, predicted_t = 0, observed_r = 0, observed_t = 0;
  const int trials = 60;
  for (int k = 0; k < trials; ++k) {
    const SyntheticData d = noisy(handeye_ata::Setup::EyeInHand, 500 + k);
    const Eigen::Isometry3d start = solveAta(test::motionsOf(d.samples), SolverOptions()).camera_T_parent.inverse();
    const RefineOutput out = refinePose(poseData(d.samples), start, std::nullopt, trueSigmas());
    ASSERT_TRUE(out.covariance.has_value());
    predicted_r += out.covariance->topLeftCorner<3, 3>().trace() / 3.0;
    predicted_t += out.covariance->bottomRightCorner<3, 3>().trace() / 3.0;
    observed_r += logSO3(out.parent_T_camera.linear() * d.parent_T_camera.linear().transpose()).squaredNorm() / 3.0;
    observed_t += (out.parent_T_camera.translation() - d.parent_T_camera.translation()).squaredNorm() / 3.0;
  }
  const double ratio_r = std::sqrt(observed_r / predicted_r), ratio_t = std::sqrt(observed_t / predicted_t);
  EXPECT_GT(ratio_r, 0.7);
  EXPECT_LT(ratio_r, 1.4);
  EXPECT_GT(ratio_t, 0.7);
  EXPECT_LT(ratio_t, 1.4);
}

TEST(PoseCosts, AnalyticJacobiansMatchFiniteDifferencesOnTheManifold) {
  std::mt19937_64 rng(11);
  ceres_pose::PoseManifold manifold;
  for (auto setup : {handeye_ata::Setup::EyeInHand, handeye_ata::Setup::EyeOnBase}) {
    for (int trial = 0; trial < 5; ++trial) {
      std::vector<ceres_pose::Block> blocks;
      for (int k = 0; k < 4; ++k) blocks.push_back(ceres_pose::toBlock(test::randomPose(rng, 2.5, 0.3)));
      const Eigen::Isometry3d measured = test::randomPose(rng, 2.5, 0.3);
      std::vector<std::unique_ptr<ceres::CostFunction>> costs;
      costs.emplace_back(pose_costs::measuredPose(measured, 0.003, 0.0005));
      costs.emplace_back(pose_costs::leftCamera(setup, measured, 0.003, 0.0005));
      costs.emplace_back(pose_costs::rightCamera(setup, measured, 0.003, 0.0005));
      for (const auto& cost : costs) {
        const int nb = static_cast<int>(cost->parameter_block_sizes().size());
        std::vector<const double*> params;
        for (int b = 0; b < nb; ++b) params.push_back(blocks[b].data());
        std::vector<std::array<double, 42>> jac(nb);
        std::vector<double*> jac_ptr;
        for (auto& j : jac) jac_ptr.push_back(j.data());
        double r[6];
        ASSERT_TRUE(cost->Evaluate(params.data(), r, jac_ptr.data()));
        for (int b = 0; b < nb; ++b) {
          double P[42];
          manifold.PlusJacobian(blocks[b].data(), P);
          const Eigen::Matrix<double, 6, 6> J = Eigen::Map<Eigen::Matrix<double, 6, 7, Eigen::RowMajor>>(jac[b].data()) *
                                                Eigen::Map<Eigen::Matrix<double, 7, 6, Eigen::RowMajor>>(P);
          for (int k = 0; k < 6; ++k) {
            const double h = 1e-6;
            double delta[6] = {0, 0, 0, 0, 0, 0};
            ceres_pose::Block plus, minus;
            delta[k] = h;
            manifold.Plus(blocks[b].data(), delta, plus.data());
            delta[k] = -h;
            manifold.Plus(blocks[b].data(), delta, minus.data());
            std::vector<const double*> pp = params, pm = params;
            pp[b] = plus.data();
            pm[b] = minus.data();
            double rp[6], rm[6];
            cost->Evaluate(pp.data(), rp, nullptr);
            cost->Evaluate(pm.data(), rm, nullptr);
            for (int i = 0; i < 6; ++i) {
              const double numeric = (rp[i] - rm[i]) / (2 * h);
              EXPECT_NEAR(J(i, k), numeric, 1e-5 * (1.0 + std::abs(numeric))) << "block " << b << " dir " << k;
            }
          }
        }
      }
    }
  }
}
