// Every registered solver recovers X from noise-free data to 1e-9, for both setups, with X near and far
// from the identity.
#include <gtest/gtest.h>

#include "handeye_ata/core/error.h"
#include "handeye_ata/solvers/solver.h"
#include "test_util.h"

using namespace handeye_ata;

namespace {

struct Case {
  std::string method;
  handeye_ata::Setup setup;
  bool far;
};

class NoiseFree : public ::testing::TestWithParam<Case> {};

TEST_P(NoiseFree, RecoversTheTransformTo1e9) {
  const Case c = GetParam();
  const Eigen::Isometry3d truth = c.far ? test::farFromIdentity() : test::nearIdentity();
  for (uint64_t seed : {1, 2, 3}) {
    const SyntheticData d = test::noiseFree(c.setup, truth, 8, seed);
    for (Pairing pairing : {Pairing::All, Pairing::Consecutive}) {
      const auto motions = test::motionsOf(d.samples, pairing);
      // ATA converges linearly (rate up to about 0.7 on these data), so the paper's stopping rule
      // (1e-4 for 20 iterations) can stop ~1e-7 short of the fixed point; exactness is checked with a
      // tight tolerance, and DefaultsStopCloseToTheFixedPoint below pins what the defaults give.
      SolverOptions options;
      options.ata_tolerance = 1e-10;
      const SolverOutput out = findSolver(c.method)(motions, options);
      EXPECT_TRUE(out.converged);
      const Eigen::Isometry3d parent_T_camera = out.camera_T_parent.inverse();
      EXPECT_LT(test::rotationDistance(parent_T_camera, truth), 1e-9) << "seed " << seed;
      EXPECT_LT(test::translationDistance(parent_T_camera, truth), 1e-9) << "seed " << seed;
    }
  }
}

std::vector<Case> allCases() {
  std::vector<Case> cases;
  for (const auto& m : solverNames())
    for (handeye_ata::Setup s : {handeye_ata::Setup::EyeInHand, handeye_ata::Setup::EyeOnBase})
      for (bool far : {false, true}) cases.push_back({m, s, far});
  return cases;
}

INSTANTIATE_TEST_SUITE_P(AllSolvers, NoiseFree, ::testing::ValuesIn(allCases()),
                         [](const ::testing::TestParamInfo<Case>& info) {
                           return info.param.method + "_" + toString(info.param.setup) +
                                  (info.param.far ? "_far" : "_near");
                         });

}  // namespace

TEST(Registry, KnowsEveryMethodAndRejectsOthers) {
  const std::vector<std::string> expected = {"ata", "idq", "tsai", "park", "daniilidis"};
  EXPECT_EQ(solverNames(), expected);
  try {
    findSolver("horaud");
    FAIL() << "no error for an unknown method";
  } catch (const HandEyeError& e) {
    EXPECT_NE(std::string(e.what()).find("horaud"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("daniilidis"), std::string::npos);
  }
}

TEST(Solvers, TooFewMotionsIsAnError) {
  const SyntheticData d = test::noiseFree(handeye_ata::Setup::EyeInHand, test::farFromIdentity(), 2);
  const auto motions = test::motionsOf(d.samples);
  ASSERT_EQ(motions.size(), 1u);
  for (const auto& m : solverNames()) {
    EXPECT_THROW(findSolver(m)(motions, SolverOptions()), HandEyeError) << m;
  }
}

TEST(Solvers, TwoMotionsWithDifferentAxesAreEnough) {
  const SyntheticData d = test::noiseFree(handeye_ata::Setup::EyeInHand, test::farFromIdentity(), 3);
  const auto motions = test::motionsOf(d.samples, Pairing::Consecutive);
  ASSERT_EQ(motions.size(), 2u);
  SolverOptions options;
  options.ata_tolerance = 1e-10;
  for (const auto& m : solverNames()) {
    const SolverOutput out = findSolver(m)(motions, options);
    EXPECT_POSE_NEAR(out.camera_T_parent.inverse(), d.parent_T_camera, 1e-9, 1e-9) << m;
  }
}

TEST(Solvers, AtaDefaultsStopCloseToTheFixedPoint) {
  for (auto setup : {handeye_ata::Setup::EyeInHand, handeye_ata::Setup::EyeOnBase}) {
    for (uint64_t seed : {1, 2, 3}) {
      const SyntheticData d = test::noiseFree(setup, test::farFromIdentity(), 8, seed);
      for (Pairing pairing : {Pairing::All, Pairing::Consecutive}) {
        const SolverOutput out = findSolver("ata")(test::motionsOf(d.samples, pairing), SolverOptions());
        EXPECT_POSE_NEAR(out.camera_T_parent.inverse(), d.parent_T_camera, 1e-6, 1e-6);
      }
    }
  }
}
