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
#include <array>
#include <optional>
#include <string>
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

/// The numbers of a pinhole + plumb_bob model (distortion 0 where the model has none): what the reprojection
/// refinement estimates (fx, fy, cx, cy, k1, k2 of them) with the hand-eye transform.
struct Intrinsics {
  double fx = 1.0, fy = 1.0, skew = 0.0, cx = 0.0, cy = 0.0;
  double k1 = 0.0, k2 = 0.0, p1 = 0.0, p2 = 0.0, k3 = 0.0;
};
Intrinsics intrinsicsOf(const CameraModel& model);
/// `base` with the numbers of `intrinsics`: plumb_bob with five coefficients once any of them is not 0 (a model
/// without distortion stays one).
CameraModel withIntrinsics(const CameraModel& base, const Intrinsics& intrinsics);

/// projectPoint for the numbers of a model; `jacobian_model` (optional) receives d(pixel) / d(fx, fy, cx, cy, k1, k2).
Eigen::Vector2d projectPoint(const Intrinsics& model, const Eigen::Vector3d& point_in_camera,
                             Eigen::Matrix<double, 2, 3>* jacobian = nullptr,
                             Eigen::Matrix<double, 2, 6>* jacobian_model = nullptr);

/// The point on the plane z = 1 of the camera frame whose projection is `pixel` (Gauss-Newton on projectPoint,
/// from the undistorted guess); nullopt when it does not converge to within 1e-6 px (a pixel beyond the range in
/// which the distortion is monotonic).
std::optional<Eigen::Vector2d> unprojectPixel(const CameraModel& model, const Eigen::Vector2d& pixel);

/// How far `moved` puts the pixels of `given` at the image's four corners ((0, 0), (w - 1, 0), (w - 1, h - 1),
/// (0, h - 1); the image size of `given`, else twice its principal point): the distance between the pixel of the
/// ray `given` sees there and the pixel `moved` projects that ray to, px. NaN for a corner that cannot be
/// unprojected.
std::array<double, 4> cornerShifts(const CameraModel& given, const CameraModel& moved);

/// Pixels of the target points seen from camera_T_target.
std::vector<Eigen::Vector2d> projectTarget(const CameraModel& model, const Eigen::Isometry3d& camera_T_target,
                                           const std::vector<Eigen::Vector3d>& target_points);

}  // namespace handeye_ata
