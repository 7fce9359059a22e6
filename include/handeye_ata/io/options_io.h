// Solver settings from YAML (config/calibration.yaml documents every key) and from the command line, shared by
// handeye_calibrate and the ROS nodes so that both read them the same way. One table holds every setting: its
// key in the file, its flag on the command line, its help line and its range, so that a flag and a key can never
// disagree about what they accept.
#pragma once

#include <yaml-cpp/yaml.h>

#include <functional>
#include <string>
#include <vector>

#include "handeye_ata/pipeline/calibration.h"

namespace handeye_ata {

/// One solver setting.
struct OptionSpec {
  std::string key;   // in the settings file; "ata.tolerance" is `tolerance` in the `ata` mapping
  std::string flag;  // handeye_calibrate's flag, without the leading "--"
  std::string help;  // one line; --help adds the default
  /// Reads the value of `node` into `options`; `where` (the key, or the flag) leads every error message:
  /// HandEyeError "WHERE: reason" for a wrong type, a value out of range or a non-finite number.
  std::function<void(const YAML::Node& node, const std::string& where, CalibrationOptions* options)> set;
  /// The value as text (the default shown by --help).
  std::function<std::string(const CalibrationOptions&)> show;
  /// Applied after the other keys of its mapping (it refines what one of them sets), in a file as on the command
  /// line (where the table's order holds).
  bool after_siblings = false;
};

/// Every solver setting, in the order of config/calibration.yaml.
const std::vector<OptionSpec>& calibrationOptionTable();

/// Applies one setting given as text (a command-line value, read as a YAML scalar) with the checks of the file.
void applyOptionText(const OptionSpec& spec, const std::string& text, const std::string& where,
                     CalibrationOptions* options);

/// What single settings cannot check: max_rotation_deg above min_rotation_deg. HandEyeError "KEY: reason".
void checkOptionRelations(const CalibrationOptions& options);

/// Applies the keys present in `yaml_text` on top of `base`. Unknown keys and invalid values throw
/// HandEyeError "SOURCE: KEY: reason", so a typo never passes silently.
CalibrationOptions parseCalibrationOptions(const std::string& yaml_text, const std::string& source,
                                           const CalibrationOptions& base = CalibrationOptions());
CalibrationOptions loadCalibrationOptions(const std::string& path,
                                          const CalibrationOptions& base = CalibrationOptions());

}  // namespace handeye_ata
