// Validation without ground truth, as the paper evaluates real data (Eq. 30): calibrate without some
// samples, predict their camera poses from the calibration and their robot poses, and compare with the
// measured ones.
//
// Eq. 30 predicts camera_T_target(j) = (X B X^-1) camera_T_target(i) from one reference sample i; with the
// reference averaged over every training sample this is
//   camera_T_target(j) = parent_T_camera^-1 * anchor_T_parent(j)^-1 * anchor_T_target
// with anchor_T_target the training calibration's target pose (types.h). Leave-one-out for small sets,
// k-fold (interleaved, so every fold spans the recording) for large ones. With a camera model and target
// points (docs/file_formats.md) the error is also given in pixels: RMS distance of the target points
// projected by the predicted pose from the sample's detected corners (or, without corners, from their
// projection by the measured pose).
#pragma once

#include <Eigen/Geometry>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "handeye_ata/core/types.h"

namespace handeye_ata {

struct ValidationOptions {
  bool enabled = true;
  int max_leave_one_out = 20;  // leave-one-out up to this many samples, k-fold above
  int folds = 10;              // k of k-fold
};

struct SamplePrediction {
  int index = 0;  // into SampleSet::samples
  double rotation_deg = 0.0;
  double translation_mm = 0.0;
  std::optional<double> pixels;  // RMS over the target points
};

struct Validation {
  std::string scheme;  // "leave-one-out" or "10-fold"
  int folds = 0;
  int failed_folds = 0;  // folds whose calibration failed (too few motions without them)
  std::vector<SamplePrediction> predictions;
  double mean_rotation_deg = 0.0, median_rotation_deg = 0.0, max_rotation_deg = 0.0;
  double mean_translation_mm = 0.0, median_translation_mm = 0.0, max_translation_mm = 0.0;
  std::optional<double> mean_pixels, median_pixels, max_pixels;
};

/// What a calibration of the training samples provides for the prediction.
struct TrainedModel {
  Eigen::Isometry3d parent_T_camera = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d anchor_T_target = Eigen::Isometry3d::Identity();
  // The camera model the calibration estimated with it (the reprojection refinement's camera model blocks): the
  // held-out corners are predicted through it; unset, through the samples file's.
  std::optional<CameraModel> camera;
};
/// Calibrates the samples listed (indices into the SampleSet); throws HandEyeError when it cannot.
using SubsetCalibration = std::function<TrainedModel(const std::vector<int>& train)>;

/// Eq. 30 with the averaged reference: the camera pose predicted for a robot pose.
Eigen::Isometry3d predictCameraTTarget(Setup setup, const Eigen::Isometry3d& base_T_effector,
                                       const TrainedModel& model);

/// The prediction error of one sample for a given model (pixels when the set has a camera model and points).
SamplePrediction predictionError(const SampleSet& set, int index, const TrainedModel& model);

/// Summary statistics of a list of predictions (fills every field but scheme and the fold counts).
void summarise(Validation* validation);

/// How well `v` predicts against `reference` on the same samples: the ratio of the median pixel errors when
/// both have them, else the mean of the ratios of the median rotation and translation errors (1 = as well,
/// below 1 = better).
double predictionScore(const Validation& v, const Validation& reference);

/// The same comparison sample by sample: the mean over the samples both predicted of the difference of their
/// errors (pixels, else rotation and translation each over the reference's median, averaged), in standard
/// errors of that mean; above 2, `v` predicts worse than the reference beyond the chance of the folds.
double predictionDifference(const Validation& v, const Validation& reference);

/// The mean of paired differences in standard errors of that mean (0 with fewer than 2; infinite when they are
/// all the same positive number): the test predictionDifference applies.
double meanInStandardErrors(const std::vector<double>& differences);

/// "0.31 deg, 1.80 mm" (and ", 2.1 px"): the medians, for messages.
std::string predictionSummary(const Validation& v);

/// Cross-validation over the samples in `use`; folds of fewer than 3 training samples are not run.
Validation crossValidate(const SampleSet& set, const std::vector<int>& use, const SubsetCalibration& calibrate,
                         const ValidationOptions& options);

}  // namespace handeye_ata
