#include "handeye_ata/ros/result_publisher.h"

#include "handeye_ata/core/error.h"
#include "handeye_ata/io/calibration_file.h"
#include "handeye_ata/io/sample_store.h"
#include "handeye_ata/ros/conversions.h"

namespace handeye_ata {

namespace {

// ~calibration_file (into `path`), loaded; throws when it is not given, cannot be read, or its samples contradict
// its setup.
ResultFile loadCalibration(const ros::NodeHandle& pnh, std::string* path) {
  if (!pnh.getParam("calibration_file", *path) || path->empty()) {
    throw HandEyeError(
        "parameter ~calibration_file is required (a handeye_ata result, an easy_handeye YAML or an "
        "easy_handeye2 .calib; with publish.launch, calibration_file:= or eye_on_hand:= for "
        "easy_handeye's default file)");
  }
  ResultFile calibration = loadDeployedCalibration(sessionPath(*path, ""));
  if (!calibration.diagnosis.empty()) {
    std::string causes;
    for (const auto& c : calibration.diagnosis) causes += (causes.empty() ? "" : ", ") + c;
    throw HandEyeError(*path + ": diagnosis: the samples of this calibration contradict its setup (" + causes +
                       "): its transform is not published; fix the mistake (the file's diagnosis.fix) and calibrate "
                       "again");
  }
  return calibration;
}

// The kind of calibration the caller expects (publish.launch's eye_on_hand, or the robot frame it overrides):
// a file of the other kind would put the camera on the wrong frame.
void checkExpectedSetup(const ros::NodeHandle& pnh, const ResultFile& calibration, const std::string& path) {
  std::string expected;
  if (!pnh.getParam("expected_setup", expected) || expected.empty()) return;
  Setup want;
  try {
    want = parseSetup(expected);
  } catch (const HandEyeError& e) {
    throw HandEyeError(std::string("~expected_setup: ") + e.what());
  }
  if (want != calibration.setup) {
    const auto kind = [](Setup s) { return s == Setup::EyeInHand ? "eye-on-hand" : "eye-on-base"; };
    throw HandEyeError(path + ": an " + std::string(kind(calibration.setup)) + " calibration, but an " + kind(want) +
                       " one was asked for (eye_on_hand:=" + (want == Setup::EyeInHand ? "true" : "false") +
                       ", or the robot frame override)");
  }
}

// Like easy_handeye's publisher: the frames of the file unless overridden (name clashes in a new setup).
void applyFrameOverrides(const ros::NodeHandle& pnh, ResultFile* calibration) {
  std::string parent, child;
  if (pnh.getParam("parent_frame", parent) && !parent.empty()) calibration->parent_frame = parent;
  if (pnh.getParam("child_frame", child) && !child.empty()) calibration->child_frame = child;
  for (std::string* frame : {&calibration->parent_frame, &calibration->child_frame, &calibration->child_frame_right}) {
    *frame = normalizedFrame(*frame);  // tf1-style "/name" (an easy_handeye file, an override)
  }
}

// The static transforms to publish: the camera's (or with `inverse` its inverse), and a stereo result's right camera.
std::vector<geometry_msgs::TransformStamped> transformsToPublish(const ros::NodeHandle& pnh, const ResultFile& c,
                                                                 bool inverse, const ros::Time& now) {
  std::vector<geometry_msgs::TransformStamped> transforms = {
      inverse ? toTransformStamped(c.parent_T_child.inverse(), c.child_frame, c.parent_frame, now)
              : toTransformStamped(c, now)};
  // A stereo result also holds the right camera's transform: publish both cameras, unless another node publishes
  // the stereo extrinsic (camera -> camera_right), which would make it a second parent of the right camera.
  bool publish_right = true;
  pnh.getParam("publish_right", publish_right);
  const bool has_right = c.parent_T_child_right && !c.child_frame_right.empty();
  if (inverse && publish_right && has_right) {
    ROS_WARN(
        "handeye_publisher: inverse: the right camera %s is not published (the parent %s has the left camera "
        "as its parent now)",
        c.child_frame_right.c_str(), c.parent_frame.c_str());
  }
  if (!inverse && publish_right && has_right) {
    transforms.push_back(toTransformStamped(*c.parent_T_child_right, c.parent_frame, c.child_frame_right, now));
  }
  return transforms;
}

}  // namespace

ResultPublisher::ResultPublisher(ros::NodeHandle pnh) {
  std::string path;
  calibration_ = loadCalibration(pnh, &path);
  checkExpectedSetup(pnh, calibration_, path);
  applyFrameOverrides(pnh, &calibration_);
  const ros::Time now = ros::Time::now();
  // inverse (easy_handeye's argument): the camera is the parent, child -> parent, for a TF tree rooted at the camera.
  bool inverse = false;
  pnh.getParam("inverse", inverse);
  broadcaster_.sendTransform(transformsToPublish(pnh, calibration_, inverse, now));
  const Eigen::Vector3d t = calibration_.parent_T_child.translation();
  ROS_INFO("handeye_publisher: %s -> %s%s from %s (%s): translation [%.6f, %.6f, %.6f] m",
           calibration_.parent_frame.c_str(), calibration_.child_frame.c_str(), inverse ? " (published inverse)" : "",
           path.c_str(), calibration_.method.empty() ? "handeye_ata" : calibration_.method.c_str(), t.x(), t.y(),
           t.z());
}

}  // namespace handeye_ata
