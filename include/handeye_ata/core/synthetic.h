// Synthetic hand-eye data by the paper's protocol (Eqs. 25-26), seeded and reproducible.
//
// A ground-truth hand-eye transform parent_T_camera and a fixed anchor_T_target are drawn; robot poses are
// a nominal pose perturbed by a rotation vector ~ N(0, motion_rotation_deg) and a translation
// ~ N(0, motion_translation_m) per axis (the "motion range" of Fig. 6a); camera poses follow from
// Eq. 25, camera_T_target = parent_T_camera^-1 anchor_T_parent^-1 anchor_T_target. Noise is then
// right-multiplied by Eq. 26, T * [rodrigues(sigma_r v_r), sigma_t v_t], independently on the robot
// poses, the camera poses, the right camera poses and the stereo extrinsic.
//
// Two options model set-ups the protocol does not: robot poses pivoting about a remote centre of motion (an
// endoscope holder, rcm_chain.h's simple convention), and camera noise as a PnP pose has it, unequal along the
// optical axis and across it, about the target's normal and about its in-plane axes.
#pragma once

#include <Eigen/Geometry>
#include <cstdint>
#include <optional>
#include <vector>

#include "handeye_ata/core/types.h"

namespace handeye_ata {

struct SyntheticOptions {
  Setup setup = Setup::EyeInHand;
  int num_poses = 10;
  double motion_rotation_deg = 10.0;   // std of each rotation-vector component of the robot poses
  double motion_translation_m = 0.01;  // std of each translation component of the robot poses
  double robot_noise_rotation_deg = 0.0;
  double robot_noise_translation_m = 0.0;
  double camera_noise_rotation_deg = 0.0;
  double camera_noise_translation_m = 0.0;
  // Camera noise in PnP's terms, when either is set: the translation noise is drawn on the camera's axes, with
  // this sigma along the optical axis (z) and camera_noise_translation_m across it; the rotation noise about the
  // target's normal (its z axis) has this sigma and camera_noise_rotation_deg about the two in-plane axes (still
  // right-multiplied, on the target's axes). Unset: Eq. 26 as it is, isotropic.
  std::optional<double> camera_noise_axial_m;
  std::optional<double> camera_noise_normal_deg;
  bool stereo = false;
  Eigen::Isometry3d left_T_right = Eigen::Isometry3d(Eigen::Translation3d(0.005, 0.0, 0.0));  // 5 mm baseline
  double stereo_noise_rotation_deg = 0.0;
  double stereo_noise_translation_m = 0.0;
  // Ground truth; drawn from the seed when unset (a rotation of up to 180 deg, translation ~ N(0, 0.1 m)).
  std::optional<Eigen::Isometry3d> parent_T_camera;
  double target_distance_m = 0.2;  // camera-to-target distance at the nominal pose
  // The true robot poses of a particular arm (an RCM chain, rcm_chain.h) instead of the random ones above, with the
  // target's pose anchor_T_target: when given, num_poses, the motion ranges and target_distance_m are not used.
  std::vector<Eigen::Isometry3d> base_T_effector;
  std::optional<Eigen::Isometry3d> anchor_T_target;
  // Robot poses pivoting about a remote centre (an endoscope holder): base_T_effector = base_T_rcm Rx(yaw)
  // Ry(pitch) Tz(insertion) Rz(roll), yaw, pitch and roll ~ N(0, motion_rotation_deg), insertion ~
  // rcm_insertion_m + N(0, motion_translation_m); base_T_rcm is drawn from the seed. Else the free motions above.
  bool remote_centre = false;
  double rcm_insertion_m = 0.1;
  // Outliers: this many samples (chosen by the seed) get a wrong robot pose, another draw of the same
  // motion distribution (as when a robot pose is paired with the wrong image).
  int corrupted = 0;
  // A camera model (640 x 480, plumb_bob; the same for the right camera) and a target grid of
  // target_cols x target_rows points `target_square_m` apart, with each sample's corners projected from its
  // (noisy) camera poses: for pixel errors of the validation. With pixel_noise_px > 0 the corners are
  // projected from the true camera poses instead and get Gaussian noise of that sigma per image axis (the
  // camera poses keep their own Eq. 26 noise). When some corner falls outside the image (the protocol does not
  // aim the camera at the target), the model's width and height are 0: size unknown.
  bool pixels = false;
  int target_cols = 8;
  int target_rows = 6;
  double target_square_m = 0.02;
  double pixel_noise_px = 0.0;
  uint64_t seed = 1;
};

struct SyntheticData {
  SampleSet samples;                  // noisy, as a calibration sees them
  std::vector<Sample> truth;          // the same samples without noise
  Eigen::Isometry3d parent_T_camera;  // ground truth result
  Eigen::Isometry3d anchor_T_target;  // ground truth fixed pose
  Eigen::Isometry3d left_T_right;     // ground truth stereo extrinsic
  std::vector<int> corrupted;         // indices of the samples with a wrong robot pose
};

SyntheticData generateSynthetic(const SyntheticOptions& options);

}  // namespace handeye_ata
