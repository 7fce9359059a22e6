#include "handeye_ata/pipeline/next_pose.h"

#include <Eigen/Cholesky>
#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>

#include "handeye_ata/core/error.h"
#include "handeye_ata/core/se3.h"
#include "handeye_ata/core/text.h"
#include "handeye_ata/solvers/ceres_pose.h"
#include "handeye_ata/solvers/eiv_problem.h"
#include "handeye_ata/solvers/pose_costs.h"
#include "handeye_ata/solvers/refine.h"

namespace handeye_ata {

std::string toString(DesignCriterion criterion) {
  switch (criterion) {
    case DesignCriterion::AOptimal:
      return "a_optimal";
    case DesignCriterion::DOptimal:
      return "d_optimal";
    case DesignCriterion::Balanced:
      return "balanced";
  }
  return "a_optimal";
}

DesignCriterion parseDesignCriterion(const std::string& text) {
  if (text == "a_optimal") return DesignCriterion::AOptimal;
  if (text == "d_optimal") return DesignCriterion::DOptimal;
  if (text == "balanced") return DesignCriterion::Balanced;
  throw HandEyeError("unknown design criterion '" + text + "' (expected a_optimal, d_optimal or balanced)");
}

namespace {

using RowMatrix6 = Eigen::Matrix<double, 6, 6, Eigen::RowMajor>;

// The Jacobians of one of the refinement's pose terms (pose_costs.h) on the tangents [w; dt] of its blocks.
void tangentJacobians(const pose_costs::TangentCost& cost, const std::vector<ceres_pose::Block>& blocks,
                      std::vector<Matrix6d>* jacobians) {
  const size_t n = blocks.size();
  std::vector<const double*> parameters(n);
  std::vector<RowMatrix6> tangent(n);
  std::vector<double*> pointers(n);
  for (size_t k = 0; k < n; ++k) {
    parameters[k] = blocks[k].data();
    pointers[k] = tangent[k].data();
  }
  double residuals[pose_costs::TangentCost::kMaxRows];
  cost.evaluateTangent(parameters.data(), residuals, pointers.data());
  jacobians->resize(n);
  for (size_t k = 0; k < n; ++k) (*jacobians)[k] = tangent[k];
}

Matrix6d poseInformation(double sigma_rotation_rad, double sigma_translation_m) {
  Eigen::Matrix<double, 6, 1> d;
  d << Eigen::Vector3d::Constant(1.0 / (sigma_rotation_rad * sigma_rotation_rad)),
      Eigen::Vector3d::Constant(1.0 / (sigma_translation_m * sigma_translation_m));
  return d.asDiagonal();
}

void checkPositive(double value, const std::string& name) {
  if (!(value > 0.0) || !std::isfinite(value)) throw HandEyeError("next pose: " + name + " must be a positive number");
}

// The squared distance of two poses in units of the repeatability (rotation and translation summed).
double repeatDistance2(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b, double rotation_deg,
                       double translation_mm) {
  const PoseError e = poseError(a, b);
  const double r = e.rotation_rad / (rotation_deg * kDegToRad);
  const double t = e.translation * 1000.0 / translation_mm;
  return r * r + t * t;
}

bool withinRepeatability(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b, double rotation_deg,
                         double translation_mm) {
  const PoseError e = poseError(a, b);
  return e.rotation_rad <= rotation_deg * kDegToRad && e.translation * 1000.0 <= translation_mm;
}

// What the m visits of one pose are worth in units of one visit: 1 / (rho + (1 - rho) / m); 0 for m = 0.
double visitsWorth(int m, double rho) { return m > 0 ? 1.0 / (rho + (1.0 - rho) / m) : 0.0; }

}  // namespace

std::vector<std::vector<int>> groupRevisits(const std::vector<Eigen::Isometry3d>& base_T_effector,
                                            double repeat_rotation_deg, double repeat_translation_mm) {
  std::vector<std::vector<int>> groups;
  for (size_t i = 0; i < base_T_effector.size(); ++i) {
    bool joined = false;
    for (auto& g : groups) {
      if (withinRepeatability(base_T_effector[static_cast<size_t>(g.front())], base_T_effector[i], repeat_rotation_deg,
                              repeat_translation_mm)) {
        g.push_back(static_cast<int>(i));
        joined = true;
        break;
      }
    }
    if (!joined) groups.push_back({static_cast<int>(i)});
  }
  return groups;
}

std::optional<double> estimateRevisitCorrelation(Setup setup, const std::vector<Sample>& samples,
                                                 const Eigen::Isometry3d& parent_T_camera,
                                                 const Eigen::Isometry3d& anchor_T_target, double repeat_rotation_deg,
                                                 double repeat_translation_mm, int min_revisits) {
  if (samples.size() < 6) return std::nullopt;
  std::vector<Eigen::Isometry3d> poses;
  std::vector<Vector6d> e;
  Vector6d mean = Vector6d::Zero();
  for (const Sample& s : samples) {
    poses.push_back(s.base_T_effector);
    e.push_back(
        rightError(anchor_T_target, anchorTParent(setup, s.base_T_effector) * parent_T_camera * s.camera_T_target));
    mean += e.back();
  }
  mean /= static_cast<double>(e.size());
  const auto groups = groupRevisits(poses, repeat_rotation_deg, repeat_translation_mm);
  const int revisits = static_cast<int>(samples.size() - groups.size());
  if (revisits < min_revisits) return std::nullopt;
  Eigen::Vector2d within = Eigen::Vector2d::Zero(), total = Eigen::Vector2d::Zero();
  for (const auto& g : groups) {
    Vector6d g_mean = Vector6d::Zero();
    for (const int i : g) g_mean += e[static_cast<size_t>(i)];
    g_mean /= static_cast<double>(g.size());
    for (const int i : g) {
      const Vector6d d = e[static_cast<size_t>(i)] - g_mean;
      within += Eigen::Vector2d(d.head<3>().squaredNorm(), d.tail<3>().squaredNorm());
    }
  }
  for (const Vector6d& v : e) {
    total += Eigen::Vector2d((v - mean).head<3>().squaredNorm(), (v - mean).tail<3>().squaredNorm());
  }
  within /= static_cast<double>(revisits);
  total /= static_cast<double>(e.size() - 1);
  double rho = 0.0;
  for (int k = 0; k < 2; ++k) rho += 0.5 * std::clamp(total(k) > 0.0 ? 1.0 - within(k) / total(k) : 0.0, 0.0, 1.0);
  return rho;
}

NextPoseOptions withRevisitModel(NextPoseOptions options, const DesignState& state, const RevisitOptions& revisits,
                                 bool estimate, bool* estimated) {
  options.revisit_correlation = revisits.correlation;
  options.repeat_rotation_deg = revisits.repeat_rotation_deg;
  options.repeat_translation_mm = revisits.repeat_translation_mm;
  std::optional<double> rho;
  if (estimate) {
    rho = estimateRevisitCorrelation(state.setup, state.samples, state.parent_T_camera, state.anchor_T_target,
                                     revisits.repeat_rotation_deg, revisits.repeat_translation_mm);
  }
  if (rho) options.revisit_correlation = *rho;
  if (estimated) *estimated = rho.has_value();
  return options;
}

int distinctPoses(const std::vector<Sample>& samples, double repeat_rotation_deg, double repeat_translation_mm) {
  std::vector<Eigen::Isometry3d> poses;
  for (const Sample& s : samples) poses.push_back(s.base_T_effector);
  return static_cast<int>(groupRevisits(poses, repeat_rotation_deg, repeat_translation_mm).size());
}

DesignState designStateFromResult(const SampleSet& set, const CalibrationResult& result) {
  DesignState s;
  s.setup = set.setup;
  s.parent_T_camera = result.parent_T_camera;
  s.anchor_T_target = result.anchor_T_target;
  if (result.stereo && result.left_T_right) {
    s.left_T_right = *result.left_T_right;
    s.extrinsic_prior = result.stereo_extrinsic_source == "samples file";
  }
  s.sigmas = result.sigmas;
  // As the refinement scales its covariance: by the reduced chi-square with fixed sigmas; estimated sigmas are used
  // as they are.
  s.scale = result.noise.mode == SigmaMode::Fixed && result.uncertainty && result.uncertainty->reduced_chi2 > 0.0
                ? result.uncertainty->reduced_chi2
                : 1.0;
  s.from_result = true;
  for (const SampleResidual& r : result.residuals) {
    if (r.index >= 0 && r.index < static_cast<int>(set.samples.size())) s.samples.push_back(set.samples[r.index]);
  }
  for (size_t i = static_cast<size_t>(std::max(0, result.samples_total)); i < set.samples.size(); ++i) {
    s.samples.push_back(set.samples[i]);
  }
  if (s.left_T_right) {
    for (const Sample& sample : s.samples) {
      if (!sample.camera_right_T_target) {
        throw HandEyeError("next pose: a stereo result, but a sample taken since has no right-camera pose");
      }
    }
  }
  return s;
}

DesignState designStateFromGuess(const SampleSet& set, const Eigen::Isometry3d& parent_T_camera_guess,
                                 const NoiseSigmas& sigmas, bool stereo) {
  if (set.samples.empty()) {
    throw HandEyeError("next pose: no sample yet; take one first (the target's place is known only from a sample)");
  }
  DesignState s;
  s.setup = set.setup;
  s.parent_T_camera = parent_T_camera_guess;
  std::vector<Eigen::Isometry3d> implied;
  for (const Sample& sample : set.samples) {
    implied.push_back(anchorTParent(set.setup, sample.base_T_effector) * parent_T_camera_guess *
                      sample.camera_T_target);
  }
  s.anchor_T_target = meanPose(implied);
  s.sigmas = sigmas;
  s.samples = set.samples;
  if (stereo) {
    std::vector<Eigen::Isometry3d> extrinsics;
    for (const Sample& sample : set.samples) {
      if (!sample.camera_right_T_target) throw HandEyeError("next pose: stereo, but a sample has no right-camera pose");
      extrinsics.push_back(sample.camera_T_target * sample.camera_right_T_target->inverse());
    }
    s.left_T_right = set.left_T_right ? *set.left_T_right : meanPose(extrinsics);
    s.extrinsic_prior = set.left_T_right.has_value();
  }
  return s;
}

InformationModel::InformationModel(DesignState state, const NextPoseOptions& options)
    : state_(std::move(state)), options_(options) {
  const NoiseSigmas& s = state_.sigmas;
  eiv::checkSigmas(s, state_.left_T_right && state_.extrinsic_prior, "next pose");
  checkPositive(options_.goal_rotation_deg, "goal_rotation_deg");
  checkPositive(options_.goal_translation_mm, "goal_translation_mm");
  checkPositive(options_.prior_rotation_deg, "prior_rotation_deg");
  checkPositive(options_.prior_translation_mm, "prior_translation_mm");
  checkPositive(state_.scale, "the covariance scale");
  checkPositive(options_.repeat_rotation_deg, "repeat_rotation_deg");
  checkPositive(options_.repeat_translation_mm, "repeat_translation_mm");
  if (!(options_.revisit_correlation >= 0.0 && options_.revisit_correlation <= 1.0)) {
    throw HandEyeError("next pose: revisit_correlation must be within 0..1");
  }
  for (int g = 0; g < kNoiseGroups; ++g) {
    const NoiseGroup group = static_cast<NoiseGroup>(g);
    if (group == NoiseGroup::Pixel) continue;  // no corner terms here
    scale_[static_cast<size_t>(g)] = 1.0 / solverSigma(s, group);
  }
  // A sample at a candidate pose has no detector covariance yet: it is taken as the mean of the samples' own.
  int left = 0, right = 0;
  Matrix6d left_sum = Matrix6d::Zero(), right_sum = Matrix6d::Zero();
  for (const Sample& sample : state_.samples) {
    if (sample.camera_covariance) left_sum += *sample.camera_covariance, ++left;
    if (sample.camera_right_covariance) right_sum += *sample.camera_right_covariance, ++right;
  }
  if (left) mean_camera_covariance_ = Matrix6d(left_sum / left);
  if (right) mean_camera_right_covariance_ = Matrix6d(right_sum / right);
  shared_ = state_.left_T_right ? 18 : 12;
  priors_ = Eigen::MatrixXd::Zero(shared_, shared_);
  if (!state_.from_result) {
    priors_.topLeftCorner<6, 6>() +=
        poseInformation(options_.prior_rotation_deg * kDegToRad, options_.prior_translation_mm * 1e-3);
  }
  if (state_.left_T_right && state_.extrinsic_prior) {
    const std::unique_ptr<pose_costs::TangentCost> prior(pose_costs::measuredPose(
        *state_.left_T_right, whitening(NoiseGroup::StereoRotation, NoiseGroup::StereoTranslation)));
    std::vector<Matrix6d> J;
    tangentJacobians(*prior, {ceres_pose::toBlock(*state_.left_T_right)}, &J);
    priors_.block<6, 6>(12, 12) += J[0].transpose() * J[0];
  }
  // What nothing constrains yet stays invertible: 10 rad and 10 m on every shared unknown, far beyond any sample.
  priors_.diagonal().array() += 1e-2;
  std::vector<Eigen::Isometry3d> poses;
  for (const Sample& sample : state_.samples) poses.push_back(sample.base_T_effector);
  groups_ = groupRevisits(poses, options_.repeat_rotation_deg, options_.repeat_translation_mm);
  information_ = priors_;
  for (const std::vector<int>& g : groups_) {
    Eigen::MatrixXd sum = Eigen::MatrixXd::Zero(shared_, shared_);
    for (const int i : g) sum += information(state_.samples[static_cast<size_t>(i)]);
    const int m = static_cast<int>(g.size());
    information_ += sum * (visitsWorth(m, options_.revisit_correlation) / m);
    group_information_.push_back(std::move(sum));
  }
}

Matrix6d InformationModel::independentCovariance() const {
  Eigen::MatrixXd A = priors_;
  for (const Eigen::MatrixXd& g : group_information_) A += g;
  return handEyeCovariance(A);
}

Matrix6d InformationModel::equalWeightCovariance() const {
  Eigen::MatrixXd A = priors_, B = priors_;
  for (size_t k = 0; k < groups_.size(); ++k) {
    const double m = static_cast<double>(groups_[k].size());
    A += group_information_[k];
    B += group_information_[k] * (1.0 + options_.revisit_correlation * (m - 1.0));
  }
  const Eigen::MatrixXd A_inverse = A.ldlt().solve(Eigen::MatrixXd::Identity(shared_, shared_));
  return state_.scale * Matrix6d((A_inverse * B * A_inverse).topLeftCorner<6, 6>());
}

Eigen::Isometry3d InformationModel::predictedCameraTTarget(const Eigen::Isometry3d& base_T_effector, bool right) const {
  const Eigen::Isometry3d left = state_.parent_T_camera.inverse() *
                                 anchorTParent(state_.setup, base_T_effector).inverse() * state_.anchor_T_target;
  if (!right) return left;
  return state_.left_T_right ? Eigen::Isometry3d(state_.left_T_right->inverse() * left) : left;
}

pose_costs::Whitening InformationModel::whitening(NoiseGroup rotation, NoiseGroup translation) const {
  return pose_costs::uniformWhitening(&scale_[static_cast<size_t>(rotation)], rotation,
                                      &scale_[static_cast<size_t>(translation)], translation);
}

// As the refinement whitens a camera pose term (eiv::cameraWhitening): by its own covariance, else by the sigmas in
// PnP's terms on the axes of the (measured or predicted) pose.
pose_costs::Whitening InformationModel::cameraWhitening(const Eigen::Isometry3d& measured,
                                                        const std::optional<Matrix6d>& covariance) const {
  if (covariance) {
    return pose_costs::covarianceWhitening(*covariance, &scale_[static_cast<size_t>(NoiseGroup::CameraCovariance)],
                                           NoiseGroup::CameraCovariance);
  }
  return pose_costs::pnpWhitening(measured, scale_.data());
}

Eigen::MatrixXd InformationModel::information(const Sample& sample) const {
  const bool stereo = state_.left_T_right.has_value();
  const ceres_pose::Block h = ceres_pose::toBlock(state_.parent_T_camera);
  const ceres_pose::Block f = ceres_pose::toBlock(state_.anchor_T_target);
  const ceres_pose::Block b = ceres_pose::toBlock(sample.base_T_effector);
  const int rows = stereo ? 18 : 12;
  Eigen::MatrixXd Js = Eigen::MatrixXd::Zero(rows, shared_);
  Eigen::MatrixXd Jb = Eigen::MatrixXd::Zero(rows, 6);
  std::vector<Matrix6d> J;
  const std::unique_ptr<pose_costs::TangentCost> robot(pose_costs::measuredPose(
      sample.base_T_effector, whitening(NoiseGroup::RobotRotation, NoiseGroup::RobotTranslation)));
  tangentJacobians(*robot, {b}, &J);
  Jb.block<6, 6>(0, 0) = J[0];
  const std::unique_ptr<pose_costs::TangentCost> left(pose_costs::leftCamera(
      state_.setup, sample.camera_T_target, cameraWhitening(sample.camera_T_target, sample.camera_covariance)));
  tangentJacobians(*left, {h, f, b}, &J);
  Js.block<6, 6>(6, 0) = J[0];
  Js.block<6, 6>(6, 6) = J[1];
  Jb.block<6, 6>(6, 0) = J[2];
  if (stereo) {
    const Eigen::Isometry3d right_measured =
        sample.camera_right_T_target ? *sample.camera_right_T_target
                                     : Eigen::Isometry3d(state_.left_T_right->inverse() * sample.camera_T_target);
    const std::unique_ptr<pose_costs::TangentCost> right(pose_costs::rightCamera(
        state_.setup, right_measured, cameraWhitening(right_measured, sample.camera_right_covariance)));
    tangentJacobians(*right, {h, f, b, ceres_pose::toBlock(*state_.left_T_right)}, &J);
    Js.block<6, 6>(12, 0) = J[0];
    Js.block<6, 6>(12, 6) = J[1];
    Jb.block<6, 6>(12, 0) = J[2];
    Js.block<6, 6>(12, 12) = J[3];
  }
  // The sample's own true robot pose eliminated (Schur complement).
  const Matrix6d Abb = Jb.transpose() * Jb;
  const Eigen::MatrixXd Asb = Js.transpose() * Jb;
  return Js.transpose() * Js - Asb * Abb.ldlt().solve(Asb.transpose());
}

Eigen::MatrixXd InformationModel::sampleInformation(const Eigen::Isometry3d& base_T_effector) const {
  Sample sample;
  sample.base_T_effector = base_T_effector;
  sample.camera_T_target = predictedCameraTTarget(base_T_effector, false);
  sample.camera_covariance = mean_camera_covariance_;
  if (state_.left_T_right) {
    sample.camera_right_T_target = predictedCameraTTarget(base_T_effector, true);
    sample.camera_right_covariance = mean_camera_right_covariance_;
  }
  return information(sample);
}

double InformationModel::revisitWeight(const Eigen::Isometry3d& base_T_effector) const {
  const NextPoseOptions& o = options_;
  // The nearest taken pose (its first sample), in units of the repeatability.
  int nearest = -1;
  double d2 = std::numeric_limits<double>::infinity();
  for (size_t k = 0; k < groups_.size(); ++k) {
    const Eigen::Isometry3d& pose = state_.samples[static_cast<size_t>(groups_[k].front())].base_T_effector;
    const double d = repeatDistance2(pose, base_T_effector, o.repeat_rotation_deg, o.repeat_translation_mm);
    if (d < d2) d2 = d, nearest = static_cast<int>(k);
  }
  if (nearest < 0) return 1.0;
  const int m = static_cast<int>(groups_[static_cast<size_t>(nearest)].size());
  const double revisit = visitsWorth(m + 1, o.revisit_correlation) - visitsWorth(m, o.revisit_correlation);
  const double s = std::exp(-0.5 * d2);
  return s * revisit + (1.0 - s);
}

Eigen::MatrixXd InformationModel::candidateInformation(const Eigen::Isometry3d& base_T_effector) const {
  return sampleInformation(base_T_effector) * revisitWeight(base_T_effector);
}

Matrix6d InformationModel::handEyeCovariance(const Eigen::MatrixXd& information) const {
  const Eigen::MatrixXd inverse = information.ldlt().solve(Eigen::MatrixXd::Identity(shared_, shared_));
  return state_.scale * Matrix6d(inverse.topLeftCorner<6, 6>());
}

double InformationModel::equivalentSigma(const Matrix6d& covariance) const {
  Eigen::Matrix<double, 6, 1> w;
  w << Eigen::Vector3d::Constant(1.0 / (options_.goal_rotation_deg * kDegToRad)),
      Eigen::Vector3d::Constant(1.0 / (options_.goal_translation_mm * 1e-3));
  const Matrix6d weighted = w.asDiagonal() * covariance * w.asDiagonal();
  if (options_.criterion != DesignCriterion::DOptimal) return std::sqrt(std::max(0.0, weighted.trace() / 6.0));
  const double det = weighted.determinant();
  return det > 0.0 ? std::pow(det, 1.0 / 12.0) : 0.0;
}

double InformationModel::choiceScore(const Matrix6d& covariance, const Matrix6d& now) const {
  if (options_.criterion != DesignCriterion::Balanced) return equivalentSigma(covariance);
  const double rotation_now = now.topLeftCorner<3, 3>().trace(),
               translation_now = now.bottomRightCorner<3, 3>().trace();
  if (!(rotation_now > 0.0) || !(translation_now > 0.0)) return equivalentSigma(covariance);
  return 0.5 * (std::sqrt(std::max(0.0, covariance.topLeftCorner<3, 3>().trace()) / rotation_now) +
                std::sqrt(std::max(0.0, covariance.bottomRightCorner<3, 3>().trace()) / translation_now));
}

namespace {

void sigmas(const Matrix6d& C, Eigen::Vector3d* rotation_deg, Eigen::Vector3d* translation_mm) {
  for (int k = 0; k < 3; ++k) {
    (*rotation_deg)(k) = std::sqrt(std::max(0.0, C(k, k))) / kDegToRad;
    (*translation_mm)(k) = std::sqrt(std::max(0.0, C(3 + k, 3 + k))) * 1000.0;
  }
}

bool nearAny(const Eigen::Isometry3d& T, const std::vector<Eigen::Isometry3d>& poses, const NextPoseOptions& o) {
  for (const Eigen::Isometry3d& P : poses) {
    if ((T.translation() - P.translation()).norm() * 1000.0 <= o.avoid_translation_mm &&
        logSO3(P.linear().transpose() * T.linear()).norm() <= o.avoid_rotation_deg * kDegToRad) {
      return true;
    }
  }
  return false;
}

// A hand-eye transform and the target pose the samples imply with it: the estimate's, and before a calibration also
// the guess moved by its prior 1-sigma along each of its 6 axes (12 more), so that a candidate is kept only when the
// target stays in view whichever way the guess is off.
struct Hypothesis {
  Eigen::Isometry3d parent_T_camera, anchor_T_target;
};

std::vector<Hypothesis> viewHypotheses(const InformationModel& model) {
  const DesignState& st = model.state();
  std::vector<Hypothesis> out = {{st.parent_T_camera, st.anchor_T_target}};
  if (st.from_result || st.samples.empty()) return out;
  const NextPoseOptions& o = model.options();
  for (int axis = 0; axis < 6; ++axis) {
    for (const double sign : {-1.0, 1.0}) {
      Eigen::Matrix<double, 6, 1> d = Eigen::Matrix<double, 6, 1>::Zero();
      d(axis) = sign * (axis < 3 ? o.prior_rotation_deg * kDegToRad : o.prior_translation_mm * 1e-3);
      const Eigen::Isometry3d H =
          makePose(Eigen::Vector3d(d.head<3>()), Eigen::Vector3d(d.tail<3>())) * st.parent_T_camera;
      std::vector<Eigen::Isometry3d> implied;
      for (const Sample& sample : st.samples) {
        implied.push_back(anchorTParent(st.setup, sample.base_T_effector) * H * sample.camera_T_target);
      }
      out.push_back({H, meanPose(implied)});
    }
  }
  return out;
}

bool inView(const InformationModel& model, const std::vector<Hypothesis>& hypotheses,
            const Eigen::Isometry3d& base_T_effector, const ViewModel& view) {
  const ViewLimits& limits = model.options().view;
  const DesignState& st = model.state();
  const Eigen::Isometry3d parent_T_anchor = anchorTParent(st.setup, base_T_effector).inverse();
  for (const Hypothesis& h : hypotheses) {
    const Eigen::Isometry3d left = h.parent_T_camera.inverse() * parent_T_anchor * h.anchor_T_target;
    if (!targetInView(view.left, left, view.target, limits)) return false;
    if (view.right && st.left_T_right &&
        !targetInView(*view.right, st.left_T_right->inverse() * left, view.target, limits)) {
      return false;
    }
  }
  return true;
}

}  // namespace

Suggestion suggestNextPose(const InformationModel& model, const std::vector<Candidate>& candidates,
                           const std::optional<ViewModel>& view, const std::vector<Eigen::Isometry3d>& avoid) {
  if (candidates.empty()) throw HandEyeError("next pose: no candidate pose in the workspace");
  Suggestion best;
  best.covariance_now = model.handEyeCovariance(model.information());
  best.equivalent_sigma_now = model.equivalentSigma(best.covariance_now);
  sigmas(best.covariance_now, &best.sigma_rotation_deg_now, &best.sigma_translation_mm_now);
  const NextPoseOptions& o = model.options();
  best.goal_reached = best.sigma_rotation_deg_now.maxCoeff() <= o.goal_rotation_deg &&
                      best.sigma_translation_mm_now.maxCoeff() <= o.goal_translation_mm && model.state().from_result;
  double best_sigma = 0.0, best_score = 0.0;
  const std::vector<Hypothesis> hypotheses = view ? viewHypotheses(model) : std::vector<Hypothesis>();
  for (size_t i = 0; i < candidates.size(); ++i) {
    ++best.candidates;
    if (!avoid.empty() && nearAny(candidates[i].base_T_effector, avoid, o)) {
      ++best.avoided;
      continue;
    }
    if (view && !inView(model, hypotheses, candidates[i].base_T_effector, *view)) continue;
    ++best.in_view;
    const Matrix6d C =
        model.handEyeCovariance(model.information() + model.candidateInformation(candidates[i].base_T_effector));
    const double score = model.choiceScore(C, best.covariance_now);
    if (best.index < 0 || score < best_score) {
      best.index = static_cast<int>(i);
      best_score = score;
      best_sigma = model.equivalentSigma(C);
      best.covariance_after = C;
    }
  }
  if (best.index < 0) {
    const std::string avoided =
        best.avoided ? " (" + std::to_string(best.avoided) + " left out near the " + std::to_string(avoid.size()) +
                           (avoid.size() == 1 ? " pose" : " poses") + " where no sample could be taken)"
                     : "";
    throw HandEyeError(
        "next pose: none of the " + std::to_string(candidates.size()) + " candidate poses keeps the target in view" +
        (view && view->right ? " of both cameras" : "") + " (margin " + formatFixed(o.view.margin_px, 0) +
        " px, obliquity at most " + formatFixed(o.view.max_obliquity_deg, 0) + " deg" +
        (hypotheses.size() > 1 ? ", whichever way the guess is off by its prior 1-sigma" : "") + ")" + avoided +
        ": widen the workspace or check the target" + (hypotheses.size() > 1 ? " and the prior" : ""));
  }
  best.candidate = candidates[static_cast<size_t>(best.index)];
  best.distinct_poses = model.distinctPoses();
  best.revisit_weight = model.revisitWeight(best.candidate.base_T_effector);
  for (const Sample& sample : model.state().samples) {
    best.revisit = best.revisit || withinRepeatability(sample.base_T_effector, best.candidate.base_T_effector,
                                                       o.repeat_rotation_deg, o.repeat_translation_mm);
  }
  best.equivalent_sigma_after = best_sigma;
  sigmas(best.covariance_after, &best.sigma_rotation_deg_after, &best.sigma_translation_mm_after);
  best.gain = best.equivalent_sigma_now > 0.0 ? 1.0 - best_sigma / best.equivalent_sigma_now : 0.0;
  best.more_samples_help = !best.goal_reached && best.gain >= o.min_gain;
  best.from_result = model.state().from_result;
  return best;
}

std::vector<Candidate> sampleLookAtCandidates(const InformationModel& model, const Eigen::AlignedBox3d& box,
                                              const Eigen::Vector3d& target_centre, int count, double max_tilt_deg,
                                              double max_roll_deg, std::mt19937_64& rng) {
  if (model.state().setup != Setup::EyeInHand) {
    throw HandEyeError(
        "next pose: look-at candidates in a taught box are for eye_in_hand; give eye_on_base a file of "
        "reachable poses");
  }
  const Eigen::Vector3d centre = model.state().anchor_T_target * target_centre;  // in the base
  const Eigen::Isometry3d camera_T_parent = model.state().parent_T_camera.inverse();
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::vector<Candidate> out;
  const double cos_tilt = std::cos(max_tilt_deg * kDegToRad);
  for (int i = 0; i < count; ++i) {
    const Eigen::Vector3d position =
        box.min() + box.sizes().cwiseProduct(Eigen::Vector3d(unit(rng), unit(rng), unit(rng)));
    const Eigen::Vector3d sight = centre - position;
    if (sight.norm() < 1e-6) continue;
    const Eigen::Vector3d z0 = sight.normalized();
    // A direction within the cone about the line of sight (uniform over its cap), then a roll about it.
    const Eigen::Vector3d helper = std::abs(z0.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
    const Eigen::Vector3d u = z0.cross(helper).normalized();
    const double tilt = std::acos(1.0 - unit(rng) * (1.0 - cos_tilt));
    const double around = (2.0 * unit(rng) - 1.0) * M_PI;
    const Eigen::Vector3d z = Eigen::AngleAxisd(around, z0) * (Eigen::AngleAxisd(tilt, u) * z0);
    const Eigen::Vector3d x = z.cross(Eigen::Vector3d::UnitZ()).norm() > 1e-6
                                  ? z.cross(Eigen::Vector3d::UnitZ()).normalized()
                                  : Eigen::Vector3d::UnitX();
    Eigen::Matrix3d R;
    R.col(0) = x;
    R.col(1) = z.cross(x);
    R.col(2) = z;
    R = Eigen::AngleAxisd((2.0 * unit(rng) - 1.0) * max_roll_deg * kDegToRad, z).toRotationMatrix() * R;
    Eigen::Isometry3d base_T_camera = Eigen::Isometry3d::Identity();
    base_T_camera.linear() = R;
    base_T_camera.translation() = position;
    Candidate c;
    c.base_T_effector = base_T_camera * camera_T_parent;
    out.push_back(c);
  }
  return out;
}

std::string describeMove(const Eigen::Isometry3d& base_T_from, const Eigen::Isometry3d& base_T_to,
                         const std::vector<double>& joints_from, const std::vector<double>& joints_to,
                         const std::vector<std::string>& joint_names, const std::vector<bool>& prismatic) {
  auto signedValue = [](double v, const char* unit) {
    return std::string(v >= 0.0 ? "+" : "") + formatFixed(v, 1) + " " + unit;
  };
  std::string out;
  if (!joints_from.empty() && joints_from.size() == joints_to.size() && joint_names.size() == joints_to.size()) {
    for (size_t k = 0; k < joints_to.size(); ++k) {
      const bool linear = k < prismatic.size() && prismatic[k];
      const double change = (joints_to[k] - joints_from[k]) * (linear ? 1000.0 : 1.0 / kDegToRad);
      if (std::abs(change) < 0.1) continue;
      out += (out.empty() ? "" : ", ") + joint_names[k] + " " + signedValue(change, linear ? "mm" : "deg");
    }
    return out.empty() ? "stay" : out;
  }
  const Eigen::Isometry3d delta = base_T_from.inverse() * base_T_to;  // in the effector's own frame
  const Eigen::Vector3d t = delta.translation() * 1000.0;
  const Eigen::Vector3d w = logSO3(delta.linear()) / kDegToRad;
  std::string moves, turns;
  for (int k = 0; k < 3; ++k) {
    const std::string axis(1, "xyz"[k]);
    if (std::abs(t(k)) >= 0.1) moves += (moves.empty() ? "" : ", ") + axis + " " + signedValue(t(k), "mm");
    if (std::abs(w(k)) >= 0.1) turns += (turns.empty() ? "about " : ", about ") + axis + " " + signedValue(w(k), "deg");
  }
  if (moves.empty() && turns.empty()) return "stay";
  return moves + (moves.empty() || turns.empty() ? "" : "; ") + turns;
}

}  // namespace handeye_ata
