#include "handeye_ata/core/motions.h"

#include <gtest/gtest.h>

#include "handeye_ata/core/error.h"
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
