#include "handeye_ata/pipeline/stereo.h"

#include <cmath>

#include "handeye_ata/core/error.h"
#include "handeye_ata/core/se3.h"

namespace handeye_ata {

namespace {
// Median of the norm of a 3-vector of independent N(0, s^2) components, in units of s: converts a
// median distance into a per-axis standard deviation.
constexpr double kMedianNorm3 = 1.5382;
}  // namespace

std::vector<Eigen::Isometry3d> perSampleExtrinsics(const SampleSet& set, const std::vector<int>& use) {
  std::vector<Eigen::Isometry3d> out;
  out.reserve(use.size());
  for (int i : use) {
    const Sample& s = set.samples.at(static_cast<size_t>(i));
    if (!s.camera_right_T_target) {
      throw HandEyeError("sample " + std::to_string(i) + " has no right-camera pose (camera_right)");
    }
    out.push_back(s.camera_T_target * s.camera_right_T_target->inverse());
  }
  return out;
}

StereoExtrinsicEstimate estimateStereoExtrinsic(const std::vector<Eigen::Isometry3d>& per_sample) {
  if (per_sample.empty()) throw HandEyeError("no sample has both camera poses: cannot estimate the stereo extrinsic");
  StereoExtrinsicEstimate e;
  std::vector<bool> inliers;
  e.left_T_right = robustMeanPose(per_sample, 3.0, &inliers);
  std::vector<double> dr, dt;
  for (size_t i = 0; i < per_sample.size(); ++i) {
    if (inliers[i]) {
      ++e.samples;
    } else {
      ++e.left_out;
    }
    const PoseError d = poseError(per_sample[i], e.left_T_right);
    dr.push_back(d.rotation_rad * kRadToDeg);
    dt.push_back(d.translation * 1000.0);
  }
  e.spread_rotation_deg = median(dr);
  e.spread_translation_mm = median(dt);
  return e;
}

StereoCheck checkStereoExtrinsic(const Eigen::Isometry3d& given, const StereoExtrinsicEstimate& estimate,
                                 double sigma_rotation_deg, double sigma_translation_m, double threshold) {
  StereoCheck c;
  const PoseError d = poseError(given, estimate.left_T_right);
  c.rotation_deg = d.rotation_rad * kRadToDeg;
  c.translation_mm = d.translation * 1000.0;
  const double n = std::max(1, estimate.samples);
  const double spread_r = estimate.spread_rotation_deg / kMedianNorm3,
               spread_t = estimate.spread_translation_mm / kMedianNorm3;
  c.expected_rotation_deg = std::sqrt(sigma_rotation_deg * sigma_rotation_deg + spread_r * spread_r / n);
  const double sigma_t_mm = sigma_translation_m * 1000.0;
  c.expected_translation_mm = std::sqrt(sigma_t_mm * sigma_t_mm + spread_t * spread_t / n);
  c.threshold = threshold;
  c.consistent = c.rotation_deg <= threshold * c.expected_rotation_deg &&
                 c.translation_mm <= threshold * c.expected_translation_mm;
  return c;
}

}  // namespace handeye_ata
