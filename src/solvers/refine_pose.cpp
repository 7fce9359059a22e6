// Errors-in-variables maximum-likelihood refinement over absolute poses (see refine.h).
#include <ceres/ceres.h>

#include <cmath>

#include "handeye_ata/core/error.h"
#include "handeye_ata/core/se3.h"
#include "handeye_ata/solvers/ceres_pose.h"
#include "handeye_ata/solvers/eiv_problem.h"
#include "handeye_ata/solvers/pose_costs.h"
#include "handeye_ata/solvers/refine.h"

namespace handeye_ata {

Eigen::Isometry3d estimateAnchorTTarget(const PoseData& data, const Eigen::Isometry3d& parent_T_camera) {
  std::vector<Eigen::Isometry3d> estimates;
  estimates.reserve(data.base_T_effector.size());
  for (size_t i = 0; i < data.base_T_effector.size(); ++i) {
    estimates.push_back(anchorTParent(data.setup, data.base_T_effector[i]) * parent_T_camera * data.camera_T_target[i]);
  }
  return meanPose(estimates);
}

Matrix6d rightHandEyeCovariance(const Eigen::Isometry3d& parent_T_camera, const Eigen::Isometry3d& left_T_right,
                                const Matrix6d& cov_hand_eye, const Matrix6d& cov_cross,
                                const Matrix6d& cov_extrinsic) {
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
  const bool stereo = !data.camera_right_T_target.empty();
  if (stereo && (data.camera_right_T_target.size() != n || !data.left_T_right)) {
    throw HandEyeError("stereo pose refinement needs a right-camera pose per sample and the stereo extrinsic");
  }
  for (const auto* c : {&data.camera_covariance, &data.camera_right_covariance}) {
    if (!c->empty() && c->size() != n)
      throw HandEyeError("pose refinement: one camera covariance entry per sample expected");
  }
  eiv::checkSigmas(options.sigmas, stereo && data.left_T_right_prior);

  EivProblem problem(n, stereo);
  problem.handEye() = ceres_pose::toBlock(parent_T_camera);
  problem.fixedPose() =
      ceres_pose::toBlock(anchor_T_target ? *anchor_T_target : estimateAnchorTTarget(data, parent_T_camera));
  if (stereo) problem.extrinsic() = ceres_pose::toBlock(data.start_left_T_right.value_or(*data.left_T_right));
  eiv::addRobotTerms(&problem, data.base_T_effector, data.start_base_T_effector, options);
  auto covariance = [](const std::vector<std::optional<Matrix6d>>& list, size_t i) {
    return list.empty() ? std::optional<Matrix6d>() : list[i];
  };
  for (size_t i = 0; i < n; ++i) {
    double* robot = problem.robot(i).data();
    problem.add(static_cast<int>(i),
                pose_costs::leftCamera(
                    data.setup, data.camera_T_target[i],
                    eiv::cameraWhitening(problem, data.camera_T_target[i], covariance(data.camera_covariance, i))),
                ceres_pose::makeLoss(options.loss, options.loss_scale, 6),
                {problem.handEye().data(), problem.fixedPose().data(), robot});
    if (stereo) {
      problem.add(static_cast<int>(i),
                  pose_costs::rightCamera(data.setup, data.camera_right_T_target[i],
                                          eiv::cameraWhitening(problem, data.camera_right_T_target[i],
                                                               covariance(data.camera_right_covariance, i))),
                  ceres_pose::makeLoss(options.loss, options.loss_scale, 6),
                  {problem.handEye().data(), problem.fixedPose().data(), robot, problem.extrinsic().data()});
    }
  }
  return eiv::solveWithNoise(&problem, stereo && data.left_T_right_prior ? data.left_T_right : std::nullopt, options);
}

}  // namespace handeye_ata
