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

}  // namespace handeye_ata
