#include "handeye_ata/pipeline/validation.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "handeye_ata/core/error.h"
#include "handeye_ata/core/projection.h"
#include "handeye_ata/core/se3.h"
#include "handeye_ata/core/text.h"

namespace handeye_ata {

namespace {

void stats(const std::vector<double>& v, double* mean, double* med, double* max) {
  if (v.empty()) return;
  double s = 0.0;
  for (double x : v) s += x;
  *mean = s / v.size();
  *med = median(v);
  *max = *std::max_element(v.begin(), v.end());
}
}  // namespace

Eigen::Isometry3d predictCameraTTarget(Setup setup, const Eigen::Isometry3d& base_T_effector,
                                       const TrainedModel& model) {
  return model.parent_T_camera.inverse() * anchorTParent(setup, base_T_effector).inverse() * model.anchor_T_target;
}

SamplePrediction predictionError(const SampleSet& set, int index, const TrainedModel& model) {
  const Sample& s = set.samples.at(static_cast<size_t>(index));
  const Eigen::Isometry3d predicted = predictCameraTTarget(set.setup, s.base_T_effector, model);
  SamplePrediction p;
  p.index = index;
  const PoseError e = poseError(predicted, s.camera_T_target);
  p.rotation_deg = e.rotation_rad * kRadToDeg;
  p.translation_mm = e.translation * 1000.0;
  if (set.camera_info && !set.target_points.empty()) {
    // The detected corners where the sample has them (all target points, or those of its corner_ids), else the
    // target points projected with the measured pose.
    const std::vector<Eigen::Vector3d> corner_points = cornerTargetPoints(set, s);
    const std::vector<Eigen::Vector3d>& points = corner_points.empty() ? set.target_points : corner_points;
    const auto projected = projectTarget(model.camera ? *model.camera : *set.camera_info, predicted, points);
    const auto reference =
        corner_points.empty() ? projectTarget(*set.camera_info, s.camera_T_target, points) : s.corners;
    double sum = 0.0;
    int count = 0;
    for (size_t k = 0; k < projected.size(); ++k) {
      const double d2 = (projected[k] - reference[k]).squaredNorm();
      if (std::isfinite(d2)) {
        sum += d2;
        ++count;
      }
    }
    if (count > 0) p.pixels = std::sqrt(sum / count);
  }
  return p;
}

void summarise(Validation* v) {
  std::vector<double> r, t, px;
  for (const auto& p : v->predictions) {
    r.push_back(p.rotation_deg);
    t.push_back(p.translation_mm);
    if (p.pixels) px.push_back(*p.pixels);
  }
  stats(r, &v->mean_rotation_deg, &v->median_rotation_deg, &v->max_rotation_deg);
  stats(t, &v->mean_translation_mm, &v->median_translation_mm, &v->max_translation_mm);
  if (!px.empty()) {
    double mean = 0, med = 0, max = 0;
    stats(px, &mean, &med, &max);
    v->mean_pixels = mean;
    v->median_pixels = med;
    v->max_pixels = max;
  }
}

double predictionScore(const Validation& v, const Validation& reference) {
  auto ratio = [](double a, double b) {
    return b > 0.0 ? a / b : (a > 0.0 ? std::numeric_limits<double>::infinity() : 1.0);
  };
  if (v.median_pixels && reference.median_pixels) return ratio(*v.median_pixels, *reference.median_pixels);
  return 0.5 * (ratio(v.median_rotation_deg, reference.median_rotation_deg) +
                ratio(v.median_translation_mm, reference.median_translation_mm));
}

double predictionDifference(const Validation& v, const Validation& reference) {
  const bool pixels = v.median_pixels && reference.median_pixels && *reference.median_pixels > 0.0;
  auto combined = [&](const SamplePrediction& p) {
    if (pixels) return p.pixels.value_or(0.0) / *reference.median_pixels;
    const double r = reference.median_rotation_deg > 0.0 ? p.rotation_deg / reference.median_rotation_deg : 0.0;
    const double t = reference.median_translation_mm > 0.0 ? p.translation_mm / reference.median_translation_mm : 0.0;
    return 0.5 * (r + t);
  };
  std::vector<double> d;
  for (const SamplePrediction& a : v.predictions) {
    for (const SamplePrediction& b : reference.predictions) {
      if (a.index == b.index) d.push_back(combined(a) - combined(b));
    }
  }
  return meanInStandardErrors(d);
}

double meanInStandardErrors(const std::vector<double>& d) {
  if (d.size() < 2) return 0.0;
  double mean = 0.0, var = 0.0;
  for (double x : d) mean += x;
  mean /= d.size();
  for (double x : d) var += (x - mean) * (x - mean);
  const double se = std::sqrt(var / (d.size() - 1) / d.size());
  return se > 0.0 ? mean / se : (mean > 0.0 ? std::numeric_limits<double>::infinity() : 0.0);
}

std::string predictionSummary(const Validation& v) {
  std::string s = formatFixed(v.median_rotation_deg, 3) + " deg, " + formatFixed(v.median_translation_mm, 2) + " mm";
  if (v.median_pixels) s += ", " + formatFixed(*v.median_pixels, 2) + " px";
  return s;
}

Validation crossValidate(const SampleSet& set, const std::vector<int>& use, const SubsetCalibration& calibrate,
                         const ValidationOptions& options) {
  Validation v;
  const int n = static_cast<int>(use.size());
  const bool loo = n <= options.max_leave_one_out;
  const int folds = loo ? n : std::max(2, std::min(options.folds, n));
  v.scheme = loo ? "leave-one-out" : std::to_string(folds) + "-fold";
  for (int f = 0; f < folds; ++f) {
    std::vector<int> train, test;
    for (int k = 0; k < n; ++k) (k % folds == f ? test : train).push_back(use[k]);
    if (train.size() < 3 || test.empty()) {
      ++v.failed_folds;
      continue;
    }
    ++v.folds;
    try {
      const TrainedModel model = calibrate(train);
      for (int j : test) v.predictions.push_back(predictionError(set, j, model));
    } catch (const HandEyeError&) {
      ++v.failed_folds;
      --v.folds;
    }
  }
  std::sort(v.predictions.begin(), v.predictions.end(),
            [](const SamplePrediction& a, const SamplePrediction& b) { return a.index < b.index; });
  summarise(&v);
  return v;
}

}  // namespace handeye_ata
