// Where an arm may go while collecting samples: an RCM chain within joint limits, a box of effector positions
// taught by moving the arm to its corners, or a file of reachable poses. Candidates for the next pose are drawn
// from it (the next-best-pose search, pipeline/next_pose.h).
//
// Frames: every pose is base_T_effector (the effector in the robot base frame, metres); a taught box bounds the
// effector's position in the base frame.
#pragma once

#include <Eigen/Geometry>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include "handeye_ata/core/rcm_chain.h"

namespace handeye_ata {

/// A pose the arm can reach, with its joints when the workspace is a chain (empty otherwise).
struct Candidate {
  Eigen::Isometry3d base_T_effector = Eigen::Isometry3d::Identity();
  std::vector<double> joints;
};

/// The axis-aligned box of the taught effector positions. Throws HandEyeError when there are fewer than 4 points
/// (the corners of a volume) or when they span no volume (all on one line or plane parallel to an axis plane
/// within `min_extent_m`).
Eigen::AlignedBox3d taughtBox(const std::vector<Eigen::Vector3d>& points, double min_extent_m = 1e-3);

/// `count` candidates of an RCM chain: joints uniform within `limits`, kept when the effector lies in `box` (if
/// given). Fewer come back when the box leaves little of the joint range (at most 20 draws per candidate).
std::vector<Candidate> sampleRcmCandidates(const RcmChain& chain, const JointLimits& limits,
                                           const std::optional<Eigen::AlignedBox3d>& box, int count,
                                           std::mt19937_64& rng);

/// Reachable poses from a YAML file: `poses: [{translation: [x, y, z], rotation: [qx, qy, qz, qw]}, ...]` (m, ROS
/// quaternion order), each optionally with `joints: [...]`. Throws HandEyeError naming the file and the entry.
std::vector<Candidate> loadCandidatesFile(const std::string& path);

/// The waypoints of a joint-space move from `from` to `to` (same size) in equal steps, none larger than `max_step`
/// per joint (same size, every entry positive); the last one is `to`, `from` is not included.
std::vector<std::vector<double>> splitMove(const std::vector<double>& from, const std::vector<double>& to,
                                           const std::vector<double>& max_step);

}  // namespace handeye_ata
