#include "handeye_ata/core/text.h"

#include <sstream>

#include "handeye_ata/core/se3.h"

namespace handeye_ata {

std::string formatFixed(double value, int precision) {
  std::ostringstream s;
  s.setf(std::ios::fixed);
  s.precision(precision);
  s << value;
  return s.str();
}

std::string formatSignificant(double value, int digits) {
  std::ostringstream s;
  s.precision(digits);
  s << value;
  return s.str();
}

std::string formatList(const std::vector<double>& values, int precision) {
  std::string out;
  for (double v : values) out += (out.empty() ? "" : ", ") + formatFixed(v, precision);
  return out;
}

std::string unitsHint(double metres) {
  return metres > kMaxTranslationM && metres <= 1000.0 * kMaxTranslationM ? " (millimetres where metres are expected?)"
                                                                          : "";
}

}  // namespace handeye_ata
