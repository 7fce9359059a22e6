#include "handeye_ata/core/noise.h"

#include "handeye_ata/core/error.h"

namespace handeye_ata {

std::string toString(RobustLoss loss) {
  switch (loss) {
    case RobustLoss::None:
      return "none";
    case RobustLoss::Huber:
      return "huber";
    case RobustLoss::Cauchy:
      return "cauchy";
  }
  return "none";
}

RobustLoss parseRobustLoss(const std::string& text) {
  if (text == "none") return RobustLoss::None;
  if (text == "huber") return RobustLoss::Huber;
  if (text == "cauchy") return RobustLoss::Cauchy;
  throw HandEyeError("unknown robust loss '" + text + "' (expected none, huber or cauchy)");
}

std::string toString(SigmaMode mode) {
  switch (mode) {
    case SigmaMode::Auto:
      return "auto";
    case SigmaMode::Prior:
      return "prior";
    case SigmaMode::Fixed:
      return "fixed";
  }
  return "auto";
}

SigmaMode parseSigmaMode(const std::string& text) {
  if (text == "auto") return SigmaMode::Auto;
  if (text == "prior") return SigmaMode::Prior;
  if (text == "fixed") return SigmaMode::Fixed;
  throw HandEyeError("unknown sigma mode '" + text + "' (expected auto, prior or fixed)");
}

std::string toString(NoiseGroup group) {
  switch (group) {
    case NoiseGroup::RobotRotation:
      return "robot_rotation";
    case NoiseGroup::RobotTranslation:
      return "robot_translation";
    case NoiseGroup::CameraRotation:
      return "camera_rotation";
    case NoiseGroup::CameraTranslation:
      return "camera_translation";
    case NoiseGroup::CameraCovariance:
      return "camera_covariance_scale";
    case NoiseGroup::StereoRotation:
      return "stereo_rotation";
    case NoiseGroup::StereoTranslation:
      return "stereo_translation";
    case NoiseGroup::Pixel:
      return "pixel";
  }
  return "?";
}

std::string unitOf(NoiseGroup group) {
  switch (group) {
    case NoiseGroup::RobotRotation:
    case NoiseGroup::CameraRotation:
    case NoiseGroup::StereoRotation:
      return "deg";
    case NoiseGroup::RobotTranslation:
    case NoiseGroup::CameraTranslation:
    case NoiseGroup::StereoTranslation:
      return "m";
    case NoiseGroup::CameraCovariance:
      return "";
    case NoiseGroup::Pixel:
      return "px";
  }
  return "";
}

double& sigmaOf(NoiseSigmas& s, NoiseGroup group) {
  switch (group) {
    case NoiseGroup::RobotRotation:
      return s.robot_rotation_deg;
    case NoiseGroup::RobotTranslation:
      return s.robot_translation_m;
    case NoiseGroup::CameraRotation:
      return s.camera_rotation_deg;
    case NoiseGroup::CameraTranslation:
      return s.camera_translation_m;
    case NoiseGroup::CameraCovariance:
      return s.camera_covariance_scale;
    case NoiseGroup::StereoRotation:
      return s.stereo_rotation_deg;
    case NoiseGroup::StereoTranslation:
      return s.stereo_translation_m;
    case NoiseGroup::Pixel:
      return s.pixel_px;
  }
  return s.pixel_px;
}

double sigmaOf(const NoiseSigmas& s, NoiseGroup group) { return sigmaOf(const_cast<NoiseSigmas&>(s), group); }

}  // namespace handeye_ata
