// Small YAML readers and writers shared by every file and settings parser (samples, results, settings,
// targets, cameras), so that every parser words its errors the same way: "SOURCE: invalid YAML: ...",
// "KEY: expected a number", "KEY: must be positive". Field errors are YamlFieldError; a file's loader
// catches them and prefixes the file's name.
#pragma once

#include <yaml-cpp/yaml.h>

#include <Eigen/Geometry>
#include <optional>
#include <string>
#include <vector>

#include "handeye_ata/core/error.h"

namespace handeye_ata {

/// A problem at one field of the document being read ("FIELD: reason"); the loader adds the source's name.
struct YamlFieldError : HandEyeError {
  using HandEyeError::HandEyeError;
};

/// Throws YamlFieldError "FIELD: REASON".
[[noreturn]] void failField(const std::string& field, const std::string& reason);

/// Largest files the readers accept (docs/file_formats.md, "What every reader refuses"). Samples and result files
/// may hold a long recording; settings, camera, target and detector files are small; images are decoded by OpenCV.
constexpr size_t kMaxDataFileBytes = size_t(256) << 20;
constexpr size_t kMaxSettingsFileBytes = size_t(1) << 20;
constexpr size_t kMaxImageFileBytes = size_t(256) << 20;

/// What camera_calibration's YAML file (the one camera_calibration_parsers reads and writes, and ROS camera drivers
/// load) holds for one camera: pixels of the image, K, the distortion model and its coefficients, the rectification
/// R and, when known, the projection P.
struct CameraCalibrationFields {
  std::string camera_name = "camera";
  int image_width = 0;
  int image_height = 0;
  Eigen::Matrix3d K = Eigen::Matrix3d::Identity();
  std::string distortion_model = "plumb_bob";
  std::vector<double> D;
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  std::optional<Eigen::Matrix<double, 3, 4>> P;  // unset: no projection_matrix
};

/// Their text: each matrix {rows, cols, data} row-major, numbers to 12 significant digits.
std::string cameraCalibrationYaml(const CameraCalibrationFields& c);

/// Checks that `path` is a regular file of at most `max_bytes` (never blocks: a named pipe or a device is
/// refused before anything is read); returns its size. HandEyeError "PATH: ..." otherwise.
size_t checkInputFile(const std::string& path, size_t max_bytes);

/// The whole file, which must be a regular file of at most `max_bytes`; HandEyeError "PATH: ..." otherwise.
std::string readTextFile(const std::string& path, size_t max_bytes = kMaxSettingsFileBytes);

/// Parses a YAML document (an empty one gives a null node); HandEyeError "SOURCE: invalid YAML: ...". Also
/// refuses what yaml-cpp accepts silently: a key given twice in one mapping (yaml-cpp keeps the first), a key
/// that is not plain text (a list, a mapping, an alias or null), and more than one document.
YAML::Node loadYaml(const std::string& text, const std::string& source);

/// Parses a YAML document that must be a mapping; HandEyeError naming `source` otherwise.
YAML::Node loadYamlMapping(const std::string& text, const std::string& source);

enum class Sign { Positive, NonNegative };
/// A finite number of the given sign; HandEyeError naming `key` otherwise.
double yamlNumber(const YAML::Node& node, const std::string& key, Sign sign);

/// A scalar as text; HandEyeError "KEY: expected a string" otherwise.
std::string yamlText(const YAML::Node& node, const std::string& key);

/// A boolean; HandEyeError "KEY: expected true or false" otherwise.
bool yamlFlag(const YAML::Node& node, const std::string& key);

/// node[key], which must exist (node must be a mapping); `field` is node's own name in errors ("" at the top).
YAML::Node yamlRequired(const YAML::Node& node, const std::string& key, const std::string& field);

/// Any finite number; YamlFieldError naming `field` otherwise.
double yamlDouble(const YAML::Node& node, const std::string& field);

/// A whole number in [0, max]; YamlFieldError naming `field` otherwise.
int yamlCount(const YAML::Node& node, const std::string& field, int max = 1000000000);

/// A list of exactly N finite numbers.
template <int N>
Eigen::Matrix<double, N, 1> yamlVector(const YAML::Node& node, const std::string& field) {
  if (!node.IsSequence() || node.size() != N) failField(field, "expected a list of " + std::to_string(N) + " numbers");
  Eigen::Matrix<double, N, 1> v;
  for (int k = 0; k < N; ++k) v(k) = yamlDouble(node[k], field + "[" + std::to_string(k) + "]");
  return v;
}

/// A flow sequence of n numbers.
void yamlEmitVector(YAML::Emitter& out, const double* v, int n);

/// Quaternions whose norm is further than this from 1 are rejected; closer ones are normalised.
constexpr double kQuaternionNormTolerance = 1e-3;

/// {translation: [x, y, z], rotation: [qx, qy, qz, qw]} <-> pose; `field` names the node in errors. The
/// translation may be at most kMaxTranslationM (se3.h) long.
Eigen::Isometry3d parsePose(const YAML::Node& node, const std::string& field);
void emitPose(YAML::Emitter& out, const Eigen::Isometry3d& pose);

/// Writes `content` to a temporary file beside `path`, flushes it to disk and renames it over `path`,
/// so that a crash at any moment leaves either the old or the new file. Creates missing directories.
void writeFileAtomically(const std::string& path, const std::string& content);

}  // namespace handeye_ata
