// Number formatting for the plain-language messages the core writes (errors, warnings, verdicts).
#pragma once

#include <string>

namespace handeye_ata {

/// `value` in fixed notation with `precision` decimals ("0.25").
std::string formatFixed(double value, int precision);

}  // namespace handeye_ata
