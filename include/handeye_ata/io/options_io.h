// Solver settings from YAML (config/calibration.yaml documents every key), shared by handeye_calibrate
// --config and the ROS nodes so that both read them the same way.
#pragma once

#include <string>

#include "handeye_ata/pipeline/calibration.h"

namespace handeye_ata {

/// Applies the keys present in `yaml_text` on top of `base`. Unknown keys and invalid values throw
/// HandEyeError "SOURCE: KEY: reason", so a typo never passes silently.
CalibrationOptions parseCalibrationOptions(const std::string& yaml_text, const std::string& source,
                                           const CalibrationOptions& base = CalibrationOptions());
CalibrationOptions loadCalibrationOptions(const std::string& path,
                                          const CalibrationOptions& base = CalibrationOptions());

}  // namespace handeye_ata
