// The one place that converts between ROS messages and core types (see ../shared/ARCHITECTURE.md).
// Poses: Eigen::Isometry3d a_T_b <-> geometry_msgs/Pose of frame b in frame a, metres.
#pragma once

#include <geometry_msgs/Pose.h>
#include <sensor_msgs/CameraInfo.h>
#include <std_msgs/Header.h>
#include <xmlrpcpp/XmlRpcValue.h>
#include <yaml-cpp/yaml.h>

#include <Eigen/Geometry>
#include <string>

#include "handeye_ata/StereoTargetDetection.h"
#include "handeye_ata/TargetDetection.h"
#include "handeye_ata/detection/camera_model.h"
#include "handeye_ata/detection/detector.h"
#include "handeye_ata/detection/stereo.h"

namespace handeye_ata {
namespace ros_conversions {

geometry_msgs::Pose toPoseMsg(const Eigen::Isometry3d& pose);

/// sensor_msgs/CameraInfo -> camera calibration; throws HandEyeError (naming `source`, e.g. the topic) for an
/// uncalibrated camera (K = 0), an unsupported distortion model, or binning / a region of interest, which the
/// detector does not model.
CameraCalibration fromCameraInfo(const sensor_msgs::CameraInfo& info, const std::string& source);

/// Detection -> message, stamped with the image's header.
TargetDetection toDetectionMsg(const Detection& detection, const std_msgs::Header& header);
StereoTargetDetection toStereoDetectionMsg(const StereoDetection& pair, const std_msgs::Header& left_header,
                                           const std_msgs::Header& right_header);

/// A parameter-server value (as rosparam loads a YAML file) as YAML, so that the core's YAML readers parse
/// node parameters and files the same way.
YAML::Node toYaml(const XmlRpc::XmlRpcValue& value);

}  // namespace ros_conversions
}  // namespace handeye_ata
