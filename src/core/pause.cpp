#include "handeye_ata/core/pause.h"

#include <algorithm>
#include <functional>
#include <map>
#include <optional>

#include "handeye_ata/core/se3.h"
#include "handeye_ata/core/text.h"

namespace handeye_ata {

namespace {

// The camera poses of an observation that must agree: the left one and, with stereo, the right one.
std::vector<Eigen::Isometry3d> cameraPoses(const Sample& s) {
  std::vector<Eigen::Isometry3d> poses = {s.camera_T_target};
  if (s.camera_right_T_target) poses.push_back(*s.camera_right_T_target);
  return poses;
}

struct Distance {
  double rotation_deg = 0.0, translation_mm = 0.0;  // the larger of the cameras'
};

Distance distance(const Sample& a, const Sample& b) {
  const auto pa = cameraPoses(a), pb = cameraPoses(b);
  Distance d;
  for (size_t k = 0; k < std::min(pa.size(), pb.size()); ++k) {
    const PoseError e = poseError(pa[k], pb[k]);
    d.rotation_deg = std::max(d.rotation_deg, e.rotation_rad * kRadToDeg);
    d.translation_mm = std::max(d.translation_mm, e.translation * 1000.0);
  }
  return d;
}

Eigen::Isometry3d meanOf(const std::vector<const Sample*>& samples,
                         const std::function<Eigen::Isometry3d(const Sample&)>& pose) {
  std::vector<Eigen::Isometry3d> poses;
  for (const Sample* s : samples) poses.push_back(pose(*s));
  return meanPose(poses);
}

// Covariance of the poses about `mean` (one pose's spread), with n - 1 degrees of freedom.
std::optional<Matrix6d> scatter(const std::vector<const Sample*>& samples, const Eigen::Isometry3d& mean, bool right) {
  if (samples.size() < 2) return std::nullopt;
  Matrix6d C = Matrix6d::Zero();
  for (const Sample* s : samples) {
    const Vector6d e = rightError(mean, right ? *s->camera_right_T_target : s->camera_T_target);
    C += e * e.transpose();
  }
  C /= static_cast<double>(samples.size() - 1);
  return Matrix6d(0.5 * (C + C.transpose()));
}

// Mean of the detector's covariances, when every averaged observation has one (not divided by their number: the
// observations of one pause see the same view, so their corner errors are largely shared).
std::optional<Matrix6d> meanCovariance(const std::vector<const Sample*>& samples, bool right) {
  Matrix6d sum = Matrix6d::Zero();
  for (const Sample* s : samples) {
    const auto& c = right ? s->camera_right_covariance : s->camera_covariance;
    if (!c) return std::nullopt;
    sum += *c;
  }
  return Matrix6d(sum / static_cast<double>(samples.size()));
}

// Mean pixel of every target point over the observations that see it; kept when at least half of them do.
void averageCorners(const std::vector<const Sample*>& samples, bool right, Sample* out) {
  std::map<int, std::pair<Eigen::Vector2d, int>> sums;
  bool all_whole = true;
  size_t whole_count = 0;
  for (const Sample* s : samples) {
    const auto& corners = right ? s->corners_right : s->corners;
    const auto& ids = right ? s->corner_ids_right : s->corner_ids;
    if (!ids.empty() || corners.empty()) all_whole = false;
    if (ids.empty() && !corners.empty()) {
      if (whole_count != 0 && whole_count != corners.size()) all_whole = false;
      whole_count = corners.size();
    }
    for (size_t k = 0; k < corners.size(); ++k) {
      const int id = ids.empty() ? static_cast<int>(k) : ids[k];
      auto& entry = sums[id];
      if (entry.second == 0) entry.first.setZero();
      entry.first += corners[k];
      ++entry.second;
    }
  }
  auto& corners = right ? out->corners_right : out->corners;
  auto& ids = right ? out->corner_ids_right : out->corner_ids;
  corners.clear();
  ids.clear();
  for (const auto& [id, sum] : sums) {
    if (2 * sum.second < static_cast<int>(samples.size())) continue;
    corners.push_back(sum.first / sum.second);
    ids.push_back(id);
  }
  if (all_whole && corners.size() == whole_count) ids.clear();
}

}  // namespace

PauseAverage averagePause(const std::vector<Sample>& observations, const PauseOptions& options) {
  PauseAverage out;
  const int n = static_cast<int>(observations.size());
  if (n == 0) {
    out.reason = "no observation";
    return out;
  }
  const auto within = [&](const Distance& d, double rotation_deg, double translation_mm) {
    return d.rotation_deg <= rotation_deg && d.translation_mm <= translation_mm;
  };
  // The consensus: the observation most others agree with, and those.
  int seed = 0, best = -1;
  for (int i = 0; i < n; ++i) {
    int support = 0;
    for (int j = 0; j < n; ++j) {
      support +=
          within(distance(observations[i], observations[j]), options.max_rotation_deg, options.max_translation_mm);
    }
    if (support > best) {
      best = support;
      seed = i;
    }
  }
  if (2 * best <= n) {
    out.reason = "no " + std::to_string(n) + " observations of the pause agree (largest agreeing group " +
                 std::to_string(best) + " of " + std::to_string(n) + ", limits " +
                 formatFixed(options.max_rotation_deg, 3) + " deg / " + formatFixed(options.max_translation_mm, 3) +
                 " mm)";
    for (int i = 0; i < n; ++i) out.disagreeing.push_back(i);
    return out;
  }
  std::vector<const Sample*> consensus;
  for (int j = 0; j < n; ++j) {
    if (within(distance(observations[seed], observations[j]), options.max_rotation_deg, options.max_translation_mm)) {
      consensus.push_back(&observations[j]);
    }
  }
  // Every observation against the consensus' mean, with the limits widened to the consensus' own spread.
  Sample mean;
  mean.camera_T_target = meanOf(consensus, [](const Sample& s) { return s.camera_T_target; });
  const bool stereo = observations[0].camera_right_T_target.has_value();
  if (stereo) mean.camera_right_T_target = meanOf(consensus, [](const Sample& s) { return *s.camera_right_T_target; });
  std::vector<double> spread_r, spread_t;
  for (const Sample* s : consensus) {
    const Distance d = distance(*s, mean);
    spread_r.push_back(d.rotation_deg);
    spread_t.push_back(d.translation_mm);
  }
  const double limit_r = std::max(options.max_rotation_deg, options.spread_factor * median(spread_r));
  const double limit_t = std::max(options.max_translation_mm, options.spread_factor * median(spread_t));
  std::vector<const Sample*> agreeing;
  for (int i = 0; i < n; ++i) {
    if (within(distance(observations[i], mean), limit_r, limit_t)) {
      agreeing.push_back(&observations[i]);
    } else {
      out.disagreeing.push_back(i);
    }
  }
  out.agreeing = static_cast<int>(agreeing.size());
  if (out.agreeing < options.min_observations || out.agreeing == 0) {
    out.reason = std::to_string(out.agreeing) + " agreeing observations in the pause, min_observations is " +
                 std::to_string(options.min_observations);
    return out;
  }
  Sample& s = out.sample;
  s.stamp = 0.0;
  for (const Sample* o : agreeing) s.stamp += o->stamp / out.agreeing;
  s.base_T_effector = meanOf(agreeing, [](const Sample& o) { return o.base_T_effector; });
  s.camera_T_target = meanOf(agreeing, [](const Sample& o) { return o.camera_T_target; });
  s.camera_covariance = meanCovariance(agreeing, false);
  s.camera_scatter = scatter(agreeing, s.camera_T_target, false);
  averageCorners(agreeing, false, &s);
  if (stereo) {
    s.camera_right_T_target = meanOf(agreeing, [](const Sample& o) { return *o.camera_right_T_target; });
    s.camera_right_covariance = meanCovariance(agreeing, true);
    s.camera_right_scatter = scatter(agreeing, *s.camera_right_T_target, true);
    averageCorners(agreeing, true, &s);
  }
  s.observations = out.agreeing;
  // A symmetric target's observations read the other way are a half turn from the rest and do not agree with them,
  // so those averaged share one reading, and the sample carries the turn to the other.
  s.target_T_turned = agreeing.front()->target_T_turned;
  out.ok = true;
  return out;
}

}  // namespace handeye_ata
