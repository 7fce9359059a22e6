#include "handeye_ata/pipeline/consensus.h"

#include <algorithm>
#include <array>
#include <limits>
#include <optional>
#include <cmath>
#include <random>

#include "handeye_ata/core/error.h"
#include "handeye_ata/core/se3.h"
#include "handeye_ata/solvers/park.h"

namespace handeye_ata {

namespace {

constexpr double kConfidence = 0.999;  // of having tried at least one all-inlier subset
constexpr int kMinHypotheses = 10;

// Park-Martin on all pairs of `use`, or nothing when the motions are degenerate.
std::optional<Eigen::Isometry3d> solveSubset(const std::vector<Eigen::Isometry3d>& P,
                                             const std::vector<Eigen::Isometry3d>& C, const std::vector<int>& use,
                                             const MotionOptions& motion_options) {
  std::vector<Eigen::Isometry3d> p, c;
  for (int i : use) {
    p.push_back(P[i]);
    c.push_back(C[i]);
  }
  MotionOptions mo = motion_options;
  mo.pairing = Pairing::All;
  const MotionSet motions = buildMotions(p, c, mo);
  if (motions.motions.size() < 2) return std::nullopt;
  try {
    const Eigen::Isometry3d X = solvePark(motions.motions, SolverOptions()).camera_T_parent;
    if (!isFinite(X)) return std::nullopt;
    return X.inverse();
  } catch (const HandEyeError&) {
    return std::nullopt;  // parallel axes
  }
}

Eigen::Isometry3d impliedTarget(const Eigen::Isometry3d& P, const Eigen::Isometry3d& H, const Eigen::Isometry3d& C) {
  return P * H * C;
}

// Expected translation noise of sample i's implied target pose under Eq. 26 (noise right-multiplied): the
// two translation noises, plus the robot's rotation noise times its lever arm, effector to target (the
// target in the parent frame for eye_in_hand, the implied target itself for eye_on_base). The camera's
// rotation noise turns the target frame about its own origin and moves no point of it there. Samples far
// from the effector are noisier, so distances are compared in these units, not in metres.
double translationUnit(Setup setup, const NoiseSigmas& s, const Eigen::Isometry3d& P, const Eigen::Isometry3d& H,
                       const Eigen::Isometry3d& C) {
  const double lever = setup == Setup::EyeInHand ? (H * C).translation().norm() : (P * H * C).translation().norm();
  const double r_robot = s.robot_rotation_deg * kDegToRad * lever;
  return std::sqrt(s.robot_translation_m * s.robot_translation_m + s.camera_translation_m * s.camera_translation_m +
                   r_robot * r_robot);
}

}  // namespace

Consensus findConsensus(Setup setup, const std::vector<Eigen::Isometry3d>& P, const std::vector<Eigen::Isometry3d>& C,
                        const std::vector<Eigen::Isometry3d>& E, const NoiseSigmas& sigmas,
                        const OutlierOptions& options, const MotionOptions& motion_options) {
  const int n = static_cast<int>(P.size());
  Consensus out;
  out.inliers.resize(n);
  for (int i = 0; i < n; ++i) out.inliers[i] = i;
  if (!options.reject) {
    out.note = "off";
    return out;
  }
  if (n < std::max(options.min_samples, 4)) {
    out.note = "skipped: " + std::to_string(n) + " samples are too few to tell which disagree (minimum " +
               std::to_string(std::max(options.min_samples, 4)) + ")";
    return out;
  }
  // Noise units: a pose implied by one sample carries robot and camera noise (translationUnit).
  const double unit_r = std::hypot(sigmas.robot_rotation_deg, sigmas.camera_rotation_deg) * kDegToRad;
  const double k = options.threshold;

  // 1. Least median of squares over minimal subsets.
  std::vector<std::array<int, 3>> subsets;
  const long long total = static_cast<long long>(n) * (n - 1) * (n - 2) / 6;
  if (total <= options.hypotheses) {
    for (int a = 0; a < n; ++a)
      for (int b = a + 1; b < n; ++b)
        for (int c = b + 1; c < n; ++c) subsets.push_back({a, b, c});
  } else {
    std::mt19937_64 rng(1);
    std::uniform_int_distribution<int> pick(0, n - 1);
    while (static_cast<int>(subsets.size()) < options.hypotheses) {
      std::array<int, 3> s{pick(rng), pick(rng), pick(rng)};
      if (s[0] == s[1] || s[1] == s[2] || s[0] == s[2]) continue;
      subsets.push_back(s);
    }
  }
  double best_score = std::numeric_limits<double>::infinity();
  std::vector<double> best_r;
  std::vector<double> r(n);
  for (const auto& s : subsets) {
    const auto H = solveSubset(P, C, {s[0], s[1], s[2]}, motion_options);
    ++out.hypotheses_tried;
    if (!H) continue;
    const Eigen::Isometry3d T =
        meanPose({impliedTarget(P[s[0]], *H, C[s[0]]), impliedTarget(P[s[1]], *H, C[s[1]]),
                  impliedTarget(P[s[2]], *H, C[s[2]])});
    for (int i = 0; i < n; ++i) {
      const PoseError e = poseError(impliedTarget(P[i], *H, C[i]), T);
      r[i] = std::pow(e.rotation_rad / unit_r, 2) + std::pow(e.translation / translationUnit(setup, sigmas, P[i], *H, C[i]), 2);
    }
    const double score = median(r);
    if (score < best_score) {
      best_score = score;
      best_r = r;
    }
    // Stop once a clean subset has almost surely been drawn, given the best hypothesis' inlier fraction.
    if (best_r.empty() || out.hypotheses_tried < kMinHypotheses) continue;
    const double limit = k * k * std::max(best_score, 1.0);
    const double w = std::count_if(best_r.begin(), best_r.end(), [&](double v) { return v <= limit; }) / double(n);
    const double needed = w >= 1.0 ? 0.0 : std::log(1.0 - kConfidence) / std::log(1.0 - w * w * w);
    if (out.hypotheses_tried >= needed) break;
  }
  if (best_r.empty()) {
    out.note = "skipped: no subset of 3 samples gave a hand-eye transform (degenerate motions)";
    return out;
  }

  // 2. Refit on the majority, then test every sample against the refit.
  std::vector<int> majority;
  const double limit = k * k * std::max(best_score, 1.0);
  for (int i = 0; i < n; ++i)
    if (best_r[i] <= limit) majority.push_back(i);
  const auto H = solveSubset(P, C, majority, motion_options);
  if (!H) {
    out.note = "skipped: the majority's motions are degenerate";
    return out;
  }
  std::vector<Eigen::Isometry3d> implied(n), implied_majority;
  for (int i = 0; i < n; ++i) implied[i] = impliedTarget(P[i], *H, C[i]);
  for (int i : majority) implied_majority.push_back(implied[i]);
  const Eigen::Isometry3d T = robustMeanPose(implied_majority);
  out.rotation_deg.resize(n);
  out.translation_mm.resize(n);
  std::vector<double> z_r(n), z_t(n), maj_r, maj_t;
  for (int i = 0; i < n; ++i) {
    const PoseError e = poseError(implied[i], T);
    out.rotation_deg[i] = e.rotation_rad / kDegToRad;
    out.translation_mm[i] = e.translation * 1000.0;
    z_r[i] = e.rotation_rad / unit_r;
    z_t[i] = e.translation / translationUnit(setup, sigmas, P[i], *H, C[i]);
  }
  for (int i : majority) {
    maj_r.push_back(z_r[i]);
    maj_t.push_back(z_t[i]);
  }
  // In noise units; the floor of 1 keeps data far cleaner than the sigmas from being split by round-off.
  const double limit_r = k * std::max(median(maj_r), 1.0);
  const double limit_t = k * std::max(median(maj_t), 1.0);
  std::vector<bool> outlier(n, false);
  for (int i = 0; i < n; ++i) outlier[i] = z_r[i] > limit_r || z_t[i] > limit_t;

  if (!E.empty()) {
    // A sample whose two cameras disagree about the rig: a wrong right-camera pose.
    std::vector<Eigen::Isometry3d> e_majority;
    for (int i : majority) e_majority.push_back(E[i]);
    const Eigen::Isometry3d E_mean = robustMeanPose(e_majority);
    std::vector<double> dr(n), dt(n), mr, mt;
    for (int i = 0; i < n; ++i) {
      const PoseError e = poseError(E[i], E_mean);
      dr[i] = e.rotation_rad;
      dt[i] = e.translation;
    }
    for (int i : majority) {
      mr.push_back(dr[i]);
      mt.push_back(dt[i]);
    }
    const double floor_r = std::sqrt(2.0) * sigmas.camera_rotation_deg * kDegToRad;
    const double floor_t = std::sqrt(2.0) * sigmas.camera_translation_m;
    for (int i = 0; i < n; ++i) {
      if (dr[i] > k * std::max(median(mr), floor_r) || dt[i] > k * std::max(median(mt), floor_t)) outlier[i] = true;
    }
  }

  std::vector<double> kept_r, kept_t;
  for (int i = 0; i < n; ++i) {
    if (!outlier[i]) {
      kept_r.push_back(z_r[i]);
      kept_t.push_back(z_t[i]);
    }
  }
  out.median_rotation_units = median(kept_r);
  out.median_translation_units = median(kept_t);
  out.median_noise_units = std::max(out.median_rotation_units, out.median_translation_units);
  const int rejected = static_cast<int>(std::count(outlier.begin(), outlier.end(), true));
  if (2 * rejected > n || n - rejected < 3) {
    out.note = "no consensus: " + std::to_string(rejected) + " of " + std::to_string(n) +
               " samples disagree with the best model, so none were rejected";
    return out;
  }
  out.applied = true;
  out.inliers.clear();
  for (int i = 0; i < n; ++i) (outlier[i] ? out.outliers : out.inliers).push_back(i);
  return out;
}

double medianNoiseUnits(const SampleSet& set, const std::vector<int>& use, const Eigen::Isometry3d& H,
                        const Eigen::Isometry3d& anchor_T_target, const NoiseSigmas& sigmas) {
  const double unit_r = std::hypot(sigmas.robot_rotation_deg, sigmas.camera_rotation_deg) * kDegToRad;
  std::vector<double> z_r, z_t;
  for (int i : use) {
    const Sample& s = set.samples[static_cast<size_t>(i)];
    const Eigen::Isometry3d P = anchorTParent(set.setup, s.base_T_effector);
    const PoseError e = poseError(impliedTarget(P, H, s.camera_T_target), anchor_T_target);
    z_r.push_back(e.rotation_rad / unit_r);
    z_t.push_back(e.translation / translationUnit(set.setup, sigmas, P, H, s.camera_T_target));
  }
  return std::max(median(z_r), median(z_t));
}

}  // namespace handeye_ata
