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
  model_column_.fill(-1);
  shared_ = stereo_ ? 18 : 12;
  setSigmas(NoiseSigmas());
  for (int g = 0; g < kNoiseGroups; ++g) component_[static_cast<size_t>(g)] = g;
}

double* EivProblem::addModelBlock(bool right, pose_costs::ModelBlock block, const Eigen::Vector2d& value) {
  const size_t slot = static_cast<size_t>((right ? pose_costs::kModelBlocks : 0) + block);
  if (model_column_[slot] < 0) {
    model_column_[slot] = shared_;
    shared_ += 2;
    problem_->AddParameterBlock(model_[slot].data(), 2);
  }
  model_[slot] = {value.x(), value.y()};
  return model_[slot].data();
}

const double* EivProblem::modelBlock(bool right, pose_costs::ModelBlock block) const {
  const size_t slot = static_cast<size_t>((right ? pose_costs::kModelBlocks : 0) + block);
  return model_column_[slot] < 0 ? nullptr : model_[slot].data();
}

int EivProblem::modelColumn(bool right, pose_costs::ModelBlock block) const {
  return model_column_[static_cast<size_t>((right ? pose_costs::kModelBlocks : 0) + block)];
}

int EivProblem::sharedParameters() const { return shared_; }

int EivProblem::columnOf(const double* block, int* width) const {
  *width = 6;
  if (block == h_.data()) return 0;
  if (block == f_.data()) return 6;
  if (block == e_.data()) return 12;
  for (size_t k = 0; k < model_.size(); ++k) {
    if (block == model_[k].data()) {
      *width = 2;
      return model_column_[k];
    }
  }
  return -1;
}

void EivProblem::setSigmas(const NoiseSigmas& sigmas) {
  sigmas_ = sigmas;
  for (int g = 0; g < kNoiseGroups; ++g) {
    const NoiseGroup group = static_cast<NoiseGroup>(g);
    scale_[static_cast<size_t>(g)] = 1.0 / solverSigma(sigmas, group);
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
  for (size_t k = 0; k < model_.size(); ++k)
    if (model_column_[k] >= 0) ordering->AddElementToGroup(model_[k].data(), 1);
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
  const int p = shared_;
  const double* robot = sample >= 0 ? robot_[static_cast<size_t>(sample)].data() : nullptr;
  constexpr int kBlocks = pose_costs::TangentCost::kMaxBlocks;
  double tangent[kBlocks][kRowsMax * 6];
  double* jacobians[kBlocks];
  for (int k = 0; k < kBlocks; ++k) jacobians[k] = tangent[k];
  const double* params[kBlocks];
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
      const double* block = t.blocks[k];
      int width = 6;
      const int column = block == robot ? -1 : columnOf(block, &width);
      const Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>> J(tangent[k], rows,
                                                                                                       width);
      if (block == robot) {
        b.Jx = weight * J;
      } else {
        b.Jy.middleCols(column, width) = weight * J;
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
      static_cast<int>(samples_), shared_, kNoiseGroups,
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
  for (size_t k = 0; k < model_.size(); ++k) {
    if (model_column_[k] < 0) continue;
    model_[k][0] += step.dy(model_column_[k]);
    model_[k][1] += step.dy(model_column_[k] + 1);
  }
  for (size_t i = 0; i < samples_; ++i) plus(robot_[i], step.dx[i]);
}

EivProblem::ComponentInformation EivProblem::componentInformation(const vce::Statistics& st) const {
  // 2 F^-1 is the covariance of the variance factors; F of a component is the sum of its groups' blocks. F is
  // regularised a little so that components the data cannot tell apart come out as huge uncertainties and
  // strongly negative correlations instead of a failed inversion.
  ComponentInformation info;
  for (int g = 0; g < kNoiseGroups; ++g) {
    if (st.rows.empty() || st.rows[static_cast<size_t>(g)] == 0) continue;
    const int c = component_[static_cast<size_t>(g)];
    if (std::find(info.leaders.begin(), info.leaders.end(), c) == info.leaders.end()) info.leaders.push_back(c);
  }
  const int k = static_cast<int>(info.leaders.size());
  if (st.helmert.size() == 0 || k == 0) return info;
  auto index = [&](int g) {
    const int c = component_[static_cast<size_t>(g)];
    return static_cast<int>(std::find(info.leaders.begin(), info.leaders.end(), c) - info.leaders.begin());
  };
  Eigen::MatrixXd F = Eigen::MatrixXd::Zero(k, k);
  for (int g = 0; g < kNoiseGroups; ++g) {
    if (st.rows[static_cast<size_t>(g)] == 0) continue;
    for (int h = 0; h < kNoiseGroups; ++h) {
      if (st.rows[static_cast<size_t>(h)] == 0) continue;
      F(index(g), index(h)) += 0.5 * (st.helmert(g, h) + st.helmert(h, g));
    }
  }
  const double ridge = 1e-9 * std::max(1.0, F.diagonal().cwiseAbs().maxCoeff());
  F.diagonal().array() += ridge;
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(F);
  const Eigen::VectorXd lambda = eig.eigenvalues().cwiseMax(ridge);
  info.covariance = 2.0 * eig.eigenvectors() * lambda.cwiseInverse().asDiagonal() * eig.eigenvectors().transpose();
  return info;
}

namespace {

// Every group's sigma and prior, and of the groups present (with residuals) their rows and redundancy.
NoiseEstimate groupFigures(const vce::Statistics& st, SigmaMode mode, const NoiseSigmas& sigmas,
                           const NoiseSigmas& prior) {
  NoiseEstimate est;
  est.mode = mode;
  for (int g = 0; g < kNoiseGroups; ++g) {
    GroupEstimate& e = est.groups[static_cast<size_t>(g)];
    const NoiseGroup group = static_cast<NoiseGroup>(g);
    e.sigma = sigmaOf(sigmas, group);
    e.prior = sigmaOf(prior, group);
    if (!st.rows.empty() && st.rows[static_cast<size_t>(g)] > 0) {
      e.present = true;
      e.residuals = st.rows[static_cast<size_t>(g)];
      e.redundancy = st.redundancy[static_cast<size_t>(g)];
    }
    if (mode == SigmaMode::Fixed) e.note = "fixed";
  }
  return est;
}

// The relative uncertainty of each present group's sigma, from the covariance of the components' variance factors
// (one row per leading group in `leaders`), and whether it is determined.
void setUncertainties(const std::vector<int>& leaders, const Eigen::MatrixXd& covariance,
                      const std::array<int, kNoiseGroups>& component, double max_relative_uncertainty,
                      NoiseEstimate* est) {
  // The relative uncertainty of a sigma is half that of its variance; a merged group has its component's.
  const int k = static_cast<int>(leaders.size());
  std::array<double, kNoiseGroups> relative{};
  for (int a = 0; a < k; ++a) {
    const double rel = std::sqrt(std::max(0.0, covariance(a, a))) / 2.0;
    relative[static_cast<size_t>(leaders[a])] = rel > 100.0 ? std::numeric_limits<double>::infinity() : rel;
  }
  for (int g = 0; g < kNoiseGroups; ++g) {
    GroupEstimate& e = est->groups[static_cast<size_t>(g)];
    if (!e.present) continue;
    e.relative_uncertainty = relative[static_cast<size_t>(component[static_cast<size_t>(g)])];
    e.determined = e.relative_uncertainty <= max_relative_uncertainty;
  }
}

// The pairs of components whose estimates correlate below -separability_correlation, one of them not determined:
// the data cannot tell them apart. Each gets a note naming the other.
void findInseparable(const std::vector<int>& leaders, const Eigen::MatrixXd& C, double separability_correlation,
                     NoiseEstimate* est) {
  const int k = static_cast<int>(leaders.size());
  for (int a = 0; a < k; ++a) {
    for (int b = a + 1; b < k; ++b) {
      const double rho = C(a, b) / std::sqrt(C(a, a) * C(b, b));
      GroupEstimate& ea = est->groups[static_cast<size_t>(leaders[a])];
      GroupEstimate& eb = est->groups[static_cast<size_t>(leaders[b])];
      if (rho < -separability_correlation && (!ea.determined || !eb.determined)) {
        const NoiseGroup ga = static_cast<NoiseGroup>(leaders[a]), gb = static_cast<NoiseGroup>(leaders[b]);
        est->inseparable.push_back({ga, gb, rho});
        ea.note = "not separable from " + toString(gb);
        eb.note = "not separable from " + toString(ga);
      }
    }
  }
}

// The notes of the groups not determined (that have no other) and of the inseparable pairs.
void noteUndeterminedAndInseparable(NoiseEstimate* est) {
  for (int g = 0; g < kNoiseGroups; ++g) {
    GroupEstimate& e = est->groups[static_cast<size_t>(g)];
    if (e.present && !e.determined && e.note.empty()) e.note = "not determined by the data: close to the prior";
  }
  for (const auto& pair : est->inseparable) {
    est->notes.push_back(toString(pair.a) + " and " + toString(pair.b) +
                         " look alike in these samples (their estimates correlate " + formatFixed(pair.correlation, 2) +
                         "): only their combined effect is determined, their ratio stays near the prior's");
  }
}

}  // namespace

NoiseEstimate EivProblem::report(const vce::Statistics& st, const RefineOptions& options,
                                 const NoiseSigmas& prior) const {
  const NoiseEstimationOptions& o = options.noise;
  NoiseEstimate est = groupFigures(st, o.mode, sigmas_, prior);
  if (o.mode == SigmaMode::Fixed) return est;
  for (int g = 0; g < kNoiseGroups; ++g) {
    const int c = component_[static_cast<size_t>(g)];
    GroupEstimate& e = est.groups[static_cast<size_t>(g)];
    if (c != g && e.present) e.merged_into = static_cast<NoiseGroup>(c);
    if (e.present && !merge_note_[static_cast<size_t>(g)].empty()) e.note = merge_note_[static_cast<size_t>(g)];
  }
  est.notes = merge_notes_;
  const ComponentInformation info = componentInformation(st);
  if (info.covariance.size() == 0) return est;
  setUncertainties(info.leaders, info.covariance, component_, o.max_relative_uncertainty, &est);
  findInseparable(info.leaders, info.covariance, o.separability_correlation, &est);
  noteUndeterminedAndInseparable(&est);
  return est;
}

double EivProblem::scoringStep(const vce::Statistics& st, const NoiseEstimationOptions& o, const NoiseSigmas& prior) {
  // Foerstner's update of each component's variance factor by its residual sum of squares q over its redundancy
  // r (both at the current sigmas, summed over its groups), in the log-variance l = log sigma^2 with a normal
  // prior of precision prior_dof / 2 at the prior sigmas:  (r + prior_dof) dl = r log(q / r) - prior_dof (l -
  // l_prior), l - l_prior the mean over the component's rows. Every group of a component moves by the same factor.
  // Component by component it is stable where two are hard to tell apart (a joint Fisher scoring step with the
  // Helmert matrix overshoots there), at the price of more, cheap, iterations.
  double change = 0.0;
  NoiseSigmas next = sigmas_;
  for (int c = 0; c < kNoiseGroups; ++c) {
    double r = 0.0, q = 0.0, rows = 0.0, relative = 0.0;
    for (int g = 0; g < kNoiseGroups; ++g) {
      const size_t k = static_cast<size_t>(g);
      if (component_[k] != c || st.rows[k] == 0) continue;
      const NoiseGroup group = static_cast<NoiseGroup>(g);
      r += std::max(st.redundancy[k], 0.0);
      q += st.sum_squares[k];
      rows += st.rows[k];
      relative += st.rows[k] * std::log(sigmaOf(sigmas_, group) / sigmaOf(prior, group));
    }
    if (rows == 0.0) continue;
    relative /= rows;
    const double ratio = r > 1e-9 ? std::max(q / r, 1e-12) : 1.0;
    const double dl = (r * std::log(ratio) - o.prior_dof * 2.0 * relative) / (r + o.prior_dof + 1e-12);
    const double factor = std::exp(0.5 * std::clamp(dl, -kMaxLogStep, kMaxLogStep));
    for (int g = 0; g < kNoiseGroups; ++g) {
      if (component_[static_cast<size_t>(g)] != c || st.rows[static_cast<size_t>(g)] == 0) continue;
      const NoiseGroup group = static_cast<NoiseGroup>(g);
      double& sigma = sigmaOf(next, group);
      const double sigma0 = sigmaOf(prior, group);
      const double updated = std::clamp(sigma * factor, sigma0 / kSigmaRange, sigma0 * kSigmaRange);
      change = std::max(change, std::abs(2.0 * std::log(updated / sigma)));
      sigma = updated;
    }
  }
  setSigmas(next);
  return change;
}

int EivProblem::iterateEstimate(const NoiseEstimationOptions& o, const NoiseSigmas& prior, int max_iterations,
                                bool* converged) {
  // Each iteration: the statistics at the current point, one Gauss-Newton step for the current weights (a
  // solver run each time would cost more than everything else), new weights.
  *converged = false;
  std::array<double, kNoiseGroups> last{}, previous{};
  int iterations = 0;
  for (; iterations < max_iterations; ++iterations) {
    vce::Step step;
    vce::Statistics st = statistics(false, &step);
    if (!st.defined) break;
    // The residuals where the step lands: the minimum for the current weights, as the update wants them.
    st.sum_squares = step.sum_squares;
    const NoiseSigmas before = sigmas_;
    const double change = scoringStep(st, o, prior);
    // The update converges linearly where components are coupled: where a group's last two changes shrink by a
    // steady ratio, jump to the limit of that geometric series (Aitken; the groups of a component move alike).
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
      *converged = true;
      return iterations + 1;
    }
  }
  return iterations;
}

void EivProblem::mergeComponent(NoiseGroup group, NoiseGroup into, const NoiseSigmas& prior,
                                const vce::Statistics& st) {
  // One variance factor from here on, at the mean (over their rows) of the two groups' factors on their priors.
  const size_t a = static_cast<size_t>(into), b = static_cast<size_t>(group);
  const double rows = st.rows[a] + st.rows[b];
  const double relative = (st.rows[a] * std::log(sigmaOf(sigmas_, into) / sigmaOf(prior, into)) +
                           st.rows[b] * std::log(sigmaOf(sigmas_, group) / sigmaOf(prior, group))) /
                          rows;
  NoiseSigmas next = sigmas_;
  sigmaOf(next, into) = sigmaOf(prior, into) * std::exp(relative);
  sigmaOf(next, group) = sigmaOf(prior, group) * std::exp(relative);
  component_[b] = static_cast<int>(into);
  setSigmas(next);
}

bool EivProblem::mergeInseparableCameraGroups(const RefineOptions& options, const NoiseSigmas& prior) {
  const NoiseEstimationOptions& o = options.noise;
  const vce::Statistics st = statistics(true);
  if (!st.defined) return false;
  const ComponentInformation info = componentInformation(st);
  auto at = [&](NoiseGroup g) {
    return static_cast<int>(std::find(info.leaders.begin(), info.leaders.end(), static_cast<int>(g)) -
                            info.leaders.begin());
  };
  const std::pair<NoiseGroup, NoiseGroup> pairs[] = {
      {NoiseGroup::CameraRotation, NoiseGroup::CameraRotationNormal},
      {NoiseGroup::CameraTranslation, NoiseGroup::CameraTranslationAxial}};
  bool merged = false;
  for (const auto& [main, part] : pairs) {
    const int a = at(main), b = at(part), k = static_cast<int>(info.leaders.size());
    if (a >= k || b >= k || component_[static_cast<size_t>(part)] != static_cast<int>(part)) continue;
    // Equal on their priors means v_part / p_part = v_main / p_main (v, p the variances). The difference of
    // the two is tested, in variance and not in log-ratio: where the main group trades with another (a mono
    // eye-in-hand camera's lateral translation with the robot's: both reach the predicted pose alike), only
    // that difference is in the data, and it is what the limit uses. The factors are on the current sigmas,
    // 1 at the estimate, with covariance 2 F^-1.
    const double u_main = std::pow(sigmaOf(sigmas_, main) / sigmaOf(prior, main), 2);
    const double u_part = std::pow(sigmaOf(sigmas_, part) / sigmaOf(prior, part), 2);
    const Eigen::MatrixXd& C = info.covariance;
    const double difference = u_part - u_main;
    const double se = std::sqrt(
        std::max(0.0, u_part * u_part * C(b, b) + u_main * u_main * C(a, a) - 2.0 * u_part * u_main * C(a, b)));
    const double ratio = std::sqrt(u_part / u_main), z = se > 0.0 ? difference / se : 0.0;
    // PnP's direction: the distance along the optical axis less certain than the position across it (the part
    // above the main group), the turn about the target's normal better determined than its tilt (below). The
    // pair is split only where the data depart from equal in that direction, by anisotropy_sigmas standard
    // errors or more (a one-sided test): a pair merged that is not equal biases the weights of its rows (by up
    // to the ratio of the two), a pair kept apart that is equal only adds the noise of one more estimate. An
    // estimate the other way round is not PnP's noise (the robot's, or errors that are not independent on these
    // axes, which the camera's groups would only absorb): the pair stays one sigma.
    const double pnp_z = main == NoiseGroup::CameraTranslation ? z : -z;
    if (pnp_z >= o.anisotropy_sigmas) {
      merge_note_[static_cast<size_t>(part)] = "estimated apart from " + toString(main) + ": ratio " +
                                               formatFixed(ratio, 2) + " of the prior's, " + formatFixed(pnp_z, 1) +
                                               " standard errors from equal";
      continue;
    }
    const double known = se / (0.5 * (u_main + u_part));
    const std::string why = known > 0.5 ? "not determined apart (the difference of their variances known to +- " +
                                              formatFixed(100.0 * known, 0) + " %)"
                            : pnp_z <= -o.anisotropy_sigmas
                                ? "the other way round from PnP's (ratio " + formatFixed(ratio, 2) +
                                      " of the prior's, " + formatFixed(-pnp_z, 1) +
                                      " standard errors), not a PnP pose's noise"
                                : "the same within " + formatFixed(o.anisotropy_sigmas, 1) +
                                      " standard errors (ratio " + formatFixed(ratio, 2) + " of the prior's)";
    mergeComponent(part, main, prior, st);
    merged = true;
    const std::string what = main == NoiseGroup::CameraRotation
                                 ? "camera rotation about the target's normal and about its in-plane axes"
                                 : "camera translation along the optical axis and across it";
    merge_note_[static_cast<size_t>(main)] = "one factor with " + toString(part) + ": " + why;
    merge_note_[static_cast<size_t>(part)] = "merged into " + toString(main) + ": " + why;
    merge_notes_.push_back(what + ": " + why + ", so one sigma for both (their prior ratio kept)");
  }
  return merged;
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
    // Plain camera poses start in PnP's terms, each pair merged back where the data cannot tell its halves apart;
    // then the estimate goes on with the components left.
    for (int g = 0; g < kNoiseGroups; ++g) component_[static_cast<size_t>(g)] = g;
    merge_note_ = {};
    merge_notes_.clear();
    if (o.camera_model == CameraNoiseModel::Isotropic) {
      component_[static_cast<size_t>(NoiseGroup::CameraRotationNormal)] = static_cast<int>(NoiseGroup::CameraRotation);
      component_[static_cast<size_t>(NoiseGroup::CameraTranslationAxial)] =
          static_cast<int>(NoiseGroup::CameraTranslation);
    }
    iterations = iterateEstimate(o, prior, o.max_iterations, &converged);
    if (o.camera_model == CameraNoiseModel::Pnp && mergeInseparableCameraGroups(options, prior)) {
      iterations += iterateEstimate(o, prior, std::max(1, o.max_iterations - iterations), &converged);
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
    out->shared_covariance = C;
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
  return pose_costs::uniformWhitening(problem.scale(rotation), rotation, problem.scale(translation), translation);
}

// The camera pose term of one sample: whitened by its own covariance when it has one, else by the camera sigmas.
pose_costs::Whitening cameraWhitening(const EivProblem& problem, const Eigen::Isometry3d& measured,
                                      const std::optional<Matrix6d>& covariance) {
  if (covariance) {
    return pose_costs::covarianceWhitening(*covariance, problem.scale(NoiseGroup::CameraCovariance),
                                           NoiseGroup::CameraCovariance);
  }
  return pose_costs::pnpWhitening(measured, problem.scales());
}

void checkSigmas(const NoiseSigmas& s, bool stereo_prior, const std::string& context) {
  checkSigma(s.robot_rotation_deg, "robot_rotation_deg", context);
  checkSigma(s.robot_translation_m, "robot_translation_m", context);
  checkSigma(s.camera_rotation_deg, "camera_rotation_deg", context);
  checkSigma(s.camera_translation_m, "camera_translation_m", context);
  checkSigma(s.camera_rotation_normal_deg, "camera_rotation_normal_deg", context);
  checkSigma(s.camera_translation_axial_m, "camera_translation_axial_m", context);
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
