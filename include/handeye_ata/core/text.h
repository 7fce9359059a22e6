// Number formatting for the plain-language messages the core writes (errors, warnings, verdicts).
#pragma once

#include <string>
#include <vector>

namespace handeye_ata {

/// `value` in fixed notation with `precision` decimals ("0.25").
std::string formatFixed(double value, int precision);

/// `value` with `digits` significant digits ("0.000352", "1.2e+03").
std::string formatSignificant(double value, int digits);

/// " (millimetres where metres are expected?)" for a translation of `metres` beyond the limit a pose may have
/// (kMaxTranslationM, se3.h) that would be a plausible one in millimetres (within that limit once divided by 1000);
/// "" otherwise.
std::string unitsHint(double metres);

/// Values in fixed notation, comma-separated ("0.10, 0.50, 0.90").
std::string formatList(const std::vector<double>& values, int precision);

}  // namespace handeye_ata
