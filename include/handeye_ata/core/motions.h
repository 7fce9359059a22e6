// Relative motions (the A and B of AX = XB, Eqs. 2-4) from absolute poses, for both setups.
//
// For samples i and j, with C = camera_T_target and P = anchor_T_parent (types.h):
//   A = C(j) * C(i)^-1     camera(j)_T_camera(i)   the camera motion (Eq. 3)
//   B = P(j)^-1 * P(i)     parent(j)_T_parent(i)   the robot motion  (Eq. 4)
//   X = camera_T_parent    (the paper's camT_robot), so that A X = X B (Eq. 2).
// For eye_in_hand P = base_T_effector; for eye_on_base P = effector_T_base, which turns the fixed camera
// into the same equation.
#pragma once

#include <Eigen/Geometry>
#include <string>
#include <vector>

#include "handeye_ata/core/types.h"

namespace handeye_ata {

/// Which camera observations a motion was formed from. Mono calibration uses Left only; the stereo
/// formulation (Eqs. 19, 22-24) adds the other three, each rewritten as a motion of the left camera.
enum class MotionKind { Left, Right, LeftRight, RightLeft };

struct Motion {
  Eigen::Isometry3d A = Eigen::Isometry3d::Identity();  // camera(j)_T_camera(i), left camera frame
  Eigen::Isometry3d B = Eigen::Isometry3d::Identity();  // parent(j)_T_parent(i)
  int i = 0;                                            // sample index of the earlier pose
  int j = 0;                                            // sample index of the later pose
  MotionKind kind = MotionKind::Left;
};

enum class Pairing { Consecutive, All };
std::string toString(Pairing pairing);
Pairing parsePairing(const std::string& text);

struct MotionOptions {
  Pairing pairing = Pairing::All;
  // All pairs grow with the square of the samples: above this many, each sample is paired with
  // max_pairs / samples others at offsets spread evenly over the recording (motionPairs).
  int max_pairs = 100000;
  double min_rotation_deg = 1.0;    // motions rotating less carry no rotation-axis information
  double max_rotation_deg = 170.0;  // near 180 deg the log (Eq. 11) is not unique
};

/// How many candidate motions were kept and why the others were left out.
struct MotionStats {
  int candidates = 0;
  int used = 0;
  int left_out_small_rotation = 0;
  int left_out_near_180 = 0;
  int leftOut() const { return left_out_small_rotation + left_out_near_180; }
  // The sample pairs formed, of how many the pairing asks for; partners > 0 when all pairs were too many and
  // each sample was paired with `partners` others (motionPairs).
  long long pairs_possible = 0;
  long long pairs_formed = 0;
  int partners = 0;
};

struct MotionSet {
  std::vector<Motion> motions;
  MotionStats stats;
};

/// The sample index pairs (i, j), i < j, of the chosen pairing over n samples. All pairs, when there are at
/// most max_pairs of them; otherwise every sample i is paired with the samples (i + s) mod n for
/// k = max(1, max_pairs / n) offsets s spread evenly over [1, (n - 1) / 2], so that every sample takes part in
/// 2k motions, no pair repeats, and the motions span the whole recording. `partners` (when given) is set to k, or 0 for
/// all pairs.
std::vector<std::pair<int, int>> motionPairs(int n, Pairing pairing, int max_pairs = 100000, int* partners = nullptr);

/// One line saying how the motions were subsampled ("" when every pair of the pairing was formed).
std::string describeSubsampling(const MotionStats& stats, int max_pairs);

/// Forms the Left motions of the chosen pairs, leaving out (and counting) the ones whose rotation is
/// below min_rotation_deg (camera and robot both) or above max_rotation_deg (camera or robot).
MotionSet buildMotions(const std::vector<Eigen::Isometry3d>& anchor_T_parent,
                       const std::vector<Eigen::Isometry3d>& camera_T_target, const MotionOptions& options);

/// The stereo formulation (Algorithm 2): for every chosen pair, the four camera motions of Eqs. 19 and
/// 22-24 against the same robot motion B, each rewritten as a motion of the left camera so that every
/// solver runs on them unchanged. With Z = right_T_left = left_T_right^-1, C^L = camera_T_target and
/// C^R = camera_right_T_target:
///   Left       A_L          = C^L(j) C^L(i)^-1                          (Eq. 19)
///   Right      Z^-1 A_R Z   = left_T_right C^R(j) C^R(i)^-1 right_T_left  (Eq. 22, A_R = C^R(j) C^R(i)^-1)
///   LeftRight  A_LR Z       = C^L(j) C^R(i)^-1 right_T_left             (Eq. 23)
///   RightLeft  Z^-1 A_RL    = left_T_right C^R(j) C^L(i)^-1             (Eq. 24)
/// i.e. the four combinations of the left camera pose and the right one seen through the extrinsic,
/// left_T_right C^R, at the two instants. The filters of `options` apply to each motion.
MotionSet buildStereoMotions(const std::vector<Eigen::Isometry3d>& anchor_T_parent,
                             const std::vector<Eigen::Isometry3d>& camera_T_target,
                             const std::vector<Eigen::Isometry3d>& camera_right_T_target,
                             const Eigen::Isometry3d& left_T_right, const MotionOptions& options);

/// True when the motion passes the rotation-angle filter of `options`; otherwise counts it in `stats`.
bool acceptMotion(const Motion& motion, const MotionOptions& options, MotionStats* stats);

/// What the motions allow: the spread of their rotation axes (0 = all parallel, 90 = two orthogonal
/// families equally represented), their largest rotation and translation, and plain-language warnings.
struct MotionDiagnostics {
  double axis_spread_deg = 0.0;
  double max_rotation_deg = 0.0;
  double median_rotation_deg = 0.0;
  double max_translation_mm = 0.0;
  std::vector<std::string> warnings;
  // One plain-language line, "good: ...", "fair: ..." or "poor: ...", saying what limits the accuracy
  // (motionVerdict); set by calibrate().
  std::string verdict;
};

/// Axis spread and ranges of a motion set (robot motions B).
MotionDiagnostics diagnoseMotions(const std::vector<Motion>& motions);

}  // namespace handeye_ata
