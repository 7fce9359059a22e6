// Core data types: the setup, the frame names and the samples a calibration is computed from.
//
// Frame convention: a_T_b is the pose of frame b in frame a (a_T_b * b_T_c == a_T_c), metres, radians.
#pragma once

#include <Eigen/Geometry>
#include <optional>
#include <string>
#include <vector>

#include "handeye_ata/core/se3.h"

namespace handeye_ata {

/// eye_in_hand: the camera rides on the effector, the target is fixed in the robot base;
///              the result is effector_T_camera.
/// eye_on_base: the camera is fixed in the robot base, the target rides on the effector;
///              the result is base_T_camera.
enum class Setup { EyeInHand, EyeOnBase };

std::string toString(Setup setup);
/// Parses "eye_in_hand" / "eye_on_base"; throws HandEyeError naming the value otherwise.
Setup parseSetup(const std::string& text);

struct Frames {
  std::string robot_base = "base";
  std::string robot_effector = "tool";
  std::string camera = "camera";              // left (or only) camera optical frame
  std::string camera_right = "camera_right";  // right camera optical frame (stereo)
  std::string target = "target";
};

/// A frame name as the rest of the package uses it: without the leading '/' that tf1-era tools and gscam write
/// ("/decklink_frame"), which tf2 refuses in lookups. Every frame read from a parameter, file or message goes
/// through this.
std::string normalizedFrame(const std::string& frame);

/// One calibration sample: the robot and the camera(s) observed at the same instant.
struct Sample {
  double stamp = 0.0;  // seconds
  Eigen::Isometry3d base_T_effector = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d camera_T_target = Eigen::Isometry3d::Identity();  // left camera
  std::optional<Eigen::Isometry3d> camera_right_T_target;             // right camera, stereo
  // Optional: the detected target corners in the left image (pixels, in the order of
  // SampleSet::target_points), and in the right image; empty when the samples file has none.
  std::vector<Eigen::Vector2d> corners;
  std::vector<Eigen::Vector2d> corners_right;
  // Optional: the 6x6 covariance of the measured camera pose (from the detector), in the convention of the
  // Eq. 26 noise model: the covariance of [log(R_true^T R_measured); R_true^T (t_measured - t_true)] with
  // T = camera_T_target, i.e. noise right-multiplied onto the pose, on the target frame's axes (rad, m).
  std::optional<Matrix6d> camera_covariance;
  std::optional<Matrix6d> camera_right_covariance;  // the same for camera_right_T_target
  // Optional, for views of part of the target: which target points the corners are, as indices into
  // SampleSet::target_points (one per corner, all different); empty: corners[k] is the pixel of target_points[k]
  // and there is one corner per target point.
  std::vector<int> corner_ids;
  std::vector<int> corner_ids_right;
  // Optional: a sample that averages several observations (the node averages the still observations of a pause
  // of the robot): how many (0 = not recorded), and the covariance of their camera poses about the sample's pose
  // in the convention of camera_covariance (the spread of one observation, symmetric positive semi-definite),
  // which measures the camera's jitter.
  int observations = 0;
  std::optional<Matrix6d> camera_scatter;
  std::optional<Matrix6d> camera_right_scatter;  // the same for camera_right_T_target
  // Optional: the target is symmetric (a chessboard with cols + rows even) and each image has a second reading,
  // the target frame turned by target_T_turned (a half turn about the board's centre normal): camera_T_target *
  // target_T_turned for the left camera, camera_right_T_target * target_T_turned for the right. The calibration
  // picks the reading the motions agree with (pipeline/symmetry.h); unset: the reading as given is the only one.
  std::optional<Eigen::Isometry3d> target_T_turned;
};

/// Pinhole intrinsics of the left camera as ROS sensor_msgs/CameraInfo holds them: K row-major, D in the
/// order of `distortion_model` (plumb_bob: k1, k2, p1, p2[, k3]; an empty D means no distortion).
struct CameraModel {
  int width = 0;  // pixels; 0 when unknown
  int height = 0;
  Eigen::Matrix3d K = Eigen::Matrix3d::Identity();
  std::string distortion_model = "plumb_bob";
  std::vector<double> D;
};

/// The content of a samples file (format handeye_ata/samples-1).
struct SampleSet {
  Setup setup = Setup::EyeInHand;
  Frames frames;
  std::optional<Eigen::Isometry3d> left_T_right;  // stereo extrinsic: right camera in the left frame
  std::vector<Sample> samples;
  // Optional, for pixel errors of the validation (docs/file_formats.md): the left camera's intrinsics and
  // the target's points in the target frame (metres).
  std::optional<CameraModel> camera_info;
  std::optional<CameraModel> camera_info_right;  // the right camera's, for its corners
  std::vector<Eigen::Vector3d> target_points;
};

/// The target points of a sample's corners, in the corners' order (target_points[corner_ids[k]], or target_points
/// itself without ids), right = the right camera's. Empty when the sample has no corners or they do not fit the
/// set's target points (cornersProblem says why).
std::vector<Eigen::Vector3d> cornerTargetPoints(const SampleSet& set, const Sample& sample, bool right = false);
/// Why a sample's corners (right: its right camera's) do not fit the set's target points, e.g. "12 corners for
/// 54 target_points" or "corner_ids[3]: 60 is not a target point (54)"; "" when they fit or there are none.
std::string cornersProblem(const SampleSet& set, const Sample& sample, bool right = false);

/// Appends `sample` to `set`, its corner_ids (and corner_ids_right) naming points of another table `points`: each
/// becomes the index of the same point (within 1e-9 m) in set->target_points, which gets the points it lacks
/// appended. A view of every target point in their order keeps no ids. A sample without corners is appended as is.
void addSampleWithCorners(SampleSet* set, Sample sample, const std::vector<Eigen::Vector3d>& points);

/// Replaces a symmetric sample's reading of one camera (right: the right camera's) by the other one: the pose
/// camera_T_target * target_T_turned, its covariance and scatter onto the turned frame's axes, and each corner's id
/// the index in set.target_points of the same point in the turned frame (target_T_turned^-1 * its point). Throws
/// HandEyeError naming the sample when it is not marked, or a turned corner is not one of the target points.
void turnReading(const SampleSet& set, int index, bool right, Sample* sample);
/// Why `target_T_turned` cannot be the turn between a symmetric target's two readings ("" when it can): not a
/// finite pose, not a half turn (a rotation by 180 deg about an axis, so that turning twice is the original
/// reading), or, when the set has target points, one of them turned that is not a target point.
std::string symmetricTurnProblem(const SampleSet& set, const Eigen::Isometry3d& target_T_turned);

/// Parent frame of the hand-eye transform: robot_effector (eye_in_hand) or robot_base (eye_on_base).
std::string parentFrame(const SampleSet& set);

/// The frame the target is fixed in: robot_base (eye_in_hand) or robot_effector (eye_on_base).
/// Every sample then satisfies  anchor_T_target = anchor_T_parent(i) * parent_T_camera * camera_T_target(i).
/// anchor_T_parent is base_T_effector for eye_in_hand and its inverse for eye_on_base.
Eigen::Isometry3d anchorTParent(Setup setup, const Eigen::Isometry3d& base_T_effector);

}  // namespace handeye_ata
