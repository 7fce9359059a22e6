#include "handeye_ata/core/motions.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>

#include "handeye_ata/core/error.h"
#include "handeye_ata/core/se3.h"
#include "handeye_ata/core/text.h"

namespace handeye_ata {

std::string toString(Pairing pairing) { return pairing == Pairing::All ? "all" : "consecutive"; }

Pairing parsePairing(const std::string& text) {
  if (text == "all") return Pairing::All;
  if (text == "consecutive") return Pairing::Consecutive;
  throw HandEyeError("unknown motion pairing '" + text + "' (expected consecutive or all)");
}

std::vector<std::pair<int, int>> motionPairs(int n, Pairing pairing, int max_pairs, int* partners) {
  std::vector<std::pair<int, int>> pairs;
  if (partners) *partners = 0;
  if (pairing == Pairing::Consecutive) {
    for (int i = 0; i + 1 < n; ++i) pairs.emplace_back(i, i + 1);
    return pairs;
  }
  const long long all = static_cast<long long>(n) * (n - 1) / 2;
  if (all <= max_pairs) {
    pairs.reserve(static_cast<size_t>(all));
    for (int i = 0; i < n; ++i)
      for (int j = i + 1; j < n; ++j) pairs.emplace_back(i, j);
    return pairs;
  }
  // Offsets below n / 2: then (i, i + s mod n) never repeats a pair, and every sample is in 2 k of them.
  const int half = (n - 1) / 2;  // >= 1: all > max_pairs >= 1 means n >= 3
  const int k = std::max(1, std::min(half, max_pairs / n));
  if (partners) *partners = k;
  pairs.reserve(static_cast<size_t>(k) * n);
  for (int m = 1; m <= k; ++m) {
    const int s = static_cast<int>(std::lround(static_cast<double>(m) * half / k));  // distinct, in [1, half]
    for (int i = 0; i < n; ++i) {
      const int j = (i + s) % n;
      pairs.emplace_back(std::min(i, j), std::max(i, j));
    }
  }
  return pairs;
}

std::string describeSubsampling(const MotionStats& stats, int max_pairs) {
  if (stats.partners == 0) return "";
  return "motions from " + std::to_string(stats.pairs_formed) + " of the " + std::to_string(stats.pairs_possible) +
         " sample pairs (more than max_pairs " + std::to_string(max_pairs) + "): each sample paired with " +
         std::to_string(stats.partners) + " others at offsets spread evenly over the recording";
}

namespace {

long long possiblePairs(int n, Pairing pairing) {
  if (n < 2) return 0;
  return pairing == Pairing::All ? static_cast<long long>(n) * (n - 1) / 2 : n - 1;
}

// cos(angle) of a rotation, (trace - 1) / 2: the filter compares cosines, so it needs no trigonometry.
double cosAngle(const Eigen::Isometry3d& T) { return 0.5 * (T.linear().trace() - 1.0); }

bool accept(double cos_a, double cos_b, const MotionOptions& options, MotionStats* stats) {
  ++stats->candidates;
  if (std::min(cos_a, cos_b) < std::cos(options.max_rotation_deg * kDegToRad)) {
    ++stats->left_out_near_180;
    return false;
  }
  if (std::max(cos_a, cos_b) > std::cos(options.min_rotation_deg * kDegToRad)) {
    ++stats->left_out_small_rotation;
    return false;
  }
  ++stats->used;
  return true;
}
}  // namespace

bool acceptMotion(const Motion& motion, const MotionOptions& options, MotionStats* stats) {
  return accept(cosAngle(motion.A), cosAngle(motion.B), options, stats);
}

MotionSet buildMotions(const std::vector<Eigen::Isometry3d>& anchor_T_parent,
                       const std::vector<Eigen::Isometry3d>& camera_T_target, const MotionOptions& options) {
  if (anchor_T_parent.size() != camera_T_target.size()) {
    throw HandEyeError("robot and camera pose lists differ in length");
  }
  MotionSet set;
  const int n = static_cast<int>(anchor_T_parent.size());
  const auto pairs = motionPairs(n, options.pairing, options.max_pairs, &set.stats.partners);
  set.stats.pairs_possible = possiblePairs(n, options.pairing);
  set.stats.pairs_formed = static_cast<long long>(pairs.size());
  for (const auto& [i, j] : pairs) {
    Motion m;
    m.i = i;
    m.j = j;
    m.A = camera_T_target[j] * camera_T_target[i].inverse();  // Eq. 3
    m.B = anchor_T_parent[j].inverse() * anchor_T_parent[i];  // Eq. 4
    if (acceptMotion(m, options, &set.stats)) set.motions.push_back(m);
  }
  return set;
}

MotionSet buildStereoMotions(const std::vector<Eigen::Isometry3d>& anchor_T_parent,
                             const std::vector<Eigen::Isometry3d>& camera_T_target,
                             const std::vector<Eigen::Isometry3d>& camera_right_T_target,
                             const Eigen::Isometry3d& left_T_right, const MotionOptions& options) {
  const size_t n = anchor_T_parent.size();
  if (camera_T_target.size() != n || camera_right_T_target.size() != n) {
    throw HandEyeError("robot, left and right camera pose lists differ in length");
  }
  // The right camera's view of the target expressed as a pose of the target in the left camera frame.
  std::vector<Eigen::Isometry3d> left_T_target_via_right(n), left_inverse(n), right_inverse(n);
  for (size_t i = 0; i < n; ++i) {
    left_T_target_via_right[i] = left_T_right * camera_right_T_target[i];
    left_inverse[i] = camera_T_target[i].inverse();
    right_inverse[i] = left_T_target_via_right[i].inverse();
  }
  MotionSet set;
  const auto pairs = motionPairs(static_cast<int>(n), options.pairing, options.max_pairs, &set.stats.partners);
  set.stats.pairs_possible = possiblePairs(static_cast<int>(n), options.pairing);
  set.stats.pairs_formed = static_cast<long long>(pairs.size());
  for (const auto& [i, j] : pairs) {
    Motion m;
    m.i = i;
    m.j = j;
    m.B = anchor_T_parent[j].inverse() * anchor_T_parent[i];  // Eq. 4, shared by the four
    const double cos_b = cosAngle(m.B);
    const struct {
      MotionKind kind;
      const Eigen::Isometry3d& later;
      const Eigen::Isometry3d& earlier_inverse;
    } kinds[] = {
        {MotionKind::Left, camera_T_target[j], left_inverse[i]},               // Eq. 19
        {MotionKind::Right, left_T_target_via_right[j], right_inverse[i]},     // Eq. 22
        {MotionKind::LeftRight, camera_T_target[j], right_inverse[i]},         // Eq. 23
        {MotionKind::RightLeft, left_T_target_via_right[j], left_inverse[i]},  // Eq. 24
    };
    for (const auto& k : kinds) {
      m.kind = k.kind;
      m.A = k.later * k.earlier_inverse;
      if (accept(cosAngle(m.A), cos_b, options, &set.stats)) set.motions.push_back(m);
    }
  }
  return set;
}

MotionDiagnostics diagnoseMotions(const std::vector<Motion>& motions) {
  MotionDiagnostics d;
  // Scatter of the robot rotation axes weighted by the squared angle (large rotations have reliable
  // axes); sign-free because n n^T = (-n)(-n)^T. The spread is the angle whose sine squared is the ratio
  // of the second to the first principal value.
  Eigen::Matrix3d S = Eigen::Matrix3d::Zero();
  std::vector<double> angles;
  for (const auto& m : motions) {
    // Stereo motion sets repeat each robot motion four times; the robot motions are what is diagnosed.
    if (m.kind != MotionKind::Left) continue;
    const Eigen::Vector3d w = logSO3(m.B.linear());
    S += w * w.transpose();
    angles.push_back(w.norm() * kRadToDeg);
    d.max_rotation_deg = std::max(d.max_rotation_deg, w.norm() * kRadToDeg);
    d.max_translation_mm = std::max(d.max_translation_mm, m.B.translation().norm() * 1000.0);
  }
  d.median_rotation_deg = median(angles);
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(S);
  const Eigen::Vector3d l = eig.eigenvalues();  // ascending
  if (l(2) > 0.0) {
    d.axis_spread_deg = std::asin(std::min(1.0, std::sqrt(std::max(0.0, l(1) / l(2))))) * kRadToDeg;
  }
  if (d.axis_spread_deg < 10.0) {
    d.warnings.push_back("rotation axes span only one direction (spread " + formatFixed(d.axis_spread_deg, 1) +
                         " deg): rotate about at least two different axes");
  }
  if (d.max_rotation_deg < 5.0) {
    d.warnings.push_back("largest motion rotation is " + formatFixed(d.max_rotation_deg, 1) +
                         " deg: small rotations make the translation poorly determined");
  }
  return d;
}

}  // namespace handeye_ata
