// The whole calibration job on a SampleSet: validate, form motions, solve, refine, report.
// Tools and nodes call this one function, so online and offline give the same answer.
#pragma once

#include <Eigen/Geometry>
#include <optional>
#include <string>
#include <vector>

#include "handeye_ata/core/motions.h"
#include "handeye_ata/core/types.h"
#include "handeye_ata/solvers/refine.h"
#include "handeye_ata/solvers/solver.h"

namespace handeye_ata {

enum class Refinement { None, Motion, Pose };
std::string toString(Refinement refinement);
Refinement parseRefinement(const std::string& text);

/// Whether to use the right camera (Eqs. 19-24): auto = when every sample has a right-camera observation.
enum class StereoMode { Auto, On, Off };
std::string toString(StereoMode mode);
StereoMode parseStereoMode(const std::string& text);

struct CalibrationOptions {
  std::string method = "ata";           // a name of solverNames()
  Refinement refine = Refinement::Pose;
  StereoMode stereo = StereoMode::Auto;
  std::string ata_init = "identity";    // ATA's starting point: identity or another method's name
  MotionOptions motions;
  SolverOptions solver;
  RefineOptions refinement;
  double min_axis_spread_deg = 2.0;     // below this, the rotation axes are called parallel (an error)
  double rotation_tolerance = 1e-6;     // max |R^T R - I| entry accepted as a rotation
};

/// How far one sample is from the calibrated model: anchor_T_target(mean)^-1 * anchor_T_parent(i) *
/// parent_T_camera * camera_T_target(i), as a rotation angle and a translation length.
struct SampleResidual {
  int index = 0;  // into SampleSet::samples
  double rotation_deg = 0.0;
  double translation_mm = 0.0;
};

/// What the motions allow: the spread of their rotation axes (0 = all parallel, 90 = two orthogonal
/// families equally represented), their largest rotation and translation, and plain-language warnings.
struct MotionDiagnostics {
  double axis_spread_deg = 0.0;
  double max_rotation_deg = 0.0;
  double max_translation_mm = 0.0;
  std::vector<std::string> warnings;
};

/// 1-sigma uncertainty of parent_T_camera from the refinement's covariance (refine.h): per axis of the
/// parent frame, rotation in degrees and translation in millimetres.
struct Uncertainty {
  Matrix6d covariance = Matrix6d::Zero();  // [rotation vector (rad); translation (m)]
  Eigen::Vector3d sigma_rotation_deg = Eigen::Vector3d::Zero();
  Eigen::Vector3d sigma_translation_mm = Eigen::Vector3d::Zero();
  double reduced_chi2 = 0.0;  // the factor the covariance was scaled by
};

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
  int samples_used = 0;
  MotionStats motions;
  std::vector<SampleResidual> residuals;
  double rms_rotation_deg = 0.0;
  double rms_translation_mm = 0.0;
  int solver_iterations = 0;
  bool solver_converged = true;
  int refine_iterations = 0;
  double refine_initial_cost = 0.0;
  double refine_final_cost = 0.0;
  NoiseSigmas sigmas;  // the ones the pose refinement used
  std::optional<Uncertainty> uncertainty;  // set by the motion and pose refinements
  MotionDiagnostics diagnostics;
  double solve_time_ms = 0.0;
};

/// Checks every sample (finite poses, orthonormal rotations, at least 3 samples); throws HandEyeError
/// naming the sample and the problem.
void validateSamples(const SampleSet& set, double rotation_tolerance = 1e-6);

/// Axis spread and ranges of a motion set (robot motions B).
MotionDiagnostics diagnoseMotions(const std::vector<Motion>& motions);

/// Per-sample residuals and their RMS for a given transform, filling result->residuals and the RMS fields.
void computeResiduals(const SampleSet& set, const Eigen::Isometry3d& parent_T_camera, CalibrationResult* result);

/// Runs the configured method (and ATA's initialiser), then the refinement. Throws HandEyeError on
/// degenerate or invalid input, with a message naming the problem.
CalibrationResult calibrate(const SampleSet& set, const CalibrationOptions& options);

}  // namespace handeye_ata
