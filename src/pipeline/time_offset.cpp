#include "handeye_ata/pipeline/time_offset.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <map>
#include <numeric>

#include "handeye_ata/core/error.h"
#include "handeye_ata/core/se3.h"
#include "handeye_ata/core/text.h"
#include "handeye_ata/solvers/refine.h"

namespace handeye_ata {

namespace {

constexpr int kInitialSamples = 60;  // the closed-form start: enough motions for every method, fast with all pairs
constexpr int kMinRefineSamples = 10;

// Integrated autocorrelation time of a sequence of residual vectors in stamp order, 1 + 2 sum of the lag-k
// autocorrelations (averaged over the components) up to the first that is not positive: the factor by which
// correlated errors shrink the number of independent samples (1 = independent).
double correlationTime(const std::vector<Vector6d>& r) {
  const size_t n = r.size();
  if (n < 8) return 1.0;
  Vector6d mean = Vector6d::Zero();
  for (const auto& v : r) mean += v;
  mean /= static_cast<double>(n);
  Vector6d var = Vector6d::Zero();
  for (const auto& v : r) var += (v - mean).cwiseAbs2();
  double tau = 1.0;
  for (size_t k = 1; k <= n / 4; ++k) {
    double rho = 0.0;
    int components = 0;
    for (int c = 0; c < 6; ++c) {
      if (!(var(c) > 0.0)) continue;
      double sum = 0.0;
      for (size_t i = 0; i + k < n; ++i) sum += (r[i](c) - mean(c)) * (r[i + k](c) - mean(c));
      rho += sum / var(c);
      ++components;
    }
    if (components == 0) break;
    rho /= components;
    if (!(rho > 0.0)) break;
    tau += 2.0 * rho;
  }
  return tau;
}

// `n` indices of `from`, evenly spread.
std::vector<int> spreadOut(const std::vector<int>& from, int n) {
  if (static_cast<int>(from.size()) <= n) return from;
  std::vector<int> out;
  for (int i = 0; i < n; ++i) out.push_back(from[static_cast<size_t>(i) * from.size() / n]);
  return out;
}

}  // namespace

TargetSpread targetSpread(const SampleSet& set, const Eigen::Isometry3d& parent_T_camera) {
  std::vector<int> all(set.samples.size());
  std::iota(all.begin(), all.end(), 0);
  TargetSpread s;
  s.samples = static_cast<int>(all.size());
  if (all.empty()) return s;
  double r2 = 0.0, t2 = 0.0;
  for (const SampleResidual& r : sampleResiduals(set, all, parent_T_camera)) {
    r2 += r.rotation_deg * r.rotation_deg;
    t2 += r.translation_mm * r.translation_mm;
  }
  s.rotation_deg = std::sqrt(r2 / all.size());
  s.translation_mm = std::sqrt(t2 / all.size());
  return s;
}

SampleSet pairedSet(const PoseStream& robot, const PoseStream& camera, Setup setup, double time_offset_s,
                    double max_gap_s) {
  SampleSet set;
  set.setup = setup;
  set.samples = pairStreams(robot, camera, time_offset_s, max_gap_s);
  return set;
}

OffsetCalibration calibrateAtOffset(const PoseStream& robot, const PoseStream& camera, Setup setup,
                                    double time_offset_s, const CalibrationOptions& options, double max_gap_s,
                                    int max_samples) {
  OffsetCalibration c;
  c.offset_s = time_offset_s;
  const SampleSet all = pairedSet(robot, camera, setup, time_offset_s, max_gap_s);
  c.pairs = static_cast<int>(all.samples.size());
  std::vector<int> every(all.samples.size());
  std::iota(every.begin(), every.end(), 0);
  SampleSet used;
  used.setup = setup;
  for (int i : spreadOut(every, std::max(3, max_samples))) used.samples.push_back(all.samples[i]);
  c.result = calibrate(used, options);
  c.spread = targetSpread(all, c.result.parent_T_camera);
  return c;
}

std::string describe(const TimeOffsetEstimate& e) {
  std::string s = formatFixed(e.offset_s * 1000.0, 2) + " ms";
  if (e.sigma_s) s += " +- " + formatFixed(*e.sigma_s * 1000.0, 2) + " ms";
  s += " (correlation " + formatFixed(e.correlation.offset_s * 1000.0, 2) + " ms, peak " +
       formatFixed(e.correlation.peak, 3);
  if (e.sigma_s) s += "; " + std::to_string(e.refine_samples) + " camera poses refined";
  return s + ")";
}

TimeOffsetEstimate estimateTimeOffset(const PoseStream& robot, const PoseStream& camera, Setup setup,
                                      const CalibrationOptions& calibration, const TimeOffsetOptions& o) {
  TimeOffsetEstimate est;
  est.correlation = correlateAngularSpeeds(robot, camera, o);
  const double d0 = est.correlation.offset_s;
  est.offset_s = d0;
  est.method = "correlation";
  if (std::abs(d0) > o.max_offset_s - 2.0 * o.resolution_s) {
    est.warnings.push_back("the angular speeds correlate best at the edge of the offsets searched (+-" +
                           formatFixed(o.max_offset_s, 3) + " s): the offset may be larger; raise max_offset_s");
  }
  if (est.correlation.peak < 0.5) {
    est.warnings.push_back("the angular speeds correlate weakly (" + formatFixed(est.correlation.peak, 2) +
                           " at the peak): check that both streams see the same motion");
  }
  if (!o.refine) return est;
  if (!(o.refine_step_s > 0.0) || !(o.refine_window_s >= o.refine_step_s) || o.refine_max_widen < 0 ||
      o.refine_max_samples < kMinRefineSamples) {
    throw HandEyeError(
        "time offset refinement: refine_step_s must be positive, refine_window_s at least that, "
        "refine_max_widen not negative and refine_max_samples at least " +
        std::to_string(kMinRefineSamples));
  }

  // Camera poses with robot poses around them for every offset the search may try.
  const RobotPoseBuffer buffer = streamBuffer(robot);
  const double reach = o.refine_window_s * (o.refine_max_widen + 1) + o.refine_step_s * 2.0;
  std::vector<int> usable;
  for (size_t i = 0; i < camera.size(); ++i) {
    const double t = camera[i].stamp - d0;
    if (!buffer.motionWithin(t - reach, t + reach, Eigen::Isometry3d::Identity(), o.max_gap_s).rejection) {
      usable.push_back(static_cast<int>(i));
    }
  }
  const std::vector<int> chosen = spreadOut(usable, o.refine_max_samples);
  if (static_cast<int>(chosen.size()) < kMinRefineSamples) {
    throw HandEyeError("time offset refinement: only " + std::to_string(chosen.size()) +
                       " camera poses have robot poses around them within +-" + formatFixed(reach, 3) +
                       " s of the correlation's offset (at least " + std::to_string(kMinRefineSamples) + ")");
  }
  auto robotAt = [&](int camera_index, double d) {
    return buffer.at(camera[camera_index].stamp - d, o.max_gap_s).pose;  // covered: checked above
  };

  // The start: the configured method (and pose refinement) on a few of them at the correlation's offset.
  CalibrationOptions copt = calibration;
  copt.validation.enabled = false;
  copt.stereo = StereoMode::Off;
  copt.refine = Refinement::Pose;
  SampleSet start;
  start.setup = setup;
  for (int i : spreadOut(chosen, kInitialSamples)) {
    Sample s;
    s.stamp = camera[i].stamp - d0;
    s.base_T_effector = robotAt(i, d0);
    s.camera_T_target = camera[i].pose;
    start.samples.push_back(s);
  }
  CalibrationResult initial;
  try {
    initial = calibrate(start, copt);
  } catch (const HandEyeError& e) {
    throw HandEyeError(std::string("time offset refinement: the calibration at the correlation's offset failed: ") +
                       e.what());
  }
  // Leave out the camera poses far from that model, as the consensus step would (outliers.threshold times the
  // median distance of the implied target pose).
  SampleSet all_chosen;
  all_chosen.setup = setup;
  for (int i : chosen) {
    Sample s;
    s.base_T_effector = robotAt(i, d0);
    s.camera_T_target = camera[i].pose;
    all_chosen.samples.push_back(s);
  }
  std::vector<int> positions(chosen.size());
  std::iota(positions.begin(), positions.end(), 0);
  const std::vector<SampleResidual> residuals =
      sampleResiduals(all_chosen, positions, initial.parent_T_camera, std::nullopt, initial.anchor_T_target);
  std::vector<double> rot, trans;
  for (const auto& r : residuals) {
    rot.push_back(r.rotation_deg);
    trans.push_back(r.translation_mm);
  }
  const double mr = std::max(median(rot), 1e-9), mt = std::max(median(trans), 1e-9);
  std::vector<int> kept;
  for (size_t k = 0; k < residuals.size(); ++k) {
    if (!calibration.outliers.reject ||
        std::max(residuals[k].rotation_deg / mr, residuals[k].translation_mm / mt) <= calibration.outliers.threshold) {
      kept.push_back(chosen[k]);
    }
  }
  if (static_cast<int>(kept.size()) < kMinRefineSamples) {
    throw HandEyeError("time offset refinement: only " + std::to_string(kept.size()) +
                       " camera poses agree with the calibration at the correlation's offset");
  }
  est.refine_samples = static_cast<int>(kept.size());

  // The profile: the refinement's cost at offset d, each solve started from the last one's answer.
  // Fixed sigmas along the profile (those the start used: estimated there, or as configured): re-estimating them
  // at every offset would let the noise absorb the misfit and flatten the profile.
  RefineOptions ropt = copt.refinement;
  ropt.compute_covariance = false;
  ropt.noise.mode = SigmaMode::Fixed;
  ropt.sigmas = initial.sigmas;
  ropt.start_sigmas.reset();
  Eigen::Isometry3d H = initial.parent_T_camera, F = initial.anchor_T_target;
  double last_chi2 = 0.0;
  std::vector<Vector6d> last_residuals;  // of the camera poses, in stamp order
  auto cost = [&](double d) {
    PoseData data;
    data.setup = setup;
    for (int i : kept) {
      data.base_T_effector.push_back(robotAt(i, d));
      data.camera_T_target.push_back(camera[i].pose);
    }
    const RefineOutput out = refinePose(data, H, F, ropt);
    H = out.parent_T_camera;
    F = out.anchor_T_target;
    last_chi2 = out.reduced_chi2;
    last_residuals.clear();
    for (size_t k = 0; k < out.base_T_effector.size(); ++k) {
      const Eigen::Isometry3d predicted = H.inverse() * anchorTParent(setup, out.base_T_effector[k]).inverse() * F;
      const Eigen::Isometry3d e = predicted.inverse() * data.camera_T_target[k];
      Vector6d v;
      v << logSO3(e.linear()), e.translation();
      last_residuals.push_back(v);
    }
    return out.final_cost;
  };
  const double step = o.refine_step_s;
  const long J = std::max(1L, std::lround(o.refine_window_s / step));
  std::map<long, double> costs;  // by grid index j: offset d0 + j step
  auto evaluate = [&](long from, long to) {
    for (long j = from; j <= to; ++j)
      if (!costs.count(j)) costs[j] = cost(d0 + j * step);
  };
  auto lowest = [&]() {
    return std::min_element(costs.begin(), costs.end(),
                            [](const auto& a, const auto& b) { return a.second < b.second; })
        ->first;
  };
  evaluate(-J, J);
  long best = lowest();
  for (int widen = 0; widen < o.refine_max_widen; ++widen) {
    if (best == costs.begin()->first) {
      evaluate(best - J, best - 1);
    } else if (best == costs.rbegin()->first) {
      evaluate(best + 1, best + J);
    } else {
      break;
    }
    best = lowest();
  }
  for (const auto& [j, c] : costs) est.profile.emplace_back(d0 + j * step, c);
  if (best == costs.begin()->first || best == costs.rbegin()->first) {
    est.warnings.push_back("the refined cost still falls at the edge of the offsets searched (" +
                           formatFixed((d0 + best * step) * 1000.0, 2) +
                           " ms): the refinement's offset is left at the correlation's");
    return est;
  }
  // The parabola through the lowest point and up to two neighbours on each side (x in steps from it).
  std::vector<std::pair<double, double>> points;
  for (long j = best - 2; j <= best + 2; ++j)
    if (costs.count(j)) points.emplace_back(static_cast<double>(j - best), costs[j]);
  Eigen::MatrixXd A(points.size(), 3);
  Eigen::VectorXd y(points.size());
  for (size_t k = 0; k < points.size(); ++k) {
    A.row(k) << points[k].first * points[k].first, points[k].first, 1.0;
    y(k) = points[k].second;
  }
  const Eigen::Vector3d abc = A.colPivHouseholderQr().solve(y);
  if (!(abc(0) > 0.0)) {
    est.warnings.push_back(
        "the refined cost does not curve about its minimum: the offset is not observable from "
        "these poses (the robot still at every camera pose?); the correlation's offset is kept");
    return est;
  }
  const double x = std::clamp(-abc(1) / (2.0 * abc(0)), -1.0, 1.0);
  est.offset_s = d0 + (best + x) * step;
  cost(est.offset_s);  // the solution there, for its reduced chi-square and residuals
  est.reduced_chi2 = last_chi2;
  est.correlation_time = correlationTime(last_residuals);
  const double curvature = 2.0 * abc(0) / (step * step);  // cost''(d), 1/s^2
  est.sigma_s = std::sqrt(std::max(last_chi2, 1e-12) * est.correlation_time / curvature);
  est.method = "correlation + pose refinement profile";
  return est;
}

}  // namespace handeye_ata
