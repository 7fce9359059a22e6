#include "handeye_ata/core/projection.h"

#include <cmath>
#include <limits>

#include "handeye_ata/core/error.h"

namespace handeye_ata {

void checkCameraModel(const CameraModel& model, const std::string& field) {
  if (model.distortion_model != "plumb_bob" && model.distortion_model != "none") {
    throw HandEyeError(field + ".distortion_model: '" + model.distortion_model +
                       "' is not supported (expected plumb_bob or none)");
  }
  const size_t nd = model.D.size();
  if (model.distortion_model == "plumb_bob" && nd != 0 && nd != 4 && nd != 5) {
    throw HandEyeError(field + ".D: plumb_bob takes 4 or 5 coefficients [k1, k2, p1, p2, k3], got " +
                       std::to_string(nd));
  }
  if (!(model.K(0, 0) > 0.0) || !(model.K(1, 1) > 0.0) || !model.K.allFinite()) {
    throw HandEyeError(field + ".K: focal lengths must be positive and every entry finite");
  }
  if (model.width < 0 || model.height < 0) throw HandEyeError(field + ": width and height must not be negative");
  const double cx = model.K(0, 2), cy = model.K(1, 2);
  if (model.width > 0 && model.height > 0 && (cx < 0.0 || cy < 0.0 || cx > model.width || cy > model.height)) {
    throw HandEyeError(field + ".K: principal point (" + std::to_string(cx) + ", " + std::to_string(cy) +
                       ") lies outside the " + std::to_string(model.width) + " x " + std::to_string(model.height) +
                       " image: the camera model does not fit the image size");
  }
}

Eigen::Vector2d projectPoint(const CameraModel& model, const Eigen::Vector3d& p,
                             Eigen::Matrix<double, 2, 3>* jacobian) {
  if (!(p.z() > 0.0)) {
    if (jacobian) jacobian->setZero();
    return Eigen::Vector2d::Constant(std::numeric_limits<double>::quiet_NaN());
  }
  const double iz = 1.0 / p.z();
  const double x = p.x() * iz, y = p.y() * iz;
  double xd = x, yd = y;
  // d(xd, yd) / d(x, y)
  double a = 1.0, b = 0.0, c = 0.0, d = 1.0;
  if (model.distortion_model == "plumb_bob" && !model.D.empty()) {
    const auto& D = model.D;
    const double k1 = D[0], k2 = D[1], p1 = D[2], p2 = D[3], k3 = D.size() > 4 ? D[4] : 0.0;
    const double r2 = x * x + y * y;
    const double radial = 1.0 + r2 * (k1 + r2 * (k2 + r2 * k3));
    xd = x * radial + 2.0 * p1 * x * y + p2 * (r2 + 2.0 * x * x);
    yd = y * radial + p1 * (r2 + 2.0 * y * y) + 2.0 * p2 * x * y;
    const double dr = k1 + r2 * (2.0 * k2 + 3.0 * k3 * r2);  // d radial / d r2
    a = radial + 2.0 * x * x * dr + 2.0 * p1 * y + 6.0 * p2 * x;
    b = 2.0 * x * y * dr + 2.0 * p1 * x + 2.0 * p2 * y;
    c = b;
    d = radial + 2.0 * y * y * dr + 6.0 * p1 * y + 2.0 * p2 * x;
  }
  const Eigen::Matrix3d& K = model.K;
  if (jacobian) {
    Eigen::Matrix<double, 2, 2> dpix_dd;  // d(u, v) / d(xd, yd)
    dpix_dd << K(0, 0), K(0, 1), 0.0, K(1, 1);
    Eigen::Matrix<double, 2, 2> dd_dn;
    dd_dn << a, b, c, d;
    Eigen::Matrix<double, 2, 3> dn_dp;  // d(x, y) / d(p)
    dn_dp << iz, 0.0, -x * iz, 0.0, iz, -y * iz;
    *jacobian = dpix_dd * dd_dn * dn_dp;
  }
  return Eigen::Vector2d(K(0, 0) * xd + K(0, 1) * yd + K(0, 2), K(1, 1) * yd + K(1, 2));
}

std::vector<Eigen::Vector2d> projectTarget(const CameraModel& model, const Eigen::Isometry3d& camera_T_target,
                                           const std::vector<Eigen::Vector3d>& target_points) {
  std::vector<Eigen::Vector2d> pixels;
  pixels.reserve(target_points.size());
  for (const auto& p : target_points) pixels.push_back(projectPoint(model, camera_T_target * p));
  return pixels;
}

}  // namespace handeye_ata
