// Symmetric targets (src/pipeline/symmetry.cpp, turnReading in src/core/types.cpp): samples read with the target
// turned by 180 deg are turned back by the motions, in mono and stereo, eye-in-hand and eye-on-base, with and
// without corners; a set whose motions cannot decide is refused naming its samples.
#include <gtest/gtest.h>

#include <algorithm>
#include <random>

#include "handeye_ata/core/error.h"
#include "handeye_ata/core/synthetic.h"
#include "handeye_ata/pipeline/calibration.h"
#include "handeye_ata/pipeline/symmetry.h"
#include "test_util.h"

using namespace handeye_ata;

namespace {

// The synthetic target grid is centred on the target origin, so the half turn about z maps it onto itself.
Eigen::Isometry3d halfTurn() {
  Eigen::Isometry3d M = Eigen::Isometry3d::Identity();
  M.linear() = Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  return M;
}

SyntheticOptions protocol(uint64_t seed, handeye_ata::Setup setup, bool stereo, bool pixels) {
  SyntheticOptions o;
  o.setup = setup;
  o.num_poses = 20;
  // Eye-on-base turns the target about the base: smaller rotations keep it in front of the camera.
  o.motion_rotation_deg = setup == handeye_ata::Setup::EyeInHand ? 10.0 : 3.0;
  o.motion_translation_m = 0.01;
  o.robot_noise_rotation_deg = o.camera_noise_rotation_deg = o.stereo_noise_rotation_deg = 0.1;
  o.robot_noise_translation_m = o.camera_noise_translation_m = o.stereo_noise_translation_m = 0.0004;
  o.stereo = stereo;
  o.pixels = pixels;
  o.pixel_noise_px = pixels ? 0.3 : 0.0;
  o.seed = seed;
  return o;
}

CalibrationOptions options() {
  CalibrationOptions o;
  o.refinement.sigmas = NoiseSigmas{0.1, 0.0004, 0.1, 0.0004, 0.1, 0.0004}.isotropicCamera();
  o.validation.enabled = false;
  return o;
}

// Every sample marked symmetric; the samples in `wrong` read the other way (the left and, in stereo, the right
// camera), as a detector that picked the other of the two readings would give them.
SampleSet markedWithWrongReadings(const SampleSet& clean, const std::vector<int>& wrong) {
  SampleSet set = clean;
  for (Sample& s : set.samples) s.target_T_turned = halfTurn();
  for (int i : wrong) {
    Sample& s = set.samples[static_cast<size_t>(i)];
    turnReading(set, i, false, &s);
    if (s.camera_right_T_target) turnReading(set, i, true, &s);
  }
  return set;
}

std::vector<int> drawWrong(int n, double fraction, uint64_t seed) {
  std::vector<int> all(static_cast<size_t>(n));
  for (int i = 0; i < n; ++i) all[static_cast<size_t>(i)] = i;
  std::mt19937_64 rng(seed);
  std::shuffle(all.begin(), all.end(), rng);
  std::vector<int> wrong(all.begin(), all.begin() + static_cast<int>(fraction * n + 0.5));
  std::sort(wrong.begin(), wrong.end());
  return wrong;
}

}  // namespace

TEST(TurnReading, TwiceIsTheOriginalAndCornersNameTheTurnedPoints) {
  const SyntheticData d = generateSynthetic(protocol(3, Setup::EyeInHand, true, true));
  SampleSet set = d.samples;
  Sample& s = set.samples[0];
  s.target_T_turned = halfTurn();
  Matrix6d cov = Matrix6d::Identity();
  cov(0, 3) = cov(3, 0) = 0.3;
  cov(2, 4) = cov(4, 2) = -0.2;
  s.camera_covariance = cov;
  const Sample before = s;
  turnReading(set, 0, false, &s);
  EXPECT_LT(test::rotationDistance(s.camera_T_target, before.camera_T_target * halfTurn()), 1e-12);
  // Corner k is still the same pixel, now named by the point it is in the turned frame.
  ASSERT_EQ(s.corner_ids.size(), s.corners.size());
  for (size_t k = 0; k < s.corners.size(); ++k) {
    const Eigen::Vector3d turned = halfTurn().inverse() * set.target_points[k];
    EXPECT_LT((set.target_points[static_cast<size_t>(s.corner_ids[k])] - turned).norm(), 1e-9) << k;
  }
  // The covariance's rotation block turns with the frame's axes; twice is the identity map.
  const Eigen::Matrix3d R = halfTurn().linear();
  EXPECT_LT((s.camera_covariance->topLeftCorner<3, 3>() - R.transpose() * cov.topLeftCorner<3, 3>() * R).norm(), 1e-12);
  turnReading(set, 0, false, &s);
  EXPECT_LT(test::rotationDistance(s.camera_T_target, before.camera_T_target), 1e-12);
  EXPECT_LT((*s.camera_covariance - cov).norm(), 1e-12);
  for (size_t k = 0; k < s.corner_ids.size(); ++k) EXPECT_EQ(s.corner_ids[k], static_cast<int>(k));
  // A turn the target points are not symmetric by is refused, naming the sample.
  Sample& other = set.samples[1];
  Eigen::Isometry3d quarter = Eigen::Isometry3d::Identity();
  quarter.linear() = Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  other.target_T_turned = quarter;
  try {
    turnReading(set, 1, false, &other);
    FAIL() << "a turn off the target points was accepted";
  } catch (const HandEyeError& e) {
    EXPECT_NE(std::string(e.what()).find("sample 1: target point"), std::string::npos) << e.what();
  }
}

TEST(Symmetry, ThirtyPercentWrongReadingsAreAllTurnedBack) {
  // Mono and stereo, eye-in-hand and eye-on-base, poses only and with corners (the reprojection refinement then
  // runs on the turned corner ids): every wrong reading is found, and the calibration is the one of the samples
  // read right.
  for (handeye_ata::Setup setup : {handeye_ata::Setup::EyeInHand, handeye_ata::Setup::EyeOnBase}) {
    for (bool stereo : {false, true}) {
      for (bool pixels : {false, true}) {
        for (uint64_t seed = 1; seed <= 3; ++seed) {
          const std::string what = toString(setup) + (stereo ? " stereo" : " mono") + (pixels ? " corners" : "") +
                                   " seed " + std::to_string(seed);
          SCOPED_TRACE(what);
          const SyntheticData d = generateSynthetic(protocol(seed, setup, stereo, pixels));
          const std::vector<int> wrong = drawWrong(20, 0.3, seed);
          const SampleSet set = markedWithWrongReadings(d.samples, wrong);
          const CalibrationResult clean = calibrate(d.samples, options());
          const CalibrationResult r = calibrate(set, options());
          EXPECT_EQ(r.symmetry.marked, 20) << what;
          EXPECT_EQ(r.symmetry.turned, wrong) << what;
          EXPECT_TRUE(r.symmetry.fits_neither.empty()) << what;
          EXPECT_EQ(r.refine, clean.refine) << what;
          EXPECT_LT(test::rotationDistance(r.parent_T_camera, clean.parent_T_camera), 1e-6) << what;
          EXPECT_LT(test::translationDistance(r.parent_T_camera, clean.parent_T_camera), 1e-7) << what;
          EXPECT_LT(test::rotationDistance(r.parent_T_camera, d.parent_T_camera), 0.5) << what;
        }
      }
    }
  }
}

TEST(Symmetry, UnmarkedSamplesFixTheFrameAndRightReadingsFollowTheRig) {
  // Half the samples of another, asymmetric view (unmarked) fix the target frame: the marked ones read the other
  // way are turned back even when they are most of the marked ones. In stereo, right readings turned alone are
  // set to agree with their left ones, with the extrinsic given and estimated.
  const SyntheticData d = generateSynthetic(protocol(7, Setup::EyeInHand, true, false));
  for (bool given : {true, false}) {
    SampleSet set = d.samples;
    if (!given) set.left_T_right.reset();
    for (int i = 10; i < 20; ++i) set.samples[static_cast<size_t>(i)].target_T_turned = halfTurn();
    const std::vector<int> wrong = {10, 11, 12, 13, 15, 16, 19};
    for (int i : wrong) {
      turnReading(set, i, false, &set.samples[static_cast<size_t>(i)]);
      turnReading(set, i, true, &set.samples[static_cast<size_t>(i)]);
    }
    const std::vector<int> right_only = {14, 16, 18};
    for (int i : right_only) turnReading(set, i, true, &set.samples[static_cast<size_t>(i)]);
    SampleSet clean_set = d.samples;
    if (!given) clean_set.left_T_right.reset();
    const CalibrationResult clean = calibrate(clean_set, options());
    const CalibrationResult r = calibrate(set, options());
    EXPECT_EQ(r.symmetry.marked, 10);
    EXPECT_EQ(r.symmetry.turned_right, right_only) << (given ? "given" : "estimated");
    EXPECT_EQ(r.symmetry.turned, wrong) << (given ? "given" : "estimated");
    EXPECT_LT(test::rotationDistance(r.parent_T_camera, clean.parent_T_camera), 1e-6);
    EXPECT_NE(r.symmetry.note.find("10 of 20 samples"), std::string::npos) << r.symmetry.note;
  }
}

TEST(Symmetry, NothingMarkedChangesNothing) {
  const SyntheticData d = generateSynthetic(protocol(2, Setup::EyeInHand, false, false));
  const CalibrationResult r = calibrate(d.samples, options());
  EXPECT_EQ(r.symmetry.marked, 0);
  EXPECT_TRUE(r.symmetry.turned.empty());
  EXPECT_TRUE(r.symmetry.note.empty());
}

TEST(Symmetry, MotionsThatCannotDecideAreRefusedNamingTheSamples) {
  // Every robot rotation about one axis: no hand-eye transform follows from the motions in any reading, so the
  // readings cannot be chosen. The message names the marked samples.
  SyntheticOptions o = protocol(5, Setup::EyeInHand, false, false);
  o.num_poses = 6;
  SyntheticData d = generateSynthetic(o);
  const Eigen::Isometry3d X = d.parent_T_camera;
  for (int i = 0; i < 6; ++i) {
    Sample& s = d.samples.samples[static_cast<size_t>(i)];
    Eigen::Isometry3d P = Eigen::Isometry3d::Identity();
    P.linear() = Eigen::AngleAxisd(0.2 * i, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    P.translation() = Eigen::Vector3d(0.01 * i, 0.0, 0.3);
    s.base_T_effector = P;
    s.camera_T_target = X.inverse() * P.inverse() * d.anchor_T_target;
    if (i >= 2) s.target_T_turned = halfTurn();
  }
  try {
    calibrate(d.samples, options());
    FAIL() << "readings the motions cannot decide were accepted";
  } catch (const HandEyeError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("cannot decide"), std::string::npos) << m;
    EXPECT_NE(m.find("samples 2, 3, 4, 5"), std::string::npos) << m;
  }
}

TEST(Symmetry, BothReadingsWithinTheNoiseAreRefusedNamingTheSamples) {
  // Enough unmarked samples to fix the target frame and the model, but noise declared so loose about the target's
  // normal (the axis of the half turn: 60 deg) that each marked sample's two readings both agree with the model
  // within the consensus threshold. The motions cannot tell them apart: refused after the re-check, naming exactly
  // the marked samples (not the seed's "no 3 samples agree").
  SyntheticOptions o = protocol(4, Setup::EyeInHand, false, false);
  o.num_poses = 12;
  const SyntheticData d = generateSynthetic(o);
  SampleSet set = d.samples;
  const std::vector<int> marked = {4, 7, 9};
  for (int i : marked) set.samples[static_cast<size_t>(i)].target_T_turned = halfTurn();
  turnReading(set, 7, false, &set.samples[7]);  // one read the other way: neither reading is the nearer by much
  CalibrationOptions opt = options();
  opt.refinement.sigmas.camera_rotation_normal_deg = 60.0;
  try {
    calibrate(set, opt);
    FAIL() << "readings within the noise of each other were accepted";
  } catch (const HandEyeError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("cannot decide the reading of samples 4, 7, 9: both readings"), std::string::npos) << m;
    EXPECT_NE(m.find("agree with the other samples within"), std::string::npos) << m;
    EXPECT_EQ(m.find("no 3 samples agree"), std::string::npos) << m;
  }
  // The same samples with the noise as it is: every reading decided, sample 7 turned back.
  const CalibrationResult r = calibrate(set, options());
  EXPECT_EQ(r.symmetry.marked, 3);
  EXPECT_EQ(r.symmetry.turned, std::vector<int>{7});
  EXPECT_LT(test::rotationDistance(r.parent_T_camera, d.parent_T_camera), 0.5);
}
