#include "handeye_ata/io/yaml_util.h"

#include <cerrno>
#include <cmath>
#include <cstring>
#include <fstream>
#include <sstream>

#include "handeye_ata/core/error.h"

namespace handeye_ata {

std::string readTextFile(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw HandEyeError(path + ": cannot open (" + std::strerror(errno) + ")");
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

YAML::Node loadYaml(const std::string& text, const std::string& source) {
  try {
    return YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw HandEyeError(source + ": invalid YAML: " + e.what());
  }
}

YAML::Node loadYamlMapping(const std::string& text, const std::string& source) {
  YAML::Node root = loadYaml(text, source);
  if (!root.IsMap()) throw HandEyeError(source + ": not a YAML mapping");
  return root;
}

double yamlNumber(const YAML::Node& node, const std::string& key, Sign sign) {
  double v;
  try {
    v = node.as<double>();
  } catch (const YAML::Exception&) {
    throw HandEyeError(key + ": expected a number");
  }
  const bool positive = sign == Sign::Positive;
  if (!std::isfinite(v) || v < 0.0 || (positive && v == 0.0)) {
    throw HandEyeError(key + ": must be " + (positive ? "positive" : "non-negative"));
  }
  return v;
}

std::string yamlText(const YAML::Node& node, const std::string& key) {
  if (!node.IsScalar()) throw HandEyeError(key + ": expected a string");
  return node.as<std::string>();
}

bool yamlFlag(const YAML::Node& node, const std::string& key) {
  try {
    return node.as<bool>();
  } catch (const YAML::Exception&) {
    throw HandEyeError(key + ": expected true or false");
  }
}

}  // namespace handeye_ata
