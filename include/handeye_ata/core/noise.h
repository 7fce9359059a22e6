// The noise model every layer shares: the sigmas of the Eq. 26 pose noise (and of the corners' pixels), how
// they are obtained (given, or estimated from the data by variance components), what the estimate says about
// each of them, and the robust loss. They weight the refinements (solvers), scale the consensus step's
// distances (pipeline) and are read from the settings files (io).
#pragma once

#include <Eigen/Core>
#include <array>
#include <optional>
#include <string>
#include <vector>

#include "handeye_ata/core/se3.h"

namespace handeye_ata {

/// Standard deviations of the pose noise (Eq. 26 model) and of the detected corners; they weight the `pose`
/// and `reprojection` refinements. Defaults are a typical research set-up: robot kinematics worse than a
/// sub-pixel camera pose. With `sigmas: auto` they are only the starting point (and a weak prior) of the
/// estimate from the data.
///
/// A camera pose without its own covariance (a plain pose from PnP) is noisy in PnP's terms: its distance along
/// the optical axis is less certain than its position across it, its turn about the target's normal better
/// determined than its tilt. Its sigmas are therefore given on the axes where those errors are independent:
/// rotation about the target's two in-plane axes (camera_rotation_deg) and about its normal, translation across
/// the camera's optical axis (camera_translation_m, its x and y) and along it (z). Equal values are the isotropic
/// model of Eq. 26.
struct NoiseSigmas {
  double robot_rotation_deg = 0.2;
  double robot_translation_m = 0.0005;
  double camera_rotation_deg = 0.1;      // about the target's in-plane axes (x, y)
  double camera_translation_m = 0.0005;  // across the optical axis (the camera's x, y)
  // Accuracy of the stereo extrinsic left_T_right (a checkerboard stereo calibration), the prior's sigmas.
  double stereo_rotation_deg = 0.05;
  double stereo_translation_m = 0.0002;
  // Factor on the detector's per-sample camera pose covariances (camera_covariance in the samples file):
  // 1 = they are right as they are.
  double camera_covariance_scale = 1.0;
  // Corner detection noise per image axis (the `reprojection` refinement), pixels.
  double pixel_px = 0.5;
  // Plain camera poses in PnP's terms (see above): about the target's normal (its z), along the optical axis (the
  // camera's z). Last, so that a brace-initialised list of the sigmas above leaves them at their defaults: call
  // isotropicCamera() to make them equal to camera_rotation_deg and camera_translation_m.
  double camera_rotation_normal_deg = 0.1;
  double camera_translation_axial_m = 0.0005;

  /// The camera's sigmas about the target's normal and along the optical axis set to the others': Eq. 26's
  /// isotropic model.
  NoiseSigmas& isotropicCamera() {
    camera_rotation_normal_deg = camera_rotation_deg;
    camera_translation_axial_m = camera_translation_m;
    return *this;
  }
};

/// Where the refinement's sigmas come from.
///   auto:  estimated from the refinement's own residuals (variance components), started at the built-in
///          defaults, which act as a weak prior;
///   prior: estimated the same way, started at the given sigmas, which act as the prior;
///   fixed: the given sigmas as they are (the covariance is then scaled by the reduced chi-square).
enum class SigmaMode { Auto, Prior, Fixed };
std::string toString(SigmaMode mode);
SigmaMode parseSigmaMode(const std::string& text);

/// How the noise of plain camera poses is estimated (NoiseEstimationOptions::camera_model).
enum class CameraNoiseModel { Pnp, Isotropic };
std::string toString(CameraNoiseModel model);
CameraNoiseModel parseCameraNoiseModel(const std::string& text);

struct NoiseEstimationOptions {
  SigmaMode mode = SigmaMode::Auto;
  // Weight of the prior sigmas (the given ones, or the defaults with auto) in the estimate of a group, in
  // residual degrees of freedom against the group's redundancy r: roughly log sigma^2 = (r log(RSS / r) +
  // prior_dof log sigma_prior^2) / (r + prior_dof), RSS the group's residual sum of squares. It decides the
  // groups the data say little about and hardly moves the others.
  double prior_dof = 1.0;
  int max_iterations = 30;  // variance-component iterations (each one a warm-started Ceres solve)
  double tolerance = 0.01;  // stop when no variance changes by more than this fraction
  // A sigma whose relative 1-sigma uncertainty exceeds this is reported as not determined by the data.
  double max_relative_uncertainty = 0.5;
  // Two groups whose estimates correlate below -this are reported as not separable (only their combined
  // effect is seen); their ratio is then chosen by the Eq. 30 held-out prediction error where it matters.
  double separability_correlation = 0.9;
  // Plain camera poses: pnp estimates the camera's rotation about the target's normal apart from its tilt, and its
  // translation along the optical axis apart from across it, and merges each pair back into one sigma (their
  // prior ratio kept) unless the data depart from equal in PnP's direction (more along the optical axis than
  // across it, less about the normal than the tilt): by `anisotropy_sigmas` standard errors of the difference of
  // their variances (on their priors) or more (a one-sided test; that standard error is large where the data do
  // not determine them or cannot separate them). A pair estimated the other way round is merged: that is not a
  // PnP pose's noise but errors the camera's groups would only absorb (the robot's, or ones that are not
  // independent on these axes). isotropic: one sigma per kind from the start. A merge that is wrong biases the
  // weights, a split that is not needed only adds the noise of one estimate: measured on simulated PnP and
  // isotropic noise, 1 standard error loses least.
  CameraNoiseModel camera_model = CameraNoiseModel::Pnp;
  double anisotropy_sigmas = 1.0;
};

/// The groups of residuals that share one noise level: every row of a residual belongs to one. Groups may be
/// estimated together as one component (one variance factor on all of them, NoiseEstimate); a new kind of noise
/// is a new group with its rows.
enum class NoiseGroup {
  RobotRotation,
  RobotTranslation,
  CameraRotation,          // left and right camera poses without their own covariance: about the target's in-plane axes
  CameraRotationNormal,    // ...about the target's normal
  CameraTranslation,       // ...across the optical axis
  CameraTranslationAxial,  // ...along the optical axis
  CameraCovariance,        // camera poses whitened by the detector's covariance: one scale factor
  StereoRotation,          // the stereo extrinsic's prior
  StereoTranslation,
  Pixel,  // corner residuals of the `reprojection` refinement
};
constexpr int kNoiseGroups = 10;
std::string toString(NoiseGroup group);
/// The unit the group's sigma is reported in: deg, m, "" (a factor) or px.
std::string unitOf(NoiseGroup group);
/// The group's sigma in NoiseSigmas (in the unit of unitOf).
double& sigmaOf(NoiseSigmas& sigmas, NoiseGroup group);
double sigmaOf(const NoiseSigmas& sigmas, NoiseGroup group);
bool isRotation(NoiseGroup group);
/// The group's sigma in the solvers' units: rad, m, a factor, px.
double solverSigma(const NoiseSigmas& sigmas, NoiseGroup group);
/// The other half of a plain camera pose's rotation or translation (CameraRotation <-> CameraRotationNormal,
/// CameraTranslation <-> CameraTranslationAxial), or nothing.
std::optional<NoiseGroup> pnpPartner(NoiseGroup group);
/// `sigmas` with the combined variance of a robot group and a camera group of the same kind split: `share` of it
/// to the robot. A plain camera group's PnP partner, estimated with it as one component, moves by the same factor.
NoiseSigmas splitVariance(const NoiseSigmas& sigmas, NoiseGroup robot, NoiseGroup camera, double share);
/// The isotropic equivalent of the camera's rotation and translation sigma: the RMS over the three axes, the
/// per-axis sigma of a noise vector of the same expected size.
double cameraRotationRmsDeg(const NoiseSigmas& sigmas);
double cameraTranslationRmsM(const NoiseSigmas& sigmas);
/// The covariance of a plain camera pose's noise, [rotation vector on the target's axes; translation on the target's
/// axes] as the pose residuals define it (pose_costs.h), for a measured camera_T_target: the translation sigmas are
/// on the camera's axes and turned onto the target's by its rotation. rad^2, m^2.
Matrix6d cameraPoseCovariance(const NoiseSigmas& sigmas, const Eigen::Matrix3d& camera_R_target);

/// What the estimate says about one group.
struct GroupEstimate {
  bool present = false;     // the refinement has residuals of this group
  int residuals = 0;        // rows of the group
  double sigma = 0.0;       // the value used (unit of unitOf)
  double prior = 0.0;       // its starting / prior value
  double redundancy = 0.0;  // the group's share of the redundancy (residuals - parameters)
  // Relative 1-sigma uncertainty of `sigma` from the variance components' information (Helmert); infinite
  // when the data do not determine it. 0 for fixed sigmas.
  double relative_uncertainty = 0.0;
  bool determined = false;  // relative_uncertainty <= max_relative_uncertainty (always false for fixed)
  std::string note;         // e.g. "not separable from camera_translation", "prior kept"
  // Estimated as one component with that group (one variance factor on both, the ratio of their priors kept):
  // the group's uncertainty and redundancy are then the component's, reported on that group.
  std::optional<NoiseGroup> merged_into;
};

struct NoiseEstimate {
  SigmaMode mode = SigmaMode::Fixed;
  std::array<GroupEstimate, kNoiseGroups> groups;
  int iterations = 0;     // variance-component iterations run
  bool converged = true;  // every factor within the tolerance of 1 before the iteration cap
  // Pairs of groups the data cannot tell apart, with the correlation of their estimates.
  struct Pair {
    NoiseGroup a = NoiseGroup::RobotRotation, b = NoiseGroup::CameraRotation;
    double correlation = 0.0;
  };
  std::vector<Pair> inseparable;
  std::vector<std::string> notes;  // plain-language: what was chosen where the data could not tell

  const GroupEstimate& operator[](NoiseGroup g) const { return groups[static_cast<size_t>(g)]; }
  GroupEstimate& operator[](NoiseGroup g) { return groups[static_cast<size_t>(g)]; }
};

/// Robust loss on each residual block: none (least squares), huber or cauchy.
enum class RobustLoss { None, Huber, Cauchy };
std::string toString(RobustLoss loss);
RobustLoss parseRobustLoss(const std::string& text);

}  // namespace handeye_ata
