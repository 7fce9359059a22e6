// The noise model every layer shares: the sigmas of the Eq. 26 pose noise and the robust loss. They weight
// the `pose` refinement (solvers), scale the consensus step's distances (pipeline) and are read from the
// settings files (io).
#pragma once

#include <string>

namespace handeye_ata {

/// Standard deviations of the pose noise (Eq. 26 model); they weight the `pose` refinement. Defaults
/// are a typical research set-up: robot kinematics worse than a sub-pixel camera pose.
struct NoiseSigmas {
  double robot_rotation_deg = 0.2;
  double robot_translation_m = 0.0005;
  double camera_rotation_deg = 0.1;
  double camera_translation_m = 0.0005;
  // Accuracy of the stereo extrinsic left_T_right (a checkerboard stereo calibration), the prior's sigmas.
  double stereo_rotation_deg = 0.05;
  double stereo_translation_m = 0.0002;
};

/// Robust loss on each residual block: none (least squares), huber or cauchy.
enum class RobustLoss { None, Huber, Cauchy };
std::string toString(RobustLoss loss);
RobustLoss parseRobustLoss(const std::string& text);

}  // namespace handeye_ata
