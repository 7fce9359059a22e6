#include <gtest/gtest.h>

#include <cmath>
#include <set>

#include "handeye_ata/core/error.h"
#include "handeye_ata/core/motions.h"
#include "test_util.h"

using namespace handeye_ata;

TEST(Motions, PairCounts) {
  EXPECT_EQ(motionPairs(6, Pairing::Consecutive).size(), 5u);
  EXPECT_EQ(motionPairs(6, Pairing::All).size(), 15u);
  EXPECT_TRUE(motionPairs(1, Pairing::All).empty());
  const auto pairs = motionPairs(4, Pairing::All);
  for (const auto& [i, j] : pairs) EXPECT_LT(i, j);
}

TEST(Motions, SatisfyAXEqualsXBForBothSetups) {
  for (handeye_ata::Setup setup : {handeye_ata::Setup::EyeInHand, handeye_ata::Setup::EyeOnBase}) {
    const SyntheticData d = test::noiseFree(setup, test::farFromIdentity());
    const Eigen::Isometry3d X = d.parent_T_camera.inverse();  // camera_T_parent
    const auto motions = test::motionsOf(d.samples);
    ASSERT_EQ(motions.size(), 28u);
    for (const auto& m : motions) {
      EXPECT_LT(((m.A * X).matrix() - (X * m.B).matrix()).cwiseAbs().maxCoeff(), 1e-12) << toString(setup);
    }
  }
}

TEST(Motions, SmallAndNear180RotationsAreLeftOutAndCounted) {
  // Poses rotating about z by 0, 0.5 deg, 90 deg and 269.9 deg (i.e. -90.1): the pairs (0,1) rotate
  // 0.5 deg, (1,3)/(0,3) by about 90, (2,3) by 179.9 deg.
  std::vector<Eigen::Isometry3d> P, C;
  for (double deg : {0.0, 0.5, 90.0, 269.9}) {
    P.push_back(makePose(Eigen::Vector3d(0, 0, deg * M_PI / 180.0), Eigen::Vector3d(0.1 * deg / 90.0, 0, 0)));
    C.push_back(P.back().inverse());  // X = identity, target at the base origin
  }
  MotionOptions o;
  o.pairing = Pairing::All;
  const MotionSet set = buildMotions(P, C, o);
  EXPECT_EQ(set.stats.candidates, 6);
  EXPECT_EQ(set.stats.left_out_small_rotation, 1);  // (0,1)
  EXPECT_EQ(set.stats.left_out_near_180, 1);        // (2,3): 179.9 deg
  EXPECT_EQ(set.stats.used, 4);
  EXPECT_EQ(set.stats.leftOut(), 2);
  EXPECT_EQ(set.motions.size(), 4u);
  o.min_rotation_deg = 0.1;
  o.max_rotation_deg = 179.95;
  EXPECT_EQ(buildMotions(P, C, o).stats.used, 6);
}

TEST(Motions, ParsePairing) {
  EXPECT_EQ(parsePairing("all"), Pairing::All);
  EXPECT_EQ(parsePairing("consecutive"), Pairing::Consecutive);
  EXPECT_THROW(parsePairing("every"), HandEyeError);
}

TEST(Motions, MismatchedListsAreAnError) {
  std::vector<Eigen::Isometry3d> P(3, Eigen::Isometry3d::Identity()), C(2, Eigen::Isometry3d::Identity());
  EXPECT_THROW(buildMotions(P, C, MotionOptions()), HandEyeError);
}

TEST(Motions, AllPairsAboveTheCapAreSpreadOverTheRecording) {
  // 1000 samples: 499500 pairs; a cap of 10000 gives each sample 10 partners at offsets up to n/2 - 1.
  const int n = 1000, cap = 10000;
  int partners = -1;
  const auto pairs = motionPairs(n, Pairing::All, cap, &partners);
  EXPECT_EQ(partners, 10);
  EXPECT_EQ(pairs.size(), 10000u);
  std::set<std::pair<int, int>> unique(pairs.begin(), pairs.end());
  EXPECT_EQ(unique.size(), pairs.size());
  std::vector<int> count(n, 0);
  std::set<int> offsets;
  for (const auto& [i, j] : pairs) {
    ASSERT_LT(i, j);
    ASSERT_GE(i, 0);
    ASSERT_LT(j, n);
    ++count[i];
    ++count[j];
    offsets.insert(std::min(j - i, n - (j - i)));
  }
  for (int c : count) EXPECT_EQ(c, 20);  // every sample in 2 k motions
  EXPECT_EQ(offsets.size(), 10u);
  EXPECT_EQ(*offsets.rbegin(), n / 2 - 1);  // the far end of the recording
  EXPECT_EQ(*offsets.begin(), 50);
  // Below the cap: every pair, and no partners.
  EXPECT_EQ(motionPairs(100, Pairing::All, cap, &partners).size(), 4950u);
  EXPECT_EQ(partners, 0);
  // Odd n, and a cap below n: one partner each at the farthest offset.
  EXPECT_EQ(motionPairs(1001, Pairing::All, 500, &partners).size(), 1001u);
  EXPECT_EQ(partners, 1);
  // Few samples, a tiny cap: still one partner each.
  EXPECT_EQ(motionPairs(10, Pairing::All, 10, &partners).size(), 10u);
  EXPECT_EQ(partners, 1);
}

TEST(Motions, TheMotionSetSaysHowItWasSubsampled) {
  std::vector<Eigen::Isometry3d> P, C;
  for (int k = 0; k < 300; ++k) {
    P.push_back(
        makePose(Eigen::Vector3d(0.3 * std::sin(k), 0.2 * std::cos(1.3 * k), 0.1 * k), Eigen::Vector3d::Zero()));
    C.push_back(P.back().inverse());
  }
  MotionOptions o;
  o.max_pairs = 3000;
  const MotionSet set = buildMotions(P, C, o);
  EXPECT_EQ(set.stats.pairs_possible, 44850);
  EXPECT_EQ(set.stats.pairs_formed, 3000);
  EXPECT_EQ(set.stats.partners, 10);
  EXPECT_EQ(set.stats.candidates, 3000);
  EXPECT_EQ(describeSubsampling(set.stats, o.max_pairs),
            "motions from 3000 of the 44850 sample pairs (more than max_pairs 3000): each sample paired with 10 "
            "others at offsets spread evenly over the recording");
  o.max_pairs = 100000;
  EXPECT_EQ(describeSubsampling(buildMotions(P, C, o).stats, o.max_pairs), "");
}
