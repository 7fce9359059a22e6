#include "handeye_ata/detection/detection_io.h"

#include <yaml-cpp/yaml.h>

#include "handeye_ata/core/yaml_util.h"

namespace handeye_ata {

std::string failureEntry(const std::string& image, const std::string& reason) {
  YAML::Emitter out;
  out << YAML::Flow << YAML::BeginSeq << YAML::BeginMap;
  out << YAML::Key << "image" << YAML::Value << image;
  out << YAML::Key << "ok" << YAML::Value << false;
  out << YAML::Key << "reason" << YAML::Value << reason;
  out << YAML::EndMap << YAML::EndSeq;
  // A one-element flow sequence "[{...}]" becomes the block list item "- {...}".
  const std::string s = out.c_str();
  return "- " + s.substr(1, s.size() - 2) + "\n";
}

std::string detectionEntry(const std::string& image, const Detection& d) {
  if (!d.ok()) return failureEntry(image, d.reason);
  YAML::Emitter out;
  out.SetDoublePrecision(10);
  out << YAML::Flow << YAML::BeginSeq << YAML::BeginMap;
  out << YAML::Key << "image" << YAML::Value << image;
  out << YAML::Key << "ok" << YAML::Value << true;
  out << YAML::Key << "pose" << YAML::Value;
  emitPose(out, d.camera_T_target);
  out.SetDoublePrecision(4);
  out << YAML::Key << "rms_px" << YAML::Value << d.rms_px;
  out << YAML::Key << "corners" << YAML::Value << d.corners;
  if (d.target_T_turned) {
    out.SetDoublePrecision(10);
    out << YAML::Key << "symmetric" << YAML::Value;
    emitPose(out, *d.target_T_turned);
  }
  out << YAML::EndMap << YAML::EndSeq;
  const std::string s = out.c_str();
  return "- " + s.substr(1, s.size() - 2) + "\n";
}

Sample sampleFromDetection(const Detection& d, const PinholeCamera& camera, const Target& target, CameraModel* model) {
  Sample sample;
  sample.camera_T_target = d.camera_T_target;
  sample.camera_covariance = d.covariance;
  sample.target_T_turned = d.target_T_turned;
  ModelCorners corners = cornersInSampleModel(camera, d.image_points);
  if (model) *model = corners.model;
  sample.corners = std::move(corners.pixels);
  bool whole = static_cast<int>(d.point_ids.size()) == target.pointCount();
  for (size_t k = 0; k < d.point_ids.size() && whole; ++k) whole = d.point_ids[k] == static_cast<int>(k);
  if (!whole) sample.corner_ids = d.point_ids;
  return sample;
}

}  // namespace handeye_ata
