// The setup-mistake diagnosis (src/pipeline/diagnosis.cpp): each cause named, with its factor, shift or offset and its
// fix, on samples that have that mistake; nothing on the same samples without it; the answer itself unchanged.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <string>

#include "../common/wobble.h"
#include "handeye_ata/core/error.h"
#include "handeye_ata/core/pairing.h"
#include "handeye_ata/core/rcm_chain.h"
#include "handeye_ata/core/se3.h"
#include "handeye_ata/core/synthetic.h"
#include "handeye_ata/pipeline/calibration.h"
#include "handeye_ata/pipeline/diagnosis.h"
#include "test_util.h"

using namespace handeye_ata;

namespace {

bool contains(const std::string& s, const std::string& part) { return s.find(part) != std::string::npos; }

// One figure of a cause's evidence by name (NaN when it has none).
double figure(const std::vector<Figure>& v, const std::string& name) {
  for (const auto& x : v)
    if (x.first == name) return x.second;
  return std::nan("");
}

// A KUKA-like eye-in-hand session: 15 poses, 25 deg / 0.1 m per axis, target 0.4 m away, noise about the default
// sigmas. The target frame turned so that its z points away from the camera (OpenCV's convention).
SyntheticData session(uint64_t seed, handeye_ata::Setup setup = Setup::EyeInHand, bool stereo = false,
                      double baseline_m = 0.005) {
  SyntheticOptions o;
  o.setup = setup;
  o.num_poses = 15;
  o.motion_rotation_deg = 25.0;
  o.motion_translation_m = 0.1;
  o.target_distance_m = 0.4;
  o.robot_noise_rotation_deg = 0.1;
  o.robot_noise_translation_m = 0.0005;
  o.camera_noise_rotation_deg = 0.1;
  o.camera_noise_translation_m = 0.0005;
  o.stereo = stereo;
  o.left_T_right = makePose(Eigen::Vector3d::Zero(), Eigen::Vector3d(baseline_m, 0.0, 0.0));
  o.stereo_noise_rotation_deg = 0.02;
  o.stereo_noise_translation_m = 0.00005;
  o.seed = seed;
  SyntheticData d = generateSynthetic(o);
  const Eigen::Isometry3d flip = makePose(Eigen::Vector3d(M_PI, 0.0, 0.0), Eigen::Vector3d::Zero());
  for (Sample& s : d.samples.samples) {
    s.camera_T_target = s.camera_T_target * flip;
    if (s.camera_right_T_target) *s.camera_right_T_target = *s.camera_right_T_target * flip;
  }
  return d;
}

CalibrationOptions fast() {
  CalibrationOptions o;
  o.validation.enabled = false;  // the diagnosis cross-validates what it needs itself
  return o;
}

const DiagnosedCause& only(const CalibrationResult& r) {
  EXPECT_EQ(r.diagnosis.causes.size(), 1u) << r.diagnosis.note;
  static const DiagnosedCause none;
  return r.diagnosis.causes.empty() ? none : r.diagnosis.causes.front();
}

bool mentions(const DiagnosedCause& c, const std::string& cause) {
  return c.cause == cause || std::find(c.same_as.begin(), c.same_as.end(), cause) != c.same_as.end();
}

std::string fixes(const DiagnosedCause& c) {
  std::string all;
  for (const auto& f : c.fix) all += f + "\n";
  return all;
}

void scaleCamera(SampleSet* set, double f) {
  for (Sample& s : set->samples) {
    s.camera_T_target.translation() *= f;
    if (s.camera_right_T_target) s.camera_right_T_target->translation() *= f;
  }
}

}  // namespace

TEST(Diagnosis, FindsNothingOnCorrectSessions) {
  for (uint64_t seed = 1; seed <= 6; ++seed) {
    for (const handeye_ata::Setup setup : {Setup::EyeInHand, Setup::EyeOnBase}) {
      const CalibrationResult r = calibrate(session(seed, setup).samples, fast());
      EXPECT_FALSE(r.contradicted()) << seed << ": " << describeDiagnosis(r.diagnosis);
      EXPECT_FALSE(contains(r.diagnostics.verdict, "wrong setup")) << r.diagnostics.verdict;
    }
  }
}

TEST(Diagnosis, ReportsWithoutChangingTheAnswer) {
  SampleSet set = session(2).samples;
  scaleCamera(&set, 1.25);
  CalibrationOptions off = fast();
  off.diagnosis.enabled = false;
  const CalibrationResult with = calibrate(set, fast()), without = calibrate(set, off);
  ASSERT_TRUE(with.contradicted());
  EXPECT_EQ(without.diagnosis.note, "off");
  EXPECT_FALSE(without.contradicted());
  EXPECT_TRUE(with.parent_T_camera.isApprox(without.parent_T_camera, 0.0));
  EXPECT_EQ(with.rms_translation_mm, without.rms_translation_mm);
  EXPECT_TRUE(contains(with.diagnostics.verdict, "wrong setup: target_scale")) << with.diagnostics.verdict;
  ASSERT_FALSE(with.diagnostics.warnings.empty());
  EXPECT_TRUE(contains(with.diagnostics.warnings.front(), "do not use this result"));
}

TEST(Diagnosis, NamesAWrongTargetSizeWithItsFactor) {
  for (const double f : {0.8, 1.25}) {
    SampleSet set = session(3).samples;
    scaleCamera(&set, 1.0 / f);  // the camera translations must be multiplied by f
    const CalibrationResult result = calibrate(set, fast());
    const DiagnosedCause& c = only(result);
    EXPECT_EQ(c.cause, "target_scale") << c.summary;
    ASSERT_TRUE(c.factor && c.factor_sigma);
    EXPECT_NEAR(*c.factor / f, 1.0, 0.03) << *c.factor;
    EXPECT_GT(*c.factor_sigma, 0.0);
    EXPECT_LT(*c.factor_sigma, 0.05 * f);
    EXPECT_TRUE(contains(fixes(c), "square_size")) << fixes(c);
    // The evidence: held-out translation as given and as re-read.
    EXPECT_GT(figure(c.given, "validation_translation_mm"), 2.0 * figure(c.reread, "validation_translation_mm"));
    EXPECT_LT(c.difference_sigmas, -3.0);
  }
}

TEST(Diagnosis, NamesMillimetresAsTranslationUnits) {
  SampleSet set = session(4).samples;
  scaleCamera(&set, 1000.0);
  const CalibrationResult result = calibrate(set, fast());
  const DiagnosedCause& c = only(result);
  EXPECT_EQ(c.cause, "translation_units") << c.summary;
  ASSERT_TRUE(c.factor && c.estimated_factor);
  EXPECT_EQ(*c.factor, 0.001);
  EXPECT_NEAR(*c.estimated_factor / 0.001, 1.0, 0.03);
  EXPECT_TRUE(contains(c.summary, "millimetres")) << c.summary;
  EXPECT_TRUE(contains(fixes(c), "metres")) << fixes(c);
}

TEST(Diagnosis, RefusesTranslationsBeyondAKilometreNamingMillimetres) {
  SampleSet set = session(4).samples;
  set.samples[0].camera_T_target.translation() = Eigen::Vector3d(0.0, 0.0, 1200.0);  // 1.2 m in millimetres
  try {
    calibrate(set, fast());
    ADD_FAILURE() << "no error";
  } catch (const HandEyeError& e) {
    EXPECT_TRUE(contains(e.what(), "millimetres where metres are expected")) << e.what();
  }
}

TEST(Diagnosis, InvertedRobotPosesNameBothReadingsAndTheirFixes) {
  SampleSet set = session(5).samples;
  for (Sample& s : set.samples) s.base_T_effector = s.base_T_effector.inverse();
  const CalibrationResult r = calibrate(set, fast());
  const DiagnosedCause& c = only(r);
  // The camera sees the target in front of it and the camera is nearer the effector than the target to the base:
  // the robot poses are the likeliest culprit, the other setup and inverted camera poses read the samples alike.
  EXPECT_EQ(c.cause, "robot_pose_inverted") << c.summary;
  EXPECT_TRUE(mentions(c, "setup_swapped"));
  EXPECT_TRUE(mentions(c, "camera_pose_inverted"));
  EXPECT_TRUE(contains(fixes(c), "robot_pose_inverted: give the pose of the effector in the robot base")) << fixes(c);
  EXPECT_TRUE(contains(fixes(c), "setup: eye_on_base")) << fixes(c);
  EXPECT_TRUE(contains(fixes(c), "eye_on_hand:=false")) << fixes(c);
  // What the result would be once fixed: the true hand-eye transform.
  ASSERT_TRUE(c.parent_T_camera.has_value());
  EXPECT_POSE_NEAR(*c.parent_T_camera, session(5).parent_T_camera, 0.01, 0.005);
}

TEST(Diagnosis, NamesASwappedSetup) {
  for (const handeye_ata::Setup truth : {Setup::EyeInHand, Setup::EyeOnBase}) {
    SampleSet set = session(6, truth).samples;
    set.setup = truth == Setup::EyeInHand ? Setup::EyeOnBase : Setup::EyeInHand;
    const CalibrationResult result = calibrate(set, fast());
    const DiagnosedCause& c = only(result);
    EXPECT_TRUE(mentions(c, "setup_swapped")) << c.cause << ": " << c.summary;
    EXPECT_TRUE(contains(fixes(c), "setup: " + toString(truth))) << fixes(c);
  }
}

TEST(Diagnosis, NamesInvertedCameraPosesFirstWhenTheTargetWouldBeBehindTheCamera) {
  SampleSet set = session(7).samples;
  for (Sample& s : set.samples) s.camera_T_target = s.camera_T_target.inverse();
  const CalibrationResult result = calibrate(set, fast());
  const DiagnosedCause& c = only(result);
  EXPECT_EQ(c.cause, "camera_pose_inverted") << c.summary;
  EXPECT_TRUE(contains(fixes(c), "target_T_camera") || contains(fixes(c), "pose of the target in the camera"))
      << fixes(c);
}

TEST(Diagnosis, NamesAPairingShiftWithItsDirection) {
  const SampleSet truth = session(8).samples;
  for (const int k : {1, -1}) {
    SampleSet set = truth;
    set.samples.clear();
    const int n = static_cast<int>(truth.samples.size());
    for (int i = 0; i < n; ++i) {
      if (i + k < 0 || i + k >= n) continue;
      Sample s = truth.samples[static_cast<size_t>(i)];
      s.base_T_effector = truth.samples[static_cast<size_t>(i + k)].base_T_effector;  // the wrong partner
      set.samples.push_back(s);
    }
    const CalibrationResult result = calibrate(set, fast());
    const DiagnosedCause& c = only(result);
    EXPECT_EQ(c.cause, "pairing_shift") << c.summary;
    ASSERT_TRUE(c.shift.has_value());
    EXPECT_EQ(*c.shift, -k);
    EXPECT_FALSE(c.samples.empty());  // one sample fewer: the ones re-paired are listed
  }
}

TEST(Diagnosis, NamesSwappedStereoCamerasWithAndWithoutAGivenExtrinsic) {
  for (const bool given : {true, false}) {
    SampleSet set = session(9, Setup::EyeInHand, true).samples;  // the right camera 5 mm along +x
    for (Sample& s : set.samples) std::swap(s.camera_T_target, *s.camera_right_T_target);
    if (!given) set.left_T_right.reset();
    const CalibrationResult r = calibrate(set, fast());
    ASSERT_TRUE(r.contradicted()) << r.diagnosis.note;
    EXPECT_EQ(r.diagnosis.causes.front().cause, "stereo_swapped") << describeDiagnosis(r.diagnosis);
    EXPECT_TRUE(contains(fixes(r.diagnosis.causes.front()), "target_pose_right_topic"));
  }
  // The same rig the right way round: nothing.
  EXPECT_FALSE(calibrate(session(9, Setup::EyeInHand, true).samples, fast()).contradicted());
}

TEST(Diagnosis, FindsTheTimeOffsetOfAMovingStream) {
  // A moving robot and a camera whose stamps are 80 ms late, paired as if they were on time (30 Hz).
  const auto streams = test::record(test::Wobble(), Setup::EyeInHand, 0.08, 100.0, 8.0, 200.0, 30.0, 0.05, 0.2);
  SampleSet set;
  set.setup = Setup::EyeInHand;
  set.samples = pairStreams(streams.robot, streams.camera, 0.0, 0.05);
  const CalibrationResult r = calibrate(set, fast());
  const DiagnosedCause& c = only(r);
  EXPECT_EQ(c.cause, "pairing_shift") << c.summary;
  ASSERT_TRUE(c.time_offset_s.has_value()) << c.summary;
  EXPECT_NEAR(*c.time_offset_s, 0.08, 0.005);
  EXPECT_TRUE(contains(fixes(c), "time_offset_s")) << fixes(c);
  // Paired right, the same stream shows nothing.
  set.samples = pairStreams(streams.robot, streams.camera, 0.08, 0.05);
  EXPECT_FALSE(calibrate(set, fast()).contradicted()) << describeDiagnosis(calibrate(set, fast()).diagnosis);
}

TEST(Diagnosis, SearchesOnlyWhenTheSamplesDisagree) {
  const CalibrationResult clean = calibrate(session(10).samples, fast());
  EXPECT_FALSE(clean.diagnosis.searched) << clean.diagnosis.note;
  EXPECT_LT(clean.diagnosis.noise_units, 3.0);
  SampleSet set = session(10).samples;
  for (Sample& s : set.samples) s.base_T_effector = s.base_T_effector.inverse();
  const CalibrationResult wrong = calibrate(set, fast());
  EXPECT_TRUE(wrong.diagnosis.searched);
  EXPECT_GT(wrong.diagnosis.noise_units, 10.0);
}

namespace {

// An RCM endoscope's stereo session, as the mistakes benchmark's ECM: yaw and pitch within +-10 deg about the remote
// centre, insertion 50-75 mm, roll +-45 deg about the shaft; the stereo camera at the tip (5 mm baseline, given), the
// target 125 mm beyond the centre. Such narrow motions, with an arm's kinematic error (0.5 deg, 2 mm), hardly
// constrain a scale of the camera translations; PnP's sideways error (0.1 mm) hardly blurs the 5 mm baseline.
SyntheticData rcmSession(uint64_t seed, double robot_noise = 1.0) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0), insertion(0.05, 0.075);
  const RcmChain chain;
  SyntheticOptions o;
  for (int i = 0; i < 15; ++i) {
    o.base_T_effector.push_back(chain.forward(
        Vector4d(10.0 * kDegToRad * u(rng), 10.0 * kDegToRad * u(rng), insertion(rng), 45.0 * kDegToRad * u(rng))));
  }
  o.num_poses = 15;
  o.parent_T_camera = makePose(Eigen::Vector3d(0.0, 0.0, M_PI / 2.0), Eigen::Vector3d(0.0025, -0.0015, 0.004));
  Eigen::Isometry3d target = makePose(Eigen::Vector3d(15.0 * kDegToRad, 0.0, 0.0), Eigen::Vector3d(0.0, 0.0, 0.125));
  o.anchor_T_target = target;
  o.stereo = true;
  o.left_T_right = makePose(Eigen::Vector3d::Zero(), Eigen::Vector3d(0.005, 0.0, 0.0));
  o.robot_noise_rotation_deg = 0.5 * robot_noise;
  o.robot_noise_translation_m = 0.002 * robot_noise;
  o.camera_noise_rotation_deg = 0.1;
  o.camera_noise_translation_m = 0.0001;
  o.stereo_noise_rotation_deg = 0.02;
  o.stereo_noise_translation_m = 0.00005;
  o.seed = seed;
  return generateSynthetic(o);
}

// The calibration options with the rig's stereo extrinsic as accurate as the user says it is.
CalibrationOptions stereoPrior() {
  CalibrationOptions o = fast();
  o.refinement.sigmas.stereo_rotation_deg = 0.02;
  o.refinement.sigmas.stereo_translation_m = 0.00005;
  return o;
}

}  // namespace

TEST(Diagnosis, NamesAWrongTargetSizeOnAnRcmStereoRigByItsBaseline) {
  for (uint64_t seed = 1; seed <= 3; ++seed) {
    EXPECT_FALSE(calibrate(rcmSession(seed).samples, stereoPrior()).contradicted()) << seed;
    for (const double f : {0.8, 1.25}) {
      SampleSet set = rcmSession(seed).samples;
      scaleCamera(&set, 1.0 / f);
      const CalibrationResult r = calibrate(set, stereoPrior());
      const DiagnosedCause& c = only(r);
      EXPECT_EQ(c.cause, "target_scale") << seed << " " << f << ": " << r.diagnosis.note;
      ASSERT_TRUE(c.factor.has_value());
      EXPECT_NEAR(*c.factor / f, 1.0, 0.03) << *c.factor;
      // The evidence: the baseline the stereo pairs measure, against the given one.
      EXPECT_NEAR(f * figure(c.given, "stereo_baseline_measured_mm") / figure(c.given, "stereo_baseline_given_mm"), 1.0,
                  0.03);
      EXPECT_NEAR(figure(c.given, "factor_from_baseline"), f, 0.03 * f);
      EXPECT_TRUE(contains(fixes(c), "square_size")) << fixes(c);
      // Without the given extrinsic the motions alone cannot tell (what the baseline adds).
      set.left_T_right.reset();
      const CalibrationResult alone = calibrate(set, stereoPrior());
      EXPECT_FALSE(alone.contradicted()) << describeDiagnosis(alone.diagnosis);
    }
  }
}

TEST(Diagnosis, AGivenBaselineTheMotionsContradictIsNotATargetSize) {
  // Wide motions fix the scale: a given extrinsic whose baseline is 25 % too long is not a target 20 % too small.
  SampleSet set = session(11, Setup::EyeInHand, true, 0.06).samples;
  set.left_T_right->translation() *= 1.25;
  const CalibrationResult r = calibrate(set, stereoPrior());
  for (const DiagnosedCause& c : r.diagnosis.causes) EXPECT_NE(c.cause, "target_scale") << c.summary;
  EXPECT_TRUE(contains(r.diagnosis.note, "the robot's motions contradict it")) << r.diagnosis.note;
}

TEST(Diagnosis, AWrongBaselineOnAnRcmRigIsNamedWithBothReadings) {
  // An RCM's motions with three times the kinematic error cannot tell a wrong baseline from a wrong target size: both
  // readings and both fixes.
  SampleSet set = rcmSession(4, 3.0).samples;
  set.left_T_right->translation() *= 1.25;
  const CalibrationResult r = calibrate(set, stereoPrior());
  const DiagnosedCause& c = only(r);
  EXPECT_EQ(c.cause, "target_scale") << r.diagnosis.note;
  EXPECT_TRUE(contains(c.summary, "the given baseline may be the one wrong")) << c.summary;
  EXPECT_TRUE(contains(fixes(c), "stereo_baseline_m")) << fixes(c);
}

TEST(Verdict, FollowsThePredictedSigmaAgainstTheGoal) {
  NoiseSigmas s;
  // Motions whose axes all lie near one direction (large rolls about the optical axis): the heuristics alone call
  // them poor, but a predicted 1-sigma within the goal is good.
  MotionDiagnostics rolls;
  rolls.axis_spread_deg = 7.8;
  rolls.median_rotation_deg = 40.0;
  rolls.max_rotation_deg = 80.0;
  EXPECT_EQ(motionVerdict(rolls, s).rfind("poor: ", 0), 0u);
  Uncertainty u;
  u.sigma_rotation_deg = Eigen::Vector3d(0.05, 0.12, 0.04);
  u.sigma_translation_mm = Eigen::Vector3d(0.3, 0.4, 0.5);
  const std::string good = motionVerdict(rolls, s, u);
  EXPECT_EQ(good.rfind("good: ", 0), 0u) << good;
  EXPECT_TRUE(contains(good, "meets the goal of 0.5 deg / 2 mm")) << good;
  // Missing the goal: fair within three times it, poor beyond, the motions saying why.
  u.sigma_translation_mm(2) = 3.0;
  const std::string fair = motionVerdict(rolls, s, u);
  EXPECT_EQ(fair.rfind("fair: ", 0), 0u) << fair;
  EXPECT_TRUE(contains(fair, "misses the goal of 0.5 deg / 2 mm (1.5x)")) << fair;
  EXPECT_TRUE(contains(fair, "only one direction")) << fair;
  u.sigma_translation_mm(2) = 7.0;
  EXPECT_EQ(motionVerdict(rolls, s, u).rfind("poor: ", 0), 0u);
  // A tighter goal turns the good one fair; good motions that miss it blame the noise.
  MotionDiagnostics wide = rolls;
  wide.axis_spread_deg = 60.0;
  u.sigma_translation_mm(2) = 0.5;
  const std::string noise = motionVerdict(wide, s, u, AccuracyGoal{0.1, 0.4});
  EXPECT_EQ(noise.rfind("fair: ", 0), 0u) << noise;
  EXPECT_TRUE(contains(noise, "noise limits it")) << noise;
}
