// The stereo extrinsic (pose of the right camera in the left camera frame, left_T_right; the paper's
// Z = right_T_left, Eq. 21) as the samples see it: estimated when the samples file has no `stereo` block,
// and checked against the data when it has one, so that a wrong extrinsic does not pass silently.
//
// Every sample with both cameras gives its own extrinsic E_i = camera_T_target(i) camera_right_T_target(i)^-1
// (left_T_target * target_T_right); with a rigid stereo rig they agree up to camera noise.
#pragma once

#include <Eigen/Geometry>
#include <vector>

#include "handeye_ata/core/types.h"

namespace handeye_ata {

/// E_i for the samples listed in `use` (every one must have a right-camera pose).
std::vector<Eigen::Isometry3d> perSampleExtrinsics(const SampleSet& set, const std::vector<int>& use);

struct StereoExtrinsicEstimate {
  Eigen::Isometry3d left_T_right = Eigen::Isometry3d::Identity();
  int samples = 0;   // E_i the mean was taken over
  int left_out = 0;  // E_i left out as outliers by the robust mean
  // Spread of the E_i about the estimate: median rotation and translation distance.
  double spread_rotation_deg = 0.0;
  double spread_translation_mm = 0.0;
};

/// Robust average of the E_i (robustMeanPose, se3.h).
StereoExtrinsicEstimate estimateStereoExtrinsic(const std::vector<Eigen::Isometry3d>& per_sample);

/// The given extrinsic against the one the samples imply.
struct StereoCheck {
  double rotation_deg = 0.0;  // distance of the given extrinsic from the samples' estimate
  double translation_mm = 0.0;
  // 1-sigma per axis expected for that distance: the extrinsic's own noise (stereo sigmas) and the
  // estimate's, from the spread of the E_i over sqrt(samples).
  double expected_rotation_deg = 0.0;
  double expected_translation_mm = 0.0;
  double threshold = 0.0;  // in those sigmas
  bool consistent = true;  // both distances within threshold * expected
};

/// `sigma_rotation_deg` / `sigma_translation_m`: the stereo calibration's accuracy (NoiseSigmas).
StereoCheck checkStereoExtrinsic(const Eigen::Isometry3d& given, const StereoExtrinsicEstimate& estimate,
                                 double sigma_rotation_deg, double sigma_translation_m, double threshold);

}  // namespace handeye_ata
