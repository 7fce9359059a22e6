// The file formats other tools rely on (documented in docs/file_formats.md):
//   samples file  format: handeye_ata/samples-1
//   result file   format: handeye_ata/result-1
// Quaternions on disk are [qx, qy, qz, qw] (ROS order), translations in metres.
// Loaders throw HandEyeError "FILE: FIELD: reason"; writers replace the file atomically.
#pragma once

#include <Eigen/Geometry>
#include <optional>
#include <string>
#include <vector>

#include "handeye_ata/core/types.h"
#include "handeye_ata/core/yaml_util.h"
#include "handeye_ata/pipeline/calibration.h"

namespace handeye_ata {

constexpr const char* kSamplesFormat = "handeye_ata/samples-1";
constexpr const char* kResultFormat = "handeye_ata/result-1";

SampleSet loadSamples(const std::string& path);
SampleSet parseSamples(const std::string& yaml_text, const std::string& source_name);
std::string samplesToYaml(const SampleSet& set);
void saveSamples(const std::string& path, const SampleSet& set);

/// What a result file holds (the fields deployment needs, plus the quality figures).
struct ResultFile {
  Setup setup = Setup::EyeInHand;
  std::string parent_frame;
  std::string child_frame;
  Eigen::Isometry3d parent_T_child = Eigen::Isometry3d::Identity();
  std::string method;
  std::string refine;
  bool stereo = false;
  int samples_used = 0;
  double rms_rotation_deg = 0.0;
  double rms_translation_mm = 0.0;
  std::optional<Eigen::Vector3d> sigma_rotation_deg;  // 1-sigma per parent axis, when the file has it
  std::optional<Eigen::Vector3d> sigma_translation_mm;
  // Stereo results: the right camera's transform (static TF parent_frame -> child_frame_right) and the
  // extrinsic used.
  std::string child_frame_right;
  std::optional<Eigen::Isometry3d> parent_T_child_right;
  std::optional<Eigen::Isometry3d> left_T_right;
  int samples_total = 0;
  std::vector<int> rejected;  // indices the consensus step left out
  std::string verdict;
  std::vector<std::string> warnings;
  // The causes of the `diagnosis` list: setup mistakes the samples showed; the transform is then not to be used.
  std::vector<std::string> diagnosis;
  // Eq. 30 cross-validation medians, when the file has them.
  std::optional<double> validation_median_rotation_deg, validation_median_translation_mm, validation_median_pixels;
  // The target pose the calibration implies (`target`), when the file has it: what handeye_overlay predicts
  // the images from.
  std::string anchor_frame;  // robot_base (eye_in_hand) or robot_effector (eye_on_base)
  std::optional<Eigen::Isometry3d> anchor_T_target;
  // The `time_offset` block, when the file has one (camera stamp minus robot stamp of the same instant, s): the
  // offset the samples were paired with, and the estimate with its 1-sigma when one was made.
  std::optional<double> time_offset_applied_s;
  std::optional<double> time_offset_s;
  std::optional<double> time_offset_sigma_s;
};

std::string resultToYaml(const CalibrationResult& result);
void saveResult(const std::string& path, const CalibrationResult& result);
ResultFile loadResult(const std::string& path);

/// A camera model as a ROS camera calibration file (camera_calibration_parsers' YAML, what camera_info_manager and
/// cameracalibrator.py read and write): image_width, image_height, camera_name, camera_matrix, distortion_model
/// plumb_bob with five distortion_coefficients, rectification_matrix I and projection_matrix [K | 0] (a mono camera's
/// rectified image with the same intrinsics). Throws HandEyeError when the model cannot be used (checkCameraModel).
std::string cameraInfoYaml(const CameraModel& model, const std::string& camera_name);
/// The same, written atomically to `path`.
void saveCameraInfo(const std::string& path, const CameraModel& model, const std::string& camera_name);
/// saveResult, and beside the result file (RESULT_camera_info.yaml and RESULT_camera_info_right.yaml, RESULT the path
/// without its .yaml / .yml) the camera models refined with the hand-eye transform as camera_info files, named after
/// the result's camera frames; their paths go into the result (RefinedCamera::written_to) before it is written.
void saveResultAndCameraInfo(const std::string& path, CalibrationResult* result);
ResultFile parseResult(const std::string& yaml_text, const std::string& source_name);

}  // namespace handeye_ata
