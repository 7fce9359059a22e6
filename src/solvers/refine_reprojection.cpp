// The image-level maximum likelihood: every detected corner against its predicted pixel (see refine.h).
#include <ceres/evaluation_callback.h>

#include <algorithm>
#include <cmath>

#include "handeye_ata/core/error.h"
#include "handeye_ata/core/se3.h"
#include "handeye_ata/solvers/ceres_pose.h"
#include "handeye_ata/solvers/eiv_problem.h"
#include "handeye_ata/solvers/pose_costs.h"
#include "handeye_ata/solvers/refine.h"

namespace handeye_ata {

namespace {

// Every sample's predicted camera poses and their derivatives, computed once per evaluation point for all
// of its corners (Ceres calls this before evaluating the costs, with the parameter blocks at that point).
class Predictions : public ceres::EvaluationCallback {
 public:
  Predictions(Setup setup, size_t samples) : setup_(setup), left(samples), right(samples) {}
  void attach(EivProblem* problem) { problem_ = problem; }
  void PrepareForEvaluation(bool, bool) override {
    const Eigen::Isometry3d H = ceres_pose::fromBlock(problem_->handEye());
    const Eigen::Isometry3d F = ceres_pose::fromBlock(problem_->fixedPose());
    const Eigen::Isometry3d E = ceres_pose::fromBlock(problem_->extrinsic());
    for (size_t i = 0; i < left.size(); ++i) {
      const Eigen::Isometry3d B = ceres_pose::fromBlock(problem_->robot(i));
      left[i] = pose_costs::predictCamera(setup_, H, F, B, nullptr);
      if (problem_->stereo()) right[i] = pose_costs::predictCamera(setup_, H, F, B, &E);
    }
  }

 private:
  Setup setup_;
  EivProblem* problem_ = nullptr;

 public:
  std::vector<pose_costs::Prediction> left, right;
};

void checkData(const ReprojectionData& d) {
  const size_t n = d.base_T_effector.size();
  if (n < 3) throw HandEyeError("reprojection refinement needs at least 3 samples");
  if (d.corners.size() != n || d.points.size() != n) {
    throw HandEyeError("reprojection refinement: one corner list and its target points per sample expected");
  }
  for (size_t i = 0; i < n; ++i) {
    if (d.corners[i].empty() || d.corners[i].size() != d.points[i].size()) {
      throw HandEyeError("reprojection refinement: sample " + std::to_string(i) + " has " +
                         std::to_string(d.corners[i].size()) + " corners for " + std::to_string(d.points[i].size()) +
                         " target points");
    }
  }
  if (!d.left_T_right) return;
  if (d.corners_right.size() != n || d.points_right.size() != n || d.camera_right_T_target.size() != n) {
    throw HandEyeError(
        "stereo reprojection refinement: right corners, their points and right camera poses per sample "
        "expected");
  }
  for (size_t i = 0; i < n; ++i) {
    if (!d.corners_right[i].empty() && (!d.camera_right || d.corners_right[i].size() != d.points_right[i].size())) {
      throw HandEyeError("stereo reprojection refinement: sample " + std::to_string(i) +
                         "'s right corners need the right camera model and one target point each");
    }
  }
}

// The blocks of one camera's model the options estimate, added to the problem with their priors at the file's
// values; what the corner costs of that camera project with.
pose_costs::CornerModel addModelBlocks(EivProblem* problem, const CameraModel& camera, bool right,
                                       const CameraModelPriors& priors) {
  pose_costs::CornerModel m{intrinsicsOf(camera)};
  if (!priors.estimate || !priors.any()) return m;
  const Eigen::Vector2d sigma[pose_costs::kModelBlocks] = {
      priors.focal_fraction * Eigen::Vector2d(m.fixed.fx, m.fixed.fy),
      Eigen::Vector2d::Constant(priors.principal_point_px), Eigen::Vector2d::Constant(priors.radial)};
  for (int b = 0; b < pose_costs::kModelBlocks; ++b) {
    if (!(sigma[b].minCoeff() > 0.0)) continue;
    const auto block = static_cast<pose_costs::ModelBlock>(b);
    const Eigen::Vector2d value = pose_costs::modelBlockOf(m.fixed, block);
    double* storage = problem->addModelBlock(right, block, value);
    problem->add(-1, pose_costs::blockPrior(value, sigma[b]), nullptr, {storage});
    m.estimated[static_cast<size_t>(b)] = true;
  }
  return m;
}

// The pose blocks of a corner followed by its camera's estimated model blocks.
std::vector<double*> cornerBlocks(EivProblem& problem, std::vector<double*> blocks, bool right) {
  for (int b = 0; b < pose_costs::kModelBlocks; ++b) {
    const double* block = problem.modelBlock(right, static_cast<pose_costs::ModelBlock>(b));
    if (block) blocks.push_back(const_cast<double*>(block));
  }
  return blocks;
}

// The camera model at the solution, with the 1-sigma of its numbers from the shared covariance.
std::optional<EstimatedCamera> estimatedCamera(const EivProblem& problem, const pose_costs::CornerModel& m,
                                               const CameraModel& camera, bool right, const RefineOutput& out) {
  if (std::none_of(m.estimated.begin(), m.estimated.end(), [](bool e) { return e; })) return std::nullopt;
  Intrinsics in = m.fixed;
  EstimatedCamera e;
  Eigen::Matrix<double, 6, 1> sigma = Eigen::Matrix<double, 6, 1>::Zero();
  for (int b = 0; b < pose_costs::kModelBlocks; ++b) {
    const auto block = static_cast<pose_costs::ModelBlock>(b);
    if (!problem.modelBlock(right, block)) continue;
    pose_costs::setModelBlock(block, problem.modelBlock(right, block), &in);
    const int column = problem.modelColumn(right, block);
    if (out.shared_covariance.rows() >= column + 2) {
      for (int a = 0; a < 2; ++a) {
        sigma(2 * b + a) = std::sqrt(std::max(0.0, out.shared_covariance(column + a, column + a)));
      }
    }
  }
  e.model = withIntrinsics(camera, in);
  if (out.shared_covariance.size() > 0) e.sigma = sigma;
  return e;
}

}  // namespace

RefineOutput refineReprojection(const ReprojectionData& data, const Eigen::Isometry3d& parent_T_camera,
                                const Eigen::Isometry3d& anchor_T_target, const RefineOptions& options) {
  checkData(data);
  const CameraModelPriors& priors = options.camera_model;
  for (const double width : {priors.focal_fraction, priors.principal_point_px, priors.radial}) {
    if (priors.estimate && !(width >= 0.0 && std::isfinite(width))) {
      throw HandEyeError("reprojection refinement: camera model prior widths must be 0 or positive numbers, got " +
                         std::to_string(width));
    }
  }
  const size_t n = data.base_T_effector.size();
  const bool stereo = data.left_T_right.has_value();
  eiv::checkSigmas(options.sigmas, stereo && data.left_T_right_prior);

  Predictions predictions(data.setup, n);
  EivProblem problem(n, stereo, &predictions);
  predictions.attach(&problem);
  problem.handEye() = ceres_pose::toBlock(parent_T_camera);
  problem.fixedPose() = ceres_pose::toBlock(anchor_T_target);
  if (stereo) problem.extrinsic() = ceres_pose::toBlock(data.start_left_T_right.value_or(*data.left_T_right));
  eiv::addRobotTerms(&problem, data.base_T_effector, data.start_base_T_effector, options);
  const double* pixel_scale = problem.scale(NoiseGroup::Pixel);
  const pose_costs::CornerModel left_model = addModelBlocks(&problem, data.camera, false, options.camera_model);
  const bool right_corners =
      stereo && data.camera_right &&
      std::any_of(data.corners_right.begin(), data.corners_right.end(), [](const auto& c) { return !c.empty(); });
  const pose_costs::CornerModel right_model =
      right_corners ? addModelBlocks(&problem, *data.camera_right, true, options.camera_model)
                    : pose_costs::CornerModel();
  auto loss = [&]() { return ceres_pose::makeLoss(options.pixel_loss, options.pixel_loss_scale, 2); };
  for (size_t i = 0; i < n; ++i) {
    const std::vector<double*> left = {problem.handEye().data(), problem.fixedPose().data(), problem.robot(i).data()};
    const std::vector<double*> left_corner = cornerBlocks(problem, left, false);
    for (size_t k = 0; k < data.corners[i].size(); ++k) {
      problem.add(static_cast<int>(i),
                  pose_costs::corner(left_model, data.points[i][k], data.corners[i][k], &predictions.left[i], false,
                                     pixel_scale),
                  loss(), left_corner);
    }
    if (!stereo) continue;
    std::vector<double*> right = left;
    right.push_back(problem.extrinsic().data());
    if (data.corners_right[i].empty()) {
      const auto covariance =
          data.camera_right_covariance.empty() ? std::optional<Matrix6d>() : data.camera_right_covariance[i];
      problem.add(static_cast<int>(i),
                  pose_costs::rightCamera(data.setup, data.camera_right_T_target[i],
                                          eiv::cameraWhitening(problem, data.camera_right_T_target[i], covariance)),
                  ceres_pose::makeLoss(options.loss, options.loss_scale, 6), right);
      continue;
    }
    const std::vector<double*> right_corner = cornerBlocks(problem, right, true);
    for (size_t k = 0; k < data.corners_right[i].size(); ++k) {
      problem.add(static_cast<int>(i),
                  pose_costs::corner(right_model, data.points_right[i][k], data.corners_right[i][k],
                                     &predictions.right[i], true, pixel_scale),
                  loss(), right_corner);
    }
  }
  RefineOutput out =
      eiv::solveWithNoise(&problem, stereo && data.left_T_right_prior ? data.left_T_right : std::nullopt, options);
  out.camera = estimatedCamera(problem, left_model, data.camera, false, out);
  if (right_corners) out.camera_right = estimatedCamera(problem, right_model, *data.camera_right, true, out);
  return out;
}

}  // namespace handeye_ata
