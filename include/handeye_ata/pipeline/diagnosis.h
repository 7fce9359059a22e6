// Diagnosis of setup mistakes: the samples re-read under each mistake users make, judged by the same truth-free
// figures the calibration reports (the Eq. 30 held-out prediction of validation.h, and the residual in units of
// the noise the sigmas allow, consensus.h), so that a wrong setup is named instead of calibrated.
//
// The mistakes (causes), each a re-reading of the samples:
//   target_scale         the camera translations times one factor (a target size entered wrong, a board the printer
//                        rescaled; a wrong focal length does the same along the optical axis). The factor is
//                        estimated in closed form: with the rotation known, anchor_T_target = anchor_T_parent(i) X
//                        [R_c(i), s t_c(i)] is linear in (s, t_X, t_target). On a stereo rig whose extrinsic is
//                        given from outside the samples (TF, the camera_info pair, stereo_baseline_m), the stereo
//                        pairs measure it too, whatever the robot did: with right_T_left = (R, b), every sample gives
//                        (t_right - R t_left) . b / |b|^2 = 1 / s. That names the scale where the motions cannot (an
//                        RCM endoscope holder pivots about a point near the target, so a scaled distance hides in the
//                        hand-eye translation along the shaft), when the robot's own estimate does not contradict it;
//                        if the motions cannot tell, a wrong baseline in the given extrinsic reads the same, and both
//                        fixes are given.
//   translation_units    the same with a factor within `units_tolerance` of a power of ten (millimetres given
//                        where metres are expected, centimetres as metres).
//   robot_pose_inverted  effector_T_base given for base_T_effector. This is the algebra of the other setup (the
//                        eye-on-base equation is the eye-in-hand one with the robot poses inverted, motions.h), so
//                        the data cannot tell it from setup_swapped: both readings and both fixes are reported.
//   camera_pose_inverted target_T_camera given for camera_T_target. The samples cannot tell this one from the two
//                        above either: if anchor_T_parent(i)^-1 X C(i) = T for every sample, then anchor_T_parent(i)
//                        T C(i)^-1 = X, the same samples read with the camera poses inverted and the hand-eye
//                        transform and the target pose exchanged. The three are reported together, the most
//                        plausible first: the camera sees the target in front of it (a camera_T_target has z > 0 in
//                        an optical frame, a target_T_camera of a board whose z points away from the camera has
//                        z < 0); an eye-in-hand camera is nearer its effector than the target is to the robot base,
//                        and an eye-on-base target nearer its effector than the camera is to the base; else the
//                        better fit.
//   pairing_shift        each camera pose paired with the robot pose `shift` samples away; with stamps of a moving
//                        stream (consecutive samples at most time_offset.max_gap_s apart), also the camera-robot
//                        time offset of the angular speeds' cross-correlation (core/time_offset.h).
//   stereo_swapped       left and right cameras exchanged: the samples' stereo extrinsic is the inverse of the
//                        given one (the given one is the stereo check's, stereo.h), or, without a given one, the
//                        right camera lies on the left camera's -x side (REP-103 optical frames, a horizontal rig).
//
// Cost is bounded: the reading as given and every re-reading are solved in closed form (Park-Martin over at most
// `screen_max_pairs` motions) and scored by the median residual in units of the prior sigmas; the re-readings are
// searched only when the samples disagree beyond `trigger_noise_units` (the scale factor and the stereo check are
// closed forms and always run). Only the best re-reading is then refined (the pose refinement, sigmas auto) and
// cross-validated (Eq. 30) beside the reading as given, both on every sample (the consensus step may explain part
// of a wrong setup away by rejecting samples, so neither uses it). A cause is reported only when the re-reading
//   - beats the reading as given: predicts held-out samples at most 1 / margin as far off in rotation or
//     translation, beyond `sigmas` standard errors sample by sample, and not worse in the other beyond chance;
//   - explains the data: its held-out prediction errors (medians) are within the plausible noise of a rig,
//     plausible_rotation_deg and plausible_translation_mm.
// The diagnosis reports; it never changes the calibration.
#pragma once

#include <Eigen/Geometry>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "handeye_ata/core/types.h"

namespace handeye_ata {

struct CalibrationOptions;
struct CalibrationResult;

struct DiagnosisOptions {
  bool enabled = true;
  // The re-readings are searched when the reading as given has a median residual beyond this many units of the
  // prior sigmas (about 1.5 when they describe the data; the consensus step's measure).
  double trigger_noise_units = 3.0;
  // A re-reading goes on to the refinement when its closed-form residual is at most 1 / screen_ratio of the
  // reading as given...
  double screen_ratio = 2.0;
  // ...and is reported when it predicts held-out samples at most 1 / margin as far off as the reading as given (in
  // rotation or in translation, medians), by more than `sigmas` standard errors sample by sample. A target scale is
  // one factor more than the reading as given, tested by its own 1-sigma first (scale_sigmas below): its held-out
  // test is 1 / scale_margin and scale_held_out_sigmas.
  double margin = 2.0;
  double sigmas = 3.0;
  double scale_margin = 1.25;
  double scale_held_out_sigmas = 2.0;
  // The noise a rig may have: a re-reading whose held-out prediction errors (medians) exceed these explains nothing.
  double plausible_rotation_deg = 3.0;
  double plausible_translation_mm = 25.0;
  // target_scale: a factor further from 1 than both this fraction and scale_sigmas of its own 1-sigma...
  double min_scale_error = 0.02;
  double scale_sigmas = 5.0;
  // target_scale from a stereo rig's given extrinsic: the baseline the stereo pairs measure further from the given
  // one than min_scale_error and this many of its 1-sigma (the scatter over the samples and the prior's stereo
  // sigmas, the given extrinsic's own uncertainty).
  double baseline_sigmas = 4.0;
  // ...is translation_units when it is within this fraction (or two of its 1-sigma) of a power of ten other than 1,
  // or more than sqrt(10) times away from 1 (then `factor` is the nearest power of ten, the estimate beside it).
  double units_tolerance = 0.03;
  int max_shift = 2;                // pairing_shift: shifts of 1 .. max_shift samples, both ways
  int screen_max_pairs = 2000;      // motions of each closed-form screening
  double min_time_offset_s = 0.01;  // pairing_shift by a time offset: only offsets beyond this
};

/// One figure of the judge, named as the result file writes it.
using Figure = std::pair<std::string, double>;

/// A mistake the samples show.
struct DiagnosedCause {
  std::string cause;                       // target_scale, translation_units, robot_pose_inverted, ... (see above)
  std::vector<std::string> same_as;        // causes the same re-reading explains (robot_pose_inverted: setup_swapped)
  std::optional<double> factor;            // target_scale, translation_units: what the camera translations must be
  std::optional<double> factor_sigma;      // multiplied by, and its 1-sigma (translation_units: the power of ten, and
  std::optional<double> estimated_factor;  // the estimate it was read from)
  std::optional<int> shift;                // pairing_shift: camera pose i belongs with robot pose i + shift
  std::optional<double> time_offset_s;     // pairing_shift by a time offset: camera stamp minus robot stamp
  std::vector<int> samples;                // the samples the re-reading used, when not all of them
  std::vector<Figure> given, reread;       // the judge's figures as given and as re-read
  double difference_sigmas = 0.0;          // the held-out comparison sample by sample (negative: re-read better)
  std::vector<std::string> fix;            // what to change, in the user's terms (one line per reading)
  std::string summary;                     // one line
  // The calibration under the re-reading (what the result would be once the mistake is fixed), for information.
  std::optional<Eigen::Isometry3d> parent_T_camera;
};

struct Diagnosis {
  bool searched = false;     // the re-readings were searched (the samples disagreed beyond trigger_noise_units)
  double noise_units = 0.0;  // the reading as given in closed form: median residual in prior sigmas
  std::string note;          // what was done: "off", "not searched: ...", "searched ...: none explains ..."
  std::vector<DiagnosedCause> causes;  // empty: no mistake found
};

/// The diagnosis of `set` calibrated as `result` with `options` (CalibrationOptions::diagnosis). Never throws on
/// what the samples are: a re-reading that cannot be solved is left out.
Diagnosis diagnoseSetup(const SampleSet& set, const CalibrationOptions& options, const CalibrationResult& result);

/// One line per cause, "robot_pose_inverted or setup_swapped: SUMMARY".
std::vector<std::string> diagnosisLines(const Diagnosis& diagnosis);
/// Those lines joined by "; ", for messages; "" without a cause.
std::string describeDiagnosis(const Diagnosis& diagnosis);

}  // namespace handeye_ata
