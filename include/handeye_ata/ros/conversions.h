// The one place that converts between ROS messages and core types (docs/architecture.md).
// Poses: geometry_msgs translation in metres, quaternion [x, y, z, w]; core Eigen::Isometry3d a_T_b.
#pragma once

#include <XmlRpcValue.h>
#include <geometry_msgs/Pose.h>
#include <geometry_msgs/PoseStamped.h>
#include <geometry_msgs/PoseWithCovarianceStamped.h>
#include <geometry_msgs/Transform.h>
#include <geometry_msgs/TransformStamped.h>
#include <ros/time.h>
#include <sensor_msgs/CameraInfo.h>
#include <std_msgs/Header.h>
#include <yaml-cpp/yaml.h>

#include <Eigen/Geometry>
#include <optional>
#include <string>

#include "handeye_ata/ComputeHandEye.h"
#include "handeye_ata/SampleInfo.h"
#include "handeye_ata/SetupMistake.h"
#include "handeye_ata/Status.h"
#include "handeye_ata/StereoTargetDetection.h"
#include "handeye_ata/TargetDetection.h"
#include "handeye_ata/core/pairing.h"
#include "handeye_ata/detection/camera_model.h"
#include "handeye_ata/detection/detector.h"
#include "handeye_ata/detection/stereo.h"
#include "handeye_ata/io/yaml_io.h"
#include "handeye_ata/pipeline/calibration.h"

namespace handeye_ata {

/// Raw values of a pose message (quaternion not normalised, so the pairing can reject a bad one).
StampedPose toStampedPose(const geometry_msgs::PoseStamped& msg);
StampedPose toStampedPose(const geometry_msgs::TransformStamped& msg);

constexpr const char* kPoseStampedType = "geometry_msgs/PoseStamped";
constexpr const char* kTransformStampedType = "geometry_msgs/TransformStamped";
constexpr const char* kPoseWithCovarianceStampedType = "geometry_msgs/PoseWithCovarianceStamped";
constexpr const char* kTargetDetectionType = "handeye_ata/TargetDetection";

/// A PoseStamped or TransformStamped held by a type-erased message: topic_tools::ShapeShifter (live)
/// or rosbag::MessageInstance (bag), which share getDataType() and instantiate<T>(). nullopt for any
/// other type, so one topic accepts both (dVRK 2.0-2.1 publish TransformStamped, 1.x and 2.2+ PoseStamped).
template <class AnyMessage>
std::optional<StampedPose> poseFromAnyMessage(const AnyMessage& message) {
  const std::string type = message.getDataType();
  if (type == kPoseStampedType) {
    const auto pose = message.template instantiate<geometry_msgs::PoseStamped>();
    if (pose) return toStampedPose(*pose);
  } else if (type == kTransformStampedType) {
    const auto transform = message.template instantiate<geometry_msgs::TransformStamped>();
    if (transform) return toStampedPose(*transform);
  }
  return std::nullopt;
}

// ---- pose covariances ----
// The core's convention (core/types.h, Sample::camera_covariance): the covariance of [w; v] with the measured pose
// = pose * [exp(w) | v], i.e. the error right-multiplied, on the axes of the pose's own (child) frame, rotation
// first. ROS's PoseWithCovariance: of [x, y, z, rotX, rotY, rotZ], the error in the parent (header) frame,
// translation first: measured position = position + [x, y, z], measured orientation = exp([rotX, rotY, rotZ]) *
// orientation (small rotations about the parent's fixed axes). With R the pose's rotation, [x y z] = R v and
// [rotX rotY rotZ] = R w, so C_ros = M C M^T with M = [0 R; R 0].

/// Core convention -> PoseWithCovariance's row-major 36 numbers, for the pose parent_T_pose.
boost::array<double, 36> toRosCovariance(const Matrix6d& covariance, const Eigen::Isometry3d& parent_T_pose);
/// PoseWithCovariance's 36 numbers -> core convention.
Matrix6d fromRosCovariance(const boost::array<double, 36>& covariance, const Eigen::Isometry3d& parent_T_pose);
/// The pose with its covariance (core convention) as PoseWithCovarianceStamped in `header`'s frame.
geometry_msgs::PoseWithCovarianceStamped toPoseWithCovarianceStamped(const Eigen::Isometry3d& frame_T_pose,
                                                                     const Matrix6d& covariance,
                                                                     const std_msgs::Header& header);

// ---- target observations (what the calibrator takes as a target pose) ----

/// A target message: a pose (PoseStamped, TransformStamped), a pose with covariance (PoseWithCovarianceStamped:
/// the covariance kept, converted; an all-zero one means none) or a handeye_ata/TargetDetection (its covariance,
/// and its corners in the camera model of a samples file, cornersInSampleModel).
struct TargetMessage {
  bool recognised = false;                       // one of those types
  std::optional<TargetObservation> observation;  // unset for a detection that was not accepted (ok false)
  std::optional<CameraModel> camera;             // TargetDetection: the model its corners are in
};
TargetMessage toTargetMessage(const geometry_msgs::PoseWithCovarianceStamped& msg);
TargetMessage toTargetMessage(const TargetDetection& msg);

/// A target message held by a type-erased message (ShapeShifter live, MessageInstance in a bag; see
/// poseFromAnyMessage); recognised false for any other type.
template <class AnyMessage>
TargetMessage targetFromAnyMessage(const AnyMessage& message) {
  const std::string type = message.getDataType();
  TargetMessage out;
  if (type == kPoseWithCovarianceStampedType) {
    if (const auto m = message.template instantiate<geometry_msgs::PoseWithCovarianceStamped>()) {
      return toTargetMessage(*m);
    }
  } else if (type == kTargetDetectionType) {
    if (const auto m = message.template instantiate<TargetDetection>()) return toTargetMessage(*m);
  } else if (const auto pose = poseFromAnyMessage(message)) {
    out.recognised = true;
    out.observation = TargetObservation();
    out.observation->pose = *pose;
  }
  return out;
}
/// Why a message of `type` on `topic` is not taken as a pose, for the log and the status. geometry_msgs/Pose (the
/// dVRK 1.x compatibility mode v1_3_0) is refused by name: it has no stamp, so it cannot be paired with the camera
/// by time (its arrival time would add the transport delay and its jitter to every sample); TF or a stamped topic
/// of the same robot can.
/// `target`: a target topic, which takes PoseWithCovarianceStamped and handeye_ata/TargetDetection too.
std::string poseTypeProblem(const std::string& topic, const std::string& type, bool target = false);

Eigen::Isometry3d toIsometry(const geometry_msgs::Transform& msg);
Eigen::Isometry3d toIsometry(const geometry_msgs::Pose& msg);
geometry_msgs::Transform toTransformMsg(const Eigen::Isometry3d& pose);
/// The TF parent -> child carrying parent_T_child.
geometry_msgs::TransformStamped toTransformStamped(const Eigen::Isometry3d& parent_T_child, const std::string& parent,
                                                   const std::string& child, const ros::Time& stamp);
geometry_msgs::TransformStamped toTransformStamped(const ResultFile& result, const ros::Time& stamp);
/// A pose as PoseStamped in `frame` (the target pose a detector publishes).
geometry_msgs::PoseStamped toPoseStamped(const Eigen::Isometry3d& frame_T_pose, const std::string& frame,
                                         const ros::Time& stamp);

/// A parameter tree (what ros::param::get returns for a namespace, as rosparam loads a YAML file) as YAML,
/// so that the core's YAML readers parse node parameters and files the same way.
YAML::Node toYamlNode(const XmlRpc::XmlRpcValue& value);
std::string toYaml(const XmlRpc::XmlRpcValue& value);

SampleInfo toSampleInfo(const Sample& sample, int index);

/// The pairing counters and the motion diversity into the ~status message (header and the node's own
/// fields are left to the caller).
void fillStatus(const PairingStats& stats, const MotionDiagnostics& diversity, Status* status);

/// A setup mistake (pipeline/diagnosis.h) as msg/SetupMistake.msg.
handeye_ata::SetupMistake toDiagnosisMsg(const DiagnosedCause& cause);

/// A calibration result into the /compute_handeye response (success and message left to the caller); in
/// stereo also the right camera's transform, and the setup mistakes found.
void fillResponse(const CalibrationResult& result, const ros::Time& stamp, ComputeHandEye::Response* response);

// ---- detection ----

geometry_msgs::Pose toPoseMsg(const Eigen::Isometry3d& pose);

/// sensor_msgs/CameraInfo -> camera calibration; throws HandEyeError (naming `source`, e.g. the topic) for an
/// uncalibrated camera (K = 0), an unsupported distortion model, or binning / a region of interest, which the
/// detector does not model.
CameraCalibration fromCameraInfo(const sensor_msgs::CameraInfo& info, const std::string& source);

/// Detection -> message, stamped with the image's header, with the camera model its corners are in.
TargetDetection toDetectionMsg(const Detection& detection, const std_msgs::Header& header, const PinholeCamera& camera);
StereoTargetDetection toStereoDetectionMsg(const StereoDetection& pair, const std_msgs::Header& left_header,
                                           const std_msgs::Header& right_header, const PinholeCamera& left_camera,
                                           const PinholeCamera& right_camera);
/// The camera model of a TargetDetection message's corners.
PinholeCamera cameraOf(const TargetDetection& msg);

}  // namespace handeye_ata
