#include "handeye_ata/pipeline/diagnosis.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <limits>
#include <map>

#include "handeye_ata/core/error.h"
#include "handeye_ata/core/pairing.h"
#include "handeye_ata/core/se3.h"
#include "handeye_ata/core/text.h"
#include "handeye_ata/core/time_offset.h"
#include "handeye_ata/pipeline/calibration.h"
#include "handeye_ata/pipeline/consensus.h"
#include "handeye_ata/pipeline/fit.h"
#include "handeye_ata/pipeline/stereo.h"
#include "handeye_ata/pipeline/validation.h"
#include "handeye_ata/solvers/park.h"

namespace handeye_ata {

namespace {

const double kInf = std::numeric_limits<double>::infinity();

std::vector<int> everyIndex(size_t n) {
  std::vector<int> v(n);
  for (size_t i = 0; i < n; ++i) v[i] = static_cast<int>(i);
  return v;
}

// A re-reading of the samples: the left camera's poses only (corners and the right camera belong to the reading as
// given), and for each of its samples the index of its camera pose in the original set.
struct Reading {
  std::string cause;  // "" for the reading as given
  SampleSet set;
  std::vector<int> camera_index;
  std::optional<double> factor, factor_sigma;
  std::optional<int> shift;
  std::optional<double> time_offset_s;
};

Reading asGiven(const SampleSet& set) {
  Reading r;
  r.set.setup = set.setup;
  r.set.frames = set.frames;
  for (const Sample& s : set.samples) {
    Sample p;
    p.stamp = s.stamp;
    p.base_T_effector = s.base_T_effector;
    p.camera_T_target = s.camera_T_target;
    r.set.samples.push_back(p);
  }
  r.camera_index = everyIndex(set.samples.size());
  return r;
}

// The closed-form screening of a reading: Park-Martin on its motions, its residual in prior sigmas.
struct Screen {
  bool ok = false;
  Eigen::Isometry3d parent_T_camera = Eigen::Isometry3d::Identity();
  double noise_units = kInf;        // the larger of rotation and translation
  double translation_units = kInf;  // translation alone (what a scale factor changes)
};

Screen screen(const Reading& r, const CalibrationOptions& options) {
  Screen out;
  const SampleSet& set = r.set;
  if (set.samples.size() < 3) return out;
  std::vector<Eigen::Isometry3d> anchor_T_parent, camera_T_target;
  for (const Sample& s : set.samples) {
    anchor_T_parent.push_back(anchorTParent(set.setup, s.base_T_effector));
    camera_T_target.push_back(s.camera_T_target);
  }
  MotionOptions mo = options.motions;
  mo.pairing = Pairing::All;
  mo.max_pairs = std::min(mo.max_pairs, options.diagnosis.screen_max_pairs);
  const MotionSet motions = buildMotions(anchor_T_parent, camera_T_target, mo);
  if (motions.motions.size() < 2) return out;
  try {
    const Eigen::Isometry3d X = solvePark(motions.motions, SolverOptions()).camera_T_parent;
    if (!isFinite(X)) return out;
    out.parent_T_camera = X.inverse();
  } catch (const HandEyeError&) {
    return out;
  }
  std::vector<Eigen::Isometry3d> implied;
  for (size_t i = 0; i < set.samples.size(); ++i) {
    implied.push_back(anchor_T_parent[i] * out.parent_T_camera * camera_T_target[i]);
  }
  const Eigen::Isometry3d anchor_T_target = robustMeanPose(implied);
  const NoiseUnits units =
      noiseUnits(set, everyIndex(set.samples.size()), out.parent_T_camera, anchor_T_target, options.refinement.sigmas);
  out.noise_units = units.larger();
  out.translation_units = units.translation;
  out.ok = std::isfinite(out.noise_units);
  return out;
}

// The factor s on the camera translations that makes the samples agree best, with the rotation of parent_T_camera
// known: anchor_T_parent(i) X [R_c(i), s t_c(i)] = anchor_T_target is linear in (s, t_X, t_target). Its 1-sigma is
// the least-squares one with the residuals' own variance.
struct ScaleFit {
  double factor = 1.0;
  double sigma = kInf;
  // What the factor's column keeps once the other unknowns have taken their share (the Schur complement of its
  // normal equation), and the degrees of freedom the camera translations' noise has in it: the least-squares factor
  // is attenuated by 1 - sigma_c^2 dof / information for a camera translation noise sigma_c (errors in variables).
  double information = 0.0;
  double noise_dof = 0.0;
};

std::optional<ScaleFit> fitScale(const SampleSet& set, const Eigen::Matrix3d& parent_R_camera) {
  const int n = static_cast<int>(set.samples.size());
  if (n < 4) return std::nullopt;
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(3 * n, 7);
  Eigen::VectorXd b(3 * n);
  for (int i = 0; i < n; ++i) {
    const Sample& s = set.samples[static_cast<size_t>(i)];
    const Eigen::Isometry3d P = anchorTParent(set.setup, s.base_T_effector);
    A.block<3, 1>(3 * i, 0) = P.linear() * parent_R_camera * s.camera_T_target.translation();
    A.block<3, 3>(3 * i, 1) = P.linear();
    A.block<3, 3>(3 * i, 4) = -Eigen::Matrix3d::Identity();
    b.segment<3>(3 * i) = -P.translation();
  }
  const Eigen::MatrixXd N = A.transpose() * A;
  const Eigen::LDLT<Eigen::MatrixXd> ldlt(N);
  if (ldlt.info() != Eigen::Success) return std::nullopt;
  const Eigen::VectorXd x = ldlt.solve(A.transpose() * b);
  const double rss = (A * x - b).squaredNorm();
  const Eigen::MatrixXd covariance = ldlt.solve(Eigen::MatrixXd::Identity(7, 7)) * (rss / (3 * n - 7));
  ScaleFit f;
  f.factor = x(0);
  f.sigma = std::sqrt(std::max(0.0, covariance(0, 0)));
  const Eigen::MatrixXd others = N.bottomRightCorner(6, 6);
  f.information = N(0, 0) - (N.block(0, 1, 1, 6) * others.ldlt().solve(N.block(1, 0, 6, 1)))(0, 0);
  f.noise_dof = 3.0 * n - 6.0;
  if (!std::isfinite(f.factor) || !std::isfinite(f.sigma) || f.factor <= 0.0) return std::nullopt;
  return f;
}

Reading scaled(const Reading& given, const ScaleFit& fit) {
  Reading r = given;
  r.cause = "target_scale";
  for (Sample& s : r.set.samples) s.camera_T_target.translation() *= fit.factor;
  r.factor = fit.factor;
  r.factor_sigma = fit.sigma;
  return r;
}

bool significantScale(const ScaleFit& f, const DiagnosisOptions& o) {
  const double error = std::abs(f.factor - 1.0);
  return error > o.min_scale_error && error > o.scale_sigmas * f.sigma;
}

Reading robotInverted(const Reading& given) {
  Reading r = given;
  r.cause = "robot_pose_inverted";
  // The other setup's anchor_T_parent is the inverse robot pose (types.h): the same re-reading.
  r.set.setup = given.set.setup == Setup::EyeInHand ? Setup::EyeOnBase : Setup::EyeInHand;
  return r;
}

Reading cameraInverted(const Reading& given) {
  Reading r = given;
  r.cause = "camera_pose_inverted";
  for (Sample& s : r.set.samples) s.camera_T_target = s.camera_T_target.inverse();
  return r;
}

// Camera pose i with robot pose i + shift.
Reading shifted(const Reading& given, int shift) {
  Reading r = given;
  r.cause = "pairing_shift";
  r.shift = shift;
  r.set.samples.clear();
  r.camera_index.clear();
  const int n = static_cast<int>(given.set.samples.size());
  for (int i = 0; i < n; ++i) {
    const int j = i + shift;
    if (j < 0 || j >= n) continue;
    Sample s = given.set.samples[static_cast<size_t>(i)];
    s.base_T_effector = given.set.samples[static_cast<size_t>(j)].base_T_effector;
    r.set.samples.push_back(s);
    r.camera_index.push_back(i);
  }
  return r;
}

// Samples of a moving stream (consecutive stamps within the pairing's gap): the camera poses re-paired at the time
// offset the angular speeds' cross-correlation finds, when it finds one beyond min_time_offset_s.
std::optional<Reading> timeOffsetReading(const Reading& given, const DiagnosisOptions& o) {
  const TimeOffsetOptions to;
  const std::vector<Sample>& samples = given.set.samples;
  if (static_cast<int>(samples.size()) < to.min_poses) return std::nullopt;
  PoseStream robot, camera;
  for (size_t i = 0; i < samples.size(); ++i) {
    if (i > 0 && !(samples[i].stamp > samples[i - 1].stamp && samples[i].stamp - samples[i - 1].stamp <= to.max_gap_s))
      return std::nullopt;
    robot.push_back({samples[i].stamp, samples[i].base_T_effector});
    camera.push_back({samples[i].stamp, samples[i].camera_T_target});
  }
  double offset = 0.0;
  try {
    offset = correlateAngularSpeeds(robot, camera, to).offset_s;
  } catch (const HandEyeError&) {
    return std::nullopt;
  }
  if (!(std::abs(offset) > o.min_time_offset_s)) return std::nullopt;
  Reading r = given;
  r.cause = "pairing_shift";
  r.time_offset_s = offset;
  r.set.samples = pairStreams(robot, camera, offset, to.max_gap_s, &r.camera_index);
  return r;
}

// ---- the judge ---------------------------------------------------------------------------------------------------

// A reading refined (the pose refinement on every sample, as the calibration's sigmas say) and cross-validated.
struct Judged {
  bool ok = false;
  std::string error;
  Fit fit;
  Validation validation;
  double noise_units = kInf;
};

Judged judge(const Reading& r, const CalibrationOptions& options) {
  Judged j;
  const std::vector<int> all = everyIndex(r.set.samples.size());
  try {
    FitSettings settings;
    settings.refine = Refinement::Pose;
    settings.covariance = false;
    j.fit = fitSamples(r.set, all, std::nullopt, options, settings, nullptr);
    const std::optional<NoiseSigmas> sigmas =
        j.fit.refined ? std::optional<NoiseSigmas>(j.fit.refined->sigmas) : std::nullopt;
    const SubsetCalibration refit = [&](const std::vector<int>& train) {
      FitSettings fold;
      fold.refine = Refinement::Pose;
      fold.covariance = false;
      fold.fixed_sigmas = sigmas;
      const Fit f = fitSamples(r.set, train, std::nullopt, options, fold, nullptr);
      return f.trained();
    };
    j.validation = crossValidate(r.set, all, refit, options.validation);
    j.noise_units =
        medianNoiseUnits(r.set, all, j.fit.parent_T_camera, j.fit.anchor_T_target, options.refinement.sigmas);
    j.ok = !j.validation.predictions.empty();
    if (!j.ok) j.error = "no fold could be calibrated";
  } catch (const HandEyeError& e) {
    j.error = e.what();
  }
  return j;
}

// The held-out comparison of a re-reading with the reading as given, on the camera poses both predicted.
struct Comparison {
  double ratio_rotation = 1.0, ratio_translation = 1.0;    // medians, re-read over given
  double paired_rotation = 0.0, paired_translation = 0.0;  // mean difference in standard errors (negative: better)
};

Comparison compare(const Judged& given, const Judged& reread, const Reading& r) {
  std::map<int, const SamplePrediction*> by_camera;
  for (const SamplePrediction& p : given.validation.predictions) by_camera[p.index] = &p;
  std::vector<double> dr, dt, gr, gt, rr, rt;
  for (const SamplePrediction& p : reread.validation.predictions) {
    const auto g = by_camera.find(r.camera_index[static_cast<size_t>(p.index)]);
    if (g == by_camera.end()) continue;
    dr.push_back(p.rotation_deg - g->second->rotation_deg);
    dt.push_back(p.translation_mm - g->second->translation_mm);
    gr.push_back(g->second->rotation_deg);
    gt.push_back(g->second->translation_mm);
    rr.push_back(p.rotation_deg);
    rt.push_back(p.translation_mm);
  }
  Comparison c;
  if (dr.size() < 3) return c;
  const auto ratio = [](double a, double b) { return b > 0.0 ? a / b : (a > 0.0 ? kInf : 1.0); };
  c.ratio_rotation = ratio(median(rr), median(gr));
  c.ratio_translation = ratio(median(rt), median(gt));
  c.paired_rotation = meanInStandardErrors(dr);
  c.paired_translation = meanInStandardErrors(dt);
  return c;
}

// Worse in one kind beyond chance: its median by more than 1 / margin, sample by sample by more than `sigmas`.
bool worse(double ratio, double paired, double margin, double sigmas) {
  return ratio > 1.0 + 1.0 / margin && paired > sigmas;
}

// Better in one kind by the margin beyond chance, and not worse in the other beyond chance.
bool beats(const Comparison& c, double margin, double sigmas, double* difference) {
  const bool rotation = c.ratio_rotation <= 1.0 / margin && c.paired_rotation < -sigmas;
  const bool translation = c.ratio_translation <= 1.0 / margin && c.paired_translation < -sigmas;
  const bool rotation_worse = worse(c.ratio_rotation, c.paired_rotation, margin, sigmas);
  const bool translation_worse = worse(c.ratio_translation, c.paired_translation, margin, sigmas);
  *difference = std::min(c.paired_rotation, c.paired_translation);
  return (rotation && !translation_worse) || (translation && !rotation_worse);
}

// A re-reading's held-out prediction errors (medians) within the noise a rig may have.
bool plausible(const Judged& j, const DiagnosisOptions& o) {
  return j.validation.median_rotation_deg <= o.plausible_rotation_deg &&
         j.validation.median_translation_mm <= o.plausible_translation_mm;
}

std::vector<Figure> figures(const Judged& j, const Screen& s, int samples) {
  std::vector<Figure> f = {{"samples", samples},
                           {"closed_form_noise_units", s.noise_units},
                           {"closed_form_translation_units", s.translation_units}};
  if (!j.ok) return f;
  f.push_back({"noise_units", j.noise_units});
  f.push_back({"validation_rotation_deg", j.validation.median_rotation_deg});
  f.push_back({"validation_translation_mm", j.validation.median_translation_mm});
  return f;
}

// ---- what to tell the user ---------------------------------------------------------------------------------------

std::string other(Setup s) { return s == Setup::EyeInHand ? "eye_on_base" : "eye_in_hand"; }

void describeScale(DiagnosedCause* c, const DiagnosisOptions& o) {
  const double f = *c->factor, sigma = c->factor_sigma.value_or(0.0);
  const double decade = std::round(std::log10(f));
  const double nearest = std::pow(10.0, decade);
  const std::string factor = formatSignificant(f, 4) + " +- " + formatSignificant(sigma, 2);
  const bool near_decade = std::abs(f - nearest) <= std::max(o.units_tolerance * nearest, 2.0 * sigma);
  if (decade != 0.0 && (near_decade || std::abs(std::log10(f)) > 0.5)) {
    c->cause = "translation_units";
    c->estimated_factor = f;
    c->factor = nearest;
    const std::string unit = decade == -3   ? "millimetres"
                             : decade == -2 ? "centimetres"
                             : decade == 3  ? "kilometres"
                                            : "other units";
    c->summary = "the camera translations are " + formatSignificant(1.0 / nearest, 3) + " times too large (" + unit +
                 " where metres are expected?): they agree with the robot once multiplied by " + factor +
                 (near_decade ? ""
                              : ", " + formatFixed(100.0 * std::abs(f / nearest - 1.0), 0) +
                                    " % off the power of ten (a poorly determined scale, or a second factor)");
    c->fix = {
        "give the target's sizes in metres (the target file's square_size, tag_size and tag_spacing, or "
        "marker_size: 0.025, not 25) and every camera translation in metres (the samples file's `camera` and "
        "`camera_right` translation): multiply them by " +
            formatSignificant(nearest, 1),
        "or, if the robot translations are the ones in other units, multiply the robot poses' translations "
        "by " +
            formatSignificant(1.0 / nearest, 1) + " instead (robot_pose_topic / the samples file's `robot`)"};
    return;
  }
  c->cause = "target_scale";
  c->summary = "the camera translations are off by a factor: they agree with the robot once multiplied by " + factor +
               " (a target size entered wrong, or a board printed at another scale)";
  c->fix = {"multiply the target's size by " + formatSignificant(f, 4) +
                " in its target file (square_size, tag_size and tag_spacing, or square_size and marker_size of a "
                "ChArUco board): measure the printed board; then take the samples again (or multiply the samples "
                "file's camera translations by it)",
            "or check the camera's focal length (its camera_info K), which scales the distance to the target the "
            "same way"};
}

void describe(DiagnosedCause* c, const Reading& r, const SampleSet& set, const DiagnosisOptions& o) {
  const std::string setup = toString(set.setup);
  if (c->cause == "target_scale") return describeScale(c, o);
  if (c->cause == "robot_pose_inverted") {
    c->same_as = {"setup_swapped"};
    c->summary =
        "the samples agree once the robot poses are inverted: either the robot poses are effector_T_base "
        "(the base in the effector frame), or the rig is " +
        other(set.setup) + ", not " + setup;
    c->fix = {
        "robot_pose_inverted: give the pose of the effector in the robot base (robot_base_frame -> "
        "robot_effector_frame; with robot_source: topic, a robot_pose_topic message whose frame_id is the "
        "base), or invert the samples file's `robot` poses",
        "setup_swapped: set setup: " + other(set.setup) +
            " (the samples file's `setup`, the node's parameter "
            "and launch argument setup:=" +
            other(set.setup) + ", or eye_on_hand:=" + (set.setup == Setup::EyeInHand ? "false" : "true") + ")"};
    return;
  }
  if (c->cause == "camera_pose_inverted") {
    c->summary =
        "the samples agree once the camera poses are inverted: they are target_T_camera (the camera in the "
        "target frame), not camera_T_target";
    c->fix = {
        "give the pose of the target in the camera frame (target_pose_topic: the target's pose with the "
        "camera frame as frame_id; with target_source: tf, the TF camera_frame -> target_frame), or invert the "
        "samples file's `camera` poses"};
    return;
  }
  if (c->cause == "pairing_shift" && r.shift) {
    const int k = *r.shift;
    c->summary = "the samples agree once each camera pose is paired with the robot pose " +
                 std::to_string(std::abs(k)) + " sample" + (std::abs(k) == 1 ? "" : "s") +
                 (k > 0 ? " later" : " earlier") + ": the camera and robot poses are paired with the wrong partner";
    c->fix = {
        "pair each camera pose with the robot pose of its own instant: check the camera's stamps against the "
        "robot's (time_offset_s, or estimate_time_offset: true), that no image or robot pose was dropped "
        "between samples, and how the samples file was written (camera pose i belongs with robot pose i" +
        std::string(k > 0 ? " + " : " - ") + std::to_string(std::abs(k)) + ")"};
    return;
  }
  if (c->cause == "pairing_shift" && r.time_offset_s) {
    c->summary = "the samples agree once the camera poses are paired with the robot poses " +
                 formatFixed(*r.time_offset_s * 1000.0, 1) + " ms earlier: the camera's stamps are " +
                 (*r.time_offset_s > 0 ? "late" : "early") + " against the robot's";
    c->fix = {"add " + formatFixed(*r.time_offset_s, 4) +
              " s to time_offset_s (the parameter of the calibrator node and of handeye_from_bag, the offset the "
              "samples were paired with), or set estimate_time_offset: true, and pair the samples again"};
  }
}

DiagnosedCause causeOf(const Reading& r, const Judged& given, const Judged& reread, const Screen& given_screen,
                       const Screen& reread_screen, const SampleSet& set, const DiagnosisOptions& o) {
  DiagnosedCause c;
  c.cause = r.cause;
  c.factor = r.factor;
  c.factor_sigma = r.factor_sigma;
  c.shift = r.shift;
  c.time_offset_s = r.time_offset_s;
  if (r.set.samples.size() != set.samples.size()) c.samples = r.camera_index;
  c.given = figures(given, given_screen, static_cast<int>(set.samples.size()));
  c.reread = figures(reread, reread_screen, static_cast<int>(r.set.samples.size()));
  c.parent_T_camera = reread.fit.parent_T_camera;
  describe(&c, r, set, o);
  return c;
}

// ---- stereo ------------------------------------------------------------------------------------------------------

std::optional<DiagnosedCause> stereoSwapped(const SampleSet& set, const CalibrationOptions& options,
                                            const CalibrationResult& result) {
  if (!result.stereo) return std::nullopt;
  const StereoExtrinsicEstimate implied =
      estimateStereoExtrinsic(perSampleExtrinsics(set, everyIndex(set.samples.size())));
  const NoiseSigmas& s = options.refinement.sigmas;
  const double threshold = options.stereo_check_threshold;
  DiagnosedCause c;
  c.cause = "stereo_swapped";
  c.summary = "the left and right cameras are exchanged: ";
  c.fix = {
      "exchange the cameras: target_pose_topic with target_pose_right_topic (and camera_frame with "
      "camera_right_frame, camera_info_topic with camera_right_info_topic), or the samples file's `camera` with "
      "`camera_right`"};
  const Eigen::Vector3d t = implied.left_T_right.translation();
  if (set.left_T_right) {
    const StereoCheck given =
        checkStereoExtrinsic(*set.left_T_right, implied, s.stereo_rotation_deg, s.stereo_translation_m, threshold);
    const StereoCheck swapped = checkStereoExtrinsic(set.left_T_right->inverse(), implied, s.stereo_rotation_deg,
                                                     s.stereo_translation_m, threshold);
    if (given.consistent || !swapped.consistent) return std::nullopt;
    const auto figuresOf = [](const StereoCheck& k) {
      return std::vector<Figure>{{"extrinsic_rotation_deg", k.rotation_deg},
                                 {"extrinsic_translation_mm", k.translation_mm},
                                 {"expected_rotation_deg", k.expected_rotation_deg},
                                 {"expected_translation_mm", k.expected_translation_mm}};
    };
    c.given = figuresOf(given);
    c.reread = figuresOf(swapped);
    c.summary += "the samples' left and right camera poses imply the inverse of the given stereo extrinsic (" +
                 formatFixed(swapped.translation_mm, 2) + " mm from it, " + formatFixed(given.translation_mm, 2) +
                 " mm from the given one)";
    return c;
  }
  // Without a given extrinsic: the right camera of a horizontal rig lies on the left camera's +x side (REP-103
  // optical frames; rectified stereo has it at [baseline, 0, 0]).
  const double expected_mm = implied.spread_translation_mm / std::sqrt(std::max(1, implied.samples));
  if (!(t.x() < 0.0 && -t.x() >= 0.8 * t.norm() && 1000.0 * t.norm() > threshold * expected_mm)) return std::nullopt;
  c.given = {{"baseline_x_mm", 1000.0 * t.x()}, {"baseline_mm", 1000.0 * t.norm()}, {"expected_mm", expected_mm}};
  c.reread = {{"baseline_x_mm", -1000.0 * t.x()}, {"baseline_mm", 1000.0 * t.norm()}, {"expected_mm", expected_mm}};
  c.summary += "the samples put the right camera " + formatFixed(-1000.0 * t.x(), 2) +
               " mm on the left camera's -x side (a horizontal rig has it on +x)";
  return c;
}

// The scale reading once refined: the factor again from the samples as given, about the refined rotation, with its
// 1-sigma (from the samples as given: a second estimate on the rescaled ones would compound the first's bias).
void refineScale(Reading* r, const Judged& j, const Reading& given) {
  if (!r->factor || !j.ok) return;
  const auto f = fitScale(given.set, j.fit.parent_T_camera.linear());
  if (!f) return;
  // The attenuation by the regressor's noise, as the refinement of the re-reading estimated it (in the units of the
  // samples as given): the camera translations' own, and the robot's rotation turning them (a rotation error dtheta
  // moves R t by dtheta x R t, 2/3 of sigma_theta^2 |t|^2 per axis; on an RCM arm's long lever this dominates).
  // Corrected, its uncertainty (the split of the noise between robot and camera is often not determined) added to
  // the factor's.
  double attenuation = 0.0;
  if (j.fit.refined && f->information > 0.0) {
    const double sigma_c = j.fit.refined->sigmas.camera_translation_m / *r->factor;
    const double sigma_theta = j.fit.refined->sigmas.robot_rotation_deg * kDegToRad;
    double length2 = 0.0;
    for (const Sample& s : given.set.samples) length2 += s.camera_T_target.translation().squaredNorm();
    length2 /= std::max<size_t>(1, given.set.samples.size());
    const double regressor2 = sigma_c * sigma_c + 2.0 / 3.0 * sigma_theta * sigma_theta * length2;
    attenuation = std::min(0.5, regressor2 * f->noise_dof / f->information);
  }
  r->factor = f->factor / (1.0 - attenuation);
  r->factor_sigma = std::hypot(f->sigma / (1.0 - attenuation), *r->factor - f->factor);
}

// ---- the three readings the samples cannot tell apart ------------------------------------------------------------

// Fraction of the camera translations with z < 0: a camera_T_target in an optical frame has the target in front.
double behindFraction(const SampleSet& set) {
  int behind = 0;
  for (const Sample& s : set.samples) behind += s.camera_T_target.translation().z() < 0.0;
  return set.samples.empty() ? 0.0 : static_cast<double>(behind) / set.samples.size();
}

// robot_pose_inverted (setup_swapped) and camera_pose_inverted, when `c` is one of them and the other reading explains
// the samples too (its closed form passed the screen): all three, the most plausible first (diagnosis.h).
void nameInversions(DiagnosedCause* c, const Judged& best, bool other_explains, const SampleSet& set,
                    const DiagnosisOptions& o) {
  const bool robot_read = c->cause == "robot_pose_inverted";
  // The robot-inverted reading's hand-eye transform and target pose (the camera-inverted one has them exchanged).
  const Eigen::Isometry3d X = robot_read ? best.fit.parent_T_camera : best.fit.anchor_T_target;
  const Eigen::Isometry3d T = robot_read ? best.fit.anchor_T_target : best.fit.parent_T_camera;
  const bool eye_in_hand = set.setup == Setup::EyeInHand;
  const double x = X.translation().norm(), t = T.translation().norm();
  const bool robot_plausible = eye_in_hand ? x < t : x > t;  // the setup as declared
  const bool camera_behind = behindFraction(set) >= 0.9;
  std::vector<std::string> order;
  if (camera_behind) {
    order = robot_plausible ? std::vector<std::string>{"camera_pose_inverted", "robot_pose_inverted", "setup_swapped"}
                            : std::vector<std::string>{"camera_pose_inverted", "setup_swapped", "robot_pose_inverted"};
  } else if (robot_plausible) {
    order = {"robot_pose_inverted", "setup_swapped", "camera_pose_inverted"};
  } else {
    order = {"setup_swapped", "camera_pose_inverted", "robot_pose_inverted"};
  }
  if (!other_explains) {
    order.erase(std::find(order.begin(), order.end(), robot_read ? "camera_pose_inverted" : "setup_swapped"));
    if (!robot_read) order.erase(std::find(order.begin(), order.end(), "robot_pose_inverted"));
  }
  DiagnosedCause robot = *c, camera = *c;
  robot.cause = "robot_pose_inverted";
  camera.cause = "camera_pose_inverted";
  describe(&robot, Reading(), set, o);
  describe(&camera, Reading(), set, o);
  c->cause = order[0];
  c->same_as.assign(order.begin() + 1, order.end());
  c->fix.clear();
  for (const std::string& name : order) {
    const std::vector<std::string>& fixes = name == "camera_pose_inverted" ? camera.fix : robot.fix;
    for (const std::string& f : fixes) {
      if (name == "camera_pose_inverted") {
        c->fix.push_back(order.size() > 1 ? name + ": " + f : f);
      } else if (f.rfind(name, 0) == 0) {
        c->fix.push_back(f);
      }
    }
  }
  c->parent_T_camera = c->cause == "camera_pose_inverted" ? T : X;
  if (!other_explains) {
    c->summary = robot_read ? robot.summary : camera.summary;
  } else {
    c->summary =
        "the samples agree once the robot poses or the camera poses are inverted (the two readings explain "
        "them alike, the hand-eye transform and the target pose exchanged): " +
        std::string(c->cause == "robot_pose_inverted" ? "most likely the robot poses are effector_T_base"
                    : c->cause == "setup_swapped"     ? "most likely the rig is " + other(set.setup)
                                                      : "most likely the camera poses are target_T_camera") +
        "; else " + c->same_as[0] + (c->same_as.size() > 1 ? " or " + c->same_as[1] : "");
  }
}

// ---- the scale the stereo baseline measures ----------------------------------------------------------------------

// With the stereo extrinsic given from outside the samples (TF, the camera_info pair, stereo_baseline_m), each stereo
// sample measures the scale of its camera translations: right_T_target = right_T_left left_T_target, so with
// right_T_left = (R, b) and the translations read 1 / factor times their true length, u(i) = (t_right(i) - R
// t_left(i)) . b / |b|^2 = 1 / factor. No regressor carries noise (unlike the robot fit, which errors in variables
// attenuate), and it does not depend on how much the robot moved: an RCM endoscope's narrow motions hardly constrain
// a scale, its stereo pairs do. Its 1-sigma adds the given extrinsic's own uncertainty along the baseline (the prior's
// stereo sigmas: a baseline off by a fraction reads as a factor off by it), common to every sample.
struct BaselineScale {
  double u = 1.0, u_sigma = kInf;  // 1 / factor, what the samples measure, and its 1-sigma
  double factor = 1.0, sigma = kInf;
  double given_mm = 0.0, measured_mm = 0.0;
  int samples = 0;
};

std::optional<BaselineScale> baselineScale(const SampleSet& set, const NoiseSigmas& sigmas) {
  if (!set.left_T_right) return std::nullopt;
  const Eigen::Isometry3d right_T_left = set.left_T_right->inverse();
  const Eigen::Vector3d b = right_T_left.translation();
  const double b2 = b.squaredNorm();
  if (!(b2 > 0.0) || !std::isfinite(b2)) return std::nullopt;
  std::vector<double> u, distance;
  for (const Sample& s : set.samples) {
    if (!s.camera_right_T_target) continue;
    const Eigen::Vector3d& t_left = s.camera_T_target.translation();
    u.push_back((s.camera_right_T_target->translation() - right_T_left.linear() * t_left).dot(b) / b2);
    distance.push_back(t_left.norm());
  }
  if (u.size() < 4) return std::nullopt;
  // The mean of the u(i) within 4 robust sigmas of their median, its standard error from their scatter.
  const double middle = median(u);
  std::vector<double> deviation;
  for (double v : u) deviation.push_back(std::abs(v - middle));
  const double mad = 1.4826 * median(deviation);
  double sum = 0.0, sum2 = 0.0;
  int n = 0;
  for (double v : u) {
    if (std::abs(v - middle) > 4.0 * mad && mad > 0.0) continue;
    sum += v;
    sum2 += v * v;
    ++n;
  }
  if (n < 4) return std::nullopt;
  const double location = sum / n;
  const double scatter = std::sqrt(std::max(0.0, sum2 / n - location * location) * n / (n - 1.0) / n);
  const double rotation = sigmas.stereo_rotation_deg * kDegToRad * median(distance);
  const double extrinsic = std::hypot(sigmas.stereo_translation_m, rotation) / std::sqrt(b2);
  if (!(location > 0.0) || !std::isfinite(location)) return std::nullopt;
  BaselineScale out;
  out.u = location;
  out.u_sigma = std::hypot(scatter, extrinsic);
  out.factor = 1.0 / location;
  out.sigma = out.u_sigma / (location * location);
  out.given_mm = 1000.0 * std::sqrt(b2);
  out.measured_mm = out.given_mm * location;
  out.samples = n;
  return out;
}

// The inverse-variance mean of two estimates of the factor.
std::pair<double, double> combined(double a, double sigma_a, double b, double sigma_b) {
  const double wa = 1.0 / (sigma_a * sigma_a), wb = 1.0 / (sigma_b * sigma_b);
  return {(wa * a + wb * b) / (wa + wb), 1.0 / std::sqrt(wa + wb)};
}

// target_scale from the stereo baseline, when its factor is significant (scale_sigmas, min_scale_error), the robot
// motions do not contradict it (the robot fit, errors in variables corrected, within `sigmas` of it), and the
// samples rescaled by it predict held-out samples no worse beyond chance and within a rig's plausible noise. The
// factor reported is the two estimates' inverse-variance mean. When the motions hardly constrain a scale, a wrong
// baseline in the given extrinsic reads the same: the summary and the fixes say so.
std::optional<DiagnosedCause> baselineCause(const BaselineScale& bs, const Reading& given, const Judged& judged_given,
                                            const Screen& given_screen, const SampleSet& set,
                                            const CalibrationOptions& options, std::string* why) {
  const DiagnosisOptions& o = options.diagnosis;
  ScaleFit fit;
  fit.factor = bs.factor;
  fit.sigma = bs.sigma;
  Reading r = scaled(given, fit);
  const Judged judged = judge(r, options);
  if (!judged.ok) {
    *why = "the rescaled samples could not be calibrated: " + judged.error;
    return std::nullopt;
  }
  Reading robot = r;
  refineScale(&robot, judged, given);
  const double robot_factor = robot.factor.value_or(1.0), robot_sigma = robot.factor_sigma.value_or(kInf);
  if (std::abs(robot_factor - bs.factor) > o.sigmas * std::hypot(robot_sigma, bs.sigma)) {
    *why = "the robot's motions contradict it (factor " + formatSignificant(robot_factor, 4) + " +- " +
           formatSignificant(robot_sigma, 2) + "): the given extrinsic, not the target, may be wrong";
    return std::nullopt;
  }
  if (judged_given.ok) {
    const Comparison c = compare(judged_given, judged, r);
    if (worse(c.ratio_rotation, c.paired_rotation, o.scale_margin, o.scale_held_out_sigmas) ||
        worse(c.ratio_translation, c.paired_translation, o.scale_margin, o.scale_held_out_sigmas)) {
      *why = "the rescaled samples predict held-out samples worse";
      return std::nullopt;
    }
  }
  if (!plausible(judged, o)) {
    *why = "the rescaled samples predict held-out samples beyond the plausible noise of a rig";
    return std::nullopt;
  }
  const bool robot_confirms = std::isfinite(robot_sigma) && significantScale({robot_factor, robot_sigma}, o);
  const auto [factor, sigma] = std::isfinite(robot_sigma) ? combined(bs.factor, bs.sigma, robot_factor, robot_sigma)
                                                          : std::pair<double, double>(bs.factor, bs.sigma);
  r.factor = factor;
  r.factor_sigma = sigma;
  DiagnosedCause c = causeOf(r, judged_given, judged, given_screen, screen(r, options), set, o);
  c.given.insert(c.given.end(), {{"stereo_baseline_given_mm", bs.given_mm},
                                 {"stereo_baseline_measured_mm", bs.measured_mm},
                                 {"factor_from_baseline", bs.factor},
                                 {"factor_from_baseline_sigma", bs.sigma},
                                 {"factor_from_robot", robot_factor},
                                 {"factor_from_robot_sigma", robot_sigma}});
  c.reread.push_back({"stereo_baseline_measured_mm", bs.measured_mm * factor});
  c.summary += "; the stereo pairs measure the baseline at " + formatFixed(bs.measured_mm, 3) +
               " mm against the given extrinsic's " + formatFixed(bs.given_mm, 3) + " mm";
  if (!robot_confirms) {
    c.summary += ", and the robot's motions hardly constrain a scale (factor " + formatSignificant(robot_factor, 3) +
                 " +- " + formatSignificant(robot_sigma, 2) + "): the given baseline may be the one wrong instead";
    c.fix.push_back("or, if the target's size is right, the stereo extrinsic's baseline is wrong: " +
                    formatFixed(bs.measured_mm, 3) + " mm where " + formatFixed(bs.given_mm, 3) +
                    " mm is given (stereo_baseline_m, the right camera_info's P (Tx = -fx baseline), or the TF from "
                    "camera_frame to camera_right_frame)");
  }
  return c;
}

// The baseline's scale, as the diagnosis' note says it.
std::string baselineNote(const BaselineScale& bs) {
  return "the stereo pairs measure the baseline at " + formatFixed(bs.measured_mm, 3) + " mm against the given " +
         formatFixed(bs.given_mm, 3) + " mm (factor " + formatSignificant(bs.factor, 4) + " +- " +
         formatSignificant(bs.sigma, 2) + ")";
}

// ---- the search --------------------------------------------------------------------------------------------------

// The re-readings worth a closed-form look: the scale factor when it differs from 1 beyond chance and the time
// offset of a moving stream always; the others when the samples disagree beyond the trigger.
std::vector<Reading> readings(const Reading& given, const Screen& given_screen, bool search, bool scale,
                              const DiagnosisOptions& o) {
  std::vector<Reading> out;
  if (given_screen.ok && scale) {
    if (const auto f = fitScale(given.set, given_screen.parent_T_camera.linear()); f && significantScale(*f, o)) {
      out.push_back(scaled(given, *f));
    }
  }
  if (auto t = timeOffsetReading(given, o)) out.push_back(std::move(*t));
  if (!search) return out;
  out.push_back(robotInverted(given));
  out.push_back(cameraInverted(given));
  for (int k = 1; k <= o.max_shift; ++k) {
    out.push_back(shifted(given, k));
    out.push_back(shifted(given, -k));
  }
  return out;
}

struct Screened {
  Reading reading;
  Screen screen;
};

// The re-readings whose closed form is clearly better than the reading as given, best first.
std::vector<Screened> screenReadings(const Reading& given, const Screen& given_screen, bool search, bool scale,
                                     const CalibrationOptions& options) {
  std::vector<Screened> out;
  const double ratio = options.diagnosis.screen_ratio;
  for (Reading& r : readings(given, given_screen, search, scale, options.diagnosis)) {
    const Screen s = screen(r, options);
    // A scale factor changes the translations alone: it is screened by them, with the scale margin.
    const bool better = r.factor
                            ? s.translation_units * options.diagnosis.scale_margin <= given_screen.translation_units
                            : s.noise_units * ratio <= given_screen.noise_units;
    if (s.ok && better) out.push_back({std::move(r), s});
  }
  // Best first: by how much each improves on the reading as given, in the kind it is screened by.
  const auto gain = [&](const Screened& x) {
    return x.reading.factor ? x.screen.translation_units / given_screen.translation_units
                            : x.screen.noise_units / given_screen.noise_units;
  };
  std::stable_sort(out.begin(), out.end(), [&](const Screened& a, const Screened& b) { return gain(a) < gain(b); });
  return out;
}

// Why the best re-reading is not reported, or "" when it is.
std::string refusal(const Reading& best, const Judged& given, const Judged& judged, const DiagnosisOptions& o,
                    double* difference) {
  if (!judged.ok) return "could not be calibrated: " + judged.error;
  const double margin = best.factor ? o.scale_margin : o.margin;
  const double sigmas = best.factor ? o.scale_held_out_sigmas : o.sigmas;
  if (given.ok && !beats(compare(given, judged, best), margin, sigmas, difference)) {
    return "does not predict held-out samples clearly better";
  }
  if (!plausible(judged, o)) {
    return "predicts held-out samples beyond the plausible noise of a rig";
  }
  if (best.factor && !significantScale({*best.factor, best.factor_sigma.value_or(kInf)}, o)) {
    return "has a factor within its own uncertainty of 1";
  }
  return "";
}

}  // namespace

Diagnosis diagnoseSetup(const SampleSet& set, const CalibrationOptions& options, const CalibrationResult& result) {
  const DiagnosisOptions& o = options.diagnosis;
  Diagnosis d;
  if (!o.enabled) {
    d.note = "off";
    return d;
  }
  if (auto s = stereoSwapped(set, options, result)) d.causes.push_back(std::move(*s));
  const Reading given = asGiven(set);
  const Screen given_screen = screen(given, options);
  d.noise_units = given_screen.noise_units;
  d.searched = !(given_screen.noise_units <= o.trigger_noise_units);
  // The reading as given refined and cross-validated, once, when a re-reading needs it beside.
  std::optional<Judged> given_judged;
  const auto judgedGiven = [&]() -> const Judged& {
    if (!given_judged) given_judged = judge(given, options);
    return *given_judged;
  };
  std::string baseline;
  bool scale_named = false;
  if (d.causes.empty() && given_screen.ok) {
    if (const auto bs = baselineScale(set, options.refinement.sigmas)) {
      baseline = "; " + baselineNote(*bs);
      std::string why;
      // Tested where the measurement is linear (u, not its inverse): a factor of 1.25 and one of 0.8 alike.
      const double u_error = std::abs(bs->u - 1.0);
      if (u_error > o.min_scale_error && u_error > o.baseline_sigmas * bs->u_sigma) {
        if (auto c = baselineCause(*bs, given, judgedGiven(), given_screen, set, options, &why)) {
          d.causes.push_back(std::move(*c));
          scale_named = true;
        } else {
          baseline += ", not named: " + why;
        }
      }
    }
  }
  std::vector<Screened> screened = screenReadings(given, given_screen, d.searched, !scale_named, options);
  const std::string searched =
      (d.searched ? "searched (the samples disagree by " + formatFixed(d.noise_units, 1) + " prior sigmas)"
                  : "not searched (the samples agree within " + formatFixed(d.noise_units, 1) + " prior sigmas)");
  if (screened.empty()) {
    d.note = searched + ": no " + (scale_named ? "other " : "") +
             "re-reading explains the samples better in closed form" + baseline;
    return d;
  }
  // Only the best is refined, beside the reading as given, both on every sample; the robot- and camera-inverted
  // readings explain the same samples (diagnosis.h) but carry their noise differently: both, when both passed.
  size_t chosen = 0;
  Judged judged_best = judge(screened.front().reading, options);
  const bool inverted = screened.front().reading.cause == "robot_pose_inverted" ||
                        screened.front().reading.cause == "camera_pose_inverted";
  const std::string twin_cause =
      screened.front().reading.cause == "robot_pose_inverted" ? "camera_pose_inverted" : "robot_pose_inverted";
  const auto twin = std::find_if(screened.begin(), screened.end(),
                                 [&](const Screened& x) { return inverted && x.reading.cause == twin_cause; });
  if (twin != screened.end()) {
    Judged other = judge(twin->reading, options);
    if (other.ok &&
        (!judged_best.ok || other.validation.median_translation_mm < judged_best.validation.median_translation_mm)) {
      judged_best = std::move(other);
      chosen = static_cast<size_t>(twin - screened.begin());
    }
  }
  Reading& best = screened[chosen].reading;
  const Judged& judged_given = judgedGiven();
  refineScale(&best, judged_best, given);
  double difference = 0.0;
  const std::string refused = refusal(best, judged_given, judged_best, o, &difference);
  if (!refused.empty()) {
    d.note = searched + ": the best " + (scale_named ? "other " : "") + "re-reading (" + best.cause + ") " + refused +
             baseline;
    return d;
  }
  DiagnosedCause c = causeOf(best, judged_given, judged_best, given_screen, screened[chosen].screen, set, o);
  c.difference_sigmas = difference;
  if (inverted) nameInversions(&c, judged_best, twin != screened.end(), set, o);
  d.causes.push_back(std::move(c));
  d.note = searched + baseline;
  return d;
}

std::vector<std::string> diagnosisLines(const Diagnosis& d) {
  std::vector<std::string> out;
  for (const DiagnosedCause& c : d.causes) {
    std::string name = c.cause;
    for (const auto& s : c.same_as) name += " or " + s;
    out.push_back(name + ": " + c.summary);
  }
  return out;
}

std::string describeDiagnosis(const Diagnosis& d) {
  std::string out;
  for (const std::string& line : diagnosisLines(d)) out += (out.empty() ? "" : "; ") + line;
  return out;
}

}  // namespace handeye_ata
