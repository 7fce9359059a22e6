// Non-linear refinement of a hand-eye estimate with Ceres, available after any method.
//
//   motion:  Eq. 18 over the motions, sum || (A X)^-1 X B - I4 ||^2, with the translation column divided by
//            the data's length scale (common.h) so that the cost does not depend on the unit.
//   pose:    the errors-in-variables maximum likelihood over absolute poses, under the noise model of Eq. 26:
//            unknowns are parent_T_camera, anchor_T_target and the true robot pose of every sample;
//            residuals are (measured robot pose vs its unknown true pose) / robot sigmas and
//            (measured camera pose vs predicted) / camera sigmas, each as the rotation vector and the
//            translation of T_true^-1 T_measured, which is the noise model of Eq. 26.
//            Prediction: camera_T_target = parent_T_camera^-1 anchor_T_parent(true)^-1 anchor_T_target.
//            Stereo (Algorithm 2 carried into the ML): the right camera's measured pose is predicted as
//            left_T_right^-1 * (the left prediction), with left_T_right an unknown tied to its calibrated
//            value by a prior residual (calibrated vs unknown) / stereo sigmas, or free when the extrinsic
//            was estimated from these same samples (no independent measurement to tie it to).
//            A camera pose with its own covariance (the detector's, samples file) is whitened by it (its
//            square-root information) instead of the camera sigmas, with one scale factor for all of them.
//   reprojection: the image-level likelihood (Koide and Menegatti, "General Hand-Eye Calibration Based on
//            Reprojection Error Minimization", RA-L 2019; Tabb and Ahmad Yousef, "Solving the robot-world
//            hand-eye(s) calibration problem with iterative methods", MVA 2017): the same unknowns, but each
//            camera term is every detected corner against the projection of its target point through the
//            predicted camera pose (core/projection.h), in pixels / sigma_px, with a robust loss per corner;
//            the right camera's corners through left_T_right. A camera without corners keeps its pose term.
//            Optionally the camera models too (RefineOptions::camera_model): focal lengths, principal point and
//            the first two radial terms of each camera with corners, as unknowns shared by every sample, each
//            block tied to the camera file's value by a prior (value - file) / sigma of fixed weight (Koide and
//            Menegatti refine the intrinsics in the same likelihood); the stereo extrinsic is an unknown anyway.
//   Both absolute refinements estimate their sigmas from their own residuals unless told not to
//   (RefineOptions::noise, core/noise.h; eiv_problem.h): variance components, the given or default sigmas
//   as the prior.
//   All take an optional robust loss (RefineOptions::loss) on every pose residual block, so that a gross
//   outlier pulls with a bounded force.
//
// Frames: parent_T_camera = X^-1 (solver.h); anchor_T_target and anchor_T_parent as in types.h.
#pragma once

#include <Eigen/Geometry>
#include <optional>
#include <string>
#include <vector>

#include "handeye_ata/core/motions.h"
#include "handeye_ata/core/noise.h"
#include "handeye_ata/core/se3.h"
#include "handeye_ata/core/types.h"

namespace handeye_ata {

/// `reprojection`: the camera models estimated with the hand-eye transform (focal lengths, principal point and the
/// first two radial distortion terms of each camera with corners; skew, tangential terms and k3 stay as in the file),
/// each number tied to the camera file's value by a Gaussian prior of this 1-sigma. The same for both cameras of a
/// stereo pair. A width of 0 keeps that block as in the file.
struct CameraModelPriors {
  bool estimate = false;
  double focal_fraction = 0.05;      // fx, fy: a fraction of the file's (0.05 = 5 %)
  double principal_point_px = 10.0;  // cx, cy, px
  double radial = 0.1;               // k1, k2 (unitless, on normalised image coordinates)
  bool any() const { return focal_fraction > 0.0 || principal_point_px > 0.0 || radial > 0.0; }
};

struct RefineOptions {
  NoiseSigmas sigmas;  // the prior of the estimate, or the sigmas used (noise.mode fixed)
  NoiseEstimationOptions noise;
  std::optional<NoiseSigmas> start_sigmas;  // where the estimate starts, when not at `sigmas`
  int max_iterations = 100;
  bool compute_covariance = true;
  // The loss is quadratic up to a block residual of `loss_scale` per component (a block of k residuals
  // switches at norm loss_scale * sqrt(k)). Units: `pose` residuals are already in sigmas; `motion`
  // residuals are divided by the median block residual at the starting point, which stands in for the
  // unknown noise level of Eq. 18.
  RobustLoss loss = RobustLoss::None;
  double loss_scale = 3.0;
  // `reprojection`: the loss on each corner (2 residuals, in pixel sigmas; switches at scale * sqrt(2)).
  RobustLoss pixel_loss = RobustLoss::Huber;
  double pixel_loss_scale = 3.0;
  CameraModelPriors camera_model;  // `reprojection` only
};

/// A camera model the `reprojection` refinement estimated: the model, and the 1-sigma of fx, fy, cx, cy, k1, k2
/// from the refinement's covariance (0 for a block kept as in the file; unset without a covariance).
struct EstimatedCamera {
  CameraModel model;
  std::optional<Eigen::Matrix<double, 6, 1>> sigma;
};

struct RefineOutput {
  Eigen::Isometry3d parent_T_camera = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d anchor_T_target = Eigen::Isometry3d::Identity();  // `pose` only
  std::vector<Eigen::Isometry3d> base_T_effector;                     // `pose` only: estimated true poses
  double initial_cost = 0.0;
  double final_cost = 0.0;
  int iterations = 0;
  bool converged = false;
  std::string report;  // Ceres' one-line summary
  // Covariance of parent_T_camera (ceres::Covariance) as [rotation vector (rad); translation (m)], both on
  // the parent frame's axes (a perturbation exp(d) * parent_T_camera), scaled by the reduced chi-square
  // 2 cost / (residuals - parameters) so that it follows the observed residuals even when the sigmas are
  // off (fixed sigmas); with estimated sigmas, the covariance under them. Unset when not requested or when the
  // problem is rank deficient there.
  std::optional<Matrix6d> covariance;
  double reduced_chi2 = 0.0;
  // `pose` and `reprojection`: the sigmas used (the estimate, or the fixed ones) and what the estimate says.
  NoiseSigmas sigmas;
  NoiseEstimate noise;
  // Stereo `pose` only: the estimated extrinsic, and the covariance of the right hand-eye transform
  // parent_T_camera * left_T_right (same convention and scaling as `covariance`).
  std::optional<Eigen::Isometry3d> left_T_right;
  std::optional<Matrix6d> covariance_right;
  // `reprojection` with RefineOptions::camera_model: the estimated camera models (the right one only for a right
  // camera with corners).
  std::optional<EstimatedCamera> camera, camera_right;
  // The covariance of every shared unknown on its tangent (H, F, E, the camera models' blocks), when computed.
  Eigen::MatrixXd shared_covariance;
};

/// Eq. 18 over `motions`, started at parent_T_camera.
RefineOutput refineMotion(const std::vector<Motion>& motions, const Eigen::Isometry3d& parent_T_camera,
                          const RefineOptions& options);

/// The absolute poses the `pose` refinement works on (only the samples to use).
struct PoseData {
  Setup setup = Setup::EyeInHand;
  std::vector<Eigen::Isometry3d> base_T_effector;
  std::vector<Eigen::Isometry3d> camera_T_target;
  // Stereo when not empty: one right-camera pose per sample, and the extrinsic (start value and prior).
  std::vector<Eigen::Isometry3d> camera_right_T_target;
  std::optional<Eigen::Isometry3d> left_T_right;
  bool left_T_right_prior = true;  // false: the extrinsic is a free unknown (it came from these samples)
  // Starting values of the unknown true robot poses and extrinsic; the measured ones when empty / unset
  // (the benchmark's accuracy limit starts every unknown at the ground truth).
  std::vector<Eigen::Isometry3d> start_base_T_effector;
  std::optional<Eigen::Isometry3d> start_left_T_right;
  // Per sample (empty: none at all): the detector's covariance of the camera pose (types.h convention).
  std::vector<std::optional<Matrix6d>> camera_covariance;
  std::vector<std::optional<Matrix6d>> camera_right_covariance;
};

/// Errors-in-variables maximum likelihood, started at parent_T_camera and anchor_T_target (the mean of
/// anchor_T_parent * parent_T_camera * camera_T_target when not given) with the measured robot poses.
RefineOutput refinePose(const PoseData& data, const Eigen::Isometry3d& parent_T_camera,
                        const std::optional<Eigen::Isometry3d>& anchor_T_target, const RefineOptions& options);

/// What the `reprojection` refinement works on (only the samples to use): the robot poses, each sample's
/// detected corners with the target points they are (a view may show part of the target) and the camera
/// models; for stereo, the right camera's corners (a sample without them keeps its right camera pose term,
/// camera_right_T_target) and the extrinsic.
struct ReprojectionData {
  Setup setup = Setup::EyeInHand;
  std::vector<Eigen::Isometry3d> base_T_effector;
  CameraModel camera;
  std::vector<std::vector<Eigen::Vector2d>> corners;  // per sample
  std::vector<std::vector<Eigen::Vector3d>> points;   // per sample, the target point of each corner (target frame)
  // Stereo when left_T_right is set: per sample, the right corners and their points (may be empty: then the
  // right pose term).
  std::optional<CameraModel> camera_right;
  std::vector<std::vector<Eigen::Vector2d>> corners_right;
  std::vector<std::vector<Eigen::Vector3d>> points_right;
  std::vector<Eigen::Isometry3d> camera_right_T_target;
  std::vector<std::optional<Matrix6d>> camera_right_covariance;
  std::optional<Eigen::Isometry3d> left_T_right;
  bool left_T_right_prior = true;
  // Starting values of the unknown true robot poses and extrinsic (the measured ones when empty / unset).
  std::vector<Eigen::Isometry3d> start_base_T_effector;
  std::optional<Eigen::Isometry3d> start_left_T_right;
};

/// The image-level maximum likelihood, started at parent_T_camera and anchor_T_target (a `pose` result).
RefineOutput refineReprojection(const ReprojectionData& data, const Eigen::Isometry3d& parent_T_camera,
                                const Eigen::Isometry3d& anchor_T_target, const RefineOptions& options);

/// Covariance of the right hand-eye transform parent_T_camera * left_T_right from the joint covariance of
/// the two factors (each [rotation vector; translation] on its parent frame's axes, the convention of
/// RefineOutput::covariance): first-order propagation. Pass zero blocks for a fixed extrinsic.
Matrix6d rightHandEyeCovariance(const Eigen::Isometry3d& parent_T_camera, const Eigen::Isometry3d& left_T_right,
                                const Matrix6d& cov_hand_eye, const Matrix6d& cov_cross, const Matrix6d& cov_extrinsic);

/// anchor_T_target estimated from every sample for a given hand-eye transform (the mean pose).
Eigen::Isometry3d estimateAnchorTTarget(const PoseData& data, const Eigen::Isometry3d& parent_T_camera);

}  // namespace handeye_ata
