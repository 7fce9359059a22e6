#include "handeye_ata/ros/image_detection.h"

#include <cv_bridge/cv_bridge.h>

#include <future>

#include "handeye_ata/core/error.h"
#include "handeye_ata/ros/camera_models.h"
#include "handeye_ata/ros/conversions.h"

namespace handeye_ata {

void CameraSource::setFile(const std::string& path, bool rectified) {
  model_ = loadPinholeCamera(path, rectified);
  from_file_ = true;
  info_error_.clear();
}

bool CameraSource::onCameraInfo(const sensor_msgs::CameraInfo& info, const std::string& topic, bool rectified) {
  if (from_file_) return true;
  try {
    model_ = pinholeCamera(info, rectified, topic);
    info_error_.clear();
    return true;
  } catch (const HandEyeError& e) {
    model_.reset();
    info_error_ = e.what();
    return false;
  }
}

ImageDetection detectInImage(const TargetDetector& detector, const sensor_msgs::ImageConstPtr& image,
                             const CameraSource& camera, const std::string& who, const std::string& info_topic,
                             TargetTrack* track) {
  ImageDetection out;
  const auto fail = [&](ImageProblem problem, const std::string& what) {
    out.problem = problem;
    out.what = what;
    return out;
  };
  if (image->width == 0 || image->height == 0 ||
      image->data.size() < static_cast<size_t>(image->step) * image->height || image->step < image->width) {
    return fail(ImageProblem::EmptyImage, who + ": empty or truncated (" + std::to_string(image->width) + " x " +
                                              std::to_string(image->height) + ", " +
                                              std::to_string(image->data.size()) + " bytes)");
  }
  try {
    out.gray = cv_bridge::toCvShare(image, "mono8")->image;
  } catch (const std::exception& e) {  // cv_bridge::Exception, or cv::Exception from a conversion
    return fail(ImageProblem::BadEncoding,
                who + ": encoding '" + image->encoding + "' cannot be converted to mono8 (" + e.what() + ")");
  }
  if (!camera.model()) {
    if (!camera.infoError().empty()) return fail(ImageProblem::CameraInfoMismatch, who + ": " + camera.infoError());
    return fail(ImageProblem::MissingCameraInfo, who + ": no camera_info received yet on " + info_topic);
  }
  try {
    out.detection =
        track ? detector.detect(out.gray, *camera.model(), *track) : detector.detect(out.gray, *camera.model());
  } catch (const HandEyeError& e) {
    return fail(ImageProblem::CameraInfoMismatch, who + ": " + e.what());
  } catch (const std::exception& e) {  // OpenCV on pathological input: report it, stay alive
    return fail(ImageProblem::CameraInfoMismatch, who + ": detection failed: " + e.what());
  }
  return out;
}

CameraDetector::CameraDetector(const DetectorSettings& settings, const std::string& who)
    : who_(who), detector_(settings.target, settings.detection) {}

ImageDetection CameraDetector::detect(const sensor_msgs::ImageConstPtr& image, const std::string& info_topic) {
  ImageDetection d = detectInImage(detector_, image, source_, who_, info_topic, &track_);
  // An image that could not be detected in says nothing of where the board is: search the next one whole.
  if (d.problem != ImageProblem::None) track_ = TargetTrack();
  return d;
}

StereoImageDetection detectStereoImages(CameraDetector& left, const sensor_msgs::ImageConstPtr& left_image,
                                        const std::string& left_info_topic, CameraDetector& right,
                                        const sensor_msgs::ImageConstPtr& right_image,
                                        const std::string& right_info_topic, const StereoCheckOptions& check) {
  StereoImageDetection out;
  // detectInImage catches what the detector throws, so the second thread ends with its result.
  std::future<ImageDetection> right_detection =
      std::async(std::launch::async, [&] { return right.detect(right_image, right_info_topic); });
  out.left = left.detect(left_image, left_info_topic);
  out.right = right_detection.get();
  if (out.left.problem != ImageProblem::None || out.right.problem != ImageProblem::None) return out;
  out.detected = true;
  out.pair.left = out.left.detection;
  out.pair.right = out.right.detection;
  checkStereoConsistency(out.pair, check);
  return out;
}

}  // namespace handeye_ata
