// Target detection in sensor_msgs/Image messages: the image checks, the mono8 conversion, the camera model from
// a camera file or camera_info, and the detector, for one image or a stereo pair (left and right on two threads).
// Shared by the target_detector node, handeye_from_bag (images in a bag) and handeye_bench_detection, so that live
// and offline detect the same poses in the same images, and the benchmark times the node's code.
#pragma once

#include <sensor_msgs/CameraInfo.h>
#include <sensor_msgs/Image.h>

#include <opencv2/core.hpp>
#include <optional>
#include <string>

#include "handeye_ata/detection/camera_model.h"
#include "handeye_ata/detection/detector.h"
#include "handeye_ata/detection/detector_settings.h"
#include "handeye_ata/detection/stereo.h"

namespace handeye_ata {

/// What can be wrong with an image before detection (the node counts each on its ~status).
enum class ImageProblem { None, EmptyImage, BadEncoding, MissingCameraInfo, CameraInfoMismatch };

/// One camera's model: fixed from a camera file, or the latest camera_info (a refused one leaves no model, so
/// that images are refused until a good one comes, rather than detected with a stale one).
class CameraSource {
 public:
  /// Throws HandEyeError when the file cannot be read.
  void setFile(const std::string& path, bool rectified);
  /// Returns false (and keeps the reason) when the camera_info is refused; `topic` names it in the reason.
  bool onCameraInfo(const sensor_msgs::CameraInfo& info, const std::string& topic, bool rectified);

  const std::optional<PinholeCamera>& model() const { return model_; }
  bool fromFile() const { return from_file_; }
  const std::string& infoError() const { return info_error_; }

 private:
  std::optional<PinholeCamera> model_;
  bool from_file_ = false;
  std::string info_error_;
};

struct ImageDetection {
  ImageProblem problem = ImageProblem::None;
  std::string what;     // the problem, for people ("" when none)
  cv::Mat gray;         // the image as mono8 (shares the message's data when it already is mono8)
  Detection detection;  // when problem is None
};

/// Checks the image, converts it to mono8 and runs the detector with the camera's model. `who` names the image
/// in problems ("left image"), `info_topic` the camera_info awaited when there is no model yet. With `track`, the
/// search starts where the board was in the camera's previous image (TargetDetector::detect) and updates it.
ImageDetection detectInImage(const TargetDetector& detector, const sensor_msgs::ImageConstPtr& image,
                             const CameraSource& camera, const std::string& who, const std::string& info_topic,
                             TargetTrack* track = nullptr);

/// One camera's detection: its model, its own detector (libapriltag's keeps state: one per thread) and where its
/// board was in the previous image it was given. The images must come in their order in time.
class CameraDetector {
 public:
  /// `who` names the camera's images in problems ("image", "left image").
  CameraDetector(const DetectorSettings& settings, const std::string& who);

  CameraSource& source() { return source_; }
  const CameraSource& source() const { return source_; }
  /// detectInImage with the camera's track; `info_topic` names the camera_info awaited.
  ImageDetection detect(const sensor_msgs::ImageConstPtr& image, const std::string& info_topic);

 private:
  std::string who_;
  TargetDetector detector_;
  TargetTrack track_;
  CameraSource source_;
};

/// A stereo pair's detections: each image's, and when both images could be detected in (no ImageProblem), the
/// pair checked against the stereo extrinsic (checkStereoConsistency).
struct StereoImageDetection {
  ImageDetection left, right;
  bool detected = false;  // neither image had a problem: `pair` holds both detections and the check
  StereoDetection pair;
};

/// Detects the left image on the calling thread and the right one on a second thread at the same time, then checks
/// the pair. `left_info_topic` / `right_info_topic` name the camera_infos awaited.
StereoImageDetection detectStereoImages(CameraDetector& left, const sensor_msgs::ImageConstPtr& left_image,
                                        const std::string& left_info_topic, CameraDetector& right,
                                        const sensor_msgs::ImageConstPtr& right_image,
                                        const std::string& right_info_topic, const StereoCheckOptions& check);

}  // namespace handeye_ata
