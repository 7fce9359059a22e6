// Small YAML readers shared by the file and settings parsers, so that every parser words its errors the
// same way: "SOURCE: invalid YAML: ...", "KEY: expected a number", "KEY: must be positive".
#pragma once

#include <yaml-cpp/yaml.h>

#include <string>

namespace handeye_ata {

/// The whole file; HandEyeError "PATH: cannot open (reason)".
std::string readTextFile(const std::string& path);

/// Parses a YAML document (an empty one gives a null node); HandEyeError "SOURCE: invalid YAML: ...".
YAML::Node loadYaml(const std::string& text, const std::string& source);

/// Parses a YAML document that must be a mapping; HandEyeError naming `source` otherwise.
YAML::Node loadYamlMapping(const std::string& text, const std::string& source);

enum class Sign { Positive, NonNegative };
/// A finite number of the given sign; HandEyeError naming `key` otherwise.
double yamlNumber(const YAML::Node& node, const std::string& key, Sign sign);

/// A scalar as text; HandEyeError "KEY: expected a string" otherwise.
std::string yamlText(const YAML::Node& node, const std::string& key);

/// A boolean; HandEyeError "KEY: expected true or false" otherwise.
bool yamlFlag(const YAML::Node& node, const std::string& key);

}  // namespace handeye_ata
