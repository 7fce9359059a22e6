// Target detection and pose: corners by OpenCV (chessboard), libapriltag (apriltag_grid) or OpenCV's ArUco markers
// and the chessboard corners between them (charuco), pose by PnP (IPPE for the planar target, then
// Levenberg-Marquardt refinement of the reprojection error), and the pose's covariance from the corner residuals.
//
// Result frame: camera_T_target = pose of the target frame (detection/target.h) in the camera's optical
// frame (detection/camera_model.h), metres.
//
// Covariance (Detection::covariance), in the convention of a sample's camera_covariance (core/types.h): of the
// 6-vector [log(R^T R_measured); R^T (t_measured - t)] for T = camera_T_target, i.e. the error right-multiplied
// onto the pose, on the target frame's axes (rad, m). First order: sigma^2 (J^T J)^-1, J the Jacobian of the
// corners' pixels with respect to that 6-vector and sigma^2 the corners' residual sum of squares over its
// redundancy 2 N - 6 (the pixel noise, assumed independent and alike for every corner and axis).
//
// Speed: the board is searched in a reduced image (chessboard: scaled down to chessboard_search_width_px;
// apriltag_grid: libapriltag's quad_decimate) and its corners refined at full resolution (cornerSubPix; the
// tags' edges), so the search's cost falls with the pixel count while the corners keep their accuracy. A
// TargetTrack carries where the board was in the camera's previous image: the next search looks in that region
// first, at the whole search's scale, and searches the whole image when the board is not there.
#pragma once

#include <Eigen/Geometry>
#include <memory>
#include <opencv2/core.hpp>
#include <optional>
#include <string>
#include <vector>

#include "handeye_ata/core/se3.h"
#include "handeye_ata/detection/camera_model.h"
#include "handeye_ata/detection/target.h"

namespace YAML {
class Node;
}

namespace handeye_ata {

/// Every key of config/target_detector.yaml's `detection:` block, with the same defaults.
struct DetectorOptions {
  double max_rms_px = 1.0;          // reject when the reprojection RMS exceeds this (px)
  double max_obliquity_deg = 65.0;  // reject when the target normal is further than this from the line of sight
  // chessboard
  bool chessboard_sb = true;              // findChessboardCornersSB (true) or findChessboardCorners + cornerSubPix
  bool chessboard_sb_accuracy = false;    // SB only: CALIB_CB_ACCURACY (slower; cornerSubPix refines anyway)
  bool chessboard_fast_check = true;      // classic only: CALIB_CB_FAST_CHECK, quick rejection of boardless images
  bool chessboard_quick = true;           // first findChessboardCorners with global thresholds (a few ms)
  int subpix_window_px = 5;               // cornerSubPix half window (px), capped at 40% of a square; 0: none
  int chessboard_search_width_px = 1000;  // search wider images scaled down to this width (0: full size)
  // apriltag_grid
  int min_tags = 1;                 // fewer tags of the board seen: rejected (too few corners)
  int max_hamming = 1;              // accept tags decoded with at most this many corrected bits (0..2)
  double quad_decimate = 0.0;       // libapriltag quad_decimate (>= 1); 0 = chosen from the image or tag size
  double quad_sigma = 0.0;          // libapriltag quad_sigma: Gaussian blur before quad detection (px)
  bool refine_edges = true;         // libapriltag refine_edges
  double decode_sharpening = 0.25;  // libapriltag decode_sharpening
  int threads = 1;                  // libapriltag nthreads
  bool tag_edge_refine = true;      // re-locate each tag's black-square edges with sub-pixel profiles
  double tag_edge_reach_px = 12.0;  // edge profile length either side (px), capped at 1/2 cell in, 1 cell out
  // charuco
  int charuco_min_markers = 2;  // an inner corner is used when this many of its two neighbouring markers are seen
  // chessboard, apriltag_grid
  bool track = true;  // search first where the board was in the previous image (TargetTrack)
};

/// Applies the keys of a YAML mapping on top of `base` (unknown keys and invalid values throw HandEyeError
/// "SOURCE: KEY: reason").
DetectorOptions parseDetectorOptions(const YAML::Node& node, const std::string& source,
                                     const DetectorOptions& base = DetectorOptions());
/// Reads the `detection:` mapping of a file such as config/target_detector.yaml (other keys are the node's
/// and ignored here); a file without `detection:` gives `base`.
DetectorOptions loadDetectorOptions(const std::string& path, const DetectorOptions& base = DetectorOptions());

enum class DetectionStatus { Ok, NoTarget, TooFewCorners, PnpFailed, RmsTooHigh, TooOblique };
/// Short machine-friendly name: ok, no_target, too_few_corners, pnp_failed, rms_too_high, too_oblique.
std::string toString(DetectionStatus status);

struct Detection {
  DetectionStatus status = DetectionStatus::NoTarget;
  std::string reason;  // human-readable; empty when ok
  bool ok() const { return status == DetectionStatus::Ok; }
  /// True when a pose was computed (ok, or rejected by the RMS / obliquity checks).
  bool has_pose = false;
  Eigen::Isometry3d camera_T_target = Eigen::Isometry3d::Identity();
  double rms_px = 0.0;         // reprojection RMS over the corners (px)
  double obliquity_deg = 0.0;  // angle between the target's normal and the line of sight to its corners
  int corners = 0;             // corners used
  int tags = 0;                // apriltag_grid: tags used; charuco: markers seen
  /// With the pose: its covariance (see the file comment) and the pixel noise it was scaled by (px).
  std::optional<Matrix6d> covariance;
  double sigma_px = 0.0;
  /// Detected corners (px, in the input image) and their points in the target frame (metres), in the same
  /// order; ids are corner indices (chessboard: r * cols + c; grid: 4 * tag index + k; charuco: the ChArUco
  /// corner id r * (cols - 1) + c).
  std::vector<cv::Point2d> image_points;
  std::vector<cv::Point3d> target_points;
  std::vector<int> point_ids;
  /// Found in the region of a TargetTrack (false: by the search of the whole image).
  bool tracked = false;
  /// Symmetric target (isSymmetric, target.h): the image reads as well with the target turned, and this is the
  /// turn (targetTurn): the other reading is camera_T_target * target_T_turned, whose corner k is the target
  /// point target_T_turned^-1 * target_points[k]. Unset for targets with one reading.
  std::optional<Eigen::Isometry3d> target_T_turned;
};

/// Where the board was found in one camera's previous image (chessboard, apriltag_grid), for the search in the
/// next one. Each camera keeps its own; TargetDetector::detect updates it.
struct TargetTrack {
  bool valid = false;
  cv::Rect2d box;           // bounding box of the points found (px)
  double spacing_px = 0.0;  // chessboard: the longest corner spacing; apriltag_grid: the longest tag side (px)
  int tags = 0;             // apriltag_grid: tags found
};

/// Detects one target in 8-bit images (mono, BGR or BGRA). Not thread-safe (libapriltag's detector keeps
/// state): use one detector per thread.
class TargetDetector {
 public:
  explicit TargetDetector(const Target& target, const DetectorOptions& options = DetectorOptions());
  ~TargetDetector();
  TargetDetector(const TargetDetector&) = delete;
  TargetDetector& operator=(const TargetDetector&) = delete;

  /// Throws HandEyeError when the image is empty, not 8-bit, or not the camera's size; every failure to
  /// find the target is a Detection with ok() false and a reason. Searches the whole image.
  Detection detect(const cv::Mat& image, const PinholeCamera& camera) const;
  /// The same, searching first in the region of `track` (when options().track and the track is valid), and
  /// updating `track` from what is found (invalid when nothing is). The region is searched as the whole image is
  /// (same scale; apriltag_grid: the same decimated pixels and threshold tiles), so tracking only saves time: the
  /// tags found there have the whole search's corners, a chessboard's differ from them by cornerSubPix's
  /// convergence tolerance (from other first guesses).
  Detection detect(const cv::Mat& image, const PinholeCamera& camera, TargetTrack& track) const;

  const Target& target() const { return target_; }
  const DetectorOptions& options() const { return options_; }

 private:
  struct AprilTag;
  struct Aruco;
  Detection search(const cv::Mat& image, const PinholeCamera& camera, const TargetTrack* track) const;
  Target target_;
  DetectorOptions options_;
  std::unique_ptr<AprilTag> apriltag_;
  std::unique_ptr<Aruco> aruco_;
};

/// Pose from 2D-3D correspondences of the planar target (IPPE, then LM) and the quality checks, shared by
/// every target type. Fills pose, covariance, rms, obliquity, status and reason of `detection`.
void estimatePose(Detection& detection, const PinholeCamera& camera, const DetectorOptions& options);

/// Projects target-frame points into the image through the camera (distortion included).
std::vector<cv::Point2d> projectTargetPoints(const std::vector<cv::Point3d>& target_points,
                                             const Eigen::Isometry3d& camera_T_target, const PinholeCamera& camera);

/// Draws the detected corners, the target axes (x red, y green, z blue, one square/tag long) and a status
/// line into a BGR copy of `image`.
cv::Mat drawDetection(const cv::Mat& image, const Detection& detection, const PinholeCamera& camera,
                      const Target& target);

}  // namespace handeye_ata
