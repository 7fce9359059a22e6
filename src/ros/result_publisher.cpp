#include "handeye_ata/ros/result_publisher.h"

#include "handeye_ata/core/error.h"
#include "handeye_ata/io/calibration_file.h"
#include "handeye_ata/io/sample_store.h"
#include "handeye_ata/ros/conversions.h"

namespace handeye_ata {

ResultPublisher::ResultPublisher(ros::NodeHandle pnh) {
  std::string path;
  if (!pnh.getParam("calibration_file", path) || path.empty()) {
    throw HandEyeError("parameter ~calibration_file is required (a handeye_ata result or an easy_handeye YAML)");
  }
  calibration_ = loadDeployedCalibration(sessionPath(path, ""));
  // Like easy_handeye's publisher: the frames of the file unless overridden (name clashes in a new setup).
  std::string parent, child;
  if (pnh.getParam("parent_frame", parent) && !parent.empty()) calibration_.parent_frame = parent;
  if (pnh.getParam("child_frame", child) && !child.empty()) calibration_.child_frame = child;
  for (std::string* frame : {&calibration_.parent_frame, &calibration_.child_frame, &calibration_.child_frame_right}) {
    *frame = normalizedFrame(*frame);  // tf1-style "/name" (an easy_handeye file, an override)
  }
  const ros::Time now = ros::Time::now();
  std::vector<geometry_msgs::TransformStamped> transforms = {toTransformStamped(calibration_, now)};
  // A stereo result also holds the right camera's transform: publish both cameras, unless another node publishes
  // the stereo extrinsic (camera -> camera_right), which would make it a second parent of the right camera.
  bool publish_right = true;
  pnh.getParam("publish_right", publish_right);
  if (publish_right && calibration_.parent_T_child_right && !calibration_.child_frame_right.empty()) {
    transforms.push_back(toTransformStamped(*calibration_.parent_T_child_right, calibration_.parent_frame,
                                            calibration_.child_frame_right, now));
  }
  broadcaster_.sendTransform(transforms);
  const Eigen::Vector3d t = calibration_.parent_T_child.translation();
  ROS_INFO("handeye_publisher: %s -> %s from %s (%s): translation [%.6f, %.6f, %.6f] m",
           calibration_.parent_frame.c_str(), calibration_.child_frame.c_str(), path.c_str(),
           calibration_.method.empty() ? "handeye_ata" : calibration_.method.c_str(), t.x(), t.y(), t.z());
}

}  // namespace handeye_ata
