// The time offset between the camera's stamps and the robot's: a constant d such that the image taken when the
// robot's clock read t carries the stamp t + d (a driver that stamps on arrival, an unsynchronised clock). The
// pairing applies it (PairingOptions::time_offset_s): the robot pose of an observation stamped s is the one at
// s - d. Positive d = camera stamps late.
//
// Estimated from a moving segment in two steps (the second in pipeline/time_offset.h):
//   1. Cross-correlation of the angular speeds of both streams. The rotation angle of a motion is the same seen
//      from the camera and from the robot (A = X B X^-1 is a conjugation, Eq. 2, which keeps the angle), so the
//      two angular speed profiles are the same curve shifted by d, whatever the hand-eye transform. Both are
//      sampled on one grid (resolution_s) as angle(R(t - w/2)^T R(t + w/2)) / w over a window w of poses
//      interpolated in each stream (the same smoothing for both, so it cannot shift the peak); the lag of the
//      highest normalised correlation, refined by a parabola through its neighbours, is the estimate. This is
//      the idea of ethz-asl/hand_eye_calibration's time alignment (Furrer et al., FSR 2017), with a finer grid,
//      normalised correlation over the stretch both signals cover at each lag, and a sub-sample peak.
//   2. A 1-D search of the errors-in-variables pose refinement's cost around that peak (its profile over d).
#pragma once

#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "handeye_ata/core/pairing.h"
#include "handeye_ata/core/pose_stream.h"

namespace handeye_ata {

struct TimeOffsetOptions {
  double max_offset_s = 0.5;     // the correlation searches offsets within +- this
  double resolution_s = 0.001;   // grid of the angular speed signals and step of the correlation's lags
  double speed_window_s = 0.1;   // angular speed over this window (smooths the camera's pose noise)
  double max_gap_s = 0.1;        // a stream is interpolated only between poses at most this far apart
  double min_speed_deg_s = 2.0;  // a stream counts as moving above this angular speed...
  double min_moving_s = 1.0;     // ...and both have to move this long together (the camera seeing the target)
  int min_poses = 10;            // poses each stream needs where the other covers it
  // Step 2 (pipeline/time_offset.h).
  bool refine = true;             // false: the correlation's estimate alone (no uncertainty)
  double refine_window_s = 0.01;  // the 1-D search spans the correlation peak +- this...
  double refine_step_s = 0.001;   // ...on this grid, moved on while the minimum is at its edge
  int refine_max_widen = 10;      // at most this many moves
  int refine_max_samples = 300;   // camera poses the refinement uses, evenly spread over the stream
};

/// Step 1's result.
struct SpeedCorrelation {
  double offset_s = 0.0;         // camera stamp minus robot stamp of the same instant
  double peak = 0.0;             // normalised correlation at the peak (1 = the same speed profile)
  double overlap_s = 0.0;        // time both speeds are defined at the peak's lag
  double moving_s = 0.0;         // of which both turn faster than min_speed_deg_s
  double max_speed_deg_s = 0.0;  // the robot's largest angular speed there
  int robot_poses = 0;           // in the streams
  int camera_poses = 0;
  std::vector<std::pair<double, double>> curve;  // (offset s, correlation) at the coarse lags searched
};

/// Angular speed (rad/s) of `stream` at t0 + k * step, k < count: angle(R(t - w/2)^T R(t + w/2)) / w with both
/// poses interpolated in it; NaN where it cannot be (outside the stream, or a gap wider than max_gap_s).
std::vector<double> angularSpeed(const RobotPoseBuffer& stream, double t0, double step, int count, double window_s,
                                 double max_gap_s);

/// Step 1 on a robot stream (base_T_effector) and a camera stream (camera_T_target, or its inverse: only the
/// rotation angles of motions are used). Throws HandEyeError naming the problem: too few poses, streams that do
/// not overlap, no moving segment, a speed profile that does not vary.
SpeedCorrelation correlateAngularSpeeds(const PoseStream& robot, const PoseStream& camera,
                                        const TimeOffsetOptions& options = TimeOffsetOptions());

/// What an estimate reports (the result file's time_offset.estimate).
struct TimeOffsetEstimate {
  double offset_s = 0.0;          // camera stamp minus robot stamp of the same instant
  std::optional<double> sigma_s;  // 1-sigma; set by the refinement (step 2) only
  std::string method;             // "correlation" or "correlation + pose refinement profile"
  SpeedCorrelation correlation;
  int refine_samples = 0;         // camera poses the refinement used
  double reduced_chi2 = 0.0;      // of the refinement at the estimate (the factor sigma_s includes)
  double correlation_time = 1.0;  // of the camera residuals in stamp order (the other factor sigma_s includes)
  std::vector<std::pair<double, double>> profile;  // (offset s, refined cost) of the 1-D search
  std::vector<std::string> warnings;
};

/// The offset a result reports: the one its samples were paired with, and the estimate, when one was made.
struct TimeOffsetReport {
  double applied_s = 0.0;
  std::optional<TimeOffsetEstimate> estimate;
};

}  // namespace handeye_ata
