// Pinhole projection with the plumb_bob distortion model (ROS sensor_msgs/CameraInfo, OpenCV's
// projectPoints with five coefficients): pixel errors of the validation (pipeline/validation.h) and the
// `reprojection` refinement (solvers/refine.h).
//
// A point p in the camera optical frame (z forward) projects to x = p_x / p_z, y = p_y / p_z, distorted by
//   r2 = x^2 + y^2,  radial = 1 + k1 r2 + k2 r2^2 + k3 r2^3,
//   x_d = x radial + 2 p1 x y + p2 (r2 + 2 x^2),  y_d = y radial + p1 (r2 + 2 y^2) + 2 p2 x y,
// then u = fx x_d + s y_d + cx, v = fy y_d + cy with K = [fx s cx; 0 fy cy; 0 0 1].
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <vector>

#include "handeye_ata/core/types.h"

namespace handeye_ata {

/// Throws HandEyeError when the model cannot be used (unknown distortion model, wrong number of
/// coefficients, non-positive focal length); `field` names it in the message.
void checkCameraModel(const CameraModel& model, const std::string& field);

/// Pixel of a point given in the camera optical frame; NaN when the point is not in front of the camera.
/// With `jacobian`, also d(pixel) / d(point_in_camera) (the reprojection refinement's chain rule).
Eigen::Vector2d projectPoint(const CameraModel& model, const Eigen::Vector3d& point_in_camera,
                             Eigen::Matrix<double, 2, 3>* jacobian = nullptr);

/// Pixels of the target points seen from camera_T_target.
std::vector<Eigen::Vector2d> projectTarget(const CameraModel& model, const Eigen::Isometry3d& camera_T_target,
                                           const std::vector<Eigen::Vector3d>& target_points);

}  // namespace handeye_ata
