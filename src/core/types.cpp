#include "handeye_ata/core/types.h"

#include "handeye_ata/core/error.h"

namespace handeye_ata {

std::string toString(Setup setup) { return setup == Setup::EyeInHand ? "eye_in_hand" : "eye_on_base"; }

Setup parseSetup(const std::string& text) {
  if (text == "eye_in_hand") return Setup::EyeInHand;
  if (text == "eye_on_base") return Setup::EyeOnBase;
  throw HandEyeError("unknown setup '" + text + "' (expected eye_in_hand or eye_on_base)");
}

std::string normalizedFrame(const std::string& frame) {
  const size_t first = frame.find_first_not_of('/');
  return first == std::string::npos ? std::string() : frame.substr(first);
}

std::string parentFrame(const SampleSet& set) {
  return set.setup == Setup::EyeInHand ? set.frames.robot_effector : set.frames.robot_base;
}

Eigen::Isometry3d anchorTParent(Setup setup, const Eigen::Isometry3d& base_T_effector) {
  return setup == Setup::EyeInHand ? base_T_effector : base_T_effector.inverse();
}

}  // namespace handeye_ata
