#include "handeye_ata/core/time_offset.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "handeye_ata/core/error.h"
#include "handeye_ata/core/se3.h"
#include "handeye_ata/core/text.h"

namespace handeye_ata {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr long kMaxGridPoints = 20000000;  // 5.5 hours at 1 ms: far beyond any session

void checkOptions(const TimeOffsetOptions& o) {
  auto positive = [](double v, const char* name) {
    if (!(v > 0.0) || !std::isfinite(v)) throw HandEyeError(std::string("time offset: ") + name + " must be positive");
  };
  positive(o.max_offset_s, "max_offset_s");
  positive(o.resolution_s, "resolution_s");
  positive(o.speed_window_s, "speed_window_s");
  positive(o.max_gap_s, "max_gap_s");
  if (!(o.min_speed_deg_s >= 0.0) || !(o.min_moving_s >= 0.0)) {
    throw HandEyeError("time offset: min_speed_deg_s and min_moving_s must not be negative");
  }
  if (o.min_poses < 2) throw HandEyeError("time offset: min_poses must be at least 2");
  if (o.speed_window_s < o.resolution_s) throw HandEyeError("time offset: speed_window_s must be >= resolution_s");
}

std::string span(const PoseStream& s) {
  return "[" + formatFixed(s.front().stamp, 3) + ", " + formatFixed(s.back().stamp, 3) + "] (" +
         std::to_string(s.size()) + " poses)";
}

int posesWithin(const PoseStream& s, double t0, double t1) {
  int n = 0;
  for (const auto& p : s) n += p.stamp >= t0 && p.stamp <= t1;
  return n;
}

// Sums of a normalised cross-correlation over the grid points where both signals are defined.
struct Lag {
  bool defined = false;
  double value = 0.0;
  long pairs = 0;
  long moving = 0;  // pairs where both turn faster than the threshold
};

}  // namespace

std::vector<double> angularSpeed(const RobotPoseBuffer& stream, double t0, double step, int count, double window_s,
                                 double max_gap_s) {
  const int W = std::max(1, static_cast<int>(std::lround(window_s / step)));
  const int half = W / 2;
  // The rotations at t0 + (k - half) step, k < count + W; the speed at point k spans rotations k and k + W.
  std::vector<Eigen::Quaterniond> q(static_cast<size_t>(count + W));
  std::vector<char> ok(q.size(), 0);
  for (size_t k = 0; k < q.size(); ++k) {
    const RobotPoseBuffer::Lookup at = stream.at(t0 + (static_cast<double>(k) - half) * step, max_gap_s);
    if (at.rejection) continue;
    q[k] = Eigen::Quaterniond(at.pose.linear());
    ok[k] = 1;
  }
  const double w = W * step;
  std::vector<double> speed(static_cast<size_t>(count), kNaN);
  for (int k = 0; k < count; ++k) {
    if (!ok[k] || !ok[k + W]) continue;
    const Eigen::Quaterniond d = q[k].conjugate() * q[k + W];
    speed[k] = 2.0 * std::atan2(d.vec().norm(), std::abs(d.w())) / w;
  }
  return speed;
}

namespace {

// The streams must hold enough poses and overlap for some offset within +-max_offset_s.
void checkStreams(const PoseStream& robot, const PoseStream& camera, const TimeOffsetOptions& o) {
  checkStream(robot, "robot stream");
  checkStream(camera, "camera stream");
  const int need = o.min_poses;
  if (static_cast<int>(robot.size()) < need || static_cast<int>(camera.size()) < need) {
    throw HandEyeError("time offset: too few poses: the robot stream has " + std::to_string(robot.size()) +
                       ", the camera stream " + std::to_string(camera.size()) + " (at least " + std::to_string(need) +
                       " each)");
  }
  const double max = o.max_offset_s;
  const double c0 = camera.front().stamp, c1 = camera.back().stamp;
  const double r0 = robot.front().stamp, r1 = robot.back().stamp;
  const double best_overlap = std::min(c1, r1 + max) - std::max(c0, r0 - max);
  if (best_overlap < o.speed_window_s) {
    throw HandEyeError("time offset: the streams do not overlap: robot poses span " + span(robot) + ", camera poses " +
                       span(camera) + ", offsets searched within +-" + formatFixed(max, 3) + " s (max_offset_s)");
  }
  const int robot_in = posesWithin(robot, c0 - max, c1 + max), camera_in = posesWithin(camera, r0 - max, r1 + max);
  if (robot_in < need || camera_in < need) {
    throw HandEyeError("time offset: too few poses where the streams overlap: " + std::to_string(robot_in) +
                       " robot poses within the camera's span and " + std::to_string(camera_in) +
                       " camera poses within the robot's (at least " + std::to_string(need) + " each)");
  }
}

// Both angular speeds on one grid. Camera grid point k: c0 + k res. Robot grid point j: c0 + (j - M) res. Lag m
// (offset m res) pairs camera point k with robot point k - m + M, always within the robot grid for |m| <= M.
struct SpeedGrid {
  double res = 0.0, min_speed = 0.0;
  long M = 0, count_c = 0;
  std::vector<double> cs, rs;

  SpeedGrid(const PoseStream& robot, const PoseStream& camera, const TimeOffsetOptions& o)
      : res(o.resolution_s), min_speed(o.min_speed_deg_s / kRadToDeg) {
    const double c0 = camera.front().stamp, c1 = camera.back().stamp;
    M = std::lround(o.max_offset_s / res);
    count_c = static_cast<long>(std::floor((c1 - c0) / res)) + 1;
    if (count_c + 2 * M > kMaxGridPoints) {
      throw HandEyeError("time offset: the camera stream spans " + formatFixed(c1 - c0, 1) + " s: too long for a " +
                         formatFixed(res * 1000.0, 3) + " ms grid (resolution_s)");
    }
    cs = angularSpeed(streamBuffer(camera), c0, res, static_cast<int>(count_c), o.speed_window_s, o.max_gap_s);
    rs = angularSpeed(streamBuffer(robot), c0 - M * res, res, static_cast<int>(count_c + 2 * M), o.speed_window_s,
                      o.max_gap_s);
  }

  // The normalised cross-correlation at lag m.
  Lag lag(long m) const {
    Lag l;
    double sc = 0, sr = 0, scc = 0, srr = 0, scr = 0;
    for (long k = 0; k < count_c; ++k) {
      const double c = cs[k], r = rs[k - m + M];
      if (std::isnan(c) || std::isnan(r)) continue;
      ++l.pairs;
      l.moving += r > min_speed && c > min_speed;
      sc += c;
      sr += r;
      scc += c * c;
      srr += r * r;
      scr += c * r;
    }
    if (l.pairs < 3) return l;
    const double n = static_cast<double>(l.pairs);
    const double vc = n * scc - sc * sc, vr = n * srr - sr * sr;
    if (!(vc > 1e-12 * n * scc) || !(vr > 1e-12 * n * srr)) return l;  // a constant signal: nothing to align
    l.defined = true;
    l.value = (n * scr - sc * sr) / std::sqrt(vc * vr);
    return l;
  }

  double robotMaxSpeed() const {
    double max_speed = 0.0;
    for (double r : rs)
      if (!std::isnan(r)) max_speed = std::max(max_speed, r);
    return max_speed;
  }
};

// The camera must see the target while it turns: pauses alone leave nothing to align (and a still camera's pose
// noise alone must not make a peak); and the robot must turn at the same time for some lag.
void checkMoving(const SpeedGrid& g, long most_moving, const TimeOffsetOptions& o) {
  long camera_moving = 0;
  double camera_max = 0.0;
  for (double c : g.cs) {
    if (std::isnan(c)) continue;
    camera_moving += c > g.min_speed;
    camera_max = std::max(camera_max, c);
  }
  if (camera_moving * g.res < o.min_moving_s) {
    throw HandEyeError("time offset: no moving segment: the camera's target pose turns faster than " +
                       formatFixed(o.min_speed_deg_s, 1) + " deg/s for " + formatFixed(camera_moving * g.res, 2) +
                       " s (at least " + formatFixed(o.min_moving_s, 2) + " s needed; its largest angular speed is " +
                       formatFixed(camera_max * kRadToDeg, 2) + " deg/s): record the moves in view of the camera");
  }
  if (most_moving * g.res < o.min_moving_s) {
    throw HandEyeError("time offset: no moving segment: the robot and the camera's target pose both turn faster than " +
                       formatFixed(o.min_speed_deg_s, 1) + " deg/s for " + formatFixed(most_moving * g.res, 2) +
                       " s (at least " + formatFixed(o.min_moving_s, 2) + " s needed; its largest angular speed is " +
                       formatFixed(g.robotMaxSpeed() * kRadToDeg, 2) + " deg/s)");
  }
}

}  // namespace

SpeedCorrelation correlateAngularSpeeds(const PoseStream& robot, const PoseStream& camera, const TimeOffsetOptions& o) {
  checkOptions(o);
  checkStreams(robot, camera, o);
  const SpeedGrid g(robot, camera, o);
  const long M = g.M;
  const double res = g.res;

  // Coarse lags first (the peak is about as wide as the speed window), then every lag around the best one.
  const long stride = std::max(1L, std::lround(o.speed_window_s / (10.0 * res)));
  std::vector<std::pair<long, Lag>> coarse;
  long most_pairs = 0, most_moving = 0;
  for (long m = -M; m <= M; m += stride) {
    coarse.emplace_back(m, g.lag(m));
    most_pairs = std::max(most_pairs, coarse.back().second.pairs);
    most_moving = std::max(most_moving, coarse.back().second.moving);
  }
  checkMoving(g, most_moving, o);
  // A lag counts only where the signals overlap for at least half the best overlap (no peak from a sliver).
  auto usable = [&](const Lag& l) { return l.defined && 2 * l.pairs >= most_pairs; };
  SpeedCorrelation out;
  long best = 0;
  double best_value = -2.0;
  for (const auto& [m, l] : coarse) {
    if (usable(l)) out.curve.emplace_back(m * res, l.value);
    if (usable(l) && l.value > best_value) {
      best_value = l.value;
      best = m;
    }
  }
  if (best_value < -1.5) {
    throw HandEyeError(
        "time offset: no moving segment: the angular speeds do not vary where the streams overlap "
        "(the robot still, or turning at one constant speed)");
  }
  Lag best_lag;
  for (long m = std::max(-M, best - stride); m <= std::min(M, best + stride); ++m) {
    const Lag l = g.lag(m);
    if (usable(l) && (!best_lag.defined || l.value > best_lag.value)) {
      best_lag = l;
      best = m;
    }
  }
  double shift = 0.0;  // sub-sample peak: the parabola through the best lag and its neighbours
  if (best > -M && best < M) {
    const Lag before = g.lag(best - 1), after = g.lag(best + 1);
    if (usable(before) && usable(after)) {
      const double curvature = before.value - 2.0 * best_lag.value + after.value;
      if (curvature < 0.0) shift = std::clamp(0.5 * (before.value - after.value) / curvature, -0.5, 0.5);
    }
  }
  out.offset_s = (best + shift) * res;
  out.peak = best_lag.value;
  out.overlap_s = best_lag.pairs * res;
  out.moving_s = best_lag.moving * res;
  out.max_speed_deg_s = g.robotMaxSpeed() * kRadToDeg;
  out.robot_poses = static_cast<int>(robot.size());
  out.camera_poses = static_cast<int>(camera.size());
  return out;
}

}  // namespace handeye_ata
