// The whole calibration job on a SampleSet: validate, form motions, solve, refine, report.
// Tools and nodes call this one function, so online and offline give the same answer.
#pragma once

#include <Eigen/Geometry>
#include <array>
#include <optional>
#include <string>
#include <vector>

#include "handeye_ata/core/motions.h"
#include "handeye_ata/core/time_offset.h"
#include "handeye_ata/core/types.h"
#include "handeye_ata/pipeline/consensus.h"
#include "handeye_ata/pipeline/diagnosis.h"
#include "handeye_ata/pipeline/stereo.h"
#include "handeye_ata/pipeline/symmetry.h"
#include "handeye_ata/pipeline/validation.h"
#include "handeye_ata/solvers/refine.h"
#include "handeye_ata/solvers/solver.h"

namespace handeye_ata {

/// The refinement after the method (solvers/refine.h). auto: `reprojection` when every sample used has
/// corners (with the camera model and the target's points), else `pose`.
enum class Refinement { None, Motion, Pose, Reprojection, Auto };
std::string toString(Refinement refinement);
Refinement parseRefinement(const std::string& text);

/// Whether to use the right camera (Eqs. 19-24): auto = when every sample has a right-camera observation.
enum class StereoMode { Auto, On, Off };
std::string toString(StereoMode mode);
StereoMode parseStereoMode(const std::string& text);

/// Whether the reprojection refinement estimates the camera models too (focal lengths, principal point, k1, k2:
/// RefineOptions::camera_model): auto = when they predict held-out images (Eq. 30 in pixels) better than the
/// camera file's model by the check's margin (CalibrationOptions::camera_model_check), on = always with the
/// reprojection refinement, off = never.
enum class CameraModelMode { Auto, On, Off };
std::string toString(CameraModelMode mode);
CameraModelMode parseCameraModelMode(const std::string& text);

/// The accuracy a calibration is judged against (the verdict, motionVerdict): the predicted 1-sigma of the
/// hand-eye transform on its worst axis.
struct AccuracyGoal {
  double rotation_deg = 0.5;
  double translation_mm = 2.0;
};

// Revisits (next_pose.h): samples within repeat_rotation_deg and repeat_translation_mm of one pose share the fraction
// `correlation` of their error variance (a real arm repeats its kinematic error at a pose, the camera its
// view-dependent bias). The pose refinement weighs every sample as independent; the covariance it reports is widened
// to that estimator's covariance under this model (InformationModel::equalWeightCovariance). 0 = visits independent.
// With 3 revisits or more, the correlation the samples show (estimateRevisitCorrelation) is used instead.
struct RevisitOptions {
  double correlation = 0.8;
  double repeat_rotation_deg = 0.5;
  double repeat_translation_mm = 0.5;
};

struct CalibrationOptions {
  std::string method = "ata";  // a name of solverNames()
  Refinement refine = Refinement::Auto;
  StereoMode stereo = StereoMode::Auto;
  std::string ata_init = "identity";  // ATA's starting point: identity or another method's name
  MotionOptions motions;
  SolverOptions solver;
  RefineOptions refinement;
  double min_axis_spread_deg = 2.0;  // below this, the rotation axes are called parallel (an error)
  double rotation_tolerance = 1e-6;  // max |R^T R - I| entry accepted as a rotation
  OutlierOptions outliers;           // the consensus step (consensus.h)
  ValidationOptions validation;      // Eq. 30 cross-validation (validation.h)
  // A given stereo extrinsic further than this many expected sigmas from the one the samples imply is
  // reported as wrong (stereo.h).
  double stereo_check_threshold = 5.0;
  // Where the noise estimate cannot separate robot from camera noise of one kind (rotation or translation),
  // these shares of their combined variance for the robot are compared by the Eq. 30 cross-validation ...
  std::vector<double> split_shares = {0.1, 0.5, 0.9};
  // ... unless the two extreme shares move the hand-eye transform by less than this many of its own sigmas
  // (Mahalanobis), in which case the split does not matter and stays as estimated.
  double split_effect_sigmas = 0.1;
  // Never worse than the start: the refined result is replaced by the closed-form one it started from when
  // it predicts held-out samples (Eq. 30) more than never_worse_margin worse (a fraction) and that difference
  // is beyond never_worse_sigmas standard errors of the sample-by-sample comparison (needs the validation).
  bool never_worse = true;
  double never_worse_margin = 0.05;
  double never_worse_sigmas = 2.0;
  // refine auto with corners: the pose refinement also runs, and is used instead of the reprojection one when
  // the reprojection refinement predicts held-out samples (Eq. 30) worse by never_worse_margin and
  // never_worse_sigmas (needs the validation).
  bool reprojection_check = true;
  // With the reprojection refinement: the camera models estimated with the hand-eye transform (CameraModelMode).
  // auto: the refinement with them also runs, and is used only when it predicts held-out images better than the one
  // with the file's models by never_worse_margin and never_worse_sigmas standard errors (needs the validation and
  // never_worse_min_samples samples). The prior widths are refinement.camera_model's.
  CameraModelMode refine_camera_model = CameraModelMode::Auto;
  // auto, the file's model kept: a warning when the model refined on every sample is further from the file's than
  // this many of its own sigmas in some number (fx, fy, cx, cy, k1, k2) and moves an image corner by more than this.
  double camera_model_warning_sigmas = 5.0;
  double camera_model_warning_px = 1.0;
  // Plain camera poses whose noise the estimate kept in PnP's terms (two sigmas of one kind): the same refinement
  // with one camera sigma per kind also runs, and is used instead when the PnP groups predict held-out samples
  // (Eq. 30) worse by more than camera_noise_check_sigmas standard errors (any margin: they are extra freedom of
  // the model; needs the validation), in rotation and translation (never in pixels: the two models differ in how
  // they weigh the optical axis, which the pixels hardly see). Measured: on simulated PnP noise they rarely predict
  // worse (they are kept in over 90 % of the sets), on real sets whose detector errors are not independent on PnP's
  // axes they do.
  bool camera_noise_check = true;
  double camera_noise_check_sigmas = 1.0;
  // Both checks are skipped with fewer samples than this: their folds would be too small to tell two results
  // apart, and a choice by chance costs more than it gains.
  int never_worse_min_samples = 6;
  AccuracyGoal goal;           // what the verdict calls good
  RevisitOptions revisits;     // the reported covariance when poses are visited more than once
  DiagnosisOptions diagnosis;  // setup mistakes (diagnosis.h)
};

/// How far one sample is from the calibrated model: anchor_T_target(mean)^-1 * anchor_T_parent(i) *
/// parent_T_camera * camera_T_target(i), as a rotation angle and a translation length.
struct SampleResidual {
  int index = 0;  // into SampleSet::samples
  double rotation_deg = 0.0;
  double translation_mm = 0.0;
};

/// 1-sigma uncertainty of parent_T_camera from the refinement's covariance (refine.h): per axis of the
/// parent frame, rotation in degrees and translation in millimetres.
struct Uncertainty {
  Matrix6d covariance = Matrix6d::Zero();  // [rotation vector (rad); translation (m)]
  Eigen::Vector3d sigma_rotation_deg = Eigen::Vector3d::Zero();
  Eigen::Vector3d sigma_translation_mm = Eigen::Vector3d::Zero();
  double reduced_chi2 = 0.0;  // the factor the covariance was scaled by
};

/// One result against an alternative on the same samples, by the Eq. 30 cross-validation of both on the same
/// folds: score = its prediction error over the alternative's (predictionScore), difference = the same sample by
/// sample in standard errors (predictionDifference). It gives way to the alternative when the score exceeds
/// 1 + never_worse_margin and the difference exceeds never_worse_sigmas. Four checks use it:
///  - never worse than the start (start_check): the refined result against the closed-form one it started from;
///  - pixels against poses (refinement_check, refine auto with corners): the reprojection refinement against
///    the pose refinement. The pixel likelihood takes each image's pose error to come from its corners' noise
///    alone; where something else moves the target's pose in an image (lens distortion the camera model lacks,
///    a board that is not flat, blur), the pose refinement, which estimates the camera poses' own noise,
///    describes the samples better and predicts held-out ones better.
///  - PnP's terms against one sigma per kind (camera_noise_check): the camera poses' noise estimated about the
///    target's normal and along the optical axis apart, against the isotropic model. Where a detector's errors
///    are not independent on those axes (a pose given at a board corner, whose tilt then moves it sideways), the
///    extra freedom fits the noise of these samples rather than the camera's, and held-out samples show it.
///  - the file's camera model against one refined with the hand-eye transform (camera_model_check,
///    refine_camera_model auto), in pixels: the file's is kept unless the refined one predicts held-out images better
///    by the margin, each fold projecting its held-out corners through the model it estimated.
struct PredictionCheck {
  // As the result file writes them: refined / closed_form, reprojection / pose, pnp / isotropic, file_model /
  // refined_model.
  std::string name, alternative_name;
  Validation validation;   // the result's
  Validation alternative;  // the alternative's
  double score = 1.0;
  double difference_sigmas = 0.0;
  bool kept = true;  // false: the alternative was used
  std::string reason;
};

/// A sample the consensus step left out, with its distance from the consensus model (consensus.h).
struct RejectedSample {
  int index = 0;  // into SampleSet::samples
  double rotation_deg = 0.0;
  double translation_mm = 0.0;
};

/// A camera model the reprojection refinement estimated with the hand-eye transform, against the camera file's.
struct RefinedCamera {
  CameraModel given;    // the samples file's camera_info
  CameraModel refined;  // the same with the estimated fx, fy, cx, cy, k1, k2
  // The 1-sigma of fx, fy, cx, cy (px), k1, k2 from the refinement's covariance; unset without one.
  std::optional<Eigen::Matrix<double, 6, 1>> sigma;
  // How far the refined model moves the pixel of each of the image's four corners (the pixel the file's model sees a
  // ray at, against where the refined model projects that ray; core/projection.h cornerShifts), px, and the largest.
  std::array<double, 4> corner_shifts_px{};
  double max_corner_shift_px = 0.0;
  std::string written_to;  // the camera_info file the caller wrote it to, when it did (handeye_calibrate)
};
RefinedCamera describeRefinedCamera(const CameraModel& given, const CameraModel& refined,
                                    const std::optional<Eigen::Matrix<double, 6, 1>>& sigma);

struct CalibrationResult {
  Setup setup = Setup::EyeInHand;
  std::string parent_frame;  // robot_effector (eye_in_hand) or robot_base (eye_on_base)
  std::string child_frame;   // the camera frame
  Eigen::Isometry3d parent_T_camera = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d anchor_T_target = Eigen::Isometry3d::Identity();  // target in base (eih) / effector (eob)
  std::string anchor_frame;
  std::string method;
  Refinement refine = Refinement::None;
  bool stereo = false;
  int samples_used = 0;   // after the consensus step
  int samples_total = 0;  // in the SampleSet
  MotionStats motions;
  std::vector<SampleResidual> residuals;  // the samples used (index into SampleSet::samples)
  double rms_rotation_deg = 0.0;
  double rms_translation_mm = 0.0;
  // Consensus step: the samples it rejected (not used by anything after it), and a note when it did
  // not run or found no consensus.
  std::vector<RejectedSample> rejected;
  std::string consensus_note;
  double consensus_noise_units = 0.0;  // Consensus::median_noise_units (0 when the step did not run)
  // Symmetric target (symmetry.h): how many samples were marked, which of them the motions read turned by 180 deg
  // (every later step, the residuals and the samples' indices included, uses them as turned), and a one-line note.
  SymmetryResolution symmetry;
  // Stereo (Algorithm 2), set when `stereo`: the right camera's hand-eye transform
  // parent_T_camera_right = parent_T_camera * left_T_right, the extrinsic used (the pose refinement's
  // estimate, else the given or estimated one), where it came from, and how the given one agrees with
  // the samples. Right-camera residuals: the right camera's implied target pose against anchor_T_target.
  std::string child_frame_right;
  std::optional<Eigen::Isometry3d> parent_T_camera_right;
  std::optional<Eigen::Isometry3d> left_T_right;
  std::string stereo_extrinsic_source;  // "samples file" or "estimated from the samples"
  std::optional<StereoCheck> stereo_check;
  std::vector<SampleResidual> residuals_right;
  double rms_right_rotation_deg = 0.0;
  double rms_right_translation_mm = 0.0;
  std::optional<Uncertainty> uncertainty_right;
  // Eq. 30 cross-validation (validation.h); unset when disabled.
  std::optional<Validation> validation;
  int solver_iterations = 0;
  bool solver_converged = true;
  int refine_iterations = 0;
  double refine_initial_cost = 0.0;
  double refine_final_cost = 0.0;
  NoiseSigmas sigmas;   // the ones the refinement used: estimated (sigmas auto / prior) or as given (fixed)
  NoiseEstimate noise;  // what the estimate says about each group (pose and reprojection refinements)
  std::optional<PredictionCheck> start_check;         // set when the refined result was checked against its start
  std::optional<PredictionCheck> refinement_check;    // set when reprojection was checked against pose
  std::optional<PredictionCheck> camera_noise_check;  // set when PnP's terms were checked against one sigma per kind
  std::optional<PredictionCheck>
      camera_model_check;  // set when the file's camera model was checked against a refined one
  // The camera models the result was computed with when they were estimated (refine_camera_model): left, right.
  std::optional<RefinedCamera> camera, camera_right;
  RobustLoss robust_loss = RobustLoss::None;  // the refinement's loss and its scale (refine.h)
  double robust_scale = 0.0;
  std::optional<Uncertainty> uncertainty;  // set by the motion and pose refinements
  MotionDiagnostics diagnostics;
  // What was subsampled so that time and memory stay linear in the samples (the motion pairs above
  // max_pairs, the consensus step's hypotheses), one line each; empty when nothing was.
  std::vector<std::string> subsampled;
  double solve_time_ms = 0.0;
  // The camera-robot time offset the samples were paired with and its estimate (core/time_offset.h); set by the
  // callers that pair streams (the node, handeye_from_bag, handeye_time_offset), never by calibrate().
  std::optional<TimeOffsetReport> time_offset;
  // Setup mistakes the samples show (diagnosis.h); the transform above is the reading as given, not to be used
  // when diagnosis.causes is not empty.
  Diagnosis diagnosis;
  bool contradicted() const { return !diagnosis.causes.empty(); }
};

/// Checks every sample (finite poses within kMaxTranslationM, orthonormal rotations, at least 3 samples);
/// throws HandEyeError naming the sample and the problem.
void validateSamples(const SampleSet& set, double rotation_tolerance = 1e-6);

/// The plain-language verdict, "good" / "fair" / "poor" and why. With an uncertainty, its predicted 1-sigma (largest
/// axis) against `goal` decides: good when it meets the goal, fair within three times it, poor beyond; the motions then
/// explain a miss (rotation axes spread, rotation range against the rotation noise, and the amplification of
/// translation noise by small rotations, 1 / (2 sin(theta / 2)) for a motion of angle theta), or else the noise.
/// Without one, those motion heuristics alone, for the configured noise.
std::string motionVerdict(const MotionDiagnostics& diagnostics, const NoiseSigmas& sigmas,
                          const std::optional<Uncertainty>& uncertainty = std::nullopt,
                          const AccuracyGoal& goal = AccuracyGoal());

/// Residuals of the samples in `use`: distance of each implied target pose from `anchor_T_target` (their
/// mean when unset); with `left_T_right`, those of the right camera
/// (anchor_T_parent * parent_T_camera * left_T_right * camera_right_T_target).
std::vector<SampleResidual> sampleResiduals(const SampleSet& set, const std::vector<int>& use,
                                            const Eigen::Isometry3d& parent_T_camera,
                                            const std::optional<Eigen::Isometry3d>& left_T_right = std::nullopt,
                                            const std::optional<Eigen::Isometry3d>& anchor_T_target = std::nullopt);

/// Validates, resolves the readings of samples of a symmetric target (symmetry.h; throws when the motions cannot
/// decide them), decides mono or stereo (CalibrationOptions::stereo), runs the consensus step, the configured
/// method (and ATA's initialiser) on the motions of the samples kept, the refinement, the residuals, the
/// Eq. 30 cross-validation and the motion verdict. Throws HandEyeError on degenerate or invalid input,
/// with a message naming the problem, and when any figure of the result is not finite (a result is never
/// returned with NaN or infinite residuals).
CalibrationResult calibrate(const SampleSet& set, const CalibrationOptions& options);

}  // namespace handeye_ata
