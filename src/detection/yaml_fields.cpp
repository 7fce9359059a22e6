#include "yaml_fields.h"

#include <cmath>

#include "handeye_ata/core/error.h"
#include "handeye_ata/core/yaml_util.h"

namespace handeye_ata {
namespace detail {

YAML::Node loadMapping(const std::string& text, const std::string& source) { return loadYamlMapping(text, source); }

void checkKeys(const YAML::Node& node, const std::set<std::string>& allowed, const std::string& source,
               const std::string& prefix) {
  for (const auto& kv : node) {
    const std::string key = kv.first.as<std::string>();
    if (allowed.count(key)) continue;
    std::string list;
    for (const auto& a : allowed) list += (list.empty() ? "" : ", ") + a;
    throw HandEyeError(source + ": " + prefix + key + ": unknown key (expected one of " + list + ")");
  }
}

YAML::Node requiredKey(const YAML::Node& node, const std::string& key, const std::string& source,
                       const std::string& prefix) {
  const YAML::Node child = node[key];
  if (!child) throw HandEyeError(source + ": " + prefix + key + ": missing");
  return child;
}

double number(const YAML::Node& node, const std::string& where) {
  double v = 0.0;
  try {
    if (!node.IsScalar()) throw YAML::Exception(YAML::Mark::null_mark(), "not a scalar");
    v = node.as<double>();
  } catch (const YAML::Exception&) {
    throw HandEyeError(where + ": expected a number");
  }
  if (!std::isfinite(v)) throw HandEyeError(where + ": not a finite number");
  return v;
}

double positiveNumber(const YAML::Node& node, const std::string& where) {
  const double v = number(node, where);
  if (v <= 0.0) throw HandEyeError(where + ": must be positive");
  return v;
}

double nonNegativeNumber(const YAML::Node& node, const std::string& where) {
  const double v = number(node, where);
  if (v < 0.0) throw HandEyeError(where + ": must not be negative");
  return v;
}

int integer(const YAML::Node& node, const std::string& where) {
  const double v = number(node, where);
  if (v != std::floor(v) || std::abs(v) > 1e9) throw HandEyeError(where + ": expected a whole number");
  return static_cast<int>(v);
}

bool boolean(const YAML::Node& node, const std::string& where) {
  if (!node.IsScalar()) throw HandEyeError(where + ": expected true or false");
  return yamlFlag(node, where);
}

std::string text(const YAML::Node& node, const std::string& where) { return yamlText(node, where); }

std::vector<double> numbers(const YAML::Node& node, const std::string& where) {
  if (!node.IsSequence()) throw HandEyeError(where + ": expected a list of numbers");
  std::vector<double> v;
  for (size_t i = 0; i < node.size(); ++i) v.push_back(number(node[i], where + "[" + std::to_string(i) + "]"));
  return v;
}

}  // namespace detail
}  // namespace handeye_ata
