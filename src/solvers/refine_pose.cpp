// Errors-in-variables maximum-likelihood refinement over absolute poses (see refine.h).
#include <ceres/ceres.h>

#include <cmath>

#include "handeye_ata/core/error.h"
#include "handeye_ata/core/se3.h"
#include "handeye_ata/solvers/ceres_pose.h"
#include "handeye_ata/solvers/pose_costs.h"
#include "handeye_ata/solvers/refine.h"

namespace handeye_ata {

namespace {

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

Matrix6d rightHandEyeCovariance(const Eigen::Isometry3d& parent_T_camera, const Eigen::Isometry3d& left_T_right,
                                const Matrix6d& cov_hand_eye, const Matrix6d& cov_cross, const Matrix6d& cov_extrinsic) {
  // right = H E with each factor perturbed as R -> exp(w) R, t -> t + dt:
  //   w_right  = w_H + R_H w_E
  //   dt_right = dt_H - [R_H t_E]_x w_H + R_H dt_E
  const Eigen::Matrix3d R_H = parent_T_camera.linear();
  Matrix6d J_H = Matrix6d::Identity(), J_E = Matrix6d::Zero();
  J_H.block<3, 3>(3, 0) = -skew(R_H * left_T_right.translation());
  J_E.block<3, 3>(0, 0) = R_H;
  J_E.block<3, 3>(3, 3) = R_H;
  const Matrix6d cross = J_H * cov_cross * J_E.transpose();
  return J_H * cov_hand_eye * J_H.transpose() + cross + cross.transpose() + J_E * cov_extrinsic * J_E.transpose();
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
  const bool stereo = !data.camera_right_T_target.empty();
  if (stereo) {
    if (data.camera_right_T_target.size() != n || !data.left_T_right) {
      throw HandEyeError("stereo pose refinement needs a right-camera pose per sample and the stereo extrinsic");
    }
    if (data.left_T_right_prior) {
      checkSigma(s.stereo_rotation_deg, "stereo_rotation_deg");
      checkSigma(s.stereo_translation_m, "stereo_translation_m");
    }
  }

  ceres_pose::Block h = ceres_pose::toBlock(parent_T_camera);
  ceres_pose::Block f = ceres_pose::toBlock(anchor_T_target ? *anchor_T_target : estimateAnchorTTarget(data, parent_T_camera));
  std::vector<ceres_pose::Block> robot(n);
  ceres_pose::Block e = ceres_pose::toBlock(
      stereo ? data.start_left_T_right.value_or(*data.left_T_right) : Eigen::Isometry3d::Identity());
  if (!data.start_base_T_effector.empty() && data.start_base_T_effector.size() != n) {
    throw HandEyeError("pose refinement: one starting robot pose per sample expected");
  }
  auto loss = [&](int size) { return ceres_pose::makeLoss(options.loss, options.loss_scale, size); };

  ceres::Problem::Options po;
  po.manifold_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  ceres::Problem problem(po);
  ceres_pose::PoseManifold manifold;
  auto* ordering = new ceres::ParameterBlockOrdering;
  for (size_t i = 0; i < n; ++i) {
    robot[i] = ceres_pose::toBlock(data.start_base_T_effector.empty() ? data.base_T_effector[i]
                                                                      : data.start_base_T_effector[i]);
    problem.AddResidualBlock(
        pose_costs::measuredPose(data.base_T_effector[i], s.robot_rotation_deg * kDegToRad, s.robot_translation_m),
        loss(6), robot[i].data());
    problem.AddResidualBlock(pose_costs::leftCamera(data.setup, data.camera_T_target[i],
                                                    s.camera_rotation_deg * kDegToRad, s.camera_translation_m),
                             loss(6), h.data(), f.data(), robot[i].data());
    if (stereo) {
      problem.AddResidualBlock(pose_costs::rightCamera(data.setup, data.camera_right_T_target[i],
                                                       s.camera_rotation_deg * kDegToRad, s.camera_translation_m),
                               loss(6), h.data(), f.data(), robot[i].data(), e.data());
    }
    problem.SetManifold(robot[i].data(), &manifold);
    ordering->AddElementToGroup(robot[i].data(), 0);  // eliminated first by the Schur complement
  }
  problem.SetManifold(h.data(), &manifold);
  problem.SetManifold(f.data(), &manifold);
  ordering->AddElementToGroup(h.data(), 1);
  ordering->AddElementToGroup(f.data(), 1);
  if (stereo) {
    if (data.left_T_right_prior) {
      // The calibrated extrinsic is a measurement of the unknown one (Eq. 26 model, right-multiplied noise).
      problem.AddResidualBlock(
          pose_costs::measuredPose(*data.left_T_right, s.stereo_rotation_deg * kDegToRad, s.stereo_translation_m),
          loss(6), e.data());
    }
    problem.SetManifold(e.data(), &manifold);
    ordering->AddElementToGroup(e.data(), 1);
  }

  ceres::Solver::Options so;
  so.linear_solver_type = ceres::DENSE_SCHUR;
  so.linear_solver_ordering.reset(ordering);
  RefineOutput out;
  const bool has_dof = ceres_pose::solveRefinement(problem, so, options.max_iterations, &out);
  out.parent_T_camera = ceres_pose::fromBlock(h);
  if (stereo) out.left_T_right = ceres_pose::fromBlock(e);
  if (options.compute_covariance && has_dof) {
    std::vector<double*> kept = {h.data(), f.data()};
    if (stereo) kept.push_back(e.data());
    const auto joint = ceres_pose::marginalCovariance(problem, kept, out.reduced_chi2);
    if (joint) {
      out.covariance = Matrix6d(joint->topLeftCorner<6, 6>());
      if (stereo) {
        out.covariance_right = rightHandEyeCovariance(out.parent_T_camera, *out.left_T_right, *out.covariance,
                                                      joint->block<6, 6>(0, 12), joint->block<6, 6>(12, 12));
      }
    }
  }
  out.anchor_T_target = ceres_pose::fromBlock(f);
  for (const auto& b : robot) out.base_T_effector.push_back(ceres_pose::fromBlock(b));
  return out;
}

}  // namespace handeye_ata
