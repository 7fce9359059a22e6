#include "handeye_ata/bench/opencv_handeye.h"

#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>

#include "handeye_ata/core/error.h"
#include "handeye_ata/core/se3.h"

namespace handeye_ata {
namespace bench {

namespace {

cv::HandEyeCalibrationMethod methodOf(const std::string& name) {
  if (name == "opencv_tsai") return cv::CALIB_HAND_EYE_TSAI;
  if (name == "opencv_park") return cv::CALIB_HAND_EYE_PARK;
  if (name == "opencv_horaud") return cv::CALIB_HAND_EYE_HORAUD;
  if (name == "opencv_andreff") return cv::CALIB_HAND_EYE_ANDREFF;
  if (name == "opencv_daniilidis") return cv::CALIB_HAND_EYE_DANIILIDIS;
  throw HandEyeError("unknown OpenCV method '" + name + "'");
}

void toCv(const Eigen::Isometry3d& T, std::vector<cv::Mat>* R, std::vector<cv::Mat>* t) {
  cv::Mat r(3, 3, CV_64F), v(3, 1, CV_64F);
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) r.at<double>(i, j) = T.linear()(i, j);
    v.at<double>(i) = T.translation()(i);
  }
  R->push_back(r);
  t->push_back(v);
}

}  // namespace

const std::vector<std::string>& opencvMethodNames() {
  static const std::vector<std::string> names = {"opencv_tsai", "opencv_park", "opencv_horaud", "opencv_andreff",
                                                 "opencv_daniilidis"};
  return names;
}

OpencvResult opencvHandEye(const SampleSet& set, const std::string& method, const std::vector<int>& indices) {
  const cv::HandEyeCalibrationMethod m = methodOf(method);
  std::vector<cv::Mat> R_gripper2base, t_gripper2base, R_target2cam, t_target2cam;
  const size_t n = indices.empty() ? set.samples.size() : indices.size();
  for (size_t k = 0; k < n; ++k) {
    const Sample& s = set.samples[indices.empty() ? k : static_cast<size_t>(indices[k])];
    toCv(anchorTParent(set.setup, s.base_T_effector), &R_gripper2base, &t_gripper2base);
    toCv(s.camera_T_target, &R_target2cam, &t_target2cam);
  }
  OpencvResult out;
  try {
    cv::Mat R, t;
    cv::calibrateHandEye(R_gripper2base, t_gripper2base, R_target2cam, t_target2cam, R, t, m);
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    for (int i = 0; i < 3; ++i) {
      for (int j = 0; j < 3; ++j) T.linear()(i, j) = R.at<double>(i, j);
      T.translation()(i) = t.at<double>(i);
    }
    if (isFinite(T) && isRotation(T.linear(), 1e-6)) {
      out.parent_T_camera = T;
    } else {
      out.error = "non-finite or non-orthonormal result";
    }
  } catch (const cv::Exception& e) {
    out.error = e.what();
  }
  return out;
}

}  // namespace bench
}  // namespace handeye_ata
