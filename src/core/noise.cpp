#include "handeye_ata/core/noise.h"

#include <algorithm>
#include <cmath>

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

std::string toString(CameraNoiseModel model) { return model == CameraNoiseModel::Pnp ? "pnp" : "isotropic"; }

CameraNoiseModel parseCameraNoiseModel(const std::string& text) {
  if (text == "pnp") return CameraNoiseModel::Pnp;
  if (text == "isotropic") return CameraNoiseModel::Isotropic;
  throw HandEyeError("unknown camera noise model '" + text + "' (expected pnp or isotropic)");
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
    case NoiseGroup::CameraRotationNormal:
      return "camera_rotation_normal";
    case NoiseGroup::CameraTranslationAxial:
      return "camera_translation_axial";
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

bool isRotation(NoiseGroup group) {
  return group == NoiseGroup::RobotRotation || group == NoiseGroup::CameraRotation ||
         group == NoiseGroup::CameraRotationNormal || group == NoiseGroup::StereoRotation;
}

std::string unitOf(NoiseGroup group) {
  switch (group) {
    case NoiseGroup::RobotRotation:
    case NoiseGroup::CameraRotation:
    case NoiseGroup::CameraRotationNormal:
    case NoiseGroup::StereoRotation:
      return "deg";
    case NoiseGroup::RobotTranslation:
    case NoiseGroup::CameraTranslation:
    case NoiseGroup::CameraTranslationAxial:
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
    case NoiseGroup::CameraRotationNormal:
      return s.camera_rotation_normal_deg;
    case NoiseGroup::CameraTranslationAxial:
      return s.camera_translation_axial_m;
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

double solverSigma(const NoiseSigmas& s, NoiseGroup group) {
  return sigmaOf(s, group) * (isRotation(group) ? kDegToRad : 1.0);
}

std::optional<NoiseGroup> pnpPartner(NoiseGroup group) {
  switch (group) {
    case NoiseGroup::CameraRotation:
      return NoiseGroup::CameraRotationNormal;
    case NoiseGroup::CameraRotationNormal:
      return NoiseGroup::CameraRotation;
    case NoiseGroup::CameraTranslation:
      return NoiseGroup::CameraTranslationAxial;
    case NoiseGroup::CameraTranslationAxial:
      return NoiseGroup::CameraTranslation;
    default:
      return std::nullopt;
  }
}

NoiseSigmas splitVariance(const NoiseSigmas& sigmas, NoiseGroup robot, NoiseGroup camera, double share) {
  NoiseSigmas s = sigmas;
  const double camera_sigma = sigmaOf(s, camera);
  const double total = std::pow(sigmaOf(s, robot), 2) + camera_sigma * camera_sigma;
  sigmaOf(s, robot) = std::sqrt(share * total);
  sigmaOf(s, camera) = std::sqrt((1.0 - share) * total);
  if (const auto partner = pnpPartner(camera)) sigmaOf(s, *partner) *= sigmaOf(s, camera) / camera_sigma;
  return s;
}

double cameraRotationRmsDeg(const NoiseSigmas& s) {
  return std::sqrt((2.0 * s.camera_rotation_deg * s.camera_rotation_deg +
                    s.camera_rotation_normal_deg * s.camera_rotation_normal_deg) /
                   3.0);
}

double cameraTranslationRmsM(const NoiseSigmas& s) {
  return std::sqrt((2.0 * s.camera_translation_m * s.camera_translation_m +
                    s.camera_translation_axial_m * s.camera_translation_axial_m) /
                   3.0);
}

Matrix6d cameraPoseCovariance(const NoiseSigmas& s, const Eigen::Matrix3d& camera_R_target) {
  const double tilt = s.camera_rotation_deg * kDegToRad, normal = s.camera_rotation_normal_deg * kDegToRad;
  const Eigen::Vector3d on_camera(s.camera_translation_m * s.camera_translation_m,
                                  s.camera_translation_m * s.camera_translation_m,
                                  s.camera_translation_axial_m * s.camera_translation_axial_m);
  Matrix6d C = Matrix6d::Zero();
  C.diagonal().head<3>() << tilt * tilt, tilt * tilt, normal * normal;
  C.bottomRightCorner<3, 3>() = camera_R_target.transpose() * on_camera.asDiagonal() * camera_R_target;
  return C;
}

}  // namespace handeye_ata
