// A sample per pause of the robot: the robust average of the still observations taken while the robot holds one
// pose (the calibration node receives tens of them in a pause of a few seconds).
//
// The observations of a pause are samples in all but name (core/types.h: robot pose, camera pose(s), the detector's
// covariance and corners). Their consensus is the largest group that agrees with one of them within the limits
// (every camera pose: rotation angle and translation distance, Eqs. 27-29); without a strict majority there is
// none. An observation further from the consensus' mean than the limits, or than `spread_factor` times the
// consensus' median distance from it when that is larger (a camera whose jitter exceeds the limits), disagrees and
// is left out. The sample is the mean of the rest (meanPose: rotations by the quaternion average, translations and
// stamps by the arithmetic mean; each corner by the mean of its pixels over the observations that have it), with
// their number and the covariance of their camera poses about the mean (Sample::camera_scatter).
//
// Frames: as Sample (base_T_effector, camera_T_target, camera_right_T_target); errors of a camera pose in the
// convention of Sample::camera_covariance, [log(R_mean^T R); R_mean^T (t - t_mean)].
#pragma once

#include <string>
#include <vector>

#include "handeye_ata/core/types.h"

namespace handeye_ata {

struct PauseOptions {
  int min_observations = 2;         // fewer agreeing observations: no sample (1: a single observation may be one)
  double max_rotation_deg = 0.5;    // observations of one pose agree within this rotation...
  double max_translation_mm = 2.0;  // ...and this translation (every camera pose)
  double spread_factor = 5.0;       // ...or within this many median distances of the consensus from its mean
};

struct PauseAverage {
  bool ok = false;               // a sample was made
  Sample sample;                 // when ok
  std::vector<int> disagreeing;  // indices of the observations left out (they disagree with the consensus)
  int agreeing = 0;              // observations averaged (or, without a sample, in the consensus)
  std::string reason;            // why there is no sample ("" when ok)
};

/// The robust average of one pause's observations (see the file comment). Every observation must have the same
/// cameras (all stereo or all mono); corners are averaged by target point: corner_ids index a common table of
/// target points, and observations without ids have one corner per point of the table, in its order. A corner is
/// kept when at least half of the agreeing observations have it; the sample lists its corners with ids (sorted)
/// unless every agreeing observation had the whole table without ids.
PauseAverage averagePause(const std::vector<Sample>& observations, const PauseOptions& options = PauseOptions());

}  // namespace handeye_ata
