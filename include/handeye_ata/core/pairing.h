// Sample pairing: a camera observation of the target and the robot pose at the same instant, and a sample per
// pause of the robot: the robust average of the pause's still observations (core/pause.h).
//
// The robot pose at a camera stamp is interpolated (slerp on the rotation, lerp on the translation)
// between the two robot poses that bracket the stamp, so the pairing skew is set by the stamps, not by
// when messages arrive.
//
// Decisions by stamps (event time). Each input is a stream in stamp order: the robot poses, the left (or only)
// camera's observations and, for stereo, the right camera's. An observation stamped t is decided once the streams
// it needs have passed it: the robot poses reach t + still_window_s / 2 (its stillness window) and, for stereo, a
// right observation stamped t or later has come (no later one can match t better). Until then it waits, in stamp
// order, so that observations arriving late or interleaved differently with the other streams are sorted in. A
// stream that stops does not hold everything up: once the newest camera stamp seen (left or right; not the robot's,
// which run ahead of every observation by the detector's latency) is max_wait_s past an observation, it is decided
// with what has come (extrapolation without robot poses after it, no_right_match without a right observation). The
// caller's clock (`now`) serves only to refuse stamps from the future and to notice a clock that jumps back (a bag
// played again); it decides nothing else.
//
// Pauses. The decided valid observations form the current pause while they lie within pause_window_s of its first
// and their robot poses within pause_max_rotation_deg / pause_max_translation_mm of its first's. It ends when one
// does not; when an observation the stillness gate rejects was taken with the robot away from the pause's pose (the
// robot left; an encoder's jitter that trips the gate at the pause's pose does not end it); when
// pause_max_observations are in; with a ~take_sample request, once it holds pause_min_observations and one stamped
// at or after the request; when the robot poses are max_age_s past its last observation's stillness window with no
// observation waiting before that (the camera stopped: max_age_s is how late an observation may arrive and still be
// sorted into its pause; one arriving after the pairing has decided past its stamp is stale); and when the input
// ends (finish(): the end of a bag, a compute request). Its sample is then the robust average of its observations
// that agree with it (core/pause.h; for stereo, after leaving out each pair whose left and right poses disagree
// through the stereo extrinsic by more than stereo_check_*), refused (short_pause, counted in pauses_refused) with
// fewer than pause_min_observations agreeing, taken on request or in auto mode when far from every sample. With the
// stereo check on, a pause waits for the extrinsic before it is averaged, and only when the input ends without one
// is it averaged unchecked (counted in stereo_unchecked).
//
// So a live node and a bag replay fed the same messages take the same samples, whatever the interleaving of the
// streams and however often update() runs. What still depends on arrival, exactly: the robot poses or the right
// camera reaching the pairing more than max_wait_s (of stamps) behind the cameras (observations are decided without
// them); an observation arriving when the robot poses are already still_window_s / 2 + max_age_s past the previous
// observation of its pause (a detector's latency, a gap in the camera's stream: the pause may have ended, and it is
// stale or starts one of its own); one topic's messages out of stamp order (several publishers on one topic) by more
// than the pairing waits; which stereo extrinsic a pause is checked with when TF and the camera_infos give it at
// different times; the messages before and after a clock jump back; when the input ends (finish()) and when
// ~take_sample requests come; and observations stamped within a few milliseconds of max_future_s ahead of the
// caller's clock.
//
// Frames: robot poses are base_T_effector, camera observations camera_T_target (types.h).
// Quaternions arrive as [qx, qy, qz, qw] and are checked, not silently normalised.
#pragma once

#include <Eigen/Geometry>
#include <array>
#include <deque>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "handeye_ata/core/motions.h"
#include "handeye_ata/core/pause.h"
#include "handeye_ata/core/pose_stream.h"
#include "handeye_ata/core/se3.h"
#include "handeye_ata/core/types.h"

namespace handeye_ata {

/// A pose as received from a message, before any check.
struct StampedPose {
  double stamp = 0.0;                                           // seconds
  Eigen::Vector3d translation = Eigen::Vector3d::Zero();        // metres
  Eigen::Vector4d rotation_xyzw = Eigen::Vector4d(0, 0, 0, 1);  // [qx, qy, qz, qw] exactly as received
  std::string frame_id;  // the message's frame (normalizedFrame); "" = not given (a message without a header)
};

/// A target observation as a detector gives it: the pose and, optionally, its covariance and the corners it came
/// from (what a samples file's camera, camera_covariance and corners hold).
struct TargetObservation {
  StampedPose pose;                            // camera_T_target
  std::optional<Matrix6d> covariance;          // convention of Sample::camera_covariance
  std::vector<Eigen::Vector2d> corners;        // detected pixels
  std::vector<Eigen::Vector3d> corner_points;  // their points in the target frame, same order and count
  // A symmetric target: the turn to the image's other reading, which the sample carries (Sample::target_T_turned).
  std::optional<Eigen::Isometry3d> target_T_turned;
};

/// Why an input was not turned into a sample. Observations count each at most once, under the first
/// reason found (in this order of checks).
enum class Rejection {
  NotFinite,          // NaN or infinite value in the pose or stamp
  NonUnitQuaternion,  // |q| differs from 1 by more than quaternion_tolerance
  Stale,              // arrived after the pairing had decided past its stamp (out of order, or later than max_age_s)
  Extrapolation,      // no robot poses on both sides of the stamp (before the buffer, none after it within max_wait_s
                      // of the newest stamps, or none after it when the input ended)
  GapTooLarge,        // the robot poses around the stamp (or inside the stillness window) are more than max_gap_s apart
  Moving,             // the robot moved more than the stillness thresholds within the window around the stamp
  NoRightMatch,       // stereo: no right-camera observation within stereo_tolerance_s of the left one
  WrongFrame,         // the pose is in another frame than the camera's (and is not, or cannot be, transformed)
  StereoInconsistent,  // stereo: left and right poses disagree through the stereo extrinsic beyond stereo_check_*
  Inconsistent,        // disagrees with the other observations of its pause (or the pause has no majority)
  ShortPause,          // its pause had fewer than pause_min_observations agreeing observations
  Future,              // stamp more than max_future_s ahead of the caller's clock (a clock jump, a bad publisher)
};
constexpr int kRejectionCount = 12;
/// not_finite, non_unit_quaternion, stale, extrapolation, gap_too_large, moving, no_right_match, wrong_frame,
/// stereo_inconsistent, inconsistent, short_pause, future.
std::string toString(Rejection reason);
std::array<Rejection, kRejectionCount> allRejections();

/// Checks a received pose and converts it (quaternion normalised) when it passes. A translation longer than
/// kMaxTranslationM (se3.h) counts as NotFinite: no robot or camera pose is that far.
std::optional<Rejection> checkPose(const StampedPose& pose, double quaternion_tolerance, Eigen::Isometry3d* out);

/// A backwards jump of the caller's clock by more than this (s) means a bag played again or a simulation
/// restarted: the pairing drops its robot poses and pending observations, as tf2_ros clears its buffer.
constexpr double kClockJumpBackS = 1.0;

/// Time-ordered robot poses with interpolation, trimmed to the last `history_s` seconds.
class RobotPoseBuffer {
 public:
  explicit RobotPoseBuffer(double history_s = 10.0) : history_s_(history_s) {}

  /// Inserts in stamp order (a pose with an existing stamp replaces it). A stamp more than history_s
  /// before the newest one means time jumped back (a bag restarted): the buffer starts over.
  void insert(double stamp, const Eigen::Isometry3d& base_T_effector);
  void clear() { poses_.clear(); }

  struct Lookup {
    std::optional<Rejection> rejection;  // Extrapolation or GapTooLarge; unset on success
    Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
    double before_s = 0.0;  // stamp minus the robot pose before it
    double after_s = 0.0;   // the robot pose after it minus stamp
    std::string detail;     // why, when rejected
  };
  /// The pose at `stamp`, interpolated between the bracketing poses when they are at most max_gap_s apart.
  Lookup at(double stamp, double max_gap_s) const;

  /// Largest rotation (rad) and translation (m) of the robot over [t0, t1] relative to `reference`: the
  /// interpolated poses at both ends and every stored pose between. Rejects like at() when the window is
  /// not covered or holds a gap larger than max_gap_s.
  struct Motion {
    std::optional<Rejection> rejection;
    double rotation_rad = 0.0;
    double translation_m = 0.0;
    std::string detail;
  };
  Motion motionWithin(double t0, double t1, const Eigen::Isometry3d& reference, double max_gap_s) const;

  bool empty() const { return poses_.empty(); }
  size_t size() const { return poses_.size(); }
  double oldest() const { return poses_.front().first; }
  double newest() const { return poses_.back().first; }

 private:
  double history_s_;
  std::deque<std::pair<double, Eigen::Isometry3d>> poses_;
};

/// A buffer holding the whole of `stream` (no history limit), for interpolating it anywhere.
RobotPoseBuffer streamBuffer(const PoseStream& stream);

/// Pairs two complete streams: every camera pose with the robot pose interpolated at its stamp minus
/// `time_offset_s` (RobotPoseBuffer::at, between robot poses at most max_gap_s apart); camera poses where that is
/// not possible are left out. Sample stamps are on the robot's clock (camera stamp minus time_offset_s);
/// `camera_index`, when given, receives each sample's index into `camera`.
std::vector<Sample> pairStreams(const PoseStream& robot, const PoseStream& camera, double time_offset_s,
                                double max_gap_s, std::vector<int>* camera_index = nullptr);

/// Interpolates between two poses: slerp on the rotation, lerp on the translation, s in [0, 1].
Eigen::Isometry3d interpolatePose(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b, double s);

enum class CaptureMode { Manual, Auto };
std::string toString(CaptureMode mode);
CaptureMode parseCaptureMode(const std::string& text);

/// Every threshold of the pairing; config/handeye_calibrator.yaml documents them with the same names.
struct PairingOptions {
  CaptureMode mode = CaptureMode::Manual;  // manual: a request takes the next pause; auto: see auto_min_*
  double history_s = 10.0;                 // robot poses kept
  double max_gap_s = 0.05;                 // largest spacing of the robot poses used for one pair
  double max_age_s = 2.0;                  // how late an observation may arrive and still join its pause
  double max_wait_s = 0.5;                 // the newest camera stamp may pass a waiting observation by this
  double still_window_s = 0.2;             // stillness window, centred on the stamp (0 = no stillness gate)
  double still_rotation_deg = 0.1;         // the robot may rotate at most this much within the window...
  double still_translation_mm = 0.5;       // ...and move at most this far
  double stereo_tolerance_s = 0.005;       // left and right stamps closer than this form one stereo observation
  double quaternion_tolerance = 1e-3;      // largest accepted | |q| - 1 |
  double max_future_s = 10.0;              // a stamp further ahead of the clock is refused (Rejection::Future)
  double auto_min_rotation_deg = 5.0;      // auto: a new sample must differ from every sample taken by this rotation...
  double auto_min_translation_mm = 10.0;   // ...or by this translation (robot poses)
  bool stereo = false;                     // expect right-camera observations and pair them with the left ones
  // Camera stamp minus robot stamp of the same instant (core/time_offset.h): an observation stamped t is paired
  // with the robot pose at t - time_offset_s, and the sample's stamp is that robot-clock instant.
  double time_offset_s = 0.0;
  double record_streams_s = 0.0;  // keep both pose streams of the last this many seconds (recorder()); 0 = none
  double stereo_check_rotation_deg = 0.5;  // stereo: left and right poses must agree with the extrinsic within this...
  double stereo_check_translation_mm = 2.0;  // ...and this (0 = no check; the check needs the extrinsic)
  int pause_max_observations = 150;  // a pause's sample is made once this many observations are in (1 = every one)
  double pause_window_s = 5.0;       // observations of one pause lie within this time of its first
  int pause_min_observations = 2;    // a pause with fewer agreeing observations gives no sample (1: a single one may)
  double pause_max_rotation_deg = 0.5;    // observations of a pause agree within this rotation (robot and cameras)...
  double pause_max_translation_mm = 2.0;  // ...and this translation (cameras: or 5 median spreads of the pause)

  /// The consensus settings of a pause (core/pause.h).
  PauseOptions pauseOptions() const;
};

/// Counters and the last pairing figures, for the status topic.
struct PairingStats {
  std::array<int, kRejectionCount> rejected{};        // camera observations, by reason
  std::array<int, kRejectionCount> robot_rejected{};  // robot poses (NotFinite / NonUnitQuaternion / Future only)
  int robot_poses = 0;                                // accepted into the buffer
  int observations = 0;                               // left (or only) camera observations received
  int right_observations = 0;                         // right camera observations received
  int valid_pairs = 0;               // observations that passed every check (counted when their pause is averaged)
  int skipped_close = 0;             // auto: pauses whose sample was too close to a sample already taken
  int taken = 0;                     // samples produced
  int pauses_refused = 0;            // pauses that gave no sample: too few agreeing observations (or no majority)
  int stereo_unchecked = 0;          // samples averaged without the stereo check: the input ended with no extrinsic
  double last_skew_s = -1.0;         // last valid pair: camera stamp to the nearest robot pose used (-1 = none yet)
  double last_gap_s = -1.0;          // last valid pair: spacing of the two robot poses interpolated between
  double last_stereo_skew_s = -1.0;  // last stereo pair: |left stamp - right stamp|
  int last_pause_observations = 0;   // the last sample taken: observations of its pause averaged into it
  double last_jitter_rotation_deg = -1.0;    // ...their scatter: RMS rotation (deg; -1 = fewer than two)
  double last_jitter_translation_mm = -1.0;  // ...and RMS translation (mm) about their mean
  std::string last_rejection;                // the reason and detail of the last rejected observation
  int clock_jumps_back = 0;  // times the clock jumped back (kClockJumpBackS) and the buffers were dropped
  int rejectedTotal() const;
};

/// Pairs camera observations with robot poses (see the file comment). Feed it robot poses and camera
/// observations in any interleaving; update() decides what the stamps seen so far allow.
class SamplePairer {
 public:
  explicit SamplePairer(const PairingOptions& options = PairingOptions());

  /// A robot pose; with the caller's clock `now`, one stamped more than max_future_s ahead is refused (a
  /// clock of 0 or less is taken as not started: simulated time before its first message). One stamped more than
  /// history_s before the newest means the robot's time jumped back: the pairing starts over (see noteClock).
  void addRobotPose(const StampedPose& pose, std::optional<double> now = std::nullopt);
  /// A target observation; `now` is the caller's clock (ROS time live, the bag's record time offline).
  void addObservation(const StampedPose& camera_T_target, double now, bool right = false);
  /// The same with the detector's covariance and corners, which go into the sample (corner_ids index
  /// targetPoints()).
  void addObservation(const TargetObservation& observation, double now, bool right = false);
  /// An observation the caller refuses before the pairing (a pose in another frame): counted as received and
  /// rejected for `reason`.
  void rejectObservation(Rejection reason, const std::string& detail, bool right = false);

  /// The caller's clock: a jump back by more than kClockJumpBackS (a bag played again) ends the current pause (its
  /// sample comes with the next update) and drops the robot poses and the waiting observations (counted in
  /// stats().clock_jumps_back). Returns true on such a jump. addObservation, update and addRobotPose with a clock
  /// call it.
  bool noteClock(double now);
  /// Whether `stamp` is further ahead of `now` than max_future_s (never while the clock has not started).
  bool fromTheFuture(double stamp, double now) const;
  /// Drops the robot poses, the waiting observations and the pauses not averaged yet (the counters stay): a fresh
  /// start.
  void clearBuffers();

  /// Decides what the stamps seen so far allow (see the file comment) and returns the samples taken, in stamp
  /// order. `now` is the caller's clock (noteClock); `taken` are the samples of the session so far (auto mode
  /// keeps away from them).
  std::vector<Sample> update(double now, const std::vector<Sample>& taken);
  /// The input ended (the end of a bag, a compute request): every waiting observation is decided with what has
  /// come, the current pause ends, and every pause is averaged (unchecked, and counted, when the stereo check still
  /// has no extrinsic). Returns the samples taken.
  std::vector<Sample> finish(const std::vector<Sample>& taken);
  bool pauseOpen() const { return !pause_.empty(); }
  /// Valid pairs of the current pause so far.
  size_t pauseObservations() const { return pause_.size(); }
  /// Ended pauses waiting for the stereo extrinsic (the stereo check needs it) before they are averaged.
  size_t pausesWaiting() const { return closed_.size(); }

  /// Stereo: the extrinsic left_T_right (right camera in the left camera frame) the stereo check compares each
  /// pair with; while unset (the default), pauses wait for it when the check is on (stereo_check_* not both 0).
  void setStereoExtrinsic(const std::optional<Eigen::Isometry3d>& left_T_right) { left_T_right_ = left_T_right; }

  /// The target points the corner_ids of the samples index (in the order they were first seen).
  const std::vector<Eigen::Vector3d>& targetPoints() const { return target_points_; }

  /// Manual mode: the next pause with an observation stamped at or after `not_before` is taken (one per request),
  /// as soon as it holds pause_min_observations.
  void requestSample(double not_before);
  void cancelRequest() { request_.reset(); }
  bool requestPending() const { return request_.has_value(); }

  /// The time offset applied to observations that arrive from now on (PairingOptions::time_offset_s).
  void setTimeOffset(double time_offset_s);
  /// The robot poses and left camera observations accepted so far (raw stamps, each on its own clock), when
  /// record_streams_s > 0; nullptr otherwise.
  const StreamRecorder* recorder() const { return recorder_ ? &*recorder_ : nullptr; }

  /// Whether the robot has been still over the last still_window_s of its poses (for the status topic).
  bool robotStill() const;

  const PairingOptions& options() const { return options_; }
  const PairingStats& stats() const { return stats_; }
  const RobotPoseBuffer& robotPoses() const { return robot_; }
  /// Left (or only) camera observations waiting to be decided.
  size_t pending() const { return pending_.size(); }

 private:
  struct Pending {
    double stamp;        // on the robot's clock
    Sample observation;  // its pose, covariance and corners (as a left camera's; stamp = the observation's)
  };
  // What deciding one left observation gave: a valid pair, or a rejection (already counted) with, when the robot
  // pose at its stamp was known, that pose.
  struct Decision {
    std::optional<Sample> pair;
    bool moving = false;
    std::optional<Eigen::Isometry3d> robot;
  };
  void reject(Rejection reason, const std::string& detail);
  // The newest stamp seen from either camera (robot's clock).
  double newestCameraStamp() const;
  double halfWindow() const;  // half the stillness window (0 without a stillness gate)
  // Whether the streams have passed the observation at `stamp` (robot poses over its stillness window, stereo: a
  // right observation at or after it).
  bool ready(double stamp) const;
  // Decides the waiting observations in stamp order: those the streams have passed, and those the newest stamps are
  // max_wait_s past (every one when `input_ended`).
  void decide(bool input_ended);
  Decision evaluate(const Pending& observation, bool input_ended);
  // The right observation that matches the left one at `stamp` best; false (rejected) when none is within
  // stereo_tolerance_s.
  bool matchRight(double stamp, Sample* sample);
  // Adds a decided observation to the current pause, ending it first or after as the file comment says.
  void account(const Decision& decision);
  // Ends the current pause when the robot poses are max_age_s past it and no observation waits before that.
  void closeByStamps();
  void closePause();  // the current pause goes to closed_ (to be averaged)
  // Averages the ended pauses (in order; they wait for the stereo extrinsic unless `input_ended`) into `out`, taking
  // each on request or in auto mode when far from every sample in `all`.
  void averageClosed(bool input_ended, std::vector<Sample>* out, std::vector<Sample>* all);
  void averageOne(std::vector<Sample> pause, bool unchecked, std::vector<Sample>* out, std::vector<Sample>* all);
  // The pairs of `pause` whose left and right poses agree through the extrinsic (the others are rejected).
  std::vector<Sample> stereoChecked(const std::vector<Sample>& pause);
  /// A symmetric target's pair whose right reading disagrees with the left one through the extrinsic: the right
  /// reading turned (types.h turnReading, the corners renamed by the target points seen), or nullopt when that one
  /// disagrees too.
  std::optional<Sample> rightTurnedToAgree(const Sample& s) const;
  /// A symmetric target's pause in one reading: each observation read the other way from the pause's first one
  /// (nearer to it turned) turned, both cameras, so that the pause average sees one pose, not two.
  std::vector<Sample> inOneReading(std::vector<Sample> pause) const;
  PoseError stereoDisagreement(const Sample& s) const;
  bool stereoAgrees(const PoseError& e) const;
  bool stereoCheckOn() const;
  bool samePose(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b) const;
  bool samePause(const Sample& first, const Sample& next) const;
  bool farFromAll(const Eigen::Isometry3d& base_T_effector, const std::vector<Sample>& taken) const;
  int pointIndex(const Eigen::Vector3d& point);
  void restartStreams();  // a jump back in time: ends the pause, drops the streams' buffers and marks

  PairingOptions options_;
  RobotPoseBuffer robot_;
  std::deque<Pending> pending_;             // left observations waiting to be decided, in stamp order
  std::deque<Pending> right_;               // right observations not matched yet, in stamp order
  std::vector<Sample> pause_;               // the current pause's valid pairs, in stamp order
  std::deque<std::vector<Sample>> closed_;  // ended pauses not averaged yet, in order
  // The streams' marks, on the robot's clock: the newest left and right stamps seen, and the stamp the pairing has
  // decided up to (an observation stamped at or before it arrives too late).
  double left_seen_, right_seen_, decided_;
  std::optional<double> request_;
  std::optional<Eigen::Isometry3d> left_T_right_;
  std::vector<Eigen::Vector3d> target_points_;
  PairingStats stats_;
  std::optional<StreamRecorder> recorder_;
  std::optional<double> last_now_;
};

/// Motion diversity of a sample set: the diagnostics calibrate() reports (axis spread of the robot
/// motions' rotation axes, largest rotation and translation), computed from the samples taken so far.
/// Zero when fewer than two motions pass the filters of `motion_options`.
MotionDiagnostics motionDiversity(const SampleSet& set, const MotionOptions& motion_options = MotionOptions());

}  // namespace handeye_ata
