// Private helpers of the detection file readers (target, camera, detector options): every error names the
// source and the key, as "SOURCE: KEY: reason".
#pragma once

#include <yaml-cpp/yaml.h>

#include <set>
#include <string>
#include <vector>

#include "handeye_ata/core/yaml_util.h"  // readTextFile

namespace handeye_ata {
namespace detail {

/// Parses YAML text that must be a mapping; throws HandEyeError "SOURCE: invalid YAML: ..." otherwise.
YAML::Node loadMapping(const std::string& text, const std::string& source);

/// Throws "SOURCE: KEY: unknown key (expected one of ...)" for a key of `node` not in `allowed`.
void checkKeys(const YAML::Node& node, const std::set<std::string>& allowed, const std::string& source,
               const std::string& prefix = "");

/// Field readers; `where` is "SOURCE: KEY" and leads every error message.
double number(const YAML::Node& node, const std::string& where);
double positiveNumber(const YAML::Node& node, const std::string& where);
double nonNegativeNumber(const YAML::Node& node, const std::string& where);
int integer(const YAML::Node& node, const std::string& where);
bool boolean(const YAML::Node& node, const std::string& where);
std::string text(const YAML::Node& node, const std::string& where);
std::vector<double> numbers(const YAML::Node& node, const std::string& where);

/// node[key], throwing "SOURCE: KEY: missing" when absent.
YAML::Node requiredKey(const YAML::Node& node, const std::string& key, const std::string& source,
                       const std::string& prefix = "");

}  // namespace detail
}  // namespace handeye_ata
