#include "handeye_ata/core/workspace.h"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>

#include "handeye_ata/core/error.h"
#include "handeye_ata/core/text.h"
#include "handeye_ata/core/yaml_util.h"

namespace handeye_ata {

Eigen::AlignedBox3d taughtBox(const std::vector<Eigen::Vector3d>& points, double min_extent_m) {
  if (points.size() < 4) {
    throw HandEyeError("taught workspace: " + std::to_string(points.size()) +
                       (points.size() == 1 ? " point" : " points") +
                       "; at least 4 are needed (move the arm to the corners of the volume it may use)");
  }
  Eigen::AlignedBox3d box;
  for (size_t i = 0; i < points.size(); ++i) {
    if (!points[i].allFinite()) throw HandEyeError("taught workspace: point " + std::to_string(i) + " is not finite");
    box.extend(points[i]);
  }
  const Eigen::Vector3d size = box.sizes();
  for (int k = 0; k < 3; ++k) {
    if (size(k) < min_extent_m) {
      throw HandEyeError("taught workspace: the " + std::to_string(points.size()) + " points span " +
                         formatFixed(size(k) * 1000.0, 2) + " mm along base " + "xyz"[k] + " (less than " +
                         formatFixed(min_extent_m * 1000.0, 2) + " mm): teach corners that enclose a volume");
    }
  }
  return box;
}

std::vector<Candidate> sampleRcmCandidates(const RcmChain& chain, const JointLimits& limits,
                                           const std::optional<Eigen::AlignedBox3d>& box, int count,
                                           std::mt19937_64& rng) {
  for (int k = 0; k < 4; ++k) {
    if (!(limits.lower(k) <= limits.upper(k))) {
      throw HandEyeError("joint limits: joint " + std::to_string(k) + " has its lower limit above its upper limit");
    }
  }
  std::vector<Candidate> out;
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  for (int draw = 0; draw < 20 * count && static_cast<int>(out.size()) < count; ++draw) {
    Vector4d q;
    for (int k = 0; k < 4; ++k) q(k) = limits.lower(k) + unit(rng) * (limits.upper(k) - limits.lower(k));
    Candidate c;
    c.base_T_effector = chain.forward(q);
    if (box && !box->contains(c.base_T_effector.translation())) continue;
    c.joints.assign(q.data(), q.data() + 4);
    out.push_back(c);
  }
  return out;
}

std::vector<Candidate> loadCandidatesFile(const std::string& path) {
  const YAML::Node root = loadYaml(readTextFile(path), path);
  const YAML::Node poses = root.IsMap() ? root["poses"] : YAML::Node();
  if (!poses || !poses.IsSequence()) throw HandEyeError(path + ": poses: expected a list of {translation, rotation}");
  std::vector<Candidate> out;
  for (size_t i = 0; i < poses.size(); ++i) {
    const std::string field = path + ": poses[" + std::to_string(i) + "]";
    Candidate c;
    c.base_T_effector = parsePose(poses[i], field);
    if (const YAML::Node joints = poses[i]["joints"]) {
      if (!joints.IsSequence()) throw HandEyeError(field + ".joints: expected a list of numbers");
      for (size_t k = 0; k < joints.size(); ++k) {
        c.joints.push_back(yamlDouble(joints[k], field + ".joints[" + std::to_string(k) + "]"));
      }
    }
    out.push_back(c);
  }
  if (out.empty()) throw HandEyeError(path + ": poses: the list is empty");
  return out;
}

std::vector<std::vector<double>> splitMove(const std::vector<double>& from, const std::vector<double>& to,
                                           const std::vector<double>& max_step) {
  if (from.size() != to.size() || max_step.size() != to.size()) {
    throw HandEyeError("move: " + std::to_string(from.size()) + " current joints, " + std::to_string(to.size()) +
                       " goal joints and " + std::to_string(max_step.size()) +
                       " step limits (expected the same number)");
  }
  int steps = 1;
  for (size_t k = 0; k < to.size(); ++k) {
    if (!(max_step[k] > 0.0))
      throw HandEyeError("move: the step limit of joint " + std::to_string(k) + " is not positive");
    if (!std::isfinite(from[k]) || !std::isfinite(to[k])) {
      throw HandEyeError("move: joint " + std::to_string(k) + " is not a finite number");
    }
    steps = std::max(steps, static_cast<int>(std::ceil(std::abs(to[k] - from[k]) / max_step[k] - 1e-9)));
  }
  std::vector<std::vector<double>> out;
  for (int i = 1; i < steps; ++i) {
    std::vector<double> q(to.size());
    for (size_t k = 0; k < to.size(); ++k) q[k] = from[k] + (to[k] - from[k]) * i / steps;
    out.push_back(q);
  }
  out.push_back(to);  // exactly the goal, not its rounding
  return out;
}

}  // namespace handeye_ata
