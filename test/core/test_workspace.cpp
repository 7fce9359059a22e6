// The RCM chain (core/rcm_chain.h), the workspace's candidates (core/workspace.h) and the view test
// (core/visibility.h).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <fstream>

#include "../common/test_paths.h"
#include "handeye_ata/core/error.h"
#include "handeye_ata/core/rcm_chain.h"
#include "handeye_ata/core/se3.h"
#include "handeye_ata/core/visibility.h"
#include "handeye_ata/core/workspace.h"
#include "test_util.h"

namespace handeye_ata {
namespace {

TEST(RcmChain, SimpleConventionIsRxRyTzRz) {
  RcmChain chain;
  const Vector4d q(0.1, -0.2, 0.06, 0.7);
  const Eigen::Isometry3d T = chain.forward(q);
  // The tip at insertion * Rx(yaw) Ry(pitch) z, its z along the shaft, x turned by the roll.
  const Eigen::Vector3d tip =
      0.06 * Eigen::Vector3d(std::sin(-0.2), -std::sin(0.1) * std::cos(-0.2), std::cos(0.1) * std::cos(-0.2));
  EXPECT_LT((T.translation() - tip).norm(), 1e-12);
  EXPECT_LT((T.linear().col(2) - tip.normalized()).norm(), 1e-12);
  const Eigen::Matrix3d expected =
      (Eigen::AngleAxisd(0.1, Eigen::Vector3d::UnitX()) * Eigen::AngleAxisd(-0.2, Eigen::Vector3d::UnitY()) *
       Eigen::AngleAxisd(0.7, Eigen::Vector3d::UnitZ()))
          .toRotationMatrix();
  EXPECT_LT((T.linear() - expected).norm(), 1e-12);
}

TEST(RcmChain, DvrkEcmPivotsAboutItsBaseOrigin) {
  RcmChain chain;
  chain.convention = RcmConvention::DvrkEcm;
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(-0.8, 0.8);
  for (int i = 0; i < 20; ++i) {
    const Vector4d q(u(rng), u(rng), 0.05 + 0.1 * std::abs(u(rng)), u(rng));
    const Eigen::Isometry3d T = chain.forward(q);
    // The tip 0.3829 - 0.3822 m beyond the insertion from the RCM, on the shaft line through the RCM, and the roll
    // turns the tip about that line without moving it.
    EXPECT_NEAR(T.translation().norm(), q(2) + 0.0007, 1e-12);
    EXPECT_LT(T.linear().col(2).cross(T.translation().normalized()).norm(), 1e-12);
    Vector4d rolled = q;
    rolled(3) += 0.5;
    EXPECT_LT((chain.forward(rolled).translation() - T.translation()).norm(), 1e-12);
  }
}

TEST(RcmChain, InverseRecoversTheJointsInBothConventions) {
  for (const RcmConvention convention : {RcmConvention::Simple, RcmConvention::DvrkEcm}) {
    RcmChain chain;
    chain.convention = convention;
    chain.base_T_rcm = makePose(Eigen::Vector3d(0.1, 0.2, -0.3), Eigen::Vector3d(0.01, 0.02, 0.03));
    chain.tip_T_effector = makePose(Eigen::Vector3d(0.0, 0.0, 0.3), Eigen::Vector3d(0.0, 0.0, 0.002));
    std::mt19937_64 rng(11);
    std::uniform_real_distribution<double> u(-0.5, 0.5);
    for (int i = 0; i < 20; ++i) {
      const Vector4d q(u(rng), u(rng), 0.06 + 0.05 * u(rng), 2.0 * u(rng));
      double error = 1.0;
      const Vector4d back = chain.inverse(chain.forward(q), q + Vector4d::Constant(0.05), &error);
      EXPECT_LT((back - q).norm(), 1e-8) << toString(convention);
      EXPECT_LT(error, 1e-10);
    }
  }
  EXPECT_THROW(parseRcmConvention("dvrk"), HandEyeError);
}

TEST(Workspace, TaughtBoxNeedsFourPointsThatEncloseAVolume) {
  try {
    taughtBox({Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(0.1, 0, 0), Eigen::Vector3d(0, 0.1, 0.1)});
    FAIL() << "three points were accepted";
  } catch (const HandEyeError& e) {
    EXPECT_NE(std::string(e.what()).find("3 points; at least 4"), std::string::npos) << e.what();
  }
  EXPECT_THROW(taughtBox({Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(0.1, 0, 0), Eigen::Vector3d(0, 0.1, 0),
                          Eigen::Vector3d(0.1, 0.1, 0)}),
               HandEyeError);  // flat: no volume along z
  const Eigen::AlignedBox3d box = taughtBox({Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(0.1, 0, 0.02),
                                             Eigen::Vector3d(0, 0.1, 0), Eigen::Vector3d(0.05, 0.05, 0.05)});
  EXPECT_LT((box.max() - Eigen::Vector3d(0.1, 0.1, 0.05)).norm(), 1e-12);
}

TEST(Workspace, RcmCandidatesStayWithinTheLimitsAndTheBox) {
  RcmChain chain;
  JointLimits limits;
  limits.lower = Vector4d(-0.2, -0.2, 0.05, -0.8);
  limits.upper = Vector4d(0.2, 0.2, 0.08, 0.8);
  const Eigen::AlignedBox3d box(Eigen::Vector3d(-0.01, -0.01, 0.0), Eigen::Vector3d(0.01, 0.01, 0.1));
  std::mt19937_64 rng(2);
  const std::vector<Candidate> c = sampleRcmCandidates(chain, limits, box, 200, rng);
  ASSERT_GT(c.size(), 50u);
  for (const Candidate& k : c) {
    ASSERT_EQ(k.joints.size(), 4u);
    const Vector4d q(k.joints[0], k.joints[1], k.joints[2], k.joints[3]);
    EXPECT_TRUE(limits.contains(q));
    EXPECT_TRUE(box.contains(k.base_T_effector.translation()));
    EXPECT_POSE_NEAR(chain.forward(q), k.base_T_effector, 1e-12, 1e-12);
  }
  limits.lower(0) = 0.3;
  EXPECT_THROW(sampleRcmCandidates(chain, limits, std::nullopt, 10, rng), HandEyeError);
}

TEST(Workspace, CandidatesFileNamesTheBadEntry) {
  const std::string path = ::testing::TempDir() + "/candidates.yaml";
  {
    std::ofstream f(path);
    f << "poses:\n  - {translation: [0, 0, 0.1], rotation: [0, 0, 0, 1], joints: [0, 0, 0.1, 0]}\n"
      << "  - {translation: [0, 0, 0.1], rotation: [0, 0, 1]}\n";
  }
  try {
    loadCandidatesFile(path);
    FAIL() << "a 3-number rotation was accepted";
  } catch (const HandEyeError& e) {
    EXPECT_NE(std::string(e.what()).find("poses[1]"), std::string::npos) << e.what();
  }
  {
    std::ofstream f(path);
    f << "poses:\n  - {translation: [0, 0, 0.1], rotation: [0, 0, 0, 1], joints: [0, 0, 0.1, 0]}\n";
  }
  const auto c = loadCandidatesFile(path);
  ASSERT_EQ(c.size(), 1u);
  EXPECT_EQ(c[0].joints.size(), 4u);
  std::remove(path.c_str());
}

// The example of docs/file_formats.md is a file the reader takes, with the values it shows.
TEST(Workspace, TheDocumentedFileFormatIsWhatTheReaderReads) {
  std::ifstream doc(handeye_ata::test::packageDir() + "/docs/file_formats.md");
  ASSERT_TRUE(doc.good());
  std::string line, example;
  bool in_section = false, in_block = false;
  while (std::getline(doc, line)) {
    if (line.rfind("## ", 0) == 0) in_section = line.find("Workspace file") != std::string::npos;
    if (!in_section) continue;
    if (line.rfind("```", 0) == 0) {
      if (in_block) break;
      in_block = line == "```yaml";
      continue;
    }
    if (in_block) example += line + "\n";
  }
  ASSERT_FALSE(example.empty()) << "no yaml example under the Workspace file heading";
  const std::string path = ::testing::TempDir() + "/documented_workspace.yaml";
  {
    std::ofstream f(path);
    f << example;
  }
  const auto c = loadCandidatesFile(path);
  ASSERT_EQ(c.size(), 2u);
  EXPECT_NEAR(c[0].base_T_effector.translation().x(), 0.412, 1e-12);
  // [qx, qy, qz, qw]: 90 deg about y.
  EXPECT_NEAR(Eigen::AngleAxisd(c[0].base_T_effector.linear()).angle(), M_PI / 2, 1e-6);
  EXPECT_NEAR((c[0].base_T_effector.linear() * Eigen::Vector3d::UnitZ()).x(), 1.0, 1e-6);
  EXPECT_EQ(c[0].joints, (std::vector<double>{0.10, -0.05, 0.080, 0.30}));
  EXPECT_TRUE(c[1].joints.empty());
  std::remove(path.c_str());
}

TEST(Workspace, MovesAreSplitIntoStepsWithinTheLimit) {
  const auto w = splitMove({0.0, 0.0, 0.05}, {0.25, -0.05, 0.05}, {0.1, 0.1, 0.001});
  ASSERT_EQ(w.size(), 3u);  // 0.25 in steps of at most 0.1
  EXPECT_NEAR(w[0][0], 0.25 / 3, 1e-12);
  EXPECT_EQ(w.back(), (std::vector<double>{0.25, -0.05, 0.05}));
  EXPECT_EQ(splitMove({0.0}, {0.0}, {0.1}).size(), 1u);  // no move: the goal itself
  EXPECT_THROW(splitMove({0.0}, {0.1, 0.2}, {0.1}), HandEyeError);
  EXPECT_THROW(splitMove({0.0}, {0.1}, {0.0}), HandEyeError);
}

TEST(Visibility, MarginAndObliquity) {
  CameraModel cam;
  cam.width = 640;
  cam.height = 480;
  cam.K << 500, 0, 320, 0, 500, 240, 0, 0, 1;
  std::vector<Eigen::Vector3d> points;
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 5; ++c) points.emplace_back(0.01 * c, 0.01 * r, 0.0);
  const TargetOutline outline = outlineOf(points);
  ViewLimits limits;
  // Face-on, centred, 0.2 m away: 0.04 m spans 100 px.
  Eigen::Isometry3d camera_T_target =
      Eigen::Isometry3d(Eigen::Translation3d(-outline.centre + Eigen::Vector3d(0, 0, 0.2)));
  EXPECT_TRUE(targetInView(cam, camera_T_target, outline, limits));
  EXPECT_NEAR(viewObliquity(camera_T_target, outline.centre), 0.0, 1e-12);
  // Shifted until the right edge is 5 px from the image border: outside the 12 px margin.
  Eigen::Isometry3d shifted = camera_T_target;
  shifted.translation().x() += (320.0 - 5.0 - 50.0) * 0.2 / 500.0;
  EXPECT_FALSE(targetInView(cam, shifted, outline, limits));
  limits.margin_px = 2.0;
  EXPECT_TRUE(targetInView(cam, shifted, outline, limits));
  // Tilted 60 deg about the target's x through its centre: beyond the 55 deg obliquity limit, within 65.
  Eigen::Isometry3d tilted = camera_T_target * Eigen::Translation3d(outline.centre) *
                             Eigen::AngleAxisd(60.0 * kDegToRad, Eigen::Vector3d::UnitX()) *
                             Eigen::Translation3d(-outline.centre);
  EXPECT_NEAR(viewObliquity(tilted, outline.centre), 60.0 * kDegToRad, 1e-9);
  EXPECT_FALSE(targetInView(cam, tilted, outline, limits));
  limits.max_obliquity_deg = 65.0;
  EXPECT_TRUE(targetInView(cam, tilted, outline, limits));
  // Behind the camera.
  Eigen::Isometry3d behind = camera_T_target;
  behind.translation().z() = -0.2;
  EXPECT_FALSE(targetInView(cam, behind, outline, limits));
}

}  // namespace
}  // namespace handeye_ata
