// A remote-centre-of-motion arm (an endoscope holder such as the da Vinci ECM): joints q = [yaw (rad),
// pitch (rad), insertion (m), roll (rad)], every pose of the tip pivoting about the RCM.
//
// Conventions (both put the RCM at the base origin; insertion is the distance from the RCM to the tip):
//   simple:   base_T_effector = Rx(yaw) Ry(pitch) Tz(insertion) Rz(roll): base z along the shaft at zero yaw
//             and pitch (the package's simulator, handeye_ata.simulation.robots.EcmModel).
//   dvrk_ecm: the dVRK ECM's modified Denavit-Hartenberg chain (sawIntuitiveResearchKit share/kinematic/ecm.json:
//             alpha = [pi/2, -pi/2, pi/2, 0], theta offsets [pi/2, -pi/2, 0, 0], d = [0, 0, q3 - 0.3822, 0.3829],
//             a = 0, the same from dVRK 1.7 to 2.3), then the ECM's tool offset Rz(-90 deg)
//             (mtsIntuitiveResearchKitECM, EndoscopeUpdate), as measured_cp reports it in ECM_base for a straight
//             endoscope; an endoscope angled 30 deg up adds Rx(-30 deg), down Rx(+30 deg): give that as tip_T_effector.
// Either is followed by base_T_rcm on the left (where the RCM is in the frame the robot poses are given in)
// and tip_T_effector on the right (the reported effector frame in the chain's tip frame).
#pragma once

#include <Eigen/Geometry>
#include <string>

namespace handeye_ata {

using Vector4d = Eigen::Matrix<double, 4, 1>;

enum class RcmConvention { Simple, DvrkEcm };
std::string toString(RcmConvention convention);
/// Parses "simple" / "dvrk_ecm"; throws HandEyeError naming the value otherwise.
RcmConvention parseRcmConvention(const std::string& text);

struct JointLimits {
  Vector4d lower = Vector4d::Zero();
  Vector4d upper = Vector4d::Zero();
  bool contains(const Vector4d& q, double tolerance = 1e-9) const;
  Vector4d clamp(const Vector4d& q) const;
};

struct RcmChain {
  RcmConvention convention = RcmConvention::Simple;
  Eigen::Isometry3d base_T_rcm = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d tip_T_effector = Eigen::Isometry3d::Identity();

  Eigen::Isometry3d forward(const Vector4d& q) const;
  /// The joints whose forward kinematics is closest to base_T_effector (Gauss-Newton from `seed`, or from the
  /// closed form of the simple convention). `error` (optional) gets the remaining distance: the rotation angle
  /// (rad) plus the translation (m).
  Vector4d inverse(const Eigen::Isometry3d& base_T_effector, const Vector4d& seed, double* error = nullptr) const;
};

/// The joints' names as the dVRK reports them in measured_js: outer_yaw, outer_pitch, insertion, outer_roll up to
/// dVRK 2.2, yaw, pitch, insertion, roll from 2.3.
extern const char* const kEcmJointNames[4];
extern const char* const kEcmJointNames23[4];

}  // namespace handeye_ata
