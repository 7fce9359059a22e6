#include "handeye_ata/core/text.h"

#include <sstream>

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

}  // namespace handeye_ata
