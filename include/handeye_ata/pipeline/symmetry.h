// Symmetric targets: which of each image's two readings the motions agree with.
//
// A chessboard with cols + rows even looks the same turned by 180 deg about its centre normal, so the detector
// reports one of two readings of each image and marks the sample with the turn to the other
// (Sample::target_T_turned). Only one reading per sample agrees with the others through the hand-eye equations:
// every sample implies a target pose anchor_T_parent(i) * parent_T_camera * camera_T_target(i) (types.h), and the
// wrong reading puts it a half turn away from the rest. The 2^n combinations are never enumerated:
//  0. Stereo: each sample's right reading is set to agree with its left one through the rig (the given extrinsic,
//     else the per-sample extrinsic left * right^-1 most samples agree with); the two then turn together.
//  1. Seed: the unmarked samples when there are at least 3 of them; else the 3 samples, with their readings, whose
//     implied target poses agree (Park-Martin on their motions) where every other reading of the same 3 disagrees.
//  2. Growth: one sample at a time, the one whose better reading the current model tells most clearly from its
//     other, with that reading; the model (Park-Martin on all pairs of the samples taken) is refitted as it grows.
//     A sample neither of whose readings fits is set aside (the consensus step judges it).
//  3. Re-check: on the model of all the samples taken, every marked sample keeps the reading nearer to it.
// Distances are in units of the noise each sample is expected to carry (consensus.h, impliedTargetUnits). When
// every sample is marked, the target frame is the one most samples were read in (the fewest are turned).
#pragma once

#include <string>
#include <vector>

#include "handeye_ata/core/motions.h"
#include "handeye_ata/core/noise.h"
#include "handeye_ata/core/types.h"
#include "handeye_ata/pipeline/consensus.h"

namespace handeye_ata {

struct SymmetryResolution {
  int marked = 0;                 // samples marked symmetric
  std::vector<int> turned;        // marked samples now read the other way (both cameras)
  std::vector<int> turned_right;  // stereo: samples whose right reading was turned to agree with their left one
  std::vector<int> fits_neither;  // marked samples neither of whose readings agrees with the rest (kept as read)
  double margin_units = 0.0;      // smallest distance, in noise units, between a marked sample's two readings
  std::string note;               // one line for the result; empty when nothing was marked
};

/// Resolves the readings of the marked samples of `set` in place (turnReading, types.h: poses, covariances,
/// scatter and corner ids). Throws HandEyeError naming the samples when the motions cannot decide: no 3 samples
/// agree in one reading only, or a marked sample's two readings both agree with the rest (within
/// options.threshold times the median distance, at least options.threshold noise units).
SymmetryResolution resolveSymmetricReadings(SampleSet* set, const NoiseSigmas& sigmas, const OutlierOptions& options,
                                            const MotionOptions& motion_options);

}  // namespace handeye_ata
