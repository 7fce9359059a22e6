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

namespace {

// The correlation's offset and its warnings (the first estimate, and the last when no refinement is asked for).
TimeOffsetEstimate correlationEstimate(const PoseStream& robot, const PoseStream& camera, const TimeOffsetOptions& o) {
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
  return est;
}

void checkRefineOptions(const TimeOffsetOptions& o) {
  if (!(o.refine_step_s > 0.0) || !(o.refine_window_s >= o.refine_step_s) || o.refine_max_widen < 0 ||
      o.refine_max_samples < kMinRefineSamples) {
    throw HandEyeError(
        "time offset refinement: refine_step_s must be positive, refine_window_s at least that, "
        "refine_max_widen not negative and refine_max_samples at least " +
        std::to_string(kMinRefineSamples));
  }
}

// The refinement's cost as a function of the offset: the pose refinement (fixed sigmas) of the camera poses that
// agree with a calibration at the correlation's offset, each solve started from the last one's answer.
class OffsetProfile {
 public:
  OffsetProfile(const PoseStream& robot, const PoseStream& camera, Setup setup, const CalibrationOptions& calibration,
                const TimeOffsetOptions& o, double d0)
      : camera_(camera), setup_(setup), o_(o), buffer_(streamBuffer(robot)) {
    const std::vector<int> chosen = chooseCameraPoses(d0);
    const CalibrationResult initial = calibrateAt(chosen, d0, calibration);
    keepAgreeing(chosen, d0, initial, calibration.outliers);
    // Fixed sigmas along the profile (those the start used: estimated there, or as configured): re-estimating them
    // at every offset would let the noise absorb the misfit and flatten the profile.
    ropt_ = copt_.refinement;
    ropt_.compute_covariance = false;
    ropt_.noise.mode = SigmaMode::Fixed;
    ropt_.sigmas = initial.sigmas;
    ropt_.start_sigmas.reset();
    H_ = initial.parent_T_camera;
    F_ = initial.anchor_T_target;
  }

  int samples() const { return static_cast<int>(kept_.size()); }
  double lastReducedChi2() const { return last_chi2_; }
  const std::vector<Vector6d>& lastResiduals() const { return last_residuals_; }

  // The refinement's final cost at offset d; its residuals (of the camera poses, in stamp order) are kept.
  double cost(double d) {
    PoseData data;
    data.setup = setup_;
    for (int i : kept_) {
      data.base_T_effector.push_back(robotAt(i, d));
      data.camera_T_target.push_back(camera_[i].pose);
    }
    const RefineOutput out = refinePose(data, H_, F_, ropt_);
    H_ = out.parent_T_camera;
    F_ = out.anchor_T_target;
    last_chi2_ = out.reduced_chi2;
    last_residuals_.clear();
    for (size_t k = 0; k < out.base_T_effector.size(); ++k) {
      const Eigen::Isometry3d predicted = H_.inverse() * anchorTParent(setup_, out.base_T_effector[k]).inverse() * F_;
      const Eigen::Isometry3d e = predicted.inverse() * data.camera_T_target[k];
      Vector6d v;
      v << logSO3(e.linear()), e.translation();
      last_residuals_.push_back(v);
    }
    return out.final_cost;
  }

 private:
  Eigen::Isometry3d robotAt(int camera_index, double d) const {
    return buffer_.at(camera_[camera_index].stamp - d, o_.max_gap_s).pose;  // covered: checked when chosen
  }

  // Camera poses with robot poses around them for every offset the search may try, evenly spread.
  std::vector<int> chooseCameraPoses(double d0) const {
    const double reach = o_.refine_window_s * (o_.refine_max_widen + 1) + o_.refine_step_s * 2.0;
    std::vector<int> usable;
    for (size_t i = 0; i < camera_.size(); ++i) {
      const double t = camera_[i].stamp - d0;
      if (!buffer_.motionWithin(t - reach, t + reach, Eigen::Isometry3d::Identity(), o_.max_gap_s).rejection) {
        usable.push_back(static_cast<int>(i));
      }
    }
    const std::vector<int> chosen = spreadOut(usable, o_.refine_max_samples);
    if (static_cast<int>(chosen.size()) < kMinRefineSamples) {
      throw HandEyeError("time offset refinement: only " + std::to_string(chosen.size()) +
                         " camera poses have robot poses around them within +-" + formatFixed(reach, 3) +
                         " s of the correlation's offset (at least " + std::to_string(kMinRefineSamples) + ")");
    }
    return chosen;
  }

  // The start: the configured method (and pose refinement) on a few of them at the correlation's offset.
  CalibrationResult calibrateAt(const std::vector<int>& chosen, double d0, const CalibrationOptions& calibration) {
    copt_ = calibration;
    copt_.validation.enabled = false;
    copt_.stereo = StereoMode::Off;
    copt_.refine = Refinement::Pose;
    SampleSet start;
    start.setup = setup_;
    for (int i : spreadOut(chosen, kInitialSamples)) {
      Sample s;
      s.stamp = camera_[i].stamp - d0;
      s.base_T_effector = robotAt(i, d0);
      s.camera_T_target = camera_[i].pose;
      start.samples.push_back(s);
    }
    try {
      return calibrate(start, copt_);
    } catch (const HandEyeError& e) {
      throw HandEyeError(std::string("time offset refinement: the calibration at the correlation's offset failed: ") +
                         e.what());
    }
  }

  // Leaves out the camera poses far from the start's model, as the consensus step would (outliers.threshold
  // times the median distance of the implied target pose).
  void keepAgreeing(const std::vector<int>& chosen, double d0, const CalibrationResult& initial,
                    const OutlierOptions& outliers) {
    SampleSet all_chosen;
    all_chosen.setup = setup_;
    for (int i : chosen) {
      Sample s;
      s.base_T_effector = robotAt(i, d0);
      s.camera_T_target = camera_[i].pose;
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
    for (size_t k = 0; k < residuals.size(); ++k) {
      if (!outliers.reject ||
          std::max(residuals[k].rotation_deg / mr, residuals[k].translation_mm / mt) <= outliers.threshold) {
        kept_.push_back(chosen[k]);
      }
    }
    if (static_cast<int>(kept_.size()) < kMinRefineSamples) {
      throw HandEyeError("time offset refinement: only " + std::to_string(kept_.size()) +
                         " camera poses agree with the calibration at the correlation's offset");
    }
  }

  const PoseStream& camera_;
  Setup setup_;
  const TimeOffsetOptions& o_;
  const RobotPoseBuffer buffer_;
  CalibrationOptions copt_;
  RefineOptions ropt_;
  std::vector<int> kept_;
  Eigen::Isometry3d H_ = Eigen::Isometry3d::Identity(), F_ = Eigen::Isometry3d::Identity();
  double last_chi2_ = 0.0;
  std::vector<Vector6d> last_residuals_;
};

// The profile's costs on the grid d0 + j step, j in [-J, J], widened towards a minimum at its edge up to
// refine_max_widen times; returns the costs by grid index and the lowest one's index.
std::pair<std::map<long, double>, long> searchProfile(OffsetProfile* profile, double d0, const TimeOffsetOptions& o) {
  const double step = o.refine_step_s;
  const long J = std::max(1L, std::lround(o.refine_window_s / step));
  std::map<long, double> costs;
  auto evaluate = [&](long from, long to) {
    for (long j = from; j <= to; ++j)
      if (!costs.count(j)) costs[j] = profile->cost(d0 + j * step);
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
  return {costs, best};
}

// The parabola a x^2 + b x + c through the lowest point and up to two neighbours on each side (x in steps from
// it).
Eigen::Vector3d parabolaAt(const std::map<long, double>& costs, long best) {
  std::vector<std::pair<double, double>> points;
  for (long j = best - 2; j <= best + 2; ++j)
    if (costs.count(j)) points.emplace_back(static_cast<double>(j - best), costs.at(j));
  Eigen::MatrixXd A(points.size(), 3);
  Eigen::VectorXd y(points.size());
  for (size_t k = 0; k < points.size(); ++k) {
    A.row(k) << points[k].first * points[k].first, points[k].first, 1.0;
    y(k) = points[k].second;
  }
  return A.colPivHouseholderQr().solve(y);
}

}  // namespace

TimeOffsetEstimate estimateTimeOffset(const PoseStream& robot, const PoseStream& camera, Setup setup,
                                      const CalibrationOptions& calibration, const TimeOffsetOptions& o) {
  TimeOffsetEstimate est = correlationEstimate(robot, camera, o);
  if (!o.refine) return est;
  checkRefineOptions(o);
  const double d0 = est.correlation.offset_s;
  OffsetProfile profile(robot, camera, setup, calibration, o, d0);
  est.refine_samples = profile.samples();

  const double step = o.refine_step_s;
  const auto [costs, best] = searchProfile(&profile, d0, o);
  for (const auto& [j, c] : costs) est.profile.emplace_back(d0 + j * step, c);
  if (best == costs.begin()->first || best == costs.rbegin()->first) {
    est.warnings.push_back("the refined cost still falls at the edge of the offsets searched (" +
                           formatFixed((d0 + best * step) * 1000.0, 2) +
                           " ms): the refinement's offset is left at the correlation's");
    return est;
  }
  const Eigen::Vector3d abc = parabolaAt(costs, best);
  if (!(abc(0) > 0.0)) {
    est.warnings.push_back(
        "the refined cost does not curve about its minimum: the offset is not observable from "
        "these poses (the robot still at every camera pose?); the correlation's offset is kept");
    return est;
  }
  const double x = std::clamp(-abc(1) / (2.0 * abc(0)), -1.0, 1.0);
  est.offset_s = d0 + (best + x) * step;
  profile.cost(est.offset_s);  // the solution there, for its reduced chi-square and residuals
  est.reduced_chi2 = profile.lastReducedChi2();
  est.correlation_time = correlationTime(profile.lastResiduals());
  const double curvature = 2.0 * abc(0) / (step * step);  // cost''(d), 1/s^2
  est.sigma_s = std::sqrt(std::max(profile.lastReducedChi2(), 1e-12) * est.correlation_time / curvature);
  est.method = "correlation + pose refinement profile";
  return est;
}

}  // namespace handeye_ata
