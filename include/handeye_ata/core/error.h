// The one exception type the core throws on bad user data. Layers above catch it at their boundary:
// tools print its message and exit non-zero, services answer success: false with it.
#pragma once

#include <stdexcept>
#include <string>

namespace handeye_ata {

class HandEyeError : public std::runtime_error {
 public:
  explicit HandEyeError(const std::string& what) : std::runtime_error(what) {}
};

}  // namespace handeye_ata
