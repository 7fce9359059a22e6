#include "handeye_ata/ros/conversions.h"

#include <tf2_eigen/tf2_eigen.h>

#include "handeye_ata/core/error.h"

namespace handeye_ata {
namespace ros_conversions {

geometry_msgs::Pose toPoseMsg(const Eigen::Isometry3d& pose) { return tf2::toMsg(pose); }

CameraCalibration fromCameraInfo(const sensor_msgs::CameraInfo& info, const std::string& source) {
  if (info.binning_x > 1 || info.binning_y > 1 || info.roi.width != 0 || info.roi.height != 0) {
    throw HandEyeError(source + ": binning and regions of interest are not supported; publish full-resolution images");
  }
  return cameraFromArrays(static_cast<int>(info.width), static_cast<int>(info.height), info.distortion_model, info.D,
                          std::vector<double>(info.K.begin(), info.K.end()),
                          std::vector<double>(info.R.begin(), info.R.end()),
                          std::vector<double>(info.P.begin(), info.P.end()), source);
}

TargetDetection toDetectionMsg(const Detection& d, const std_msgs::Header& header) {
  TargetDetection m;
  m.header = header;
  m.ok = d.ok();
  m.status = toString(d.status);
  m.reason = d.reason;
  m.has_pose = d.has_pose;
  if (d.has_pose) m.pose = toPoseMsg(d.camera_T_target);
  else m.pose.orientation.w = 1.0;
  m.rms_px = d.rms_px;
  m.obliquity_deg = d.obliquity_deg;
  m.corners = static_cast<uint32_t>(d.corners);
  m.tags = static_cast<uint32_t>(d.tags);
  for (size_t i = 0; i < d.image_points.size(); ++i) {
    geometry_msgs::Point32 p, X;
    p.x = static_cast<float>(d.image_points[i].x);
    p.y = static_cast<float>(d.image_points[i].y);
    m.image_points.push_back(p);
    if (i < d.target_points.size()) {
      X.x = static_cast<float>(d.target_points[i].x);
      X.y = static_cast<float>(d.target_points[i].y);
      X.z = static_cast<float>(d.target_points[i].z);
      m.target_points.push_back(X);
    }
    if (i < d.point_ids.size()) m.point_ids.push_back(static_cast<uint32_t>(d.point_ids[i]));
  }
  return m;
}

StereoTargetDetection toStereoDetectionMsg(const StereoDetection& pair, const std_msgs::Header& left_header,
                                           const std_msgs::Header& right_header) {
  StereoTargetDetection m;
  m.header = left_header;
  m.left = toDetectionMsg(pair.left, left_header);
  m.right = toDetectionMsg(pair.right, right_header);
  m.ok = pair.ok;
  m.reason = pair.reason;
  m.checked = pair.checked;
  m.rotation_difference_deg = pair.rotation_difference_deg;
  m.translation_difference_m = pair.translation_difference_m;
  return m;
}

YAML::Node toYaml(const XmlRpc::XmlRpcValue& value) {
  XmlRpc::XmlRpcValue v = value;  // the accessors are not const
  switch (v.getType()) {
    case XmlRpc::XmlRpcValue::TypeBoolean: return YAML::Node(static_cast<bool>(v));
    case XmlRpc::XmlRpcValue::TypeInt: return YAML::Node(static_cast<int>(v));
    case XmlRpc::XmlRpcValue::TypeDouble: return YAML::Node(static_cast<double>(v));
    case XmlRpc::XmlRpcValue::TypeString: return YAML::Node(static_cast<std::string>(v));
    case XmlRpc::XmlRpcValue::TypeArray: {
      YAML::Node n(YAML::NodeType::Sequence);
      for (int i = 0; i < v.size(); ++i) n.push_back(toYaml(v[i]));
      return n;
    }
    case XmlRpc::XmlRpcValue::TypeStruct: {
      YAML::Node n(YAML::NodeType::Map);
      for (auto it = v.begin(); it != v.end(); ++it) n[it->first] = toYaml(it->second);
      return n;
    }
    default: return YAML::Node();
  }
}

}  // namespace ros_conversions
}  // namespace handeye_ata
