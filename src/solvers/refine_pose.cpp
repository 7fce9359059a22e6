// Errors-in-variables maximum-likelihood refinement over absolute poses (see refine.h).
#include <ceres/ceres.h>

#include <cmath>

#include "handeye_ata/core/error.h"
#include "handeye_ata/core/se3.h"
#include "handeye_ata/solvers/ceres_pose.h"
#include "handeye_ata/solvers/refine.h"

namespace handeye_ata {

namespace {

constexpr double kDeg = M_PI / 180.0;

// Measured robot pose against its unknown true pose: base_T_effector(true)^-1 base_T_effector(measured).
struct RobotCost {
  RobotCost(const Eigen::Isometry3d& measured, double sigma_r, double sigma_t)
      : measured_(measured), sigma_r_(sigma_r), sigma_t_(sigma_t) {}

  template <typename T>
  bool operator()(const T* base_T_effector, T* residual) const {
    using P = ceres_pose::Pose<T>;
    ceres_pose::poseResidual(P::fromParameters(base_T_effector), P::fromIsometry(measured_), T(sigma_r_),
                             T(sigma_t_), residual);
    return true;
  }

  Eigen::Isometry3d measured_;
  double sigma_r_, sigma_t_;
};

// Measured camera_T_target against the prediction parent_T_camera^-1 anchor_T_parent^-1 anchor_T_target,
// where anchor_T_parent is the true robot pose (eye_in_hand) or its inverse (eye_on_base).
struct CameraCost {
  CameraCost(Setup setup, const Eigen::Isometry3d& measured, double sigma_r, double sigma_t)
      : eye_in_hand_(setup == Setup::EyeInHand), measured_(measured), sigma_r_(sigma_r), sigma_t_(sigma_t) {}

  template <typename T>
  bool operator()(const T* parent_T_camera, const T* anchor_T_target, const T* base_T_effector, T* residual) const {
    using P = ceres_pose::Pose<T>;
    const P E = P::fromParameters(base_T_effector);
    const P parent_T_anchor = eye_in_hand_ ? E.inverse() : E;
    const P predicted =
        P::fromParameters(parent_T_camera).inverse() * parent_T_anchor * P::fromParameters(anchor_T_target);
    ceres_pose::poseResidual(predicted, P::fromIsometry(measured_), T(sigma_r_), T(sigma_t_), residual);
    return true;
  }

  bool eye_in_hand_;
  Eigen::Isometry3d measured_;
  double sigma_r_, sigma_t_;
};

void checkSigma(double value, const char* name) {
  if (!(value > 0.0) || !std::isfinite(value)) {
    throw HandEyeError(std::string("pose refinement: sigma ") + name + " must be a positive number");
  }
}

}  // namespace

Eigen::Isometry3d estimateAnchorTTarget(const PoseData& data, const Eigen::Isometry3d& parent_T_camera) {
  std::vector<Eigen::Isometry3d> estimates;
  estimates.reserve(data.base_T_effector.size());
  for (size_t i = 0; i < data.base_T_effector.size(); ++i) {
    estimates.push_back(anchorTParent(data.setup, data.base_T_effector[i]) * parent_T_camera *
                        data.camera_T_target[i]);
  }
  return meanPose(estimates);
}

RefineOutput refinePose(const PoseData& data, const Eigen::Isometry3d& parent_T_camera,
                        const std::optional<Eigen::Isometry3d>& anchor_T_target, const RefineOptions& options) {
  const size_t n = data.base_T_effector.size();
  if (n < 3 || data.camera_T_target.size() != n) {
    throw HandEyeError("pose refinement needs at least 3 samples with robot and camera poses");
  }
  const NoiseSigmas& s = options.sigmas;
  checkSigma(s.robot_rotation_deg, "robot_rotation_deg");
  checkSigma(s.robot_translation_m, "robot_translation_m");
  checkSigma(s.camera_rotation_deg, "camera_rotation_deg");
  checkSigma(s.camera_translation_m, "camera_translation_m");

  ceres_pose::Block h = ceres_pose::toBlock(parent_T_camera);
  ceres_pose::Block f = ceres_pose::toBlock(anchor_T_target ? *anchor_T_target : estimateAnchorTTarget(data, parent_T_camera));
  std::vector<ceres_pose::Block> robot(n);

  ceres::Problem::Options po;
  po.manifold_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  ceres::Problem problem(po);
  ceres_pose::PoseManifold manifold;
  auto* ordering = new ceres::ParameterBlockOrdering;
  for (size_t i = 0; i < n; ++i) {
    robot[i] = ceres_pose::toBlock(data.base_T_effector[i]);
    problem.AddResidualBlock(new ceres::AutoDiffCostFunction<RobotCost, 6, 7>(new RobotCost(
                                 data.base_T_effector[i], s.robot_rotation_deg * kDeg, s.robot_translation_m)),
                             nullptr, robot[i].data());
    problem.AddResidualBlock(new ceres::AutoDiffCostFunction<CameraCost, 6, 7, 7, 7>(new CameraCost(
                                 data.setup, data.camera_T_target[i], s.camera_rotation_deg * kDeg,
                                 s.camera_translation_m)),
                             nullptr, h.data(), f.data(), robot[i].data());
    problem.SetManifold(robot[i].data(), &manifold);
    ordering->AddElementToGroup(robot[i].data(), 0);  // eliminated first by the Schur complement
  }
  problem.SetManifold(h.data(), &manifold);
  problem.SetManifold(f.data(), &manifold);
  ordering->AddElementToGroup(h.data(), 1);
  ordering->AddElementToGroup(f.data(), 1);

  ceres::Solver::Options so;
  so.linear_solver_type = ceres::DENSE_SCHUR;
  so.linear_solver_ordering.reset(ordering);
  so.max_num_iterations = options.max_iterations;
  so.function_tolerance = 1e-14;
  so.gradient_tolerance = 1e-14;
  so.parameter_tolerance = 1e-14;
  ceres::Solver::Summary summary;
  ceres::Solve(so, &problem, &summary);

  RefineOutput out;
  const int dof = summary.num_residuals_reduced - summary.num_effective_parameters_reduced;
  out.reduced_chi2 = dof > 0 ? 2.0 * summary.final_cost / dof : 0.0;
  if (options.compute_covariance && dof > 0) {
    out.covariance = ceres_pose::blockCovariance(problem, h.data(), out.reduced_chi2);
  }
  out.parent_T_camera = ceres_pose::fromBlock(h);
  out.anchor_T_target = ceres_pose::fromBlock(f);
  for (const auto& b : robot) out.base_T_effector.push_back(ceres_pose::fromBlock(b));
  out.initial_cost = summary.initial_cost;
  out.final_cost = summary.final_cost;
  out.iterations = static_cast<int>(summary.iterations.size()) - 1;
  out.converged = summary.termination_type == ceres::CONVERGENCE;
  out.report = summary.BriefReport();
  return out;
}

}  // namespace handeye_ata
