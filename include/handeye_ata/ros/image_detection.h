// Target detection in sensor_msgs/Image messages: the image checks, the mono8 conversion, the camera model from
// a camera file or camera_info, and the detector. Shared by the target_detector node and handeye_from_bag (images
// in a bag), so that live and offline detect the same poses in the same images.
#pragma once

#include <sensor_msgs/CameraInfo.h>
#include <sensor_msgs/Image.h>

#include <opencv2/core.hpp>
#include <optional>
#include <string>

#include "handeye_ata/detection/camera_model.h"
#include "handeye_ata/detection/detector.h"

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
/// in problems ("left image"), `info_topic` the camera_info awaited when there is no model yet.
ImageDetection detectInImage(const TargetDetector& detector, const sensor_msgs::ImageConstPtr& image,
                             const CameraSource& camera, const std::string& who, const std::string& info_topic);

}  // namespace handeye_ata
