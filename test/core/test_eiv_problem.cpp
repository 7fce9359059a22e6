// The errors-in-variables problem's own statistics (src/solvers/eiv_problem.cpp): its covariance is Ceres'
// covariance, and its variance components recover the sigmas the data were drawn with where the data can
// tell them apart, and say where they cannot.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <memory>

#include "handeye_ata/core/synthetic.h"
#include "handeye_ata/solvers/ata.h"
#include "handeye_ata/solvers/eiv_problem.h"
#include "handeye_ata/solvers/refine.h"
#include "test_util.h"

using namespace handeye_ata;

namespace {

SyntheticOptions wide(bool stereo, int poses, uint64_t seed) {
  SyntheticOptions o;
  o.num_poses = poses;
  o.motion_rotation_deg = 30.0;
  o.motion_translation_m = 0.1;
  o.parent_T_camera = test::farFromIdentity();
  o.robot_noise_rotation_deg = 0.05;
  o.robot_noise_translation_m = 0.0002;
  o.camera_noise_rotation_deg = 0.3;
  o.camera_noise_translation_m = 0.001;
  o.stereo = stereo;
  o.stereo_noise_rotation_deg = 0.05;
  o.stereo_noise_translation_m = 0.0002;
  o.seed = seed;
  return o;
}

PoseData poseData(const SampleSet& set, bool stereo) {
  PoseData p;
  p.setup = set.setup;
  for (const auto& s : set.samples) {
    p.base_T_effector.push_back(s.base_T_effector);
    p.camera_T_target.push_back(s.camera_T_target);
    if (stereo) p.camera_right_T_target.push_back(*s.camera_right_T_target);
  }
  if (stereo) p.left_T_right = set.left_T_right;
  return p;
}

Eigen::Isometry3d ataStart(const SampleSet& set) {
  return solveAta(test::motionsOf(set), SolverOptions()).camera_T_parent.inverse();
}

// The stereo errors-in-variables problem of `data` (drawn as `d`) with the fixed sigmas `o`, started at the
// truth, solved by Ceres.
std::unique_ptr<EivProblem> solvedStereoProblem(const SyntheticData& d, const PoseData& data, const RefineOptions& o,
                                                RefineOutput* out) {
  auto owned = std::make_unique<EivProblem>(data.base_T_effector.size(), true);
  EivProblem& problem = *owned;
  problem.setSigmas(o.sigmas);
  problem.handEye() = ceres_pose::toBlock(d.parent_T_camera);
  problem.fixedPose() = ceres_pose::toBlock(d.anchor_T_target);
  problem.extrinsic() = ceres_pose::toBlock(*data.left_T_right);
  eiv::addRobotTerms(&problem, data.base_T_effector, {}, o);
  for (size_t i = 0; i < data.base_T_effector.size(); ++i) {
    const std::vector<double*> left = {problem.handEye().data(), problem.fixedPose().data(), problem.robot(i).data()};
    problem.add(static_cast<int>(i),
                pose_costs::leftCamera(data.setup, data.camera_T_target[i],
                                       eiv::cameraWhitening(problem, data.camera_T_target[i], std::nullopt)),
                nullptr, left);
    std::vector<double*> right = left;
    right.push_back(problem.extrinsic().data());
    problem.add(static_cast<int>(i),
                pose_costs::rightCamera(data.setup, data.camera_right_T_target[i],
                                        eiv::cameraWhitening(problem, data.camera_right_T_target[i], std::nullopt)),
                nullptr, right);
  }
  eiv::addStereoPrior(&problem, *data.left_T_right, o);
  problem.solve(100, out);
  return owned;
}

}  // namespace

TEST(EivProblem, CovarianceEqualsCeresCovariance) {
  const SyntheticData d = generateSynthetic(wide(true, 8, 3));
  const PoseData data = poseData(d.samples, true);
  RefineOptions o;
  o.noise.mode = SigmaMode::Fixed;
  RefineOutput out;
  const std::unique_ptr<EivProblem> owned = solvedStereoProblem(d, data, o, &out);
  EivProblem& problem = *owned;
  const vce::Statistics st = problem.statistics(false);
  ASSERT_TRUE(st.defined);
  const auto ceres_cov = ceres_pose::marginalCovariance(
      problem.ceresProblem(), {problem.handEye().data(), problem.fixedPose().data(), problem.extrinsic().data()}, 1.0);
  ASSERT_TRUE(ceres_cov.has_value());
  EXPECT_LT((st.covariance - *ceres_cov).cwiseAbs().maxCoeff(), 1e-6 * ceres_cov->cwiseAbs().maxCoeff());
}

TEST(EivProblem, StereoRecoversEverySigmaOfRobotAndCamera) {
  // 60 stereo poses: the left and right camera disagree by camera noise only, which separates it from the
  // robot's; robot rotation shows through its lever arm. Every estimate the refinement calls determined lies
  // within 3 of its own claimed relative uncertainties of the sigma the data were drawn with; robot
  // translation, 5 times below the camera's, may be left to the prior.
  for (uint64_t seed : {21, 22}) {
    const SyntheticOptions so = wide(true, 60, seed);
    const SyntheticData d = generateSynthetic(so);
    const RefineOutput out = refinePose(poseData(d.samples, true), ataStart(d.samples), std::nullopt, RefineOptions());
    EXPECT_TRUE(out.noise.converged);
    const std::pair<NoiseGroup, double> expected[] = {{NoiseGroup::RobotRotation, so.robot_noise_rotation_deg},
                                                      {NoiseGroup::RobotTranslation, so.robot_noise_translation_m},
                                                      {NoiseGroup::CameraRotation, so.camera_noise_rotation_deg},
                                                      {NoiseGroup::CameraTranslation, so.camera_noise_translation_m}};
    for (const auto& [group, truth] : expected) {
      const GroupEstimate& g = out.noise[group];
      EXPECT_TRUE(g.present);
      if (group != NoiseGroup::RobotTranslation) {
        EXPECT_TRUE(g.determined) << toString(group) << " relative uncertainty " << g.relative_uncertainty;
      }
      if (g.determined) {
        EXPECT_NEAR(g.sigma / truth, 1.0, 3.0 * g.relative_uncertainty) << toString(group) << " seed " << seed;
      } else {
        EXPECT_FALSE(g.note.empty());
      }
    }
    double total = 0.0;
    for (const auto& g : out.noise.groups) total += g.redundancy;
    // 60 x (6 robot + 12 camera) + 6 prior residuals against 60 x 6 + 18 unknowns.
    EXPECT_NEAR(total, 60 * 18 + 6 - (60 * 6 + 18), 1e-6);
  }
}

TEST(EivProblem, MonoRobotAndCameraTranslationAreReportedInseparable) {
  // With one camera, isotropic robot and camera translation noise reach the implied target pose alike: only
  // their combined size is in the data.
  const SyntheticData d = generateSynthetic(wide(false, 30, 5));
  const RefineOutput out = refinePose(poseData(d.samples, false), ataStart(d.samples), std::nullopt, RefineOptions());
  bool found = false;
  for (const auto& pair : out.noise.inseparable) {
    found |= (pair.a == NoiseGroup::RobotTranslation && pair.b == NoiseGroup::CameraTranslation) ||
             (pair.b == NoiseGroup::RobotTranslation && pair.a == NoiseGroup::CameraTranslation);
  }
  EXPECT_TRUE(found);
  EXPECT_FALSE(out.noise[NoiseGroup::RobotTranslation].determined);
  EXPECT_FALSE(out.noise.notes.empty());
  // Their combined size is right: sqrt(sigma_r^2 + sigma_c^2) against the truth, within 3 times the 1 /
  // sqrt(2 x redundancy) a variance estimate from about 50 redundant residuals has.
  const double combined = std::hypot(out.sigmas.robot_translation_m, out.sigmas.camera_translation_m);
  EXPECT_NEAR(combined / std::hypot(0.0002, 0.001), 1.0, 0.3);
}

TEST(EivProblem, FixedSigmasAreReportedAsSuch) {
  const SyntheticData d = generateSynthetic(wide(false, 10, 6));
  RefineOptions o;
  o.noise.mode = SigmaMode::Fixed;
  const RefineOutput out = refinePose(poseData(d.samples, false), ataStart(d.samples), std::nullopt, o);
  EXPECT_EQ(out.noise.mode, SigmaMode::Fixed);
  EXPECT_EQ(out.sigmas.robot_rotation_deg, o.sigmas.robot_rotation_deg);
  EXPECT_EQ(out.noise[NoiseGroup::RobotRotation].note, "fixed");
  EXPECT_EQ(out.noise.iterations, 0);
}

TEST(EivProblem, EstimatedSigmasPredictTheObservedErrorSpread) {
  // Defaults only (auto): over 60 seeded trials the covariance under the estimated sigmas matches the actual
  // error of the hand-eye transform, as with the true sigmas (test_refine).
  double predicted_r = 0, predicted_t = 0, observed_r = 0, observed_t = 0;
  for (int k = 0; k < 60; ++k) {
    const SyntheticData d = test::noisy(handeye_ata::Setup::EyeInHand, test::farFromIdentity(), 700 + k);
    const RefineOutput out = refinePose(poseData(d.samples, false), ataStart(d.samples), std::nullopt, RefineOptions());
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

TEST(EivProblem, DetectorCovariancesAreScaledByOneEstimatedFactor) {
  // Camera noise drawn from a per-sample anisotropic covariance (5x along the viewing ray); the refinement is
  // given each covariance divided by 4, and finds the factor 2 on the sigmas.
  SyntheticOptions so = wide(false, 40, 9);
  so.camera_noise_rotation_deg = so.camera_noise_translation_m = 0.0;
  SyntheticData d = generateSynthetic(so);
  std::mt19937_64 rng(9);
  std::normal_distribution<double> n(0.0, 1.0);
  PoseData data = poseData(d.samples, false);
  for (size_t i = 0; i < data.camera_T_target.size(); ++i) {
    Vector6d sd;
    sd << 0.002, 0.002, 0.0005, 0.0003, 0.0003, 0.0015;  // rad, m on the target axes
    const Matrix6d C = sd.array().square().matrix().asDiagonal();
    Vector6d noise;
    for (int k = 0; k < 6; ++k) noise(k) = sd(k) * n(rng);
    data.camera_T_target[i] =
        data.camera_T_target[i] * makePose(Eigen::Vector3d(noise.head<3>()), Eigen::Vector3d(noise.tail<3>()));
    data.camera_covariance.push_back(Matrix6d(C / 4.0));
  }
  const RefineOutput out = refinePose(data, ataStart(d.samples), std::nullopt, RefineOptions());
  const GroupEstimate& g = out.noise[NoiseGroup::CameraCovariance];
  ASSERT_TRUE(g.present);
  EXPECT_FALSE(out.noise[NoiseGroup::CameraRotation].present);
  EXPECT_NEAR(g.sigma, 2.0, 3.0 * g.relative_uncertainty * 2.0);
}

TEST(EivProblem, GaussNewtonStepOfTheStatisticsMatchesTheSolver) {
  // At the solver's minimum the step vanishes; after a change of weights, one step goes most of the way to
  // where the solver lands (the problem is nearly linear there: what is left is second order).
  const SyntheticData d = generateSynthetic(wide(true, 12, 4));
  const PoseData data = poseData(d.samples, true);
  RefineOptions o;
  o.noise.mode = SigmaMode::Fixed;
  RefineOutput out;
  const std::unique_ptr<EivProblem> owned = solvedStereoProblem(d, data, o, &out);
  EivProblem& problem = *owned;
  vce::Step step;
  problem.statistics(false, &step);
  EXPECT_LT(step.dy.norm(), 1e-9);
  NoiseSigmas other = o.sigmas;
  other.robot_rotation_deg *= 3.0;
  other.camera_translation_m /= 2.0;
  problem.setSigmas(other);
  problem.statistics(false, &step);
  EXPECT_GT(step.dy.norm(), 1e-6);
  const Eigen::Isometry3d before = ceres_pose::fromBlock(problem.handEye());
  problem.applyStep(step);
  const Eigen::Isometry3d after_step = ceres_pose::fromBlock(problem.handEye());
  problem.solve(100, &out);
  const Eigen::Isometry3d solved = ceres_pose::fromBlock(problem.handEye());
  const PoseError move = poseError(before, solved), left = poseError(after_step, solved);
  EXPECT_GT(move.rotation_rad, 1e-5);
  EXPECT_LT(left.rotation_rad, 0.05 * move.rotation_rad);
  EXPECT_LT(left.translation, 0.05 * move.translation);
}

namespace {

// Stereo wide motions with camera noise in PnP's terms (4 times along the optical axis, a third about the target's
// normal) or isotropic, the robot's well below it: the left and right cameras' disagreement is camera noise only.
SyntheticOptions pnpNoise(bool anisotropic, int poses, uint64_t seed) {
  SyntheticOptions o = wide(true, poses, seed);
  o.robot_noise_rotation_deg = 0.03;
  o.robot_noise_translation_m = 0.0001;
  o.camera_noise_rotation_deg = 0.3;
  o.camera_noise_translation_m = 0.0004;
  if (anisotropic) {
    o.camera_noise_normal_deg = 0.1;
    o.camera_noise_axial_m = 0.0016;
  }
  return o;
}

const NoiseGroup kCameraGroups[] = {NoiseGroup::CameraRotation, NoiseGroup::CameraRotationNormal,
                                    NoiseGroup::CameraTranslation, NoiseGroup::CameraTranslationAxial};

double trueCameraSigma(const SyntheticOptions& o, NoiseGroup g) {
  switch (g) {
    case NoiseGroup::CameraRotation:
      return o.camera_noise_rotation_deg;
    case NoiseGroup::CameraRotationNormal:
      return o.camera_noise_normal_deg.value_or(o.camera_noise_rotation_deg);
    case NoiseGroup::CameraTranslation:
      return o.camera_noise_translation_m;
    default:
      return o.camera_noise_axial_m.value_or(o.camera_noise_translation_m);
  }
}

}  // namespace

TEST(EivProblem, PnpGroupsRecoverAnisotropicSigmasWithinTheirStatedUncertainty) {
  // Over 10 data sets, every camera group is kept apart and determined, and its error in units of its own stated
  // relative 1-sigma has an RMS of about 1 (the stated uncertainty is the actual spread) and no value beyond 3.5.
  double sum = 0.0, worst = 0.0;
  int count = 0;
  for (uint64_t seed = 40; seed < 50; ++seed) {
    const SyntheticOptions so = pnpNoise(true, 40, seed);
    const SyntheticData d = generateSynthetic(so);
    const RefineOutput out = refinePose(poseData(d.samples, true), ataStart(d.samples), std::nullopt, RefineOptions());
    ASSERT_TRUE(out.noise.converged);
    for (NoiseGroup g : kCameraGroups) {
      const GroupEstimate& e = out.noise[g];
      ASSERT_TRUE(e.present) << toString(g);
      EXPECT_FALSE(e.merged_into.has_value()) << toString(g) << " seed " << seed << ": " << e.note;
      ASSERT_TRUE(e.determined) << toString(g) << " seed " << seed;
      const double z = (e.sigma / trueCameraSigma(so, g) - 1.0) / e.relative_uncertainty;
      sum += z * z;
      worst = std::max(worst, std::abs(z));
      ++count;
    }
  }
  const double rms = std::sqrt(sum / count);
  EXPECT_GT(rms, 0.6);
  EXPECT_LT(rms, 1.5);
  EXPECT_LT(worst, 3.5);
}

TEST(EivProblem, PnpGroupsCollapseToOneSigmaPerKindOnIsotropicData) {
  // Isotropic camera noise: a pair is merged unless its two variances differ in PnP's direction by one standard
  // error or more, the most of the pairs; each merged pair has one sigma for both (their prior ratio, 1), reports its
  // component and why, and recovers the true sigma. The same data sets with PnP's noise keep every pair apart.
  int merged = 0, pairs = 0;
  for (uint64_t seed = 60; seed < 70; ++seed) {
    const int merged_before = merged;
    const SyntheticOptions so = pnpNoise(false, 40, seed);
    const SyntheticData d = generateSynthetic(so);
    const RefineOutput out = refinePose(poseData(d.samples, true), ataStart(d.samples), std::nullopt, RefineOptions());
    for (const auto& [main, part] : {std::pair{NoiseGroup::CameraRotation, NoiseGroup::CameraRotationNormal},
                                     std::pair{NoiseGroup::CameraTranslation, NoiseGroup::CameraTranslationAxial}}) {
      ++pairs;
      const GroupEstimate& m = out.noise[main];
      const GroupEstimate& p = out.noise[part];
      if (!p.merged_into) {
        // Kept apart: equal within their uncertainty all the same.
        EXPECT_NEAR(p.sigma / m.sigma, 1.0, 3.0 * std::hypot(p.relative_uncertainty, m.relative_uncertainty));
        continue;
      }
      ++merged;
      EXPECT_EQ(*p.merged_into, main);
      EXPECT_FALSE(m.merged_into.has_value());
      EXPECT_DOUBLE_EQ(p.sigma, m.sigma);
      EXPECT_DOUBLE_EQ(p.relative_uncertainty, m.relative_uncertainty);
      EXPECT_NE(p.note.find("merged into " + toString(main)), std::string::npos) << p.note;
      EXPECT_NEAR(m.sigma / trueCameraSigma(so, main), 1.0, 3.0 * m.relative_uncertainty);
    }
    if (merged > merged_before) EXPECT_FALSE(out.noise.notes.empty());
    const SyntheticData a = generateSynthetic(pnpNoise(true, 40, seed));
    const RefineOutput pnp = refinePose(poseData(a.samples, true), ataStart(a.samples), std::nullopt, RefineOptions());
    for (NoiseGroup g : kCameraGroups) EXPECT_FALSE(pnp.noise[g].merged_into.has_value()) << toString(g);
  }
  EXPECT_GE(merged, pairs / 2) << merged << " of " << pairs << " pairs merged";
}

TEST(EivProblem, PnpGroupsEstimatedTheOtherWayRoundArePutBackTogether) {
  // Anisotropy against PnP's geometry (less noise along the optical axis than across it, more about the target's
  // normal than its tilt), clear in the data: not a PnP pose's noise, so each pair is one sigma, and it says why.
  for (uint64_t seed = 80; seed < 83; ++seed) {
    SyntheticOptions so = pnpNoise(false, 40, seed);
    so.camera_noise_normal_deg = 0.9;
    so.camera_noise_axial_m = 0.0001;
    const SyntheticData d = generateSynthetic(so);
    const RefineOutput out = refinePose(poseData(d.samples, true), ataStart(d.samples), std::nullopt, RefineOptions());
    for (NoiseGroup part : {NoiseGroup::CameraRotationNormal, NoiseGroup::CameraTranslationAxial}) {
      const GroupEstimate& p = out.noise[part];
      ASSERT_TRUE(p.merged_into.has_value()) << toString(part) << " seed " << seed << ": " << p.note;
      EXPECT_NE(p.note.find("the other way round from PnP's"), std::string::npos) << p.note;
    }
    EXPECT_DOUBLE_EQ(out.sigmas.camera_rotation_normal_deg, out.sigmas.camera_rotation_deg);
    EXPECT_DOUBLE_EQ(out.sigmas.camera_translation_axial_m, out.sigmas.camera_translation_m);
  }
}

TEST(EivProblem, TheIsotropicCameraModelEstimatesOneSigmaPerKind) {
  const SyntheticData d = generateSynthetic(pnpNoise(true, 30, 71));
  RefineOptions o;
  o.noise.camera_model = CameraNoiseModel::Isotropic;
  const RefineOutput out = refinePose(poseData(d.samples, true), ataStart(d.samples), std::nullopt, o);
  EXPECT_EQ(out.noise[NoiseGroup::CameraRotationNormal].merged_into, NoiseGroup::CameraRotation);
  EXPECT_EQ(out.noise[NoiseGroup::CameraTranslationAxial].merged_into, NoiseGroup::CameraTranslation);
  EXPECT_DOUBLE_EQ(out.sigmas.camera_rotation_normal_deg, out.sigmas.camera_rotation_deg);
  EXPECT_DOUBLE_EQ(out.sigmas.camera_translation_axial_m, out.sigmas.camera_translation_m);
}

TEST(EivProblem, DetectorCovariancesTakePrecedenceOverThePnpGroups) {
  // Camera poses with their own covariance are whitened by it: no PnP group has rows.
  SyntheticData d = generateSynthetic(pnpNoise(true, 20, 72));
  PoseData data = poseData(d.samples, true);
  Matrix6d C = Matrix6d::Identity();
  C.diagonal() << 3e-5, 3e-5, 3e-6, 2e-7, 2e-7, 3e-6;
  data.camera_covariance.assign(data.camera_T_target.size(), C);
  data.camera_right_covariance.assign(data.camera_T_target.size(), C);
  const RefineOutput out = refinePose(data, ataStart(d.samples), std::nullopt, RefineOptions());
  EXPECT_TRUE(out.noise[NoiseGroup::CameraCovariance].present);
  for (NoiseGroup g : kCameraGroups) EXPECT_FALSE(out.noise[g].present) << toString(g);
}
