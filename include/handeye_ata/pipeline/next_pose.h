// The next-best pose: where one more sample would shrink the hand-eye covariance most.
//
// The information of the samples is that of the pose refinement's errors-in-variables model (refine.h, its cost
// functions pose_costs.h) linearised at the current estimate: per sample, the robot pose term and the camera term(s)
// give Jacobians on the shared unknowns s = (parent_T_camera H, anchor_T_target F[, left_T_right E]) and on the
// sample's own true robot pose b; eliminating b (Schur complement) leaves the sample's information on s,
//   L_i = J_s^T J_s - J_s^T J_b (J_b^T J_b)^-1 J_b^T J_s,
// and the samples' sum (plus the stereo extrinsic's prior) is the information the refinement's covariance inverts.
// A candidate robot pose adds the L of a sample taken there, its camera poses predicted from the estimate
// (camera_T_target = H^-1 anchor_T_parent^-1 F). The hand-eye covariance after it is the H block of
// scale * (L + L_candidate)^-1, with `scale` the result's reduced chi-square, as the refinement scales its own.
// Before a calibration the estimate is a guess and a prior on H (prior_*) stands in for the missing samples.
//
// Revisits. A pose's error is not independent of its last visit: a real arm repeats its kinematic error at a pose
// (within its repeatability) and the camera its view-dependent bias. A fraction rho (revisit_correlation) of each
// sample's error variance is taken as shared by every visit of one pose, so that the mean of m visits has the variance
// of one visit times (rho + (1 - rho) / m), and the m samples of one pose carry
//   L_pose = mean(L_i) / (rho + (1 - rho) / m)
// (m L_i for independent visits, rho = 0; one visit's L however many, rho = 1). Samples are one pose when both their
// rotation and translation are within repeat_rotation_deg / repeat_translation_mm of the pose's first sample. A
// candidate adds what that model says: a new pose its full L, a revisit the increase of the factor
// 1 / (rho + (1 - rho) / (m + 1)) - 1 / (rho + (1 - rho) / m) (small), and a candidate near a taken pose a blend of the
// two weighted by exp(-d^2 / 2), d its distance to that pose in units of the repeatability. The calibration estimates
// rho from the revisits where there are enough (estimateRevisitCorrelation), and the advisor scores a calibrated
// design with the same rho (withRevisitModel).
//
// Criteria on that 6x6 covariance C, in the units of the goal W = diag(1/goal_rotation x3, 1/goal_translation x3):
//   a_optimal: trace(W C W) (the summed variances, rotation against translation weighted by the goal);
//   d_optimal: log det C (the volume of the uncertainty; independent of the weighting).
//   balanced: the relative drops of the rotation part and of the translation part averaged,
//     (sqrt(trace C_rot / trace C_rot_now) + sqrt(trace C_trans / trace C_trans_now)) / 2, so that translation drives
//     the choice as much as rotation whatever their units and however far either is from its goal.
// Each is reported as an equivalent 1-sigma in goal units (sqrt(trace / 6), or det^(1/12); balanced as a_optimal),
// and the gain of a pose is the relative drop of that figure.
//
// Frames: covariances are [rotation vector (rad); translation (m)] on the parent frame's axes (refine.h).
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include "handeye_ata/core/noise.h"
#include "handeye_ata/core/types.h"
#include "handeye_ata/core/visibility.h"
#include "handeye_ata/core/workspace.h"
#include "handeye_ata/pipeline/calibration.h"
#include "handeye_ata/solvers/pose_costs.h"

namespace handeye_ata {

enum class DesignCriterion { AOptimal, DOptimal, Balanced };
std::string toString(DesignCriterion criterion);
/// Parses "a_optimal" / "d_optimal" / "balanced"; throws HandEyeError naming the value otherwise.
DesignCriterion parseDesignCriterion(const std::string& text);

struct NextPoseOptions {
  DesignCriterion criterion = DesignCriterion::AOptimal;
  double goal_rotation_deg = 0.05;  // the 1-sigma per axis to reach; also the weights of a_optimal
  double goal_translation_mm = 0.1;
  double prior_rotation_deg = 10.0;  // before a calibration: 1-sigma of the guessed hand-eye transform
  double prior_translation_mm = 20.0;
  double min_gain = 0.02;  // a best pose that lowers the equivalent 1-sigma less than this: enough samples
  ViewLimits view;
  // A pose where no sample could be taken (the target was not seen where the estimate put it) is not suggested again,
  // nor any candidate this close to it (both the rotation and the translation of the effector within).
  double avoid_rotation_deg = 3.0;
  double avoid_translation_mm = 3.0;
  // The fraction of a sample's error variance that a revisit of its pose repeats (0..1; see the header), and the
  // robot's repeatability: poses closer than both are one pose (the node takes them from the solver's revisits).
  double revisit_correlation = 0.8;
  double repeat_rotation_deg = 0.5;
  double repeat_translation_mm = 0.5;
};

/// The poses the samples were taken at, counted as the information model counts them: a sample within
/// repeat_rotation_deg and repeat_translation_mm of an earlier pose's first sample is a revisit of it.
/// Returns, per distinct pose, the indices of its samples (in `base_T_effector` order).
std::vector<std::vector<int>> groupRevisits(const std::vector<Eigen::Isometry3d>& base_T_effector,
                                            double repeat_rotation_deg, double repeat_translation_mm);
/// The number of distinct poses of a sample set (groupRevisits).
int distinctPoses(const std::vector<Sample>& samples, double repeat_rotation_deg, double repeat_translation_mm);

/// The revisit correlation the samples show, where they allow it: each sample's target pose implied by the estimate,
/// e_i = rightError(anchor_T_target, anchor_T_parent_i H camera_T_target_i), scatters about its pose's mean by the
/// independent part of the error only, so rho = 1 - (pooled within-pose variance) / (variance over all samples), for
/// the rotation and the translation part apart and averaged, clipped to 0..1. nullopt with fewer than
/// `min_revisits` revisits (samples beyond the first of their pose) or fewer than 6 samples.
std::optional<double> estimateRevisitCorrelation(Setup setup, const std::vector<Sample>& samples,
                                                 const Eigen::Isometry3d& parent_T_camera,
                                                 const Eigen::Isometry3d& anchor_T_target, double repeat_rotation_deg,
                                                 double repeat_translation_mm, int min_revisits = 3);

/// Where the information is linearised, and what it is the information of.
struct DesignState {
  Setup setup = Setup::EyeInHand;
  Eigen::Isometry3d parent_T_camera = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d anchor_T_target = Eigen::Isometry3d::Identity();
  std::optional<Eigen::Isometry3d> left_T_right;  // stereo when set
  bool extrinsic_prior = true;                    // the extrinsic is a calibrated measurement (else free)
  NoiseSigmas sigmas;
  double scale = 1.0;           // the covariance's factor (the result's reduced chi-square)
  bool from_result = false;     // false: a guess, with the prior on H
  std::vector<Sample> samples;  // the samples whose information is counted
};

/// The state of a calibration result: its estimate, sigmas and scale, the samples it used plus those taken after it
/// (indices from result.samples_total on).
DesignState designStateFromResult(const SampleSet& set, const CalibrationResult& result);

/// The state before a calibration: every sample, the guessed hand-eye transform, the target placed by the samples'
/// mean implied pose. Throws HandEyeError when there is no sample yet (nothing tells where the target is).
DesignState designStateFromGuess(const SampleSet& set, const Eigen::Isometry3d& parent_T_camera_guess,
                                 const NoiseSigmas& sigmas, bool stereo);

/// The revisit model of a design: `options` with the repeatability of `revisits` and its correlation, or, when
/// `estimate` and the design's samples hold enough revisits, the correlation they show (estimateRevisitCorrelation,
/// which needs the design to be a calibration's: the implied target poses scatter by the noise only there).
/// `estimated`, when given, says which was used. The calibration's covariance and the advisor both take it.
NextPoseOptions withRevisitModel(NextPoseOptions options, const DesignState& state, const RevisitOptions& revisits,
                                 bool estimate, bool* estimated = nullptr);

class InformationModel {
 public:
  InformationModel(DesignState state, const NextPoseOptions& options);

  const DesignState& state() const { return state_; }
  const NextPoseOptions& options() const { return options_; }
  /// The information of the samples (and priors) on the shared unknowns (H, F[, E]), 6 columns each.
  const Eigen::MatrixXd& information() const { return information_; }
  /// What one more sample at base_T_effector would add, its camera poses predicted from the estimate, as a visit of a
  /// new pose (independent of every sample).
  Eigen::MatrixXd sampleInformation(const Eigen::Isometry3d& base_T_effector) const;
  /// The factor of sampleInformation() a sample there is worth under the revisit model (see the header): 1 far from
  /// every taken pose, small at a revisit.
  double revisitWeight(const Eigen::Isometry3d& base_T_effector) const;
  /// sampleInformation() times revisitWeight(): what the candidate is scored by.
  Eigen::MatrixXd candidateInformation(const Eigen::Isometry3d& base_T_effector) const;
  /// The distinct poses of the samples counted (groupRevisits).
  int distinctPoses() const { return static_cast<int>(groups_.size()); }
  /// The hand-eye covariance (scaled) of the refinement, which weighs every sample as independent, under the revisit
  /// model: the sandwich A^-1 B A^-1 (H block) with A the samples' information as independent (sum of L_i, plus the
  /// priors) and B the covariance of the score under the model, sum over poses of (1 + rho (m - 1)) sum_i L_i plus the
  /// priors (the m visits of one pose taken with the same Jacobians). Equal to the refinement's own covariance when
  /// no pose is visited twice or rho = 0.
  Matrix6d equalWeightCovariance() const;
  /// handEyeCovariance() of the samples' information as independent (every visit a new pose), plus the priors.
  Matrix6d independentCovariance() const;
  /// The hand-eye covariance (scaled) of an information matrix of the shared unknowns.
  Matrix6d handEyeCovariance(const Eigen::MatrixXd& information) const;
  /// The criterion's equivalent 1-sigma in goal units (see the header).
  double equivalentSigma(const Matrix6d& covariance) const;
  /// What the candidates are ranked by (lower is better): equivalentSigma(), or for balanced the mean relative
  /// 1-sigma of the rotation and translation parts against `now`.
  double choiceScore(const Matrix6d& covariance, const Matrix6d& now) const;
  /// The camera (right = the right camera) pose of the target predicted at a robot pose.
  Eigen::Isometry3d predictedCameraTTarget(const Eigen::Isometry3d& base_T_effector, bool right) const;

 private:
  Eigen::MatrixXd information(const Sample& sample) const;
  pose_costs::Whitening whitening(NoiseGroup rotation, NoiseGroup translation) const;
  pose_costs::Whitening cameraWhitening(const Eigen::Isometry3d& measured,
                                        const std::optional<Matrix6d>& covariance) const;

  DesignState state_;
  NextPoseOptions options_;
  int shared_ = 12;
  std::array<double, kNoiseGroups> scale_{};  // 1 / sigma per group (rad, m, a factor), as the refinement's
  std::optional<Matrix6d> mean_camera_covariance_, mean_camera_right_covariance_;
  Eigen::MatrixXd information_;
  Eigen::MatrixXd priors_;                          // the part of information_ that is not the samples'
  std::vector<std::vector<int>> groups_;            // the samples of each distinct pose
  std::vector<Eigen::MatrixXd> group_information_;  // per distinct pose, the sum of its samples' L_i
};

/// The cameras a candidate must keep the target in view of (the right one when stereo), and the target.
struct ViewModel {
  CameraModel left;
  std::optional<CameraModel> right;
  TargetOutline target;
};

struct Suggestion {
  int index = -1;  // into the candidates
  Candidate candidate;
  int candidates = 0;         // scored
  int in_view = 0;            // of them, those with the target in view (all when no view model is given)
  int avoided = 0;            // of them, those left out near a pose where no sample could be taken
  int distinct_poses = 0;     // of the samples counted (groupRevisits)
  bool revisit = false;       // the suggested pose is within the repeatability of a taken one
  double revisit_weight = 1;  // the information of a sample there against a new pose's (revisitWeight)
  Matrix6d covariance_now = Matrix6d::Zero(), covariance_after = Matrix6d::Zero();
  Eigen::Vector3d sigma_rotation_deg_now = Eigen::Vector3d::Zero(), sigma_rotation_deg_after = Eigen::Vector3d::Zero();
  Eigen::Vector3d sigma_translation_mm_now = Eigen::Vector3d::Zero(),
                  sigma_translation_mm_after = Eigen::Vector3d::Zero();
  double equivalent_sigma_now = 0.0, equivalent_sigma_after = 0.0;  // in goal units
  double gain = 0.0;                                                // 1 - after / now
  bool goal_reached = false;                                        // now: every axis within the goal
  bool more_samples_help = false;                                   // goal not reached and gain >= min_gain
  bool from_result = false;                                         // the estimate is a calibration's (else the guess)
};

/// Scores every candidate (those with the target out of view of a camera, and those near a pose of `avoid`, where no
/// sample could be taken, are skipped) and returns the best. Before a calibration the target must stay in view with
/// the guess moved by its prior 1-sigma (prior_*) along each of its 6 axes, the guess being only a guess. Throws
/// HandEyeError when there is no candidate, or none is left (saying how many were tried and why they were left out).
Suggestion suggestNextPose(const InformationModel& model, const std::vector<Candidate>& candidates,
                           const std::optional<ViewModel>& view,
                           const std::vector<Eigen::Isometry3d>& avoid = std::vector<Eigen::Isometry3d>());

/// Candidates for an eye-in-hand camera in a taught box: effector positions uniform in the box, the camera's optical
/// axis towards the target centre within `max_tilt_deg`, turned about it uniformly within +-max_roll_deg.
std::vector<Candidate> sampleLookAtCandidates(const InformationModel& model, const Eigen::AlignedBox3d& box,
                                              const Eigen::Vector3d& target_centre, int count, double max_tilt_deg,
                                              double max_roll_deg, std::mt19937_64& rng);

/// A move a person can follow: with joints, the change of each joint that moves ("roll +30.0 deg, pitch -8.0 deg",
/// names from `joint_names`, angles in deg, lengths in mm; prismatic joints are those named in `prismatic`); without,
/// the effector's translation and rotation in its own frame ("x +12.0 mm, z -3.0 mm; about y +5.0 deg").
/// Changes below 0.1 deg / 0.1 mm are left out; "stay" when nothing moves.
std::string describeMove(const Eigen::Isometry3d& base_T_from, const Eigen::Isometry3d& base_T_to,
                         const std::vector<double>& joints_from, const std::vector<double>& joints_to,
                         const std::vector<std::string>& joint_names, const std::vector<bool>& prismatic);

}  // namespace handeye_ata
