#include "handeye_ata/pipeline/consensus.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <optional>
#include <random>

#include "handeye_ata/core/error.h"
#include "handeye_ata/core/se3.h"
#include "handeye_ata/solvers/park.h"

namespace handeye_ata {

namespace {

constexpr double kConfidence = 0.999;  // of having tried at least one all-inlier subset
constexpr int kMinHypotheses = 10;
constexpr int kMinSamples = 4;

// The inputs every step reads.
struct Problem {
  Setup setup;
  const std::vector<Eigen::Isometry3d>& P;  // anchor_T_parent
  const std::vector<Eigen::Isometry3d>& C;  // camera_T_target
  const std::vector<Eigen::Isometry3d>& E;  // per-sample stereo extrinsics (empty for mono)
  const NoiseSigmas& sigmas;
  const OutlierOptions& options;
  const MotionOptions& motion_options;
  int n() const { return static_cast<int>(P.size()); }
};

// Park-Martin on all pairs of `use` (at most max_pairs of them), or nothing when the motions are degenerate.
std::optional<Eigen::Isometry3d> solveSubset(const Problem& pb, const std::vector<int>& use) {
  std::vector<Eigen::Isometry3d> p, c;
  p.reserve(use.size());
  c.reserve(use.size());
  for (int i : use) {
    p.push_back(pb.P[i]);
    c.push_back(pb.C[i]);
  }
  MotionOptions mo = pb.motion_options;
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

// Distance of sample i's implied target pose P H C from a model's, rotation and translation each in units of the
// noise the sample is expected to carry under Eq. 26 (right-multiplied noise), as a Mahalanobis length:
//  - rotation: the robot's rotation noise (isotropic, on the anchor's axes too) plus the camera's about the
//    target's axes (PnP's terms: in-plane and about the normal), turned onto the anchor's axes by the implied pose;
//  - translation: the two translation noises, the camera's on its own axes (across and along the optical axis)
//    turned onto the anchor's, plus the robot's rotation noise times its lever arm, effector to target (the target
//    in the parent frame for eye_in_hand, the implied target itself for eye_on_base), taken isotropic. The
//    camera's rotation noise turns the target frame about its own origin and moves no point of it there.
// With isotropic camera sigmas these are the plain lengths over the per-axis sigma. Samples far from the effector
// are noisier, so distances are compared in these units, not in metres.
struct NoiseDistance {
  double rotation = 0.0, translation = 0.0;
};

NoiseDistance noiseDistance(Setup setup, const NoiseSigmas& s, const Eigen::Isometry3d& P, const Eigen::Isometry3d& H,
                            const Eigen::Isometry3d& C, const Eigen::Isometry3d& model) {
  const Eigen::Isometry3d implied = P * H * C;
  const Matrix6d camera = cameraPoseCovariance(s, C.linear());  // on the target's axes
  const Eigen::Matrix3d R = implied.linear();                   // target axes -> anchor axes
  const double robot_r = s.robot_rotation_deg * kDegToRad;
  const Eigen::Matrix3d rotation =
      robot_r * robot_r * Eigen::Matrix3d::Identity() + R * camera.topLeftCorner<3, 3>() * R.transpose();
  const double lever = setup == Setup::EyeInHand ? (H * C).translation().norm() : implied.translation().norm();
  const double isotropic = s.robot_translation_m * s.robot_translation_m + std::pow(robot_r * lever, 2);
  const Eigen::Matrix3d translation =
      isotropic * Eigen::Matrix3d::Identity() + R * camera.bottomRightCorner<3, 3>() * R.transpose();
  const Eigen::Vector3d e_r = logSO3(implied.linear() * model.linear().transpose());
  const Eigen::Vector3d e_t = implied.translation() - model.translation();
  NoiseDistance d;
  d.rotation = std::sqrt(std::max(0.0, e_r.dot(rotation.ldlt().solve(e_r))));
  d.translation = std::sqrt(std::max(0.0, e_t.dot(translation.ldlt().solve(e_t))));
  return d;
}

// The minimal subsets to try: all of them when there are few, else `hypotheses` drawn with a fixed seed.
std::vector<std::array<int, 3>> drawSubsets(int n, int hypotheses, long long* possible) {
  std::vector<std::array<int, 3>> subsets;
  *possible = static_cast<long long>(n) * (n - 1) * (n - 2) / 6;
  if (*possible <= hypotheses) {
    for (int a = 0; a < n; ++a)
      for (int b = a + 1; b < n; ++b)
        for (int c = b + 1; c < n; ++c) subsets.push_back({a, b, c});
    return subsets;
  }
  std::mt19937_64 rng(1);
  std::uniform_int_distribution<int> pick(0, n - 1);
  while (static_cast<int>(subsets.size()) < hypotheses) {
    const std::array<int, 3> s{pick(rng), pick(rng), pick(rng)};
    if (s[0] != s[1] && s[1] != s[2] && s[0] != s[2]) subsets.push_back(s);
  }
  return subsets;
}

// Squared distance of every sample's implied target pose from the subset's mean, in noise units.
std::vector<double> scoreHypothesis(const Problem& pb, const std::array<int, 3>& s, const Eigen::Isometry3d& H) {
  const Eigen::Isometry3d T =
      meanPose({impliedTarget(pb.P[s[0]], H, pb.C[s[0]]), impliedTarget(pb.P[s[1]], H, pb.C[s[1]]),
                impliedTarget(pb.P[s[2]], H, pb.C[s[2]])});
  std::vector<double> r(pb.n());
  for (int i = 0; i < pb.n(); ++i) {
    const NoiseDistance d = noiseDistance(pb.setup, pb.sigmas, pb.P[i], H, pb.C[i], T);
    r[i] = d.rotation * d.rotation + d.translation * d.translation;
  }
  return r;
}

struct Best {
  double score = std::numeric_limits<double>::infinity();  // median squared distance
  std::vector<double> residuals;                           // empty when no subset gave a transform
};

// Step 1, least median of squares; stops once a clean subset has almost surely been drawn, given the best
// hypothesis' inlier fraction.
Best leastMedianOfSquares(const Problem& pb, const std::vector<std::array<int, 3>>& subsets, int* tried) {
  Best best;
  const double k = pb.options.threshold;
  for (const auto& s : subsets) {
    const auto H = solveSubset(pb, {s[0], s[1], s[2]});
    ++*tried;
    if (!H) continue;
    std::vector<double> r = scoreHypothesis(pb, s, *H);
    const double score = median(r);
    if (score < best.score) {
      best.score = score;
      best.residuals = std::move(r);
    }
    if (best.residuals.empty() || *tried < kMinHypotheses) continue;
    const double limit = k * k * std::max(best.score, 1.0);
    const double w = std::count_if(best.residuals.begin(), best.residuals.end(), [&](double v) { return v <= limit; }) /
                     double(pb.n());
    const double needed = w >= 1.0 ? 0.0 : std::log(1.0 - kConfidence) / std::log(1.0 - w * w * w);
    if (*tried >= needed) break;
  }
  return best;
}

std::vector<double> pick(const std::vector<double>& v, const std::vector<int>& indices) {
  std::vector<double> out;
  out.reserve(indices.size());
  for (int i : indices) out.push_back(v[static_cast<size_t>(i)]);
  return out;
}

// Step 2: distances of every sample from the majority's refit, in metres and degrees (into `out`) and in
// noise units; a sample is an outlier beyond `threshold` times the majority's median in either.
std::vector<bool> markOutliers(const Problem& pb, const std::vector<int>& majority, const Eigen::Isometry3d& H,
                               Consensus* out, std::vector<double>* z_r, std::vector<double>* z_t) {
  const int n = pb.n();
  std::vector<Eigen::Isometry3d> implied(n), implied_majority;
  for (int i = 0; i < n; ++i) implied[i] = impliedTarget(pb.P[i], H, pb.C[i]);
  for (int i : majority) implied_majority.push_back(implied[i]);
  const Eigen::Isometry3d T = robustMeanPose(implied_majority);
  out->rotation_deg.resize(n);
  out->translation_mm.resize(n);
  z_r->resize(n);
  z_t->resize(n);
  for (int i = 0; i < n; ++i) {
    const PoseError e = poseError(implied[i], T);
    out->rotation_deg[i] = e.rotation_rad / kDegToRad;
    out->translation_mm[i] = e.translation * 1000.0;
    const NoiseDistance d = noiseDistance(pb.setup, pb.sigmas, pb.P[i], H, pb.C[i], T);
    (*z_r)[i] = d.rotation;
    (*z_t)[i] = d.translation;
  }
  // In noise units; the floor of 1 keeps data far cleaner than the sigmas from being split by round-off.
  const double k = pb.options.threshold;
  const double limit_r = k * std::max(median(pick(*z_r, majority)), 1.0);
  const double limit_t = k * std::max(median(pick(*z_t, majority)), 1.0);
  std::vector<bool> outlier(n, false);
  for (int i = 0; i < n; ++i) outlier[i] = (*z_r)[i] > limit_r || (*z_t)[i] > limit_t;
  return outlier;
}

// A stereo sample whose two cameras disagree about the rig (a wrong right-camera pose) is an outlier too.
void markStereoOutliers(const Problem& pb, const std::vector<int>& majority, std::vector<bool>* outlier) {
  std::vector<Eigen::Isometry3d> e_majority;
  for (int i : majority) e_majority.push_back(pb.E[i]);
  const Eigen::Isometry3d E_mean = robustMeanPose(e_majority);
  std::vector<double> dr(pb.n()), dt(pb.n());
  for (int i = 0; i < pb.n(); ++i) {
    const PoseError e = poseError(pb.E[i], E_mean);
    dr[i] = e.rotation_rad;
    dt[i] = e.translation;
  }
  const double k = pb.options.threshold;
  // Two camera poses' noise, each of the size of its per-axis RMS (PnP's terms as one length).
  const double floor_r = std::sqrt(2.0) * cameraRotationRmsDeg(pb.sigmas) * kDegToRad;
  const double floor_t = std::sqrt(2.0) * cameraTranslationRmsM(pb.sigmas);
  const double limit_r = k * std::max(median(pick(dr, majority)), floor_r);
  const double limit_t = k * std::max(median(pick(dt, majority)), floor_t);
  for (int i = 0; i < pb.n(); ++i) {
    if (dr[i] > limit_r || dt[i] > limit_t) (*outlier)[i] = true;
  }
}

}  // namespace

Consensus findConsensus(Setup setup, const std::vector<Eigen::Isometry3d>& P, const std::vector<Eigen::Isometry3d>& C,
                        const std::vector<Eigen::Isometry3d>& E, const NoiseSigmas& sigmas,
                        const OutlierOptions& options, const MotionOptions& motion_options) {
  const Problem pb{setup, P, C, E, sigmas, options, motion_options};
  const int n = pb.n();
  Consensus out;
  out.inliers.resize(n);
  for (int i = 0; i < n; ++i) out.inliers[i] = i;
  if (!options.reject) {
    out.note = "off";
    return out;
  }
  const int min_samples = std::max(options.min_samples, kMinSamples);
  if (n < min_samples) {
    out.note = "skipped: " + std::to_string(n) + " samples are too few to tell which disagree (minimum " +
               std::to_string(min_samples) + ")";
    return out;
  }

  // 1. Least median of squares over minimal subsets.
  const std::vector<std::array<int, 3>> subsets = drawSubsets(n, options.hypotheses, &out.subsets_possible);
  const Best best = leastMedianOfSquares(pb, subsets, &out.hypotheses_tried);
  if (best.residuals.empty()) {
    out.note = "skipped: no subset of 3 samples gave a hand-eye transform (degenerate motions)";
    return out;
  }

  // 2. Refit on the majority, then test every sample against the refit.
  std::vector<int> majority;
  const double limit = options.threshold * options.threshold * std::max(best.score, 1.0);
  for (int i = 0; i < n; ++i)
    if (best.residuals[i] <= limit) majority.push_back(i);
  const auto H = solveSubset(pb, majority);
  if (!H) {
    out.note = "skipped: the majority's motions are degenerate";
    return out;
  }
  std::vector<double> z_r, z_t;
  std::vector<bool> outlier = markOutliers(pb, majority, *H, &out, &z_r, &z_t);
  if (!E.empty()) markStereoOutliers(pb, majority, &outlier);

  std::vector<int> kept;
  for (int i = 0; i < n; ++i)
    if (!outlier[i]) kept.push_back(i);
  out.median_rotation_units = median(pick(z_r, kept));
  out.median_translation_units = median(pick(z_t, kept));
  out.median_noise_units = std::max(out.median_rotation_units, out.median_translation_units);

  // 3. Nothing is rejected when more than half would be.
  const int rejected = n - static_cast<int>(kept.size());
  if (2 * rejected > n || n - rejected < 3) {
    out.note = "no consensus: " + std::to_string(rejected) + " of " + std::to_string(n) +
               " samples disagree with the best model, so none were rejected";
    return out;
  }
  out.applied = true;
  out.inliers = kept;
  for (int i = 0; i < n; ++i)
    if (outlier[i]) out.outliers.push_back(i);
  return out;
}

NoiseUnits noiseUnits(const SampleSet& set, const std::vector<int>& use, const Eigen::Isometry3d& H,
                      const Eigen::Isometry3d& anchor_T_target, const NoiseSigmas& sigmas) {
  std::vector<double> z_r, z_t;
  for (int i : use) {
    const Sample& s = set.samples[static_cast<size_t>(i)];
    const Eigen::Isometry3d P = anchorTParent(set.setup, s.base_T_effector);
    const NoiseDistance d = noiseDistance(set.setup, sigmas, P, H, s.camera_T_target, anchor_T_target);
    z_r.push_back(d.rotation);
    z_t.push_back(d.translation);
  }
  return {median(z_r), median(z_t)};
}

NoiseUnits impliedTargetUnits(Setup setup, const NoiseSigmas& sigmas, const Eigen::Isometry3d& anchor_T_parent,
                              const Eigen::Isometry3d& parent_T_camera, const Eigen::Isometry3d& camera_T_target,
                              const Eigen::Isometry3d& anchor_T_target) {
  const NoiseDistance d =
      noiseDistance(setup, sigmas, anchor_T_parent, parent_T_camera, camera_T_target, anchor_T_target);
  return {d.rotation, d.translation};
}

double medianNoiseUnits(const SampleSet& set, const std::vector<int>& use, const Eigen::Isometry3d& H,
                        const Eigen::Isometry3d& anchor_T_target, const NoiseSigmas& sigmas) {
  return noiseUnits(set, use, H, anchor_T_target, sigmas).larger();
}

}  // namespace handeye_ata
