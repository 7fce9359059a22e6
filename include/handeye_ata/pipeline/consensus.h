// Consensus step: finds the samples whose motions disagree with the rest (wrong robot or camera poses,
// a mis-detected target) before the calibration uses them.
//
// Every sample i implies a target pose anchor_T_target(i) = anchor_T_parent(i) * parent_T_camera *
// camera_T_target(i); for the right hand-eye transform these agree up to noise, so a sample whose motions
// disagree with the others stands out as one whose implied target pose is far from the rest.
//  1. Hypotheses (least median of squares): hand-eye transforms from minimal subsets of 3 samples (3
//     motions, Park-Martin), each scored by the median over all samples of the squared distance of the
//     implied target pose from the subset's, rotation and translation in units of the configured noise
//     (NoiseSigmas). The best hypothesis needs only a majority of good samples. Subsets are enumerated
//     when there are few, drawn with a fixed seed otherwise, and the search stops early once the
//     inlier fraction seen makes a clean subset almost certain (99.9 %).
//  2. Refit on the best hypothesis' majority (Park-Martin, all pairs); a sample is an outlier when its
//     rotation or translation distance, in units of the noise it is expected to carry, exceeds
//     `threshold` times the median (at least `threshold` units, so data cleaner than the sigmas is never
//     split by round-off). Stereo samples are also outliers when their own extrinsic (stereo.h) is that
//     far from the others'.
//  3. Nothing is rejected when more than half would be: then there is no consensus to trust.
#pragma once

#include <Eigen/Geometry>
#include <string>
#include <vector>

#include "handeye_ata/core/motions.h"
#include "handeye_ata/core/noise.h"
#include "handeye_ata/core/types.h"

namespace handeye_ata {

struct OutlierOptions {
  bool reject = true;      // run the consensus step
  double threshold = 5.0;  // outlier beyond this many times the median distance (rotation or translation)
  int hypotheses = 100;    // most minimal-subset hypotheses tried
  int min_samples = 6;     // fewer samples: skipped (too few to tell who disagrees)
};

struct Consensus {
  bool applied = false;      // false when skipped (see note)
  std::string note;          // why it was skipped or found no consensus; empty otherwise
  std::vector<int> inliers;  // indices into the input lists
  std::vector<int> outliers;
  // Per input sample: distance of its implied target pose from the consensus model's.
  std::vector<double> rotation_deg;
  std::vector<double> translation_mm;
  int hypotheses_tried = 0;
  long long subsets_possible = 0;  // 3-sample subsets there are (all tried when at most `hypotheses`)
  // Median distance of the kept samples from the consensus model in units of the noise they are expected
  // to carry (the larger of rotation and translation): about 1.5 when the sigmas describe the data, far
  // more when the samples disagree beyond their noise (wrong sigmas, mispaired poses, wrong frames).
  double median_noise_units = 0.0;
  // The same, for rotation and translation separately (the larger of the two is median_noise_units).
  double median_rotation_units = 0.0;
  double median_translation_units = 0.0;
};

/// anchor_T_parent and camera_T_target per sample (types.h); per_sample_extrinsics empty for mono.
/// Distances are compared in units of the noise each sample is expected to carry (rotation sigmas, and
/// translation sigmas plus the robot's rotation sigma times the sample's effector-to-target lever arm), the camera's
/// in PnP's terms (NoiseSigmas: about the target's normal and in-plane axes, along and across the optical axis) as
/// a Mahalanobis length on the axes they have at that sample.
Consensus findConsensus(Setup setup, const std::vector<Eigen::Isometry3d>& anchor_T_parent,
                        const std::vector<Eigen::Isometry3d>& camera_T_target,
                        const std::vector<Eigen::Isometry3d>& per_sample_extrinsics, const NoiseSigmas& sigmas,
                        const OutlierOptions& options, const MotionOptions& motion_options);

/// Median distance of the implied target poses of the samples in `use` from anchor_T_target, in units of
/// the noise `sigmas` predict for each (as findConsensus measures it), rotation and translation apart.
struct NoiseUnits {
  double rotation = 0.0;
  double translation = 0.0;
  double larger() const { return rotation > translation ? rotation : translation; }
};
NoiseUnits noiseUnits(const SampleSet& set, const std::vector<int>& use, const Eigen::Isometry3d& parent_T_camera,
                      const Eigen::Isometry3d& anchor_T_target, const NoiseSigmas& sigmas);

/// Distance of one implied target pose anchor_T_parent * parent_T_camera * camera_T_target from anchor_T_target, in
/// units of the noise `sigmas` predict for that sample (as findConsensus measures it).
NoiseUnits impliedTargetUnits(Setup setup, const NoiseSigmas& sigmas, const Eigen::Isometry3d& anchor_T_parent,
                              const Eigen::Isometry3d& parent_T_camera, const Eigen::Isometry3d& camera_T_target,
                              const Eigen::Isometry3d& anchor_T_target);

/// The larger of the two: about 1.5 when the sigmas explain the samples.
double medianNoiseUnits(const SampleSet& set, const std::vector<int>& use, const Eigen::Isometry3d& parent_T_camera,
                        const Eigen::Isometry3d& anchor_T_target, const NoiseSigmas& sigmas);

}  // namespace handeye_ata
