// The next-best pose (pipeline/next_pose.h): its information against the pose refinement's covariance, the
// prediction of one more sample against calibrating with it, the choice of a pose that adds a missing rotation
// axis, and the clear answers to bad requests.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "handeye_ata/core/error.h"
#include "handeye_ata/core/se3.h"
#include "handeye_ata/core/synthetic.h"
#include "handeye_ata/pipeline/calibration.h"
#include "handeye_ata/pipeline/next_pose.h"
#include "handeye_ata/solvers/refine.h"
#include "test_util.h"

namespace handeye_ata {
namespace {

SyntheticOptions noisy(bool stereo, int poses, uint64_t seed) {
  SyntheticOptions o;
  o.num_poses = poses;
  o.motion_rotation_deg = 15.0;
  o.motion_translation_m = 0.05;
  o.robot_noise_rotation_deg = 0.2;
  o.robot_noise_translation_m = 0.0005;
  o.camera_noise_rotation_deg = 0.1;
  o.camera_noise_translation_m = 0.0005;
  o.stereo = stereo;
  o.stereo_noise_rotation_deg = 0.05;
  o.stereo_noise_translation_m = 0.0002;
  o.seed = seed;
  return o;
}

CalibrationOptions poseRefinement() {
  CalibrationOptions o;
  o.validation.enabled = false;
  o.outliers.reject = false;
  return o;
}

void expectSigmasNear(const Matrix6d& a, const Matrix6d& b, double relative) {
  for (int k = 0; k < 6; ++k) {
    EXPECT_NEAR(std::sqrt(a(k, k)), std::sqrt(b(k, k)), relative * std::sqrt(b(k, k))) << "axis " << k;
  }
}

TEST(NextPose, InformationOfTheSamplesIsTheRefinementsCovariance) {
  // Estimated sigmas (the covariance under them) and fixed ones (the covariance scaled by the reduced chi-square).
  for (const auto& [stereo, mode] : {std::pair{false, SigmaMode::Auto}, std::pair{true, SigmaMode::Auto},
                                     std::pair{false, SigmaMode::Fixed}, std::pair{true, SigmaMode::Fixed}}) {
    const SyntheticData d = generateSynthetic(noisy(stereo, 12, 4));
    CalibrationOptions o = poseRefinement();
    o.refinement.noise.mode = mode;
    const CalibrationResult r = calibrate(d.samples, o);
    ASSERT_EQ(r.stereo, stereo);
    ASSERT_TRUE(r.uncertainty);
    const InformationModel model(designStateFromResult(d.samples, r), NextPoseOptions());
    // Linearised at the measured robot poses rather than the refined ones: equal to a fraction of the noise.
    expectSigmasNear(model.handEyeCovariance(model.information()), r.uncertainty->covariance, 0.03);
  }
}

TEST(NextPose, TheInformationWeighsPlainCameraPosesInPnpTerms) {
  // Camera noise 5 times along the optical axis and a third about the target's normal, given as it is: the model's
  // covariance is the refinement's, and the same sigmas taken isotropic (their RMS over the axes) would predict
  // another one.
  SyntheticOptions so = noisy(false, 12, 6);
  so.camera_noise_axial_m = 5.0 * so.camera_noise_translation_m;
  so.camera_noise_normal_deg = so.camera_noise_rotation_deg / 3.0;
  const SyntheticData d = generateSynthetic(so);
  CalibrationOptions o = poseRefinement();
  o.refinement.noise.mode = SigmaMode::Fixed;
  NoiseSigmas& s = o.refinement.sigmas;
  s.robot_rotation_deg = so.robot_noise_rotation_deg;
  s.robot_translation_m = so.robot_noise_translation_m;
  s.camera_rotation_deg = so.camera_noise_rotation_deg;
  s.camera_rotation_normal_deg = *so.camera_noise_normal_deg;
  s.camera_translation_m = so.camera_noise_translation_m;
  s.camera_translation_axial_m = *so.camera_noise_axial_m;
  const CalibrationResult r = calibrate(d.samples, o);
  ASSERT_TRUE(r.uncertainty);
  DesignState state = designStateFromResult(d.samples, r);
  const InformationModel model(state, NextPoseOptions());
  expectSigmasNear(model.handEyeCovariance(model.information()), r.uncertainty->covariance, 0.03);
  state.sigmas.camera_rotation_deg = state.sigmas.camera_rotation_normal_deg = cameraRotationRmsDeg(s);
  state.sigmas.camera_translation_m = state.sigmas.camera_translation_axial_m = cameraTranslationRmsM(s);
  const InformationModel isotropic(state, NextPoseOptions());
  const Matrix6d a = isotropic.handEyeCovariance(isotropic.information()), b = r.uncertainty->covariance;
  double largest = 0.0;
  for (int k = 0; k < 6; ++k) largest = std::max(largest, std::abs(std::sqrt(a(k, k) / b(k, k)) - 1.0));
  EXPECT_GT(largest, 0.1);
}

TEST(NextPose, OneMoreSampleIsPredictedAsCalibratingWithItGives) {
  for (const bool stereo : {false, true}) {
    const SyntheticData d = generateSynthetic(noisy(stereo, 13, 7));
    SampleSet first = d.samples;
    first.samples.pop_back();
    // Fixed sigmas in both runs, so that both informations are under the same noise (estimated sigmas differ from
    // one run to the next).
    CalibrationOptions fixed = poseRefinement();
    fixed.refinement.noise.mode = SigmaMode::Fixed;
    const CalibrationResult before = calibrate(first, fixed);
    DesignState state = designStateFromResult(first, before);
    state.scale = 1.0;  // compare the information alone, not the chi-square of either run
    const InformationModel model(state, NextPoseOptions());
    const Matrix6d predicted = model.handEyeCovariance(
        model.information() + model.sampleInformation(d.samples.samples.back().base_T_effector));
    const CalibrationResult after = calibrate(d.samples, fixed);
    ASSERT_TRUE(after.uncertainty);
    expectSigmasNear(predicted, after.uncertainty->covariance / after.uncertainty->reduced_chi2, 0.05);
    // And it is smaller than before on every axis.
    const Matrix6d now = model.handEyeCovariance(model.information());
    for (int k = 0; k < 6; ++k) EXPECT_LT(predicted(k, k), now(k, k));
  }
}

// Noise-free samples rotating about the effector's z only, from a guess (no calibration is possible yet).
SampleSet aboutOneAxis(const Eigen::Isometry3d& parent_T_camera, const Eigen::Isometry3d& base_T_target) {
  SampleSet set;
  for (double angle : {-20.0, 0.0, 20.0}) {
    Sample s;
    s.base_T_effector = makePose(Eigen::Vector3d(0, 0, angle * kDegToRad), Eigen::Vector3d(0.0, 0.0, 0.0));
    s.camera_T_target = parent_T_camera.inverse() * s.base_T_effector.inverse() * base_T_target;
    set.samples.push_back(s);
  }
  return set;
}

TEST(NextPose, PrefersTheRotationAxisTheSamplesLack) {
  const Eigen::Isometry3d H = makePose(Eigen::Vector3d(0.0, 0.0, 1.5), Eigen::Vector3d(0.002, -0.001, 0.004));
  const Eigen::Isometry3d base_T_target = makePose(Eigen::Vector3d(0.1, 0.0, 0.3), Eigen::Vector3d(0.0, 0.0, 0.15));
  const SampleSet set = aboutOneAxis(H, base_T_target);
  const InformationModel model(designStateFromGuess(set, H, NoiseSigmas(), false), NextPoseOptions());
  std::vector<Candidate> candidates(3);
  candidates[0].base_T_effector = makePose(Eigen::Vector3d(0, 0, 0.7), Eigen::Vector3d::Zero());   // z again
  candidates[1].base_T_effector = makePose(Eigen::Vector3d(0.35, 0, 0), Eigen::Vector3d::Zero());  // about x
  candidates[2].base_T_effector = set.samples[1].base_T_effector;                                  // a repeat
  const Suggestion s = suggestNextPose(model, candidates, std::nullopt);
  EXPECT_EQ(s.index, 1);
  EXPECT_EQ(s.candidates, 3);
  EXPECT_GT(s.gain, 0.3);
  EXPECT_LT(s.equivalent_sigma_after, s.equivalent_sigma_now);
  EXPECT_FALSE(s.goal_reached);  // a guess never reaches the goal
  EXPECT_TRUE(s.more_samples_help);
  // The prior bounds what the samples leave open: the rotation about x and y is the prior's 10 deg at most.
  EXPECT_LE(s.sigma_rotation_deg_now.maxCoeff(), 10.0 + 1e-9);
}

// A revisit of a sampled pose repeats the share revisit_correlation of its error: the information of a set with a pose
// taken twice, the gain the advisor gives a revisit against a new pose, and the count of distinct poses.
TEST(NextPose, ARevisitIsWorthWhatTheRevisitModelSays) {
  const SyntheticData d = generateSynthetic(noisy(true, 8, 11));
  CalibrationOptions fixed = poseRefinement();
  fixed.refinement.noise.mode = SigmaMode::Fixed;
  const CalibrationResult r = calibrate(d.samples, fixed);
  DesignState state = designStateFromResult(d.samples, r);
  state.scale = 1.0;
  const Eigen::Isometry3d taken = d.samples.samples[2].base_T_effector;
  // A pose rotated well beyond the repeatability from every sample.
  const Eigen::Isometry3d fresh = d.samples.samples[5].base_T_effector *
                                  makePose(Eigen::Vector3d(0.15, -0.1, 0.05), Eigen::Vector3d(0.004, 0.0, -0.003));
  // The same set with sample 2 taken again (a second visit of its pose).
  DesignState twice = state;
  twice.samples.push_back(state.samples[2]);
  EXPECT_EQ(distinctPoses(twice.samples, 0.5, 0.5), 8);
  EXPECT_EQ(static_cast<int>(twice.samples.size()), 9);
  auto trace = [](const Matrix6d& C) { return C.trace(); };
  for (const double rho : {0.0, 0.8, 1.0}) {
    NextPoseOptions o;
    o.revisit_correlation = rho;
    const InformationModel model(state, o), with_revisit(twice, o);
    EXPECT_EQ(with_revisit.distinctPoses(), 8);
    // What the model predicts for the revisit is what the set with the revisit has.
    const Matrix6d predicted = model.handEyeCovariance(model.information() + model.candidateInformation(taken));
    // (the camera poses of the candidate are predicted from the estimate, those of the revisit measured)
    expectSigmasNear(predicted, with_revisit.handEyeCovariance(with_revisit.information()), 0.02);
    // 1 / (rho + (1 - rho) / 2) - 1: 1 independent, 0.11 at 0.8, 0 when a revisit repeats the error.
    EXPECT_NEAR(model.revisitWeight(taken), 1.0 / (rho + (1.0 - rho) / 2.0) - 1.0, 1e-9);
    EXPECT_NEAR(model.revisitWeight(fresh), 1.0, 1e-6);
    const double now = trace(model.handEyeCovariance(model.information()));
    const double gain_revisit = 1.0 - predicted.trace() / now;
    const double gain_fresh =
        1.0 - trace(model.handEyeCovariance(model.information() + model.candidateInformation(fresh))) / now;
    if (rho == 1.0) {
      EXPECT_NEAR(gain_revisit, 0.0, 1e-9);
    }
    if (rho > 0.0) {
      EXPECT_LT(gain_revisit, 0.5 * gain_fresh) << "rho " << rho;
    }
    // A candidate near a taken pose (half the repeatability away) is worth between a revisit and a new pose.
    const Eigen::Isometry3d near = taken * makePose(Eigen::Vector3d(0.25 * kDegToRad, 0, 0), Eigen::Vector3d::Zero());
    if (rho > 0.0) {
      EXPECT_GT(model.revisitWeight(near), model.revisitWeight(taken));
      EXPECT_LT(model.revisitWeight(near), 1.0);
    }
  }
  // The advisor picks the new pose over the revisit, and says when its best is a revisit.
  const InformationModel model(state, NextPoseOptions());
  std::vector<Candidate> candidates(2);
  candidates[0].base_T_effector = taken;
  candidates[1].base_T_effector = fresh;
  const Suggestion best = suggestNextPose(model, candidates, std::nullopt);
  EXPECT_EQ(best.index, 1);
  EXPECT_FALSE(best.revisit);
  EXPECT_EQ(best.distinct_poses, 8);
  candidates.pop_back();
  const Suggestion only = suggestNextPose(model, candidates, std::nullopt);
  EXPECT_TRUE(only.revisit);
  EXPECT_LT(only.revisit_weight, 0.2);
  EXPECT_LT(only.gain, best.gain);
  NextPoseOptions bad;
  bad.revisit_correlation = 1.5;
  EXPECT_THROW(InformationModel(state, bad), HandEyeError);
}

// The reported covariance under the same model: every pose visited twice with the same errors (a revisit that repeats
// it all) is no more certain than one visit each; with independent visits (correlation 0) it is sqrt(2) more. On a
// stereo rig the right camera's covariance takes the same widening through the rig.
TEST(NextPose, TheReportedCovarianceCountsARevisitAsTheModelDoes) {
  for (const bool stereo : {false, true}) {
    const SyntheticData d = generateSynthetic(noisy(stereo, 8, 13));
    SampleSet twice = d.samples;
    for (const Sample& sample : d.samples.samples) {
      Sample again = sample;
      again.stamp += 1000.0;
      twice.samples.push_back(again);
    }
    CalibrationOptions o = poseRefinement();
    o.refine = Refinement::Pose;
    o.refinement.noise.mode = SigmaMode::Fixed;
    const CalibrationResult once = calibrate(d.samples, o);
    ASSERT_TRUE(once.uncertainty);
    std::vector<CalibrationResult> results;
    for (const double rho : {0.0, 1.0}) {
      o.revisits.correlation = rho;
      const CalibrationResult r = calibrate(twice, o);
      ASSERT_TRUE(r.uncertainty);
      ASSERT_EQ(r.samples_used, 16);
      ASSERT_EQ(r.uncertainty_right.has_value(), stereo);
      for (int k = 0; k < 3; ++k) {
        // The duplicates leave the residuals as they are; the reduced chi-square changes only by the degrees of
        // freedom.
        const double rotation = r.uncertainty->sigma_rotation_deg(k) / once.uncertainty->sigma_rotation_deg(k);
        const double translation = r.uncertainty->sigma_translation_mm(k) / once.uncertainty->sigma_translation_mm(k);
        const double expected = rho == 1.0 ? 1.0 : std::sqrt(0.5);
        EXPECT_NEAR(rotation, expected, 0.15 * expected) << "rho " << rho << " axis " << k << " stereo " << stereo;
        EXPECT_NEAR(translation, expected, 0.15 * expected) << "rho " << rho << " axis " << k << " stereo " << stereo;
      }
      results.push_back(r);
    }
    if (!stereo) continue;
    // rho 1 against rho 0 (no widening): the right camera's covariance grows by the left's growth through the rig.
    const CalibrationResult &independent = results[0], &repeated = results[1];
    ASSERT_TRUE(repeated.left_T_right);
    const Matrix6d growth = repeated.uncertainty->covariance - independent.uncertainty->covariance;
    const Matrix6d right_growth = repeated.uncertainty_right->covariance - independent.uncertainty_right->covariance;
    const Matrix6d expected_growth = rightHandEyeCovariance(repeated.parent_T_camera, *repeated.left_T_right, growth,
                                                            Matrix6d::Zero(), Matrix6d::Zero());
    EXPECT_GT(growth.trace(), 0.2 * independent.uncertainty->covariance.trace());
    EXPECT_LT((right_growth - expected_growth).norm(), 1e-6 * expected_growth.norm());
    for (int k = 0; k < 3; ++k) {
      EXPECT_GT(repeated.uncertainty_right->sigma_translation_mm(k),
                1.2 * independent.uncertainty_right->sigma_translation_mm(k));
    }
  }
}

// balanced: a pose that halves the translation variance beats one that takes 30 % off the rotation variance, whatever
// the goal's units; a_optimal, whose weights are the goal's, prefers the rotation when rotation is far from its goal.
TEST(NextPose, TheBalancedCriterionWeighsTranslationAsMuchAsRotation) {
  const SyntheticData d = generateSynthetic(noisy(false, 8, 17));
  const CalibrationResult r = calibrate(d.samples, poseRefinement());
  Eigen::Matrix<double, 6, 1> v;
  v << Eigen::Vector3d::Constant(std::pow(0.5 * kDegToRad, 2)), Eigen::Vector3d::Constant(std::pow(0.1e-3, 2));
  const Matrix6d now = v.asDiagonal();
  Matrix6d rotation_better = now, translation_better = now;
  rotation_better.topLeftCorner<3, 3>() *= 0.7;
  translation_better.bottomRightCorner<3, 3>() *= 0.5;
  NextPoseOptions o;  // goal 0.05 deg / 0.1 mm: rotation 10 goals off, translation at its goal
  o.criterion = DesignCriterion::Balanced;
  const InformationModel balanced(designStateFromResult(d.samples, r), o);
  EXPECT_NEAR(balanced.choiceScore(now, now), 1.0, 1e-12);
  EXPECT_NEAR(balanced.choiceScore(translation_better, now), 0.5 * (1.0 + std::sqrt(0.5)), 1e-12);
  EXPECT_LT(balanced.choiceScore(translation_better, now), balanced.choiceScore(rotation_better, now));
  o.criterion = DesignCriterion::AOptimal;
  const InformationModel a_optimal(designStateFromResult(d.samples, r), o);
  EXPECT_GT(a_optimal.choiceScore(translation_better, now), a_optimal.choiceScore(rotation_better, now));
  EXPECT_EQ(parseDesignCriterion("balanced"), DesignCriterion::Balanced);
  EXPECT_EQ(toString(DesignCriterion::Balanced), "balanced");
}

// The correlation of revisits from the data: 1 when every visit of a pose repeats its errors, near 0 when each visit
// draws its own, none with too few revisits.
TEST(NextPose, TheRevisitCorrelationIsEstimatedFromRepeatedVisits) {
  const SyntheticData d = generateSynthetic(noisy(false, 10, 19));
  std::mt19937_64 rng(5);
  std::normal_distribution<double> n(0.0, 1.0);
  auto noise = [&](double rotation_deg, double translation_m) {
    return makePose(Eigen::Vector3d(n(rng), n(rng), n(rng)) * rotation_deg * kDegToRad,
                    Eigen::Vector3d(n(rng), n(rng), n(rng)) * translation_m);
  };
  std::vector<Sample> repeated, fresh;
  for (size_t i = 0; i < d.truth.size(); ++i) {
    for (int visit = 0; visit < 2; ++visit) {
      repeated.push_back(d.samples.samples[i]);
      Sample s = d.truth[i];
      s.base_T_effector = s.base_T_effector * noise(0.05, 0.0001);
      s.camera_T_target = s.camera_T_target * noise(0.1, 0.0003);
      fresh.push_back(s);
    }
  }
  auto estimate = [&](const std::vector<Sample>& samples, int min_revisits) {
    return estimateRevisitCorrelation(Setup::EyeInHand, samples, d.parent_T_camera, d.anchor_T_target, 2.0, 3.0,
                                      min_revisits);
  };
  ASSERT_TRUE(estimate(repeated, 3));
  EXPECT_NEAR(*estimate(repeated, 3), 1.0, 1e-9);
  ASSERT_TRUE(estimate(fresh, 3));
  EXPECT_LT(*estimate(fresh, 3), 0.4);
  EXPECT_FALSE(estimate(fresh, 11));  // 10 revisits only
  EXPECT_FALSE(estimate(std::vector<Sample>(d.samples.samples.begin(), d.samples.samples.end()), 1));  // none

  // The model the calibration's covariance and the advisor take: the estimate where there is one, else the setting.
  RevisitOptions revisits;
  revisits.correlation = 0.3;
  revisits.repeat_rotation_deg = 2.0;
  revisits.repeat_translation_mm = 3.0;
  auto model = [&](const std::vector<Sample>& samples, bool calibrated, bool* estimated) {
    DesignState state;
    state.parent_T_camera = d.parent_T_camera;
    state.anchor_T_target = d.anchor_T_target;
    state.samples = samples;
    return withRevisitModel(NextPoseOptions(), state, revisits, calibrated, estimated);
  };
  bool estimated = false;
  EXPECT_NEAR(model(repeated, true, &estimated).revisit_correlation, 1.0, 1e-9);
  EXPECT_TRUE(estimated);
  EXPECT_LT(model(fresh, true, &estimated).revisit_correlation, 0.4);
  EXPECT_NE(model(fresh, true, &estimated).revisit_correlation, revisits.correlation);
  EXPECT_TRUE(estimated);
  const NextPoseOptions guessed = model(repeated, false, &estimated);  // no calibration places the targets
  EXPECT_EQ(guessed.revisit_correlation, revisits.correlation);
  EXPECT_FALSE(estimated);
  EXPECT_EQ(guessed.repeat_rotation_deg, revisits.repeat_rotation_deg);
  EXPECT_EQ(guessed.repeat_translation_mm, revisits.repeat_translation_mm);
  const std::vector<Sample> once(d.samples.samples.begin(), d.samples.samples.end());
  EXPECT_EQ(model(once, true, &estimated).revisit_correlation, revisits.correlation);
  EXPECT_FALSE(estimated);
}

TEST(NextPose, TheGoalReachedMeansNoMoreSamplesHelp) {
  const SyntheticData d = generateSynthetic(noisy(false, 15, 9));
  const CalibrationResult r = calibrate(d.samples, poseRefinement());
  NextPoseOptions o;
  o.goal_rotation_deg = 5.0;
  o.goal_translation_mm = 50.0;
  const InformationModel model(designStateFromResult(d.samples, r), o);
  std::vector<Candidate> candidates(1);
  candidates[0].base_T_effector =
      d.samples.samples[3].base_T_effector * makePose(Eigen::Vector3d(0.2, 0.1, 0.0), Eigen::Vector3d::Zero());
  const Suggestion s = suggestNextPose(model, candidates, std::nullopt);
  EXPECT_TRUE(s.goal_reached);
  EXPECT_FALSE(s.more_samples_help);
  EXPECT_GT(s.gain, 0.0);
}

TEST(NextPose, BadRequestsAreClearErrors) {
  const Eigen::Isometry3d H = Eigen::Isometry3d::Identity();
  try {
    designStateFromGuess(SampleSet(), H, NoiseSigmas(), false);
    FAIL() << "a suggestion without samples";
  } catch (const HandEyeError& e) {
    EXPECT_NE(std::string(e.what()).find("no sample yet"), std::string::npos) << e.what();
  }
  const Eigen::Isometry3d base_T_target = makePose(Eigen::Vector3d::Zero(), Eigen::Vector3d(0.0, 0.0, 0.15));
  const InformationModel model(designStateFromGuess(aboutOneAxis(H, base_T_target), H, NoiseSigmas(), false),
                               NextPoseOptions());
  EXPECT_THROW(suggestNextPose(model, {}, std::nullopt), HandEyeError);
  // A camera that looks away from the target: no candidate is in view.
  ViewModel view;
  view.left.width = 640;
  view.left.height = 480;
  view.left.K << 500, 0, 320, 0, 500, 240, 0, 0, 1;
  view.target = outlineOf({Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(0.01, 0, 0), Eigen::Vector3d(0, 0.01, 0)});
  std::vector<Candidate> away(2);
  away[0].base_T_effector = makePose(Eigen::Vector3d(M_PI, 0, 0), Eigen::Vector3d::Zero());
  away[1].base_T_effector = makePose(Eigen::Vector3d(0, M_PI, 0), Eigen::Vector3d::Zero());
  try {
    suggestNextPose(model, away, view);
    FAIL() << "candidates out of view were accepted";
  } catch (const HandEyeError& e) {
    EXPECT_NE(std::string(e.what()).find("none of the 2 candidate poses keeps the target in view"), std::string::npos)
        << e.what();
  }
  // The same camera facing the target sees it.
  std::vector<Candidate> facing(1);
  const Suggestion s = suggestNextPose(model, facing, view);
  EXPECT_EQ(s.in_view, 1);
  NextPoseOptions bad;
  bad.goal_rotation_deg = 0.0;
  EXPECT_THROW(InformationModel(designStateFromGuess(aboutOneAxis(H, base_T_target), H, NoiseSigmas(), false), bad),
               HandEyeError);
  NoiseSigmas no_robot;
  no_robot.robot_rotation_deg = 0.0;
  try {
    InformationModel(designStateFromGuess(aboutOneAxis(H, base_T_target), H, no_robot, false), NextPoseOptions());
    FAIL() << "a zero robot sigma was accepted";
  } catch (const HandEyeError& e) {
    EXPECT_STREQ(e.what(), "next pose: sigma robot_rotation_deg must be a positive number");
  }
  EXPECT_THROW(parseDesignCriterion("e_optimal"), HandEyeError);
}

TEST(NextPose, PosesWithoutASampleAreAvoided) {
  const Eigen::Isometry3d H = makePose(Eigen::Vector3d(0.0, 0.0, 1.5), Eigen::Vector3d(0.002, -0.001, 0.004));
  const Eigen::Isometry3d base_T_target = makePose(Eigen::Vector3d(0.1, 0.0, 0.3), Eigen::Vector3d(0.0, 0.0, 0.15));
  const InformationModel model(designStateFromGuess(aboutOneAxis(H, base_T_target), H, NoiseSigmas(), false),
                               NextPoseOptions());
  std::vector<Candidate> candidates(2);
  candidates[0].base_T_effector = makePose(Eigen::Vector3d(0.35, 0, 0), Eigen::Vector3d::Zero());  // the best
  candidates[1].base_T_effector = makePose(Eigen::Vector3d(0, 0.3, 0), Eigen::Vector3d::Zero());
  ASSERT_EQ(suggestNextPose(model, candidates, std::nullopt).index, 0);
  // No sample could be taken close to the best one (within 3 deg and 3 mm): the other is suggested.
  const std::vector<Eigen::Isometry3d> avoid = {candidates[0].base_T_effector *
                                                makePose(Eigen::Vector3d(0.02, 0, 0), Eigen::Vector3d(0.001, 0, 0))};
  const Suggestion s = suggestNextPose(model, candidates, std::nullopt, avoid);
  EXPECT_EQ(s.index, 1);
  EXPECT_EQ(s.avoided, 1);
  // Farther than that from it: not avoided.
  const std::vector<Eigen::Isometry3d> far = {candidates[0].base_T_effector *
                                              makePose(Eigen::Vector3d(0.07, 0, 0), Eigen::Vector3d::Zero())};
  EXPECT_EQ(suggestNextPose(model, candidates, std::nullopt, far).index, 0);
  try {
    suggestNextPose(model, {candidates[0]}, std::nullopt, avoid);
    FAIL() << "an avoided pose was suggested";
  } catch (const HandEyeError& e) {
    EXPECT_NE(std::string(e.what()).find("1 left out near the 1 pose where no sample could be taken"),
              std::string::npos)
        << e.what();
  }
}

TEST(NextPose, BeforeACalibrationTheViewMustHoldWhicheverWayTheGuessIsOff) {
  // A ring of target points face-on 0.2 m ahead, centred, 30 px from the image's top and bottom edges. Turning the
  // effector 60 deg about the optical axis keeps the ring where it is if the guess (camera = effector) is right; with
  // the camera 20 mm off the axis (the default prior's 1-sigma) it moves the ring by about 50 px, out of view.
  CameraModel camera;
  camera.width = 640;
  camera.height = 480;
  camera.K << 500, 0, 320, 0, 500, 240, 0, 0, 1;
  ViewModel view;
  view.left = camera;
  std::vector<Eigen::Vector3d> ring;
  const double radius = (240.0 - 30.0) * 0.2 / 500.0;
  for (int k = 0; k < 16; ++k) ring.emplace_back(radius * std::cos(k * M_PI / 8), radius * std::sin(k * M_PI / 8), 0);
  view.target = outlineOf(ring);
  SampleSet set;
  Sample sample;
  sample.camera_T_target = Eigen::Isometry3d(Eigen::Translation3d(0.0, 0.0, 0.2));
  set.samples.push_back(sample);
  std::vector<Candidate> turned(1);
  turned[0].base_T_effector = makePose(Eigen::Vector3d(0, 0, M_PI / 3), Eigen::Vector3d::Zero());
  const Eigen::Isometry3d H = Eigen::Isometry3d::Identity();
  const InformationModel loose(designStateFromGuess(set, H, NoiseSigmas(), false), NextPoseOptions());
  try {
    suggestNextPose(loose, turned, view);
    FAIL() << "a view that only the guess itself keeps was accepted";
  } catch (const HandEyeError& e) {
    EXPECT_NE(std::string(e.what()).find("whichever way the guess is off"), std::string::npos) << e.what();
  }
  NextPoseOptions tight;  // a guess known to 1 deg and 2 mm
  tight.prior_rotation_deg = 1.0;
  tight.prior_translation_mm = 2.0;
  const InformationModel better(designStateFromGuess(set, H, NoiseSigmas(), false), tight);
  EXPECT_EQ(suggestNextPose(better, turned, view).in_view, 1);
  // After a calibration the estimate alone decides.
  DesignState calibrated = designStateFromGuess(set, H, NoiseSigmas(), false);
  calibrated.from_result = true;
  EXPECT_EQ(suggestNextPose(InformationModel(calibrated, NextPoseOptions()), turned, view).in_view, 1);
}

TEST(NextPose, LookAtCandidatesPointTheCameraAtTheTarget) {
  const Eigen::Isometry3d H = makePose(Eigen::Vector3d(0.0, 0.0, 1.5), Eigen::Vector3d(0.002, -0.001, 0.004));
  const Eigen::Isometry3d base_T_target = makePose(Eigen::Vector3d::Zero(), Eigen::Vector3d(0.0, 0.0, 0.5));
  const InformationModel model(designStateFromGuess(aboutOneAxis(H, base_T_target), H, NoiseSigmas(), false),
                               NextPoseOptions());
  const Eigen::AlignedBox3d box(Eigen::Vector3d(-0.1, -0.1, 0.0), Eigen::Vector3d(0.1, 0.1, 0.2));
  std::mt19937_64 rng(3);
  const auto candidates = sampleLookAtCandidates(model, box, Eigen::Vector3d::Zero(), 50, 5.0, 30.0, rng);
  ASSERT_EQ(candidates.size(), 50u);
  for (const Candidate& c : candidates) {
    const Eigen::Isometry3d base_T_camera = c.base_T_effector * H;
    EXPECT_TRUE(box.contains(base_T_camera.translation()));
    const Eigen::Vector3d sight = (base_T_target.translation() - base_T_camera.translation()).normalized();
    EXPECT_LT(std::acos(std::min(1.0, sight.dot(base_T_camera.linear().col(2)))), 5.0 * kDegToRad + 1e-9);
  }
}

TEST(NextPose, DescribesAMoveAPersonCanFollow) {
  const std::vector<std::string> names = {"yaw", "pitch", "insertion", "roll"};
  const std::vector<bool> prismatic = {false, false, true, false};
  const Eigen::Isometry3d I = Eigen::Isometry3d::Identity();
  EXPECT_EQ(
      describeMove(I, I, {0.0, 0.0, 0.05, 0.0}, {0.0, -8.0 * kDegToRad, 0.055, 30.0 * kDegToRad}, names, prismatic),
      "pitch -8.0 deg, insertion +5.0 mm, roll +30.0 deg");
  EXPECT_EQ(describeMove(I, I, {0.0, 0.0, 0.05, 0.0}, {0.0, 0.0, 0.05, 0.0}, names, prismatic), "stay");
  const Eigen::Isometry3d from = makePose(Eigen::Vector3d(0, 0, M_PI / 2), Eigen::Vector3d(0.1, 0, 0));
  const Eigen::Isometry3d to = from * makePose(Eigen::Vector3d(0, 5.0 * kDegToRad, 0), Eigen::Vector3d(0.012, 0, 0));
  EXPECT_EQ(describeMove(from, to, {}, {}, {}, {}), "x +12.0 mm; about y +5.0 deg");
}

}  // namespace
}  // namespace handeye_ata
