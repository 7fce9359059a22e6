// The two Ceres refinements: they lower their cost, keep an exact answer, and the errors-in-variables
// refinement lands on the same minimum from ATA as from the truth.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <array>
#include <functional>
#include <memory>
#include <random>

#include "handeye_ata/core/error.h"
#include "handeye_ata/pipeline/calibration.h"
#include "handeye_ata/solvers/ata.h"
#include "handeye_ata/solvers/ceres_pose.h"
#include "handeye_ata/solvers/pose_costs.h"
#include "handeye_ata/solvers/refine.h"
#include "handeye_ata/solvers/tsai.h"
#include "test_util.h"

using namespace handeye_ata;

namespace {

SyntheticData noisy(handeye_ata::Setup setup, uint64_t seed) {
  return test::noisy(setup, test::farFromIdentity(), seed);
}

PoseData poseData(const SampleSet& set) {
  PoseData p;
  p.setup = set.setup;
  for (const auto& s : set.samples) {
    p.base_T_effector.push_back(s.base_T_effector);
    p.camera_T_target.push_back(s.camera_T_target);
  }
  return p;
}

// The sigmas the data were drawn with, used as they are (no estimate).
RefineOptions trueSigmas() {
  RefineOptions o;
  o.noise.mode = SigmaMode::Fixed;
  o.sigmas.robot_rotation_deg = 0.2;
  o.sigmas.robot_translation_m = 0.0004;
  o.sigmas.camera_rotation_deg = 0.2;
  o.sigmas.camera_translation_m = 0.0004;
  o.sigmas.isotropicCamera();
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

namespace {

// Finite differences of a cost on the manifold against its analytic Jacobian; `refresh` recomputes what the
// cost reads besides its parameters (a corner's prediction) for the blocks given.
void checkJacobians(const ceres::CostFunction& cost, std::vector<ceres_pose::Block> blocks,
                    const std::function<void(const std::vector<ceres_pose::Block>&)>& refresh) {
  ceres_pose::PoseManifold manifold;
  const int nb = static_cast<int>(cost.parameter_block_sizes().size());
  const int rows = cost.num_residuals();
  blocks.resize(static_cast<size_t>(nb));
  auto pointers = [&](const std::vector<ceres_pose::Block>& b) {
    std::vector<const double*> p;
    for (int k = 0; k < nb; ++k) p.push_back(b[static_cast<size_t>(k)].data());
    return p;
  };
  refresh(blocks);
  std::vector<std::array<double, 42>> jac(static_cast<size_t>(nb));
  std::vector<double*> jac_ptr;
  for (auto& j : jac) jac_ptr.push_back(j.data());
  std::vector<double> r(static_cast<size_t>(rows)), rp(r), rm(r);
  ASSERT_TRUE(cost.Evaluate(pointers(blocks).data(), r.data(), jac_ptr.data()));
  for (int b = 0; b < nb; ++b) {
    double P[42];
    manifold.PlusJacobian(blocks[static_cast<size_t>(b)].data(), P);
    const Eigen::MatrixXd J = Eigen::Map<Eigen::Matrix<double, Eigen::Dynamic, 7, Eigen::RowMajor>>(
                                  jac[static_cast<size_t>(b)].data(), rows, 7) *
                              Eigen::Map<Eigen::Matrix<double, 7, 6, Eigen::RowMajor>>(P);
    for (int k = 0; k < 6; ++k) {
      const double h = 1e-6;
      double delta[6] = {0, 0, 0, 0, 0, 0};
      std::vector<ceres_pose::Block> plus = blocks, minus = blocks;
      delta[k] = h;
      manifold.Plus(blocks[static_cast<size_t>(b)].data(), delta, plus[static_cast<size_t>(b)].data());
      delta[k] = -h;
      manifold.Plus(blocks[static_cast<size_t>(b)].data(), delta, minus[static_cast<size_t>(b)].data());
      refresh(plus);
      cost.Evaluate(pointers(plus).data(), rp.data(), nullptr);
      refresh(minus);
      cost.Evaluate(pointers(minus).data(), rm.data(), nullptr);
      for (int i = 0; i < rows; ++i) {
        const double numeric = (rp[static_cast<size_t>(i)] - rm[static_cast<size_t>(i)]) / (2 * h);
        EXPECT_NEAR(J(i, k), numeric, 1e-5 * (1.0 + std::abs(numeric))) << "block " << b << " dir " << k;
      }
    }
  }
  refresh(blocks);
}

}  // namespace

TEST(PoseCosts, AnalyticJacobiansMatchFiniteDifferencesOnTheManifold) {
  std::mt19937_64 rng(11);
  const double scale_r = 1.0 / 0.003, scale_t = 1.0 / 0.0005, scale_c = 0.7;
  const pose_costs::Whitening iso =
      pose_costs::uniformWhitening(&scale_r, NoiseGroup::RobotRotation, &scale_t, NoiseGroup::RobotTranslation);
  Matrix6d A = Matrix6d::Random();
  const Matrix6d covariance = 1e-6 * (A * A.transpose() + Matrix6d::Identity());
  const pose_costs::Whitening full =
      pose_costs::covarianceWhitening(covariance, &scale_c, NoiseGroup::CameraCovariance);
  std::array<double, kNoiseGroups> pnp_scales{};
  for (int g = 0; g < kNoiseGroups; ++g) pnp_scales[static_cast<size_t>(g)] = 100.0 + 50.0 * g;
  auto none = [](const std::vector<ceres_pose::Block>&) {};
  for (auto setup : {handeye_ata::Setup::EyeInHand, handeye_ata::Setup::EyeOnBase}) {
    for (int trial = 0; trial < 5; ++trial) {
      std::vector<ceres_pose::Block> blocks;
      for (int k = 0; k < 4; ++k) blocks.push_back(ceres_pose::toBlock(test::randomPose(rng, 2.5, 0.3)));
      const Eigen::Isometry3d measured = test::randomPose(rng, 2.5, 0.3);
      const pose_costs::Whitening pnp = pose_costs::pnpWhitening(measured, pnp_scales.data());
      for (const pose_costs::Whitening& w : {iso, full, pnp}) {
        std::vector<std::unique_ptr<ceres::CostFunction>> costs;
        costs.emplace_back(pose_costs::measuredPose(measured, w));
        costs.emplace_back(pose_costs::leftCamera(setup, measured, w));
        costs.emplace_back(pose_costs::rightCamera(setup, measured, w));
        for (const auto& cost : costs) checkJacobians(*cost, blocks, none);
      }
    }
  }
}

TEST(PoseCosts, PnpWhiteningPutsEachRowOnItsAxis) {
  // A measured pose off its prediction by a rotation about the target's axes (right) and a translation on the
  // camera's axes: each row is that component over its group's sigma, in the group of that axis.
  std::array<double, kNoiseGroups> scales{};
  scales.fill(1.0);
  scales[static_cast<size_t>(NoiseGroup::CameraRotation)] = 1.0 / 0.004;
  scales[static_cast<size_t>(NoiseGroup::CameraRotationNormal)] = 1.0 / 0.001;
  scales[static_cast<size_t>(NoiseGroup::CameraTranslation)] = 1.0 / 0.0003;
  scales[static_cast<size_t>(NoiseGroup::CameraTranslationAxial)] = 1.0 / 0.002;
  std::mt19937_64 rng(13);
  const Eigen::Isometry3d predicted = test::randomPose(rng, 2.5, 0.3);
  const Eigen::Vector3d w(2e-4, -1e-4, 3e-5), t(-2e-5, 1e-5, 4e-4);  // target axes; camera axes
  Eigen::Isometry3d measured = predicted;
  measured.linear() = predicted.linear() * expSO3(w);
  measured.translation() += t;
  const std::unique_ptr<pose_costs::TangentCost> cost(
      pose_costs::measuredPose(measured, pose_costs::pnpWhitening(measured, scales.data())));
  const ceres_pose::Block block = ceres_pose::toBlock(predicted);
  const double* parameters[] = {block.data()};
  Vector6d r;
  cost->Evaluate(parameters, r.data(), nullptr);
  Vector6d expected;
  expected << w(0) / 0.004, w(1) / 0.004, w(2) / 0.001, t(0) / 0.0003, t(1) / 0.0003, t(2) / 0.002;
  // To first order: what is left is the product of the rotation and the translation (1e-7 m here).
  for (int k = 0; k < 6; ++k) EXPECT_NEAR(r(k), expected(k), 5e-3 * expected.cwiseAbs().maxCoeff()) << "row " << k;
  const NoiseGroup groups[] = {NoiseGroup::CameraRotation,       NoiseGroup::CameraRotation,
                               NoiseGroup::CameraRotationNormal, NoiseGroup::CameraTranslation,
                               NoiseGroup::CameraTranslation,    NoiseGroup::CameraTranslationAxial};
  for (int k = 0; k < 6; ++k) EXPECT_EQ(cost->rowGroup(k), groups[k]) << "row " << k;
}

TEST(PoseCosts, CornerJacobiansMatchFiniteDifferences) {
  std::mt19937_64 rng(12);
  CameraModel camera;
  camera.K << 800, 0, 320, 0, 790, 240, 0, 0, 1;
  camera.D = {-0.2, 0.08, 0.002, -0.001, 0.01};
  const double scale = 2.0;
  for (auto setup : {handeye_ata::Setup::EyeInHand, handeye_ata::Setup::EyeOnBase}) {
    for (bool right : {false, true}) {
      // A target 0.3 m in front of the camera: H, B random, F placed so that the prediction sees it.
      const Eigen::Isometry3d H = test::randomPose(rng, 2.5, 0.1), B = test::randomPose(rng, 2.5, 0.3);
      const Eigen::Isometry3d E = makePose(Eigen::Vector3d(0.01, -0.02, 0.005), Eigen::Vector3d(0.005, 0, 0));
      const Eigen::Isometry3d camera_T_target =
          makePose(Eigen::Vector3d(2.9, 0.1, -0.2), Eigen::Vector3d(0.01, -0.02, 0.3));
      const Eigen::Isometry3d F = anchorTParent(setup, B) * H * camera_T_target;
      std::vector<ceres_pose::Block> blocks = {ceres_pose::toBlock(H), ceres_pose::toBlock(F), ceres_pose::toBlock(B),
                                               ceres_pose::toBlock(E)};
      pose_costs::Prediction prediction;
      auto refresh = [&](const std::vector<ceres_pose::Block>& b) {
        const Eigen::Isometry3d e = ceres_pose::fromBlock(b[3]);
        prediction = pose_costs::predictCamera(setup, ceres_pose::fromBlock(b[0]), ceres_pose::fromBlock(b[1]),
                                               ceres_pose::fromBlock(b[2]), right ? &e : nullptr);
      };
      std::unique_ptr<ceres::CostFunction> cost(pose_costs::corner(
          camera, Eigen::Vector3d(0.03, -0.02, 0.0), Eigen::Vector2d(300, 250), &prediction, right, &scale));
      checkJacobians(*cost, blocks, refresh);
    }
  }
}
