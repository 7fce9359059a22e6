#include "handeye_ata/solvers/eiv_problem.h"

#include <ceres/solver.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <limits>

#include "handeye_ata/core/error.h"
#include "handeye_ata/core/se3.h"
#include "handeye_ata/core/text.h"

namespace handeye_ata {

namespace {

constexpr int kRowsMax = pose_costs::TangentCost::kMaxRows;

bool isRotationGroup(NoiseGroup g) {
  return g == NoiseGroup::RobotRotation || g == NoiseGroup::CameraRotation || g == NoiseGroup::StereoRotation;
}

// The estimate of a group never leaves [1e-3, 1e3] times its prior: a group whose residuals vanish (exact
// data) keeps a usable weight.
constexpr double kSigmaRange = 1e3;
// A step changes a variance by at most a factor 10.
const double kMaxLogStep = std::log(10.0);

}  // namespace

EivProblem::EivProblem(size_t samples, bool stereo, ceres::EvaluationCallback* callback)
    : samples_(samples), stereo_(stereo), robot_(samples), terms_of_sample_(samples + 1), callback_(callback) {
  ceres::Problem::Options po;
  po.manifold_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  po.evaluation_callback = callback;
  problem_ = std::make_unique<ceres::Problem>(po);
  h_ = ceres_pose::toBlock(Eigen::Isometry3d::Identity());
  f_ = e_ = h_;
  problem_->AddParameterBlock(h_.data(), 7, &manifold_);
  problem_->AddParameterBlock(f_.data(), 7, &manifold_);
  if (stereo_) problem_->AddParameterBlock(e_.data(), 7, &manifold_);
  for (auto& r : robot_) {
    r = h_;
    problem_->AddParameterBlock(r.data(), 7, &manifold_);
  }
  setSigmas(NoiseSigmas());
}

void EivProblem::setSigmas(const NoiseSigmas& sigmas) {
  sigmas_ = sigmas;
  for (int g = 0; g < kNoiseGroups; ++g) {
    const NoiseGroup group = static_cast<NoiseGroup>(g);
    const double s = sigmaOf(sigmas, group) * (isRotationGroup(group) ? kDegToRad : 1.0);
    scale_[static_cast<size_t>(g)] = 1.0 / s;
  }
}

void EivProblem::add(int sample, pose_costs::TangentCost* cost, ceres::LossFunction* loss,
                     const std::vector<double*>& blocks) {
  problem_->AddResidualBlock(cost, loss, blocks);
  terms_.push_back({sample, cost, loss, blocks});
  terms_of_sample_[sample < 0 ? samples_ : static_cast<size_t>(sample)].push_back(terms_.size() - 1);
}

bool EivProblem::solve(int max_iterations, RefineOutput* out) {
  auto* ordering = new ceres::ParameterBlockOrdering;
  for (auto& r : robot_) ordering->AddElementToGroup(r.data(), 0);  // eliminated first by the Schur complement
  ordering->AddElementToGroup(h_.data(), 1);
  ordering->AddElementToGroup(f_.data(), 1);
  if (stereo_) ordering->AddElementToGroup(e_.data(), 1);
  ceres::Solver::Options so;
  so.linear_solver_type = ceres::DENSE_SCHUR;
  so.linear_solver_ordering.reset(ordering);
  RefineOutput run;
  const bool has_dof = ceres_pose::solveRefinement(*problem_, so, max_iterations, &run);
  if (!solved_) {
    out->initial_cost = run.initial_cost;
    out->iterations = 0;
  }
  solved_ = true;
  out->final_cost = run.final_cost;
  out->iterations += run.iterations;
  out->converged = run.converged;
  out->report = run.report;
  out->reduced_chi2 = run.reduced_chi2;
  return has_dof;
}

void EivProblem::blocksOf(int sample, std::vector<vce::Block>* out) const {
  const int p = stereo_ ? 18 : 12;
  const double* robot = sample >= 0 ? robot_[static_cast<size_t>(sample)].data() : nullptr;
  double tangent[4][kRowsMax * 6];
  double* jacobians[4] = {tangent[0], tangent[1], tangent[2], tangent[3]};
  const double* params[4];
  for (size_t index : terms_of_sample_[sample < 0 ? samples_ : static_cast<size_t>(sample)]) {
    const Term& t = terms_[index];
    const int rows = t.cost->num_residuals();
    vce::Block b;
    b.r.resize(rows);
    for (size_t k = 0; k < t.blocks.size(); ++k) params[k] = t.blocks[k];
    if (!t.cost->evaluateTangent(params, b.r.data(), jacobians)) continue;
    double weight = 1.0;
    if (t.loss) {
      double rho[3];
      t.loss->Evaluate(b.r.squaredNorm(), rho);
      weight = std::sqrt(std::max(0.0, rho[1]));
    }
    b.r *= weight;
    b.Jx.resize(rows, robot ? 6 : 0);
    b.Jy.setZero(rows, p);
    for (size_t k = 0; k < t.blocks.size(); ++k) {
      const Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, 6, Eigen::RowMajor>> J(tangent[k], rows, 6);
      const double* block = t.blocks[k];
      if (block == robot) {
        b.Jx = weight * J;
      } else {
        const int column = block == h_.data() ? 0 : block == f_.data() ? 6 : 12;
        b.Jy.middleCols<6>(column) = weight * J;
      }
    }
    b.group.resize(rows);
    for (int a = 0; a < rows; ++a) b.group(a) = static_cast<int>(t.cost->rowGroup(a));
    // Small blocks of one sample (a corner's 2 rows) go together into one, up to the block size: the
    // statistics cost per block, not per row.
    if (!out->empty() && out->back().Jx.cols() == b.Jx.cols() && out->back().r.size() + rows <= vce::kMaxBlockRows) {
      vce::Block& last = out->back();
      const int at = static_cast<int>(last.r.size());
      last.r.conservativeResize(at + rows);
      last.r.tail(rows) = b.r;
      last.Jx.conservativeResize(at + rows, b.Jx.cols());
      last.Jx.bottomRows(rows) = b.Jx;
      last.Jy.conservativeResize(at + rows, p);
      last.Jy.bottomRows(rows) = b.Jy;
      last.group.conservativeResize(at + rows);
      last.group.tail(rows) = b.group;
      continue;
    }
    out->push_back(std::move(b));
  }
}

vce::Statistics EivProblem::statistics(bool helmert, vce::Step* step) const {
  if (callback_) callback_->PrepareForEvaluation(true, true);
  return vce::compute(
      static_cast<int>(samples_), stereo_ ? 18 : 12, kNoiseGroups,
      [this](int i, std::vector<vce::Block>* blocks) { blocksOf(i, blocks); }, helmert, step);
}

void EivProblem::applyStep(const vce::Step& step) {
  if (!step.dy.allFinite()) return;
  auto plus = [](ceres_pose::Block& b, const Vector6d& d) {
    if (!d.allFinite()) return;
    Eigen::Isometry3d T = ceres_pose::fromBlock(b);
    T.linear() = expSO3(d.head<3>()) * T.linear();
    T.translation() += d.tail<3>();
    b = ceres_pose::toBlock(T);
  };
  plus(h_, step.dy.segment<6>(0));
  plus(f_, step.dy.segment<6>(6));
  if (stereo_) plus(e_, step.dy.segment<6>(12));
  for (size_t i = 0; i < samples_; ++i) plus(robot_[i], step.dx[i]);
}

NoiseEstimate EivProblem::report(const vce::Statistics& st, const RefineOptions& options,
                                 const NoiseSigmas& prior) const {
  const NoiseEstimationOptions& o = options.noise;
  NoiseEstimate est;
  est.mode = o.mode;
  std::vector<int> present;
  for (int g = 0; g < kNoiseGroups; ++g) {
    GroupEstimate& e = est.groups[static_cast<size_t>(g)];
    const NoiseGroup group = static_cast<NoiseGroup>(g);
    e.sigma = sigmaOf(sigmas_, group);
    e.prior = sigmaOf(prior, group);
    if (!st.rows.empty() && st.rows[static_cast<size_t>(g)] > 0) {
      e.present = true;
      e.residuals = st.rows[static_cast<size_t>(g)];
      e.redundancy = st.redundancy[static_cast<size_t>(g)];
      present.push_back(g);
    }
    if (o.mode == SigmaMode::Fixed) e.note = "fixed";
  }
  if (o.mode == SigmaMode::Fixed || st.helmert.size() == 0 || present.empty()) return est;

  // 2 F^-1 is the covariance of the variance factors; the relative uncertainty of a sigma is half that of
  // its variance. F is regularised a little so that groups the data cannot tell apart come out as huge
  // uncertainties and strongly negative correlations instead of a failed inversion.
  const int k = static_cast<int>(present.size());
  Eigen::MatrixXd F(k, k);
  for (int a = 0; a < k; ++a)
    for (int b = 0; b < k; ++b)
      F(a, b) = 0.5 * (st.helmert(present[a], present[b]) + st.helmert(present[b], present[a]));
  const double ridge = 1e-9 * std::max(1.0, F.diagonal().cwiseAbs().maxCoeff());
  F.diagonal().array() += ridge;
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(F);
  const Eigen::VectorXd lambda = eig.eigenvalues().cwiseMax(ridge);
  const Eigen::MatrixXd Finv = eig.eigenvectors() * lambda.cwiseInverse().asDiagonal() * eig.eigenvectors().transpose();
  for (int a = 0; a < k; ++a) {
    GroupEstimate& e = est.groups[static_cast<size_t>(present[a])];
    const double rel = std::sqrt(std::max(0.0, Finv(a, a)) / 2.0);
    e.relative_uncertainty = rel > 100.0 ? std::numeric_limits<double>::infinity() : rel;
    e.determined = e.relative_uncertainty <= o.max_relative_uncertainty;
  }
  for (int a = 0; a < k; ++a) {
    for (int b = a + 1; b < k; ++b) {
      const double rho = Finv(a, b) / std::sqrt(Finv(a, a) * Finv(b, b));
      GroupEstimate& ea = est.groups[static_cast<size_t>(present[a])];
      GroupEstimate& eb = est.groups[static_cast<size_t>(present[b])];
      if (rho < -o.separability_correlation && (!ea.determined || !eb.determined)) {
        est.inseparable.push_back({static_cast<NoiseGroup>(present[a]), static_cast<NoiseGroup>(present[b]), rho});
        ea.note = "not separable from " + toString(static_cast<NoiseGroup>(present[b]));
        eb.note = "not separable from " + toString(static_cast<NoiseGroup>(present[a]));
      }
    }
  }
  for (int g : present) {
    GroupEstimate& e = est.groups[static_cast<size_t>(g)];
    if (!e.determined && e.note.empty()) e.note = "not determined by the data: close to the prior";
  }
  for (const auto& pair : est.inseparable) {
    est.notes.push_back(toString(pair.a) + " and " + toString(pair.b) +
                        " look alike in these samples (their estimates correlate " + formatFixed(pair.correlation, 2) +
                        "): only their combined effect is determined, their ratio stays near the prior's");
  }
  return est;
}

double EivProblem::scoringStep(const vce::Statistics& st, const NoiseEstimationOptions& o, const NoiseSigmas& prior) {
  // Foerstner's update of each group's variance by its residual sum of squares q over its redundancy r (both
  // at the current sigmas), in the log-variance l = log sigma^2 with a normal prior of precision prior_dof / 2
  // at the prior sigmas:  (r + prior_dof) dl = r log(q / r) - prior_dof (l - l_prior).
  // Group by group it is stable where two groups are hard to tell apart (a joint Fisher scoring step with the
  // Helmert matrix overshoots there), at the price of more, cheap, iterations.
  double change = 0.0;
  NoiseSigmas next = sigmas_;
  for (int g = 0; g < kNoiseGroups; ++g) {
    const size_t k = static_cast<size_t>(g);
    if (st.rows[k] == 0) continue;
    const NoiseGroup group = static_cast<NoiseGroup>(g);
    double& sigma = sigmaOf(next, group);
    const double sigma0 = sigmaOf(prior, group);
    const double r = std::max(st.redundancy[k], 0.0);
    const double ratio = r > 1e-9 ? std::max(st.sum_squares[k] / r, 1e-12) : 1.0;
    const double dl = (r * std::log(ratio) - o.prior_dof * 2.0 * std::log(sigma / sigma0)) / (r + o.prior_dof + 1e-12);
    const double updated = std::clamp(sigma * std::exp(0.5 * std::clamp(dl, -kMaxLogStep, kMaxLogStep)),
                                      sigma0 / kSigmaRange, sigma0 * kSigmaRange);
    change = std::max(change, std::abs(2.0 * std::log(updated / sigma)));
    sigma = updated;
  }
  setSigmas(next);
  return change;
}

void EivProblem::solveAndEstimate(const RefineOptions& options, const NoiseSigmas& prior, RefineOutput* out) {
  const NoiseEstimationOptions& o = options.noise;
  const bool has_dof = solve(options.max_iterations, out);
  // Residuals that vanish (exact data) carry no noise level: the prior sigmas stay.
  const bool exact = out->reduced_chi2 < 1e-12;
  const bool estimate = o.mode != SigmaMode::Fixed && has_dof && !exact;
  int iterations = 0;
  bool converged = !estimate;
  vce::Statistics st;
  if (estimate) {
    // Each iteration: the statistics at the current point, one Gauss-Newton step for the current weights (a
    // solver run each time would cost more than everything else), new weights.
    std::array<double, kNoiseGroups> last{}, previous{};
    for (; iterations < o.max_iterations; ++iterations) {
      vce::Step step;
      st = statistics(false, &step);
      if (!st.defined) break;
      // The residuals where the step lands: the minimum for the current weights, as the update wants them.
      st.sum_squares = step.sum_squares;
      const NoiseSigmas before = sigmas_;
      const double change = scoringStep(st, o, prior);
      // The group-by-group update converges linearly where groups are coupled: where a group's last two
      // changes shrink by a steady ratio, jump to the limit of that geometric series (Aitken).
      NoiseSigmas extrapolated = sigmas_;
      for (int g = 0; g < kNoiseGroups; ++g) {
        const NoiseGroup group = static_cast<NoiseGroup>(g);
        previous[static_cast<size_t>(g)] = last[static_cast<size_t>(g)];
        last[static_cast<size_t>(g)] = std::log(sigmaOf(sigmas_, group) / sigmaOf(before, group));
        const double ratio = last[static_cast<size_t>(g)] / previous[static_cast<size_t>(g)];
        if (iterations % 3 == 2 && std::isfinite(ratio) && ratio > 0.0 && ratio < 0.95) {
          sigmaOf(extrapolated, group) *= std::exp(last[static_cast<size_t>(g)] * ratio / (1.0 - ratio));
          last[static_cast<size_t>(g)] = 0.0;
        }
      }
      setSigmas(extrapolated);
      applyStep(step);
      if (change < o.tolerance) {
        converged = true;
        ++iterations;
        break;
      }
    }
  }
  const bool need_statistics = estimate || (options.compute_covariance && has_dof);
  if (estimate && !converged) {
    solve(options.max_iterations, out);
    st = statistics(true);
  } else if (estimate) {
    // Converged: the weights moved by less than the tolerance in the last step, so one more Gauss-Newton step
    // of the final statistics finishes the solution (a solver run would only repeat it).
    vce::Step step;
    st = statistics(true, &step);
    if (st.defined) {
      applyStep(step);
      double cost = 0.0;
      for (double q : step.sum_squares) cost += 0.5 * q;
      out->final_cost = cost;
    }
  } else if (need_statistics) {
    st = statistics(false);
  }
  out->sigmas = sigmas_;
  out->noise = report(st, options, prior);
  out->noise.iterations = iterations;
  out->noise.converged = converged;
  if (o.mode != SigmaMode::Fixed && exact) {
    out->noise.notes.push_back(
        "the residuals vanish (exact data): no noise level to estimate, the prior sigmas are kept");
  }
  if (estimate && !converged) {
    out->noise.notes.push_back("the noise estimate stopped at its iteration cap (" + std::to_string(o.max_iterations) +
                               ") before every factor settled within " + formatFixed(o.tolerance, 3));
  }
  if (options.compute_covariance && has_dof && st.defined) {
    // With estimated sigmas the covariance is that of the noise model the residuals imply; with fixed ones
    // it is scaled by the reduced chi-square, so that it follows the observed residuals even when they are off.
    const double scale = o.mode == SigmaMode::Fixed ? out->reduced_chi2 : 1.0;
    const Eigen::MatrixXd C = scale * st.covariance;
    out->covariance = Matrix6d(C.topLeftCorner<6, 6>());
    if (stereo_) {
      out->covariance_right = rightHandEyeCovariance(ceres_pose::fromBlock(h_), ceres_pose::fromBlock(e_),
                                                     *out->covariance, C.block<6, 6>(0, 12), C.block<6, 6>(12, 12));
    }
  }
}

namespace eiv {

namespace {

void checkSigma(double value, const char* name, const std::string& context) {
  if (!(value > 0.0) || !std::isfinite(value)) {
    throw HandEyeError(context + ": sigma " + name + " must be a positive number");
  }
}

}  // namespace

pose_costs::Whitening groupWhitening(const EivProblem& problem, NoiseGroup rotation, NoiseGroup translation) {
  pose_costs::Whitening w;
  w.scale_rotation = problem.scale(rotation);
  w.scale_translation = problem.scale(translation);
  w.group_rotation = rotation;
  w.group_translation = translation;
  return w;
}

// The camera pose term of one sample: whitened by its own covariance when it has one, else by the camera sigmas.
pose_costs::Whitening cameraWhitening(const EivProblem& problem, const std::optional<Matrix6d>& covariance) {
  if (covariance) {
    return pose_costs::covarianceWhitening(*covariance, problem.scale(NoiseGroup::CameraCovariance),
                                           NoiseGroup::CameraCovariance);
  }
  pose_costs::Whitening w;
  w.scale_rotation = problem.scale(NoiseGroup::CameraRotation);
  w.scale_translation = problem.scale(NoiseGroup::CameraTranslation);
  w.group_rotation = NoiseGroup::CameraRotation;
  w.group_translation = NoiseGroup::CameraTranslation;
  return w;
}

void checkSigmas(const NoiseSigmas& s, bool stereo_prior, const std::string& context) {
  checkSigma(s.robot_rotation_deg, "robot_rotation_deg", context);
  checkSigma(s.robot_translation_m, "robot_translation_m", context);
  checkSigma(s.camera_rotation_deg, "camera_rotation_deg", context);
  checkSigma(s.camera_translation_m, "camera_translation_m", context);
  checkSigma(s.camera_covariance_scale, "camera_covariance_scale", context);
  checkSigma(s.pixel_px, "pixel_px", context);
  if (stereo_prior) {
    checkSigma(s.stereo_rotation_deg, "stereo_rotation_deg", context);
    checkSigma(s.stereo_translation_m, "stereo_translation_m", context);
  }
}

void addRobotTerms(EivProblem* problem, const std::vector<Eigen::Isometry3d>& base_T_effector,
                   const std::vector<Eigen::Isometry3d>& start, const RefineOptions& options) {
  if (!start.empty() && start.size() != base_T_effector.size()) {
    throw HandEyeError("refinement: one starting robot pose per sample expected");
  }
  const pose_costs::Whitening w = groupWhitening(*problem, NoiseGroup::RobotRotation, NoiseGroup::RobotTranslation);
  for (size_t i = 0; i < base_T_effector.size(); ++i) {
    problem->robot(i) = ceres_pose::toBlock(start.empty() ? base_T_effector[i] : start[i]);
    problem->add(static_cast<int>(i), pose_costs::measuredPose(base_T_effector[i], w),
                 ceres_pose::makeLoss(options.loss, options.loss_scale, 6), {problem->robot(i).data()});
  }
}

void addStereoPrior(EivProblem* problem, const Eigen::Isometry3d& left_T_right, const RefineOptions& options) {
  // The calibrated extrinsic is a measurement of the unknown one (Eq. 26 model, right-multiplied noise).
  problem->add(-1,
               pose_costs::measuredPose(
                   left_T_right, groupWhitening(*problem, NoiseGroup::StereoRotation, NoiseGroup::StereoTranslation)),
               ceres_pose::makeLoss(options.loss, options.loss_scale, 6), {problem->extrinsic().data()});
}

RefineOutput solveWithNoise(EivProblem* problem, const std::optional<Eigen::Isometry3d>& prior_left_T_right,
                            const RefineOptions& options) {
  if (prior_left_T_right) addStereoPrior(problem, *prior_left_T_right, options);
  RefineOutput out;
  problem->setSigmas(options.start_sigmas.value_or(options.sigmas));
  problem->solveAndEstimate(options, options.sigmas, &out);
  return collectOutput(*problem, out);
}

RefineOutput collectOutput(EivProblem& problem, RefineOutput out) {
  out.parent_T_camera = ceres_pose::fromBlock(problem.handEye());
  out.anchor_T_target = ceres_pose::fromBlock(problem.fixedPose());
  if (problem.stereo()) out.left_T_right = ceres_pose::fromBlock(problem.extrinsic());
  out.base_T_effector.clear();
  for (size_t i = 0; i < problem.samples(); ++i) out.base_T_effector.push_back(ceres_pose::fromBlock(problem.robot(i)));
  return out;
}

}  // namespace eiv
}  // namespace handeye_ata
