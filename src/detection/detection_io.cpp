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
  out << YAML::EndMap << YAML::EndSeq;
  const std::string s = out.c_str();
  return "- " + s.substr(1, s.size() - 2) + "\n";
}

}  // namespace handeye_ata
