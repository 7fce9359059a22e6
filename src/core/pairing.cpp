#include "handeye_ata/core/pairing.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "handeye_ata/core/error.h"
#include "handeye_ata/core/motions.h"
#include "handeye_ata/core/se3.h"
#include "handeye_ata/core/text.h"

namespace handeye_ata {

std::string toString(Rejection reason) {
  switch (reason) {
    case Rejection::NotFinite:
      return "not_finite";
    case Rejection::NonUnitQuaternion:
      return "non_unit_quaternion";
    case Rejection::Stale:
      return "stale";
    case Rejection::Extrapolation:
      return "extrapolation";
    case Rejection::GapTooLarge:
      return "gap_too_large";
    case Rejection::Moving:
      return "moving";
    case Rejection::NoRightMatch:
      return "no_right_match";
    case Rejection::WrongFrame:
      return "wrong_frame";
    case Rejection::StereoInconsistent:
      return "stereo_inconsistent";
    case Rejection::Inconsistent:
      return "inconsistent";
    case Rejection::ShortPause:
      return "short_pause";
    case Rejection::Future:
      return "future";
  }
  return "unknown";
}

std::array<Rejection, kRejectionCount> allRejections() {
  return {Rejection::NotFinite,     Rejection::NonUnitQuaternion, Rejection::Stale,
          Rejection::Extrapolation, Rejection::GapTooLarge,       Rejection::Moving,
          Rejection::NoRightMatch,  Rejection::WrongFrame,        Rejection::StereoInconsistent,
          Rejection::Inconsistent,  Rejection::ShortPause,        Rejection::Future};
}

std::optional<Rejection> checkPose(const StampedPose& pose, double quaternion_tolerance, Eigen::Isometry3d* out) {
  if (!std::isfinite(pose.stamp) || !pose.translation.allFinite() || !pose.rotation_xyzw.allFinite() ||
      pose.translation.norm() > kMaxTranslationM) {
    return Rejection::NotFinite;
  }
  const double norm = pose.rotation_xyzw.norm();
  if (std::abs(norm - 1.0) > quaternion_tolerance) return Rejection::NonUnitQuaternion;
  const Eigen::Vector4d& q = pose.rotation_xyzw;
  if (out) *out = makePose(Eigen::Quaterniond(q(3), q(0), q(1), q(2)), pose.translation);
  return std::nullopt;
}

RobotPoseBuffer streamBuffer(const PoseStream& stream) {
  RobotPoseBuffer buffer(std::numeric_limits<double>::infinity());
  for (const StampedTransform& p : stream) buffer.insert(p.stamp, p.pose);
  return buffer;
}

std::vector<Sample> pairStreams(const PoseStream& robot, const PoseStream& camera, double time_offset_s,
                                double max_gap_s, std::vector<int>* camera_index) {
  const RobotPoseBuffer buffer = streamBuffer(robot);
  std::vector<Sample> out;
  if (camera_index) camera_index->clear();
  for (size_t i = 0; i < camera.size(); ++i) {
    const double t = camera[i].stamp - time_offset_s;
    const RobotPoseBuffer::Lookup lookup = buffer.at(t, max_gap_s);
    if (lookup.rejection) continue;
    Sample s;
    s.stamp = t;
    s.base_T_effector = lookup.pose;
    s.camera_T_target = camera[i].pose;
    out.push_back(s);
    if (camera_index) camera_index->push_back(static_cast<int>(i));
  }
  return out;
}

Eigen::Isometry3d interpolatePose(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b, double s) {
  const Eigen::Quaterniond qa(a.linear()), qb(b.linear());
  Eigen::Isometry3d out = Eigen::Isometry3d::Identity();
  out.linear() = qa.slerp(s, qb).normalized().toRotationMatrix();  // Eigen's slerp takes the shorter arc
  out.translation() = (1.0 - s) * a.translation() + s * b.translation();
  return out;
}

// ---- RobotPoseBuffer -----------------------------------------------------------------------------

void RobotPoseBuffer::insert(double stamp, const Eigen::Isometry3d& base_T_effector) {
  if (!poses_.empty() && stamp < poses_.back().first - history_s_) poses_.clear();  // time jumped back
  if (poses_.empty() || stamp > poses_.back().first) {
    poses_.emplace_back(stamp, base_T_effector);
  } else {
    auto it = std::lower_bound(poses_.begin(), poses_.end(), stamp,
                               [](const std::pair<double, Eigen::Isometry3d>& p, double t) { return p.first < t; });
    if (it != poses_.end() && it->first == stamp) {
      it->second = base_T_effector;
    } else {
      poses_.emplace(it, stamp, base_T_effector);
    }
  }
  const double oldest_kept = poses_.back().first - history_s_;
  while (poses_.size() > 1 && poses_.front().first < oldest_kept) poses_.pop_front();
}

RobotPoseBuffer::Lookup RobotPoseBuffer::at(double stamp, double max_gap_s) const {
  Lookup r;
  if (poses_.empty()) {
    r.rejection = Rejection::Extrapolation;
    r.detail = "no robot pose received yet";
    return r;
  }
  if (stamp < poses_.front().first || stamp > poses_.back().first) {
    r.rejection = Rejection::Extrapolation;
    r.detail = "stamp " + formatFixed(stamp, 3) + " is outside the robot poses [" +
               formatFixed(poses_.front().first, 3) + ", " + formatFixed(poses_.back().first, 3) + "]";
    return r;
  }
  auto after = std::upper_bound(poses_.begin(), poses_.end(), stamp,
                                [](double t, const std::pair<double, Eigen::Isometry3d>& p) { return t < p.first; });
  if (after == poses_.end()) {  // stamp == newest
    r.pose = poses_.back().second;
    return r;
  }
  const auto before = std::prev(after);  // exists: stamp >= front
  const double gap = after->first - before->first;
  r.before_s = stamp - before->first;
  r.after_s = after->first - stamp;
  if (r.before_s == 0.0) {
    r.pose = before->second;
    return r;
  }
  if (gap > max_gap_s) {
    r.rejection = Rejection::GapTooLarge;
    r.detail = "robot poses around stamp " + formatFixed(stamp, 3) + " are " + formatFixed(gap, 3) +
               " s apart (max_gap_s " + formatFixed(max_gap_s, 3) + ")";
    return r;
  }
  r.pose = interpolatePose(before->second, after->second, r.before_s / gap);
  return r;
}

RobotPoseBuffer::Motion RobotPoseBuffer::motionWithin(double t0, double t1, const Eigen::Isometry3d& reference,
                                                      double max_gap_s) const {
  Motion m;
  const Eigen::Isometry3d inv = reference.inverse();
  auto account = [&](const Eigen::Isometry3d& pose) {
    const Eigen::Isometry3d d = inv * pose;
    m.rotation_rad = std::max(m.rotation_rad, rotationAngle(d.linear()));
    m.translation_m = std::max(m.translation_m, d.translation().norm());
  };
  for (const double t : {t0, t1}) {
    const Lookup end = at(t, max_gap_s);
    if (end.rejection) {
      m.rejection = end.rejection;
      m.detail = "stillness window: " + end.detail;
      return m;
    }
    account(end.pose);
  }
  // Stored poses strictly inside the window, and their spacing (the ends' brackets were checked above).
  auto it = std::upper_bound(poses_.begin(), poses_.end(), t0,
                             [](double t, const std::pair<double, Eigen::Isometry3d>& p) { return t < p.first; });
  double previous = t0;
  for (; it != poses_.end() && it->first < t1; ++it) {
    if (it->first - previous > max_gap_s) {
      m.rejection = Rejection::GapTooLarge;
      m.detail = "stillness window: robot poses " + formatFixed(it->first - previous, 3) + " s apart near " +
                 formatFixed(it->first, 3);
      return m;
    }
    previous = it->first;
    account(it->second);
  }
  return m;
}

// ---- modes, stats --------------------------------------------------------------------------------

std::string toString(CaptureMode mode) { return mode == CaptureMode::Auto ? "auto" : "manual"; }

CaptureMode parseCaptureMode(const std::string& text) {
  if (text == "manual") return CaptureMode::Manual;
  if (text == "auto") return CaptureMode::Auto;
  throw HandEyeError("unknown mode '" + text + "' (expected manual or auto)");
}

PauseOptions PairingOptions::pauseOptions() const {
  PauseOptions o;
  o.min_observations = pause_min_observations;
  o.max_rotation_deg = pause_max_rotation_deg;
  o.max_translation_mm = pause_max_translation_mm;
  return o;
}

int PairingStats::rejectedTotal() const {
  int n = 0;
  for (int v : rejected) n += v;
  return n;
}

// ---- SamplePairer --------------------------------------------------------------------------------

namespace {
constexpr double kNever = -std::numeric_limits<double>::infinity();
}  // namespace

SamplePairer::SamplePairer(const PairingOptions& options)
    : options_(options), robot_(options.history_s), left_seen_(kNever), right_seen_(kNever), decided_(kNever) {
  if (options.record_streams_s > 0.0) recorder_.emplace(options.record_streams_s);
}

void SamplePairer::reject(Rejection reason, const std::string& detail) {
  ++stats_.rejected[static_cast<int>(reason)];
  stats_.last_rejection = toString(reason) + ": " + detail;
}

void SamplePairer::rejectObservation(Rejection reason, const std::string& detail, bool right) {
  ++(right ? stats_.right_observations : stats_.observations);
  reject(reason, detail);
}

bool SamplePairer::fromTheFuture(double stamp, double now) const {
  return now > 0.0 && stamp > now + options_.max_future_s;
}

bool SamplePairer::noteClock(double now) {
  const bool jumped = last_now_ && now < *last_now_ - kClockJumpBackS;
  last_now_ = now;
  if (!jumped) return false;
  restartStreams();
  ++stats_.clock_jumps_back;
  return true;
}

void SamplePairer::restartStreams() {
  // The input before the jump ended: its pause is over (averaged at the next update); what waited cannot be paired
  // with the robot poses after the jump.
  closePause();
  robot_.clear();
  pending_.clear();
  right_.clear();
  left_seen_ = right_seen_ = decided_ = kNever;
  if (recorder_) recorder_->clear();
}

void SamplePairer::clearBuffers() {
  restartStreams();
  pause_.clear();
  closed_.clear();
}

void SamplePairer::setTimeOffset(double time_offset_s) {
  // The marks are on the robot's clock: the observations to come, shifted by the new offset, compare with them as
  // the ones before did.
  const double shift = options_.time_offset_s - time_offset_s;
  for (double* mark : {&left_seen_, &right_seen_, &decided_}) *mark += shift;
  options_.time_offset_s = time_offset_s;
}

void SamplePairer::addRobotPose(const StampedPose& pose, std::optional<double> now) {
  Eigen::Isometry3d T;
  if (const auto bad = checkPose(pose, options_.quaternion_tolerance, &T)) {
    ++stats_.robot_rejected[static_cast<int>(*bad)];
    return;
  }
  if (now) {
    noteClock(*now);
    if (fromTheFuture(pose.stamp, *now)) {
      ++stats_.robot_rejected[static_cast<int>(Rejection::Future)];
      return;
    }
  }
  // The robot's time jumped back (its publisher restarted) without the caller's clock: start over as for a clock jump.
  if (!robot_.empty() && pose.stamp < robot_.newest() - options_.history_s) restartStreams();
  robot_.insert(pose.stamp, T);
  if (recorder_) recorder_->addRobot(pose.stamp, T);
  ++stats_.robot_poses;
}

void SamplePairer::addObservation(const StampedPose& camera_T_target, double now, bool right) {
  TargetObservation observation;
  observation.pose = camera_T_target;
  addObservation(observation, now, right);
}

int SamplePairer::pointIndex(const Eigen::Vector3d& point) {
  for (size_t k = 0; k < target_points_.size(); ++k) {
    if ((target_points_[k] - point).norm() <= 1e-9) return static_cast<int>(k);
  }
  target_points_.push_back(point);
  return static_cast<int>(target_points_.size()) - 1;
}

void SamplePairer::addObservation(const TargetObservation& observation, double now, bool right) {
  noteClock(now);
  const StampedPose& camera_T_target = observation.pose;
  ++(right ? stats_.right_observations : stats_.observations);
  const std::string which = right ? "right camera observation" : "camera observation";
  Eigen::Isometry3d T;
  if (const auto bad = checkPose(camera_T_target, options_.quaternion_tolerance, &T)) {
    const Eigen::Vector4d& q = camera_T_target.rotation_xyzw;
    reject(*bad, which + " at " + formatFixed(camera_T_target.stamp, 3) +
                     (*bad == Rejection::NotFinite ? " has a NaN or infinite value, or a translation beyond " +
                                                         formatFixed(kMaxTranslationM, 0) + " m"
                                                   : " has quaternion norm " + formatFixed(q.norm(), 4)));
    return;
  }
  if (fromTheFuture(camera_T_target.stamp, now)) {
    reject(Rejection::Future, which + " at " + formatFixed(camera_T_target.stamp, 3) + " is " +
                                  formatFixed(camera_T_target.stamp - now, 3) + " s ahead of the clock (max_future_s " +
                                  formatFixed(options_.max_future_s, 3) + ")");
    return;
  }
  if (right && !options_.stereo) return;  // not asked for: ignored, not an error
  if (recorder_ && !right) recorder_->addCamera(camera_T_target.stamp, T);
  const double stamp = camera_T_target.stamp - options_.time_offset_s;  // on the robot's clock
  // A left observation the pairing has decided past, or a right one that no left one still waiting can match.
  const double too_late = right ? decided_ - options_.stereo_tolerance_s : decided_;
  if (stamp <= too_late) {
    reject(Rejection::Stale, which + " at " + formatFixed(camera_T_target.stamp, 3) +
                                 " arrived after the pairing had decided up to " + formatFixed(decided_, 3) +
                                 ": out of order, or more than max_age_s (" + formatFixed(options_.max_age_s, 3) +
                                 " s) behind the robot poses");
    return;
  }
  Pending p{stamp, Sample()};
  p.observation.stamp = stamp;
  p.observation.camera_T_target = T;
  p.observation.camera_covariance = observation.covariance;
  p.observation.target_T_turned = observation.target_T_turned;
  if (observation.corners.size() == observation.corner_points.size()) {
    p.observation.corners = observation.corners;
    for (const auto& X : observation.corner_points) p.observation.corner_ids.push_back(pointIndex(X));
  }
  (right ? right_seen_ : left_seen_) = std::max(right ? right_seen_ : left_seen_, stamp);
  std::deque<Pending>& queue = right ? right_ : pending_;
  // In stamp order: an observation that arrives late is sorted in among those still waiting.
  auto it =
      std::upper_bound(queue.begin(), queue.end(), p.stamp, [](double t, const Pending& q) { return t < q.stamp; });
  queue.insert(it, p);
}

void SamplePairer::requestSample(double not_before) { request_ = not_before; }

bool SamplePairer::farFromAll(const Eigen::Isometry3d& base_T_effector, const std::vector<Sample>& taken) const {
  for (const auto& s : taken) {
    const Eigen::Isometry3d d = s.base_T_effector.inverse() * base_T_effector;
    const bool rotated = rotationAngle(d.linear()) * kRadToDeg >= options_.auto_min_rotation_deg;
    const bool moved = d.translation().norm() * 1000.0 >= options_.auto_min_translation_mm;
    if (!rotated && !moved) return false;
  }
  return true;
}

double SamplePairer::halfWindow() const { return options_.still_window_s > 0.0 ? 0.5 * options_.still_window_s : 0.0; }

double SamplePairer::newestCameraStamp() const { return std::max(left_seen_, right_seen_); }

bool SamplePairer::ready(double stamp) const {
  const double h = halfWindow();
  if (robot_.empty() || robot_.newest() < stamp + h) return false;
  // A right observation at or after the stamp has come: any later one is further from it.
  return !options_.stereo || right_seen_ >= stamp;
}

SamplePairer::Decision SamplePairer::evaluate(const Pending& obs, bool input_ended) {
  Decision d;
  const double h = halfWindow();
  if (!robot_.empty() && robot_.newest() < obs.stamp + h && obs.stamp >= robot_.oldest()) {
    const std::string when = input_ended ? " before the input ended"
                                         : " within max_wait_s (" + formatFixed(options_.max_wait_s, 3) +
                                               " s) of the newest camera stamps: robot poses stopped or lag";
    reject(Rejection::Extrapolation, "no robot pose after " + formatFixed(obs.stamp + h, 3) + " (camera stamp " +
                                         formatFixed(obs.stamp, 3) + (h > 0.0 ? " and its stillness window" : "") +
                                         ")" + when);
    return d;
  }
  const RobotPoseBuffer::Lookup robot = robot_.at(obs.stamp, options_.max_gap_s);
  if (robot.rejection) {
    reject(*robot.rejection, robot.detail);
    return d;
  }
  d.robot = robot.pose;
  if (h > 0.0) {
    const auto motion = robot_.motionWithin(obs.stamp - h, obs.stamp + h, robot.pose, options_.max_gap_s);
    if (motion.rejection) {
      reject(*motion.rejection, motion.detail);
      return d;
    }
    const double rot_deg = motion.rotation_rad * kRadToDeg, trans_mm = motion.translation_m * 1000.0;
    if (rot_deg > options_.still_rotation_deg || trans_mm > options_.still_translation_mm) {
      reject(Rejection::Moving, "robot moved " + formatFixed(rot_deg, 3) + " deg / " + formatFixed(trans_mm, 3) +
                                    " mm within " + formatFixed(options_.still_window_s, 3) + " s around " +
                                    formatFixed(obs.stamp, 3) + " (limits " +
                                    formatFixed(options_.still_rotation_deg, 3) + " deg / " +
                                    formatFixed(options_.still_translation_mm, 3) + " mm)");
      d.moving = true;
      return d;
    }
  }
  Sample sample = obs.observation;
  sample.base_T_effector = robot.pose;
  if (options_.stereo && !matchRight(obs.stamp, &sample)) return d;
  stats_.last_skew_s = std::min(robot.before_s, robot.after_s);
  stats_.last_gap_s = robot.before_s + robot.after_s;
  d.pair = sample;
  return d;
}

bool SamplePairer::matchRight(double stamp, Sample* sample) {
  // Right observations up to this left one's stamp (and its tolerance) can match no later left one.
  std::optional<Pending> best;
  while (!right_.empty() && right_.front().stamp <= stamp + options_.stereo_tolerance_s) {
    const Pending r = right_.front();
    right_.pop_front();
    if (std::abs(r.stamp - stamp) <= options_.stereo_tolerance_s &&
        (!best || std::abs(r.stamp - stamp) < std::abs(best->stamp - stamp))) {
      best = r;
    }
  }
  if (!best) {
    reject(Rejection::NoRightMatch, "no right camera observation within " +
                                        formatFixed(options_.stereo_tolerance_s, 3) + " s of the left one at " +
                                        formatFixed(stamp, 3));
    return false;
  }
  sample->camera_right_T_target = best->observation.camera_T_target;
  sample->camera_right_covariance = best->observation.camera_covariance;
  if (!sample->target_T_turned) sample->target_T_turned = best->observation.target_T_turned;
  sample->corners_right = best->observation.corners;
  sample->corner_ids_right = best->observation.corner_ids;
  stats_.last_stereo_skew_s = std::abs(best->stamp - stamp);
  return true;
}

bool SamplePairer::samePose(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b) const {
  // The pause's limits, not the stillness gate's: an encoder's jitter moves single robot poses by a good part of the
  // gate's limits, while poses the auto mode tells apart differ by far more.
  const Eigen::Isometry3d d = a.inverse() * b;
  return rotationAngle(d.linear()) * kRadToDeg <= options_.pause_max_rotation_deg &&
         d.translation().norm() * 1000.0 <= options_.pause_max_translation_mm;
}

bool SamplePairer::samePause(const Sample& first, const Sample& next) const {
  return next.stamp - first.stamp <= options_.pause_window_s && samePose(first.base_T_effector, next.base_T_effector);
}

void SamplePairer::closePause() {
  if (pause_.empty()) return;
  closed_.push_back(std::move(pause_));
  pause_.clear();
}

void SamplePairer::account(const Decision& d) {
  if (!d.pair) {
    // The robot left the pause's pose (not a jitter that tripped the stillness gate where it stands).
    if (d.moving && d.robot && !pause_.empty() && !samePose(pause_.front().base_T_effector, *d.robot)) closePause();
    return;
  }
  if (!pause_.empty() && !samePause(pause_.front(), *d.pair)) closePause();
  pause_.push_back(*d.pair);
  const int n = static_cast<int>(pause_.size());
  const bool requested = request_ && n >= options_.pause_min_observations && d.pair->stamp >= *request_;
  if (n >= options_.pause_max_observations || requested) closePause();
}

void SamplePairer::decide(bool input_ended) {
  while (!pending_.empty()) {
    const double t = pending_.front().stamp;
    // Not the robot's stamps: they run ahead of every camera observation by the detector's latency.
    if (!ready(t) && !input_ended && newestCameraStamp() - t <= options_.max_wait_s) break;  // later ones wait too
    const Pending current = pending_.front();
    pending_.pop_front();
    decided_ = std::max(decided_, t);
    account(evaluate(current, input_ended));
  }
  // Right observations that no left one still to come can match (or that only one beyond the robot poses' history
  // could).
  const double oldest = std::max(robot_.empty() ? kNever : robot_.oldest(), right_seen_ - options_.history_s);
  while (!right_.empty() &&
         (right_.front().stamp < decided_ - options_.stereo_tolerance_s || right_.front().stamp < oldest)) {
    right_.pop_front();
  }
}

void SamplePairer::closeByStamps() {
  if (pause_.empty() || robot_.empty()) return;
  const double h = halfWindow();
  const double frontier = robot_.newest() - h - options_.max_age_s;
  if (frontier <= pause_.back().stamp) return;
  if (!pending_.empty() && pending_.front().stamp <= frontier) return;  // decided first (in stamp order)
  closePause();
  decided_ = std::max(decided_, frontier);  // an observation stamped before it now arrives too late
}

bool SamplePairer::stereoCheckOn() const {
  return options_.stereo && (options_.stereo_check_rotation_deg > 0.0 || options_.stereo_check_translation_mm > 0.0);
}

PoseError SamplePairer::stereoDisagreement(const Sample& s) const {
  return poseError(s.camera_T_target, *left_T_right_ * *s.camera_right_T_target);
}

bool SamplePairer::stereoAgrees(const PoseError& e) const {
  return !(options_.stereo_check_rotation_deg > 0.0 &&
           e.rotation_rad * kRadToDeg > options_.stereo_check_rotation_deg) &&
         !(options_.stereo_check_translation_mm > 0.0 && e.translation * 1000.0 > options_.stereo_check_translation_mm);
}

std::optional<Sample> SamplePairer::rightTurnedToAgree(const Sample& s) const {
  if (!s.target_T_turned) return std::nullopt;
  SampleSet points;
  points.target_points = target_points_;
  Sample turned = s;
  try {
    turnReading(points, 0, true, &turned);
  } catch (const HandEyeError&) {
    return std::nullopt;  // a corner turned onto a point not seen yet: left as read, and judged so
  }
  if (!stereoAgrees(stereoDisagreement(turned))) return std::nullopt;
  return turned;
}

std::vector<Sample> SamplePairer::inOneReading(std::vector<Sample> pause) const {
  if (pause.empty()) return pause;
  SampleSet points;
  points.target_points = target_points_;
  const Eigen::Isometry3d reference = pause.front().camera_T_target;
  for (size_t i = 1; i < pause.size(); ++i) {
    Sample& s = pause[i];
    if (!s.target_T_turned) continue;
    const double as_read = poseError(s.camera_T_target, reference).rotation_rad;
    if (poseError(s.camera_T_target * *s.target_T_turned, reference).rotation_rad >= as_read) continue;
    Sample turned = s;
    try {
      turnReading(points, static_cast<int>(i), false, &turned);
      if (turned.camera_right_T_target) turnReading(points, static_cast<int>(i), true, &turned);
    } catch (const HandEyeError&) {
      continue;  // a corner turned onto a point not seen yet: left as read (the pause's consensus judges it)
    }
    s = std::move(turned);
  }
  return pause;
}

std::vector<Sample> SamplePairer::stereoChecked(const std::vector<Sample>& pause) {
  if (!stereoCheckOn() || !left_T_right_) return pause;
  std::vector<Sample> kept;
  for (const Sample& s : pause) {
    if (!s.camera_right_T_target) continue;  // not a stereo pair (cannot happen: matchRight made it)
    const PoseError e = stereoDisagreement(s);
    if (stereoAgrees(e)) {
      kept.push_back(s);
      continue;
    }
    // A symmetric target's right image read the other way from the left one: the same pair, once turned.
    if (std::optional<Sample> turned = rightTurnedToAgree(s)) {
      kept.push_back(std::move(*turned));
      continue;
    }
    const double rot_deg = e.rotation_rad * kRadToDeg, trans_mm = e.translation * 1000.0;
    reject(Rejection::StereoInconsistent, "left and right poses at " + formatFixed(s.stamp, 3) +
                                              " disagree with the stereo extrinsic by " + formatFixed(rot_deg, 3) +
                                              " deg / " + formatFixed(trans_mm, 3) + " mm (limits " +
                                              formatFixed(options_.stereo_check_rotation_deg, 3) + " deg / " +
                                              formatFixed(options_.stereo_check_translation_mm, 3) + " mm)");
  }
  return kept;
}

void SamplePairer::averageOne(std::vector<Sample> pause, bool unchecked, std::vector<Sample>* out,
                              std::vector<Sample>* all) {
  const std::vector<Sample> checked = inOneReading(stereoChecked(pause));
  const PauseAverage a = averagePause(checked, options_.pauseOptions());
  for (const int i : a.disagreeing) {
    reject(Rejection::Inconsistent, "observation at " + formatFixed(checked[i].stamp, 3) +
                                        " disagrees with the others of its pause" +
                                        (a.ok ? " (" + std::to_string(a.agreeing) + " agree)" : ": " + a.reason));
  }
  if (!a.ok) {
    ++stats_.pauses_refused;
    if (a.disagreeing.empty()) {
      for (const auto& o : checked)
        reject(Rejection::ShortPause, "pause at " + formatFixed(o.stamp, 3) + ": " + a.reason);
    }
    return;
  }
  stats_.valid_pairs += a.agreeing;
  if (unchecked) ++stats_.stereo_unchecked;
  bool take = false;
  if (request_ && checked.back().stamp >= *request_) {
    take = true;  // a request takes the next valid pause in either mode
    request_.reset();
  } else if (options_.mode == CaptureMode::Auto) {
    take = farFromAll(a.sample.base_T_effector, *all);
    if (!take) ++stats_.skipped_close;
  }
  if (!take) return;
  ++stats_.taken;
  // What the sample taken averaged (not a pause skipped as too close).
  stats_.last_pause_observations = a.agreeing;
  stats_.last_jitter_rotation_deg = stats_.last_jitter_translation_mm = -1.0;
  if (a.sample.camera_scatter) {
    const Matrix6d& C = *a.sample.camera_scatter;
    stats_.last_jitter_rotation_deg = std::sqrt(std::max(0.0, C.topLeftCorner<3, 3>().trace())) * kRadToDeg;
    stats_.last_jitter_translation_mm = std::sqrt(std::max(0.0, C.bottomRightCorner<3, 3>().trace())) * 1000.0;
  }
  all->push_back(a.sample);
  out->push_back(a.sample);
}

void SamplePairer::averageClosed(bool input_ended, std::vector<Sample>* out, std::vector<Sample>* all) {
  while (!closed_.empty()) {
    // The stereo check must not be skipped because the extrinsic has not come yet: wait for it while input comes.
    const bool unchecked = stereoCheckOn() && !left_T_right_;
    if (unchecked && !input_ended) return;
    std::vector<Sample> pause = std::move(closed_.front());
    closed_.pop_front();
    averageOne(std::move(pause), unchecked, out, all);
  }
}

std::vector<Sample> SamplePairer::update(double now, const std::vector<Sample>& taken) {
  noteClock(now);
  std::vector<Sample> out;
  std::vector<Sample> all = taken;
  decide(false);
  closeByStamps();
  averageClosed(false, &out, &all);
  return out;
}

std::vector<Sample> SamplePairer::finish(const std::vector<Sample>& taken) {
  std::vector<Sample> out;
  std::vector<Sample> all = taken;
  decide(true);
  closePause();
  averageClosed(true, &out, &all);
  return out;
}

bool SamplePairer::robotStill() const {
  if (robot_.empty() || options_.still_window_s <= 0.0) return false;
  const double t1 = robot_.newest();
  const RobotPoseBuffer::Lookup ref = robot_.at(t1, options_.max_gap_s);
  const auto m = robot_.motionWithin(t1 - options_.still_window_s, t1, ref.pose, options_.max_gap_s);
  return !m.rejection && m.rotation_rad * kRadToDeg <= options_.still_rotation_deg &&
         m.translation_m * 1000.0 <= options_.still_translation_mm;
}

MotionDiagnostics motionDiversity(const SampleSet& set, const MotionOptions& motion_options) {
  std::vector<Eigen::Isometry3d> anchor_T_parent, camera_T_target;
  for (const auto& s : set.samples) {
    anchor_T_parent.push_back(anchorTParent(set.setup, s.base_T_effector));
    camera_T_target.push_back(s.camera_T_target);
  }
  const MotionSet motions = buildMotions(anchor_T_parent, camera_T_target, motion_options);
  if (motions.motions.size() < 2) return MotionDiagnostics();
  return diagnoseMotions(motions.motions);
}

}  // namespace handeye_ata
