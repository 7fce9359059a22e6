// The camera-robot time offset (core/time_offset.h) refined with the calibration, and the consistency figure it
// is judged by on real data.
//
// Step 2 of the estimate: the profile of the errors-in-variables pose refinement (solvers/refine.h) over the
// offset. Camera poses of the moving stream are paired with the robot pose interpolated at their stamp minus d;
// for each d on a grid around the correlation peak the refinement solves every other unknown (hand-eye
// transform, target pose, true robot poses), and the offset is the minimum of a parabola through the lowest
// costs. Why a 1-D search rather than one more unknown inside the refinement: the cost is a sum of squares in
// the poses while d enters only through the robot poses interpolated between stamps, which makes it piecewise
// smooth with kinks at every robot stamp (its derivative jumps there); the search needs no derivative, leaves the
// refinement unchanged, and its parabola's curvature is the profile likelihood's: for Gaussian noise the
// inverse of cost''(d) is the marginal variance of d (every other unknown at its best for each d), scaled here by
// the reduced chi-square at the minimum as the refinement's own covariance is, and by the integrated
// autocorrelation time of the camera residuals in stamp order: poses taken a few milliseconds apart share much of
// their error (a detector's bias for one view, a robot's kinematic error along one move), so they count as fewer
// independent ones (a variance inflation, as for the mean of a correlated series).
#pragma once

#include <Eigen/Geometry>

#include "handeye_ata/core/pose_stream.h"
#include "handeye_ata/core/time_offset.h"
#include "handeye_ata/core/types.h"
#include "handeye_ata/pipeline/calibration.h"

namespace handeye_ata {

/// Spread of the target pose the samples imply (anchor_T_parent(i) * parent_T_camera * camera_T_target(i), the
/// target in the base for eye_in_hand): RMS rotation angle and RMS distance about their mean.
struct TargetSpread {
  double rotation_deg = 0.0;
  double translation_mm = 0.0;
  int samples = 0;
};
TargetSpread targetSpread(const SampleSet& set, const Eigen::Isometry3d& parent_T_camera);

/// The samples of two streams paired at `time_offset_s` (core/pairing.h pairStreams) as a set of `setup`.
SampleSet pairedSet(const PoseStream& robot, const PoseStream& camera, Setup setup, double time_offset_s,
                    double max_gap_s);

/// A calibration of two streams paired at one offset, judged by the target spread over every pair.
struct OffsetCalibration {
  double offset_s = 0.0;
  int pairs = 0;             // camera poses paired
  CalibrationResult result;  // from at most max_samples of the pairs, evenly spread
  TargetSpread spread;       // over every pair, with the result's hand-eye transform
};
OffsetCalibration calibrateAtOffset(const PoseStream& robot, const PoseStream& camera, Setup setup,
                                    double time_offset_s, const CalibrationOptions& options, double max_gap_s,
                                    int max_samples);

/// Both steps on a robot stream (base_T_effector) and a camera stream (camera_T_target): the correlation, then,
/// when options.refine, the refinement's profile with `calibration`'s method, sigmas and consensus threshold
/// (mono: the left camera). Throws HandEyeError naming the problem (see correlateAngularSpeeds; a refinement
/// without enough camera poses around the peak, a calibration that fails there).
TimeOffsetEstimate estimateTimeOffset(const PoseStream& robot, const PoseStream& camera, Setup setup,
                                      const CalibrationOptions& calibration,
                                      const TimeOffsetOptions& options = TimeOffsetOptions());

/// An estimate in one line: "42.13 ms +- 0.21 ms (correlation 41.00 ms, peak 0.98, 300 camera poses refined)".
std::string describe(const TimeOffsetEstimate& estimate);

}  // namespace handeye_ata
