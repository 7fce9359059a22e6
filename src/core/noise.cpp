#include "handeye_ata/core/noise.h"

#include "handeye_ata/core/error.h"

namespace handeye_ata {

std::string toString(RobustLoss loss) {
  switch (loss) {
    case RobustLoss::None: return "none";
    case RobustLoss::Huber: return "huber";
    case RobustLoss::Cauchy: return "cauchy";
  }
  return "none";
}

RobustLoss parseRobustLoss(const std::string& text) {
  if (text == "none") return RobustLoss::None;
  if (text == "huber") return RobustLoss::Huber;
  if (text == "cauchy") return RobustLoss::Cauchy;
  throw HandEyeError("unknown robust loss '" + text + "' (expected none, huber or cauchy)");
}

}  // namespace handeye_ata
