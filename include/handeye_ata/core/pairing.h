// Sample pairing: a camera observation of the target and the robot pose at the same instant, and a sample per
// pause of the robot: the robust average of the pause's still observations (core/pause.h).
//
// The robot pose at a camera stamp is interpolated (slerp on the rotation, lerp on the translation)
// between the two robot poses that bracket the stamp, so the pairing skew is set by the stamps, not by
// when messages arrive. Every decision depends only on stamps and on the caller's clock (`now`, used for
// waiting), so a live node and a bag replay fed the same messages take the same samples.
//
// The observations paired with a still robot form the current pause while they lie within pause_window_s of its
// first and the robot within the stillness thresholds of its pose then; the pause ends when one does not, when the
// robot moves, when pause_max_observations are in, or when the robot poses pass its window, and its average
// becomes the candidate sample (taken on request, or in auto mode when far from every sample).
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
};

/// Why an input was not turned into a sample. Observations count each at most once, under the first
/// reason found (in this order of checks).
enum class Rejection {
  NotFinite,          // NaN or infinite value in the pose or stamp
  NonUnitQuaternion,  // |q| differs from 1 by more than quaternion_tolerance
  Stale,              // stamp older than max_age_s behind the newest robot pose when it arrived
  Extrapolation,      // no robot poses on both sides of the stamp (before the buffer, or none after it in max_wait_s)
  GapTooLarge,        // the robot poses around the stamp (or inside the stillness window) are more than max_gap_s apart
  Moving,             // the robot moved more than the stillness thresholds within the window around the stamp
  NoRightMatch,       // stereo: no right-camera observation within stereo_tolerance_s of the left one
  WrongFrame,         // the pose is in another frame than the camera's (and is not, or cannot be, transformed)
  StereoInconsistent,  // stereo: left and right poses disagree with the stereo extrinsic beyond stereo_check_*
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
  CaptureMode mode = CaptureMode::Manual;  // manual: a request takes the next valid pair; auto: see auto_min_*
  double history_s = 10.0;                 // robot poses kept
  double max_gap_s = 0.05;                 // largest spacing of the robot poses used for one pair
  double max_age_s = 0.5;                  // an observation older than this behind the newest robot pose is stale
  double max_wait_s = 0.5;                 // clock time an observation waits for robot poses after its stamp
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
  int pause_max_observations = 30;        // a pause's sample is made once this many observations are in (1 = every one)
  double pause_window_s = 1.0;            // observations of one pause lie within this time of its first
  int pause_min_observations = 1;         // a pause with fewer agreeing observations gives no sample
  double pause_max_rotation_deg = 0.5;    // observations of a pause agree within this rotation...
  double pause_max_translation_mm = 2.0;  // ...and this translation (or 5 median spreads of the pause, if larger)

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
  int valid_pairs = 0;               // observations that passed every check (counted when their pause ends)
  int skipped_close = 0;             // auto: valid pairs too close to a sample already taken
  int taken = 0;                     // samples produced
  double last_skew_s = -1.0;         // last valid pair: camera stamp to the nearest robot pose used (-1 = none yet)
  double last_gap_s = -1.0;          // last valid pair: spacing of the two robot poses interpolated between
  double last_stereo_skew_s = -1.0;  // last stereo pair: |left stamp - right stamp|
  int last_pause_observations = 0;   // last pause that gave a sample: observations averaged
  double last_jitter_rotation_deg = -1.0;    // ...their scatter: RMS rotation (deg; -1 = fewer than two)
  double last_jitter_translation_mm = -1.0;  // ...and RMS translation (mm) about their mean
  std::string last_rejection;                // the reason and detail of the last rejected observation
  int clock_jumps_back = 0;  // times the clock jumped back (kClockJumpBackS) and the buffers were dropped
  int rejectedTotal() const;
};

/// Pairs camera observations with robot poses (see the file comment). Feed it robot poses and camera
/// observations in any interleaving; update() decides the observations the robot poses now cover.
class SamplePairer {
 public:
  explicit SamplePairer(const PairingOptions& options = PairingOptions());

  /// A robot pose; with the caller's clock `now`, one stamped more than max_future_s ahead is refused (a
  /// clock of 0 or less is taken as not started: simulated time before its first message).
  void addRobotPose(const StampedPose& pose, std::optional<double> now = std::nullopt);
  /// A target observation; `now` is the caller's clock (ROS time live, the bag's record time offline).
  void addObservation(const StampedPose& camera_T_target, double now, bool right = false);
  /// The same with the detector's covariance and corners, which go into the sample (corner_ids index
  /// targetPoints()).
  void addObservation(const TargetObservation& observation, double now, bool right = false);
  /// An observation the caller refuses before the pairing (a pose in another frame): counted as received and
  /// rejected for `reason`.
  void rejectObservation(Rejection reason, const std::string& detail, bool right = false);

  /// The caller's clock: a jump back by more than kClockJumpBackS drops the robot poses and the pending
  /// observations (counted in stats().clock_jumps_back). Returns true on such a jump. addObservation, update
  /// and addRobotPose with a clock call it.
  bool noteClock(double now);
  /// Whether `stamp` is further ahead of `now` than max_future_s (never while the clock has not started).
  bool fromTheFuture(double stamp, double now) const;
  /// Drops the robot poses and the pending observations (the counters stay).
  void clearBuffers();

  /// Decides every pending observation that can be decided at `now` and returns the samples taken, in
  /// stamp order. `taken` are the samples of the session so far (auto mode keeps away from them).
  std::vector<Sample> update(double now, const std::vector<Sample>& taken);
  /// Ends the current pause now (the input ended: the end of a bag, or messages stopped) and returns the sample
  /// taken from it, if any.
  std::vector<Sample> endPause(const std::vector<Sample>& taken);
  bool pauseOpen() const { return !pause_.empty(); }
  /// Valid pairs of the current pause so far.
  size_t pauseObservations() const { return pause_.size(); }

  /// Stereo: the extrinsic left_T_right (right camera in the left camera frame) the stereo check compares each
  /// pair with; unset (the default) = no check.
  void setStereoExtrinsic(const std::optional<Eigen::Isometry3d>& left_T_right) { left_T_right_ = left_T_right; }

  /// The target points the corner_ids of the samples index (in the order they were first seen).
  const std::vector<Eigen::Vector3d>& targetPoints() const { return target_points_; }

  /// Manual mode: the next valid pair with stamp >= `not_before` is taken (one per request).
  void requestSample(double not_before);
  void cancelRequest() { request_.reset(); }
  bool requestPending() const { return request_.has_value(); }

  /// The time offset applied to observations that arrive from now on (PairingOptions::time_offset_s).
  void setTimeOffset(double time_offset_s) { options_.time_offset_s = time_offset_s; }
  /// The robot poses and left camera observations accepted so far (raw stamps, each on its own clock), when
  /// record_streams_s > 0; nullptr otherwise.
  const StreamRecorder* recorder() const { return recorder_ ? &*recorder_ : nullptr; }

  /// Whether the robot has been still over the last still_window_s of its poses (for the status topic).
  bool robotStill() const;

  const PairingOptions& options() const { return options_; }
  const PairingStats& stats() const { return stats_; }
  const RobotPoseBuffer& robotPoses() const { return robot_; }
  size_t pending() const { return pending_.size(); }

 private:
  struct Pending {
    double stamp;
    double arrival;      // caller's clock when it arrived
    Sample observation;  // its pose, covariance and corners (as a left camera's; stamp = the observation's)
  };
  void reject(Rejection reason, const std::string& detail);
  // Decides one left observation that the robot poses cover; returns the sample when it is a valid pair.
  std::optional<Sample> evaluate(const Pending& observation);
  // Matches a right observation to the left one in `sample`; false (rejected) when none matches or they disagree
  // with the stereo extrinsic.
  bool matchRight(double stamp, Sample* sample);
  // Ends the current pause: its average, taken on request or in auto mode when far from every sample in `all`.
  void closePause(std::vector<Sample>* out, std::vector<Sample>* all);
  bool samePause(const Sample& first, const Sample& next) const;
  bool farFromAll(const Eigen::Isometry3d& base_T_effector, const std::vector<Sample>& taken) const;
  int pointIndex(const Eigen::Vector3d& point);

  PairingOptions options_;
  RobotPoseBuffer robot_;
  std::deque<Pending> pending_;  // left observations, in stamp order
  std::deque<Pending> right_;    // right observations, in stamp order
  std::vector<Sample> pause_;    // the current pause's valid pairs, in stamp order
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
