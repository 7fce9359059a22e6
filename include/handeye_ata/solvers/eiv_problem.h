// The errors-in-variables problem both absolute refinements build (refine.h): the shared unknowns
// parent_T_camera (H), anchor_T_target (F) and, with a right camera, left_T_right (E); one unknown true robot
// pose per sample; optionally numbers of the camera models (blocks of 2, pose_costs::ModelBlock), shared like H;
// residual terms whose rows belong to noise groups (core/noise.h). It solves with Ceres
// (DENSE_SCHUR, the robot poses eliminated first), estimates the groups' sigmas from its own residuals by
// variance components (variance_components.h: re-weight every group by its residual sum of squares over its
// redundancy until the factors settle) and gives the covariance of the shared unknowns; what it adds costs
// time linear in the samples.
#pragma once

#include <ceres/evaluation_callback.h>
#include <ceres/loss_function.h>
#include <ceres/problem.h>

#include <array>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "handeye_ata/core/noise.h"
#include "handeye_ata/solvers/ceres_pose.h"
#include "handeye_ata/solvers/pose_costs.h"
#include "handeye_ata/solvers/refine.h"
#include "handeye_ata/solvers/variance_components.h"

namespace handeye_ata {

class EivProblem {
 public:
  /// `callback` (optional, not owned) runs before every evaluation, e.g. to update shared predictions.
  EivProblem(size_t samples, bool stereo, ceres::EvaluationCallback* callback = nullptr);

  ceres_pose::Block& handEye() { return h_; }
  ceres_pose::Block& fixedPose() { return f_; }
  ceres_pose::Block& extrinsic() { return e_; }
  ceres_pose::Block& robot(size_t i) { return robot_[i]; }
  bool stereo() const { return stereo_; }
  size_t samples() const { return samples_; }
  /// Adds a block of the left (or right) camera model as an unknown shared by every sample, started at `value`;
  /// returns its storage (stable for the problem's life). Its prior is a term like any other (pose_costs::blockPrior).
  double* addModelBlock(bool right, pose_costs::ModelBlock block, const Eigen::Vector2d& value);
  /// The block's storage, nullptr when it is not an unknown; its first column among the shared parameters (-1).
  const double* modelBlock(bool right, pose_costs::ModelBlock block) const;
  int modelColumn(bool right, pose_costs::ModelBlock block) const;
  /// The shared parameters' count on their tangents: H, F (and E), then the model blocks in the order added.
  int sharedParameters() const;
  ceres::Problem& ceresProblem() { return *problem_; }

  /// 1 / sigma of a group in the solver's units (rad, m, a factor, px): the costs keep this pointer.
  const double* scale(NoiseGroup group) const { return &scale_[static_cast<size_t>(group)]; }
  /// The same for every group, indexed by NoiseGroup (pose_costs::pnpWhitening).
  const double* scales() const { return scale_.data(); }
  void setSigmas(const NoiseSigmas& sigmas);
  const NoiseSigmas& sigmas() const { return sigmas_; }

  /// A residual term of `sample` (-1: one on the shared unknowns only), over `blocks` (pointers to the
  /// blocks above). The problem owns the cost and the loss (nullptr: least squares).
  void add(int sample, pose_costs::TangentCost* cost, ceres::LossFunction* loss, const std::vector<double*>& blocks);

  /// Runs Ceres from the current values; fills the summary fields of `out` (the first call sets the initial
  /// cost, later ones add their iterations). Returns whether there are more residuals than parameters.
  bool solve(int max_iterations, RefineOutput* out);

  /// The statistics of the whitened problem at the current values (variance_components.h); shared
  /// parameters in the order H, F, E (6 columns each).
  vce::Statistics statistics(bool helmert, vce::Step* step = nullptr) const;
  /// Moves every unknown by a step on its tangent (R -> exp(w) R, t -> t + dt).
  void applyStep(const vce::Step& step);

  /// Solves, then (unless options.noise.mode is fixed) estimates the sigmas of every group present by
  /// variance components with `prior` as the prior, re-solving after each update; finally the covariance of
  /// H (and of the right hand-eye transform) into `out`, with out->sigmas and out->noise. The problem's
  /// sigmas (setSigmas) are the starting point. Plain camera poses are estimated in PnP's terms, each pair of
  /// groups (about the normal and in-plane, along the optical axis and across it) merged into one component where
  /// the data do not tell its halves apart (NoiseEstimationOptions::camera_model).
  void solveAndEstimate(const RefineOptions& options, const NoiseSigmas& prior, RefineOutput* out);

 private:
  struct Term {
    int sample;
    const pose_costs::TangentCost* cost;
    const ceres::LossFunction* loss;
    std::vector<double*> blocks;
  };
  void blocksOf(int sample, std::vector<vce::Block>* out) const;
  // One variance-component update of the sigmas; returns the largest change of a log-variance.
  double scoringStep(const vce::Statistics& st, const NoiseEstimationOptions& options, const NoiseSigmas& prior);
  // Variance-component iterations until the factors settle or the cap; returns the iterations run.
  int iterateEstimate(const NoiseEstimationOptions& options, const NoiseSigmas& prior, int max_iterations,
                      bool* converged);
  // The components present (their leading groups) and the covariance of their variance factors, 2 F^-1.
  struct ComponentInformation {
    std::vector<int> leaders;
    Eigen::MatrixXd covariance;
  };
  ComponentInformation componentInformation(const vce::Statistics& st) const;
  // Merges each pair of plain camera groups the data do not tell apart; returns whether any was merged.
  bool mergeInseparableCameraGroups(const RefineOptions& options, const NoiseSigmas& prior);
  void mergeComponent(NoiseGroup group, NoiseGroup into, const NoiseSigmas& prior, const vce::Statistics& st);
  NoiseEstimate report(const vce::Statistics& st, const RefineOptions& options, const NoiseSigmas& prior) const;

  size_t samples_;
  bool stereo_;
  ceres_pose::Block h_{}, f_{}, e_{};
  std::vector<ceres_pose::Block> robot_;
  static constexpr int kModelSlots = 2 * pose_costs::kModelBlocks;  // left then right camera
  std::array<std::array<double, 2>, kModelSlots> model_{};
  std::array<int, kModelSlots> model_column_{};  // -1: not an unknown
  int shared_ = 0;
  // The tangent column of a shared block (-1 for a sample's robot pose) and its width.
  int columnOf(const double* block, int* width) const;
  std::array<double, kNoiseGroups> scale_{};
  NoiseSigmas sigmas_;
  // Each group's component: the group whose variance factor it shares (itself when it is estimated alone).
  std::array<int, kNoiseGroups> component_{};
  std::array<std::string, kNoiseGroups> merge_note_;  // why a group was merged, per group
  std::vector<std::string> merge_notes_;              // the same in plain language, for NoiseEstimate::notes
  ceres_pose::PoseManifold manifold_;
  std::unique_ptr<ceres::Problem> problem_;
  std::vector<Term> terms_;
  std::vector<std::vector<size_t>> terms_of_sample_;  // index into terms_, per sample; shared ones at the end
  ceres::EvaluationCallback* callback_ = nullptr;
  bool solved_ = false;
};

/// Building blocks both refinements use.
namespace eiv {

/// Whitening of a pose term by the sigmas of two groups.
pose_costs::Whitening groupWhitening(const EivProblem& problem, NoiseGroup rotation, NoiseGroup translation);
/// Whitening of a camera pose term: by its own covariance when it has one, else by the camera sigmas in PnP's
/// terms on the axes of the `measured` pose (pose_costs::pnpWhitening).
pose_costs::Whitening cameraWhitening(const EivProblem& problem, const Eigen::Isometry3d& measured,
                                      const std::optional<Matrix6d>& covariance);
/// Throws HandEyeError naming the first sigma that is not a positive number ("CONTEXT: sigma NAME must be ...").
void checkSigmas(const NoiseSigmas& sigmas, bool stereo_prior, const std::string& context = "refinement");
/// One measured-robot-pose term per sample, each robot block started at `start` (the measured poses when empty).
void addRobotTerms(EivProblem* problem, const std::vector<Eigen::Isometry3d>& base_T_effector,
                   const std::vector<Eigen::Isometry3d>& start, const RefineOptions& options);
/// The calibrated stereo extrinsic as a measurement of the unknown one.
void addStereoPrior(EivProblem* problem, const Eigen::Isometry3d& left_T_right, const RefineOptions& options);
/// The solved unknowns into `out`.
RefineOutput collectOutput(EivProblem& problem, RefineOutput out);
/// What both refinements end with once their terms are in: the stereo extrinsic's prior (when `prior_left_T_right`
/// is set), the solve with the noise estimate from the start sigmas, and the solved unknowns.
RefineOutput solveWithNoise(EivProblem* problem, const std::optional<Eigen::Isometry3d>& prior_left_T_right,
                            const RefineOptions& options);

}  // namespace eiv
}  // namespace handeye_ata
