// Eq. 18 refinement over the motions.
#include <ceres/ceres.h>

#include "handeye_ata/solvers/ceres_pose.h"
#include "handeye_ata/solvers/common.h"
#include "handeye_ata/solvers/refine.h"

namespace handeye_ata {

namespace {

// One motion's term of Eq. 18: (A X)^-1 X B - I4, the 3x4 block, translation column over the length scale.
// With X = parent_T_camera^-1 = H^-1:  (A H^-1)^-1 H^-1 B = H A^-1 H^-1 B.
struct MotionCost {
  MotionCost(const Eigen::Isometry3d& A, const Eigen::Isometry3d& B, double scale) : A_(A), B_(B), scale_(scale) {}

  template <typename T>
  bool operator()(const T* parent_T_camera, T* residual) const {
    using P = ceres_pose::Pose<T>;
    const P H = P::fromParameters(parent_T_camera);
    const P E = H * P::fromIsometry(A_).inverse() * H.inverse() * P::fromIsometry(B_);
    const Eigen::Matrix<T, 3, 3> R = E.q.normalized().toRotationMatrix();
    for (int r = 0; r < 3; ++r) {
      for (int c = 0; c < 3; ++c) residual[3 * r + c] = R(r, c) - (r == c ? T(1) : T(0));
      residual[9 + r] = E.t[r] / T(scale_);
    }
    return true;
  }

  Eigen::Isometry3d A_, B_;
  double scale_;
};

}  // namespace

RefineOutput refineMotion(const std::vector<Motion>& motions, const Eigen::Isometry3d& parent_T_camera,
                          const RefineOptions& options) {
  requireMotions(motions, "motion refinement");
  const double scale = motionLengthScale(motions);
  ceres_pose::Block h = ceres_pose::toBlock(parent_T_camera);
  // Eq. 18 has no noise model: the robust loss's unit is the median block residual at the start.
  double unit = 1.0;
  if (options.loss != RobustLoss::None) {
    std::vector<double> norms;
    for (const auto& m : motions) {
      double r[12];
      MotionCost(m.A, m.B, scale)(h.data(), r);
      norms.push_back(Eigen::Map<Eigen::Matrix<double, 12, 1>>(r).norm() / std::sqrt(12.0));
    }
    unit = std::max(median(norms), 1e-12);
  }
  ceres::Problem problem;
  for (const auto& m : motions) {
    problem.AddResidualBlock(new ceres::AutoDiffCostFunction<MotionCost, 12, 7>(new MotionCost(m.A, m.B, scale)),
                             ceres_pose::makeLoss(options.loss, options.loss_scale * unit, 12), h.data());
  }
  problem.SetManifold(h.data(), new ceres_pose::PoseManifold);

  ceres::Solver::Options so;
  so.linear_solver_type = ceres::DENSE_QR;
  RefineOutput out;
  // Eq. 18 has no noise model, so the covariance is meaningful only through the reduced chi-square.
  if (ceres_pose::solveRefinement(problem, so, options.max_iterations, &out) && options.compute_covariance) {
    const auto c = ceres_pose::marginalCovariance(problem, {h.data()}, out.reduced_chi2);
    if (c) out.covariance = Matrix6d(*c);
  }
  out.parent_T_camera = ceres_pose::fromBlock(h);
  return out;
}

}  // namespace handeye_ata
