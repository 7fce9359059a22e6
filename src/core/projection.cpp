#include "handeye_ata/core/projection.h"

#include <algorithm>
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

Intrinsics intrinsicsOf(const CameraModel& model) {
  Intrinsics in;
  in.fx = model.K(0, 0);
  in.fy = model.K(1, 1);
  in.skew = model.K(0, 1);
  in.cx = model.K(0, 2);
  in.cy = model.K(1, 2);
  if (model.distortion_model == "plumb_bob" && model.D.size() >= 4) {
    const auto& D = model.D;
    in.k1 = D[0];
    in.k2 = D[1];
    in.p1 = D[2];
    in.p2 = D[3];
    in.k3 = D.size() > 4 ? D[4] : 0.0;
  }
  return in;
}

CameraModel withIntrinsics(const CameraModel& base, const Intrinsics& in) {
  CameraModel m = base;
  m.K << in.fx, in.skew, in.cx, 0.0, in.fy, in.cy, 0.0, 0.0, 1.0;
  const std::vector<double> D = {in.k1, in.k2, in.p1, in.p2, in.k3};
  const bool distorted = std::any_of(D.begin(), D.end(), [](double d) { return d != 0.0; });
  if (distorted) {
    m.distortion_model = "plumb_bob";
    m.D = D;
  } else if (m.distortion_model == "plumb_bob") {
    m.D.clear();
  }
  return m;
}

Eigen::Vector2d projectPoint(const Intrinsics& m, const Eigen::Vector3d& p, Eigen::Matrix<double, 2, 3>* jacobian,
                             Eigen::Matrix<double, 2, 6>* jacobian_model) {
  if (!(p.z() > 0.0)) {
    if (jacobian) jacobian->setZero();
    if (jacobian_model) jacobian_model->setZero();
    return Eigen::Vector2d::Constant(std::numeric_limits<double>::quiet_NaN());
  }
  const double iz = 1.0 / p.z();
  const double x = p.x() * iz, y = p.y() * iz;
  const double r2 = x * x + y * y;
  const double radial = 1.0 + r2 * (m.k1 + r2 * (m.k2 + r2 * m.k3));
  const double xd = x * radial + 2.0 * m.p1 * x * y + m.p2 * (r2 + 2.0 * x * x);
  const double yd = y * radial + m.p1 * (r2 + 2.0 * y * y) + 2.0 * m.p2 * x * y;
  if (jacobian) {
    // d(xd, yd) / d(x, y)
    const double dr = m.k1 + r2 * (2.0 * m.k2 + 3.0 * m.k3 * r2);  // d radial / d r2
    const double a = radial + 2.0 * x * x * dr + 2.0 * m.p1 * y + 6.0 * m.p2 * x;
    const double b = 2.0 * x * y * dr + 2.0 * m.p1 * x + 2.0 * m.p2 * y;
    const double d = radial + 2.0 * y * y * dr + 6.0 * m.p1 * y + 2.0 * m.p2 * x;
    Eigen::Matrix<double, 2, 2> dpix_dd;  // d(u, v) / d(xd, yd)
    dpix_dd << m.fx, m.skew, 0.0, m.fy;
    Eigen::Matrix<double, 2, 2> dd_dn;
    dd_dn << a, b, b, d;
    Eigen::Matrix<double, 2, 3> dn_dp;  // d(x, y) / d(p)
    dn_dp << iz, 0.0, -x * iz, 0.0, iz, -y * iz;
    *jacobian = dpix_dd * dd_dn * dn_dp;
  }
  if (jacobian_model) {
    // u = fx xd + s yd + cx, v = fy yd + cy; xd and yd grow by (x, y) r2 per unit of k1 and by (x, y) r2^2 per k2.
    const double r4 = r2 * r2;
    *jacobian_model << xd, 0.0, 1.0, 0.0, (m.fx * x + m.skew * y) * r2, (m.fx * x + m.skew * y) * r4,  //
        0.0, yd, 0.0, 1.0, m.fy * y * r2, m.fy * y * r4;
  }
  return Eigen::Vector2d(m.fx * xd + m.skew * yd + m.cx, m.fy * yd + m.cy);
}

Eigen::Vector2d projectPoint(const CameraModel& model, const Eigen::Vector3d& p,
                             Eigen::Matrix<double, 2, 3>* jacobian) {
  return projectPoint(intrinsicsOf(model), p, jacobian);
}

std::optional<Eigen::Vector2d> unprojectPixel(const CameraModel& model, const Eigen::Vector2d& pixel) {
  const Intrinsics m = intrinsicsOf(model);
  // The undistorted guess, then Gauss-Newton on the 2 x 2 system (the z column of the Jacobian drops out at z = 1).
  Eigen::Vector2d n((pixel.x() - m.cx - m.skew * (pixel.y() - m.cy) / m.fy) / m.fx, (pixel.y() - m.cy) / m.fy);
  for (int iteration = 0; iteration < 50; ++iteration) {
    Eigen::Matrix<double, 2, 3> J;
    const Eigen::Vector2d error = projectPoint(m, Eigen::Vector3d(n.x(), n.y(), 1.0), &J) - pixel;
    if (!error.allFinite()) return std::nullopt;
    if (error.norm() < 1e-6) return n;
    const Eigen::Matrix2d A = J.leftCols<2>();
    if (!(std::abs(A.determinant()) > 0.0)) return std::nullopt;
    n -= A.inverse() * error;
  }
  return std::nullopt;
}

std::array<double, 4> cornerShifts(const CameraModel& given, const CameraModel& moved) {
  const double w = given.width > 0 ? given.width : 2.0 * given.K(0, 2) + 1.0;
  const double h = given.height > 0 ? given.height : 2.0 * given.K(1, 2) + 1.0;
  const Eigen::Vector2d corners[4] = {{0.0, 0.0}, {w - 1.0, 0.0}, {w - 1.0, h - 1.0}, {0.0, h - 1.0}};
  std::array<double, 4> shifts;
  for (int k = 0; k < 4; ++k) {
    const std::optional<Eigen::Vector2d> ray = unprojectPixel(given, corners[k]);
    shifts[static_cast<size_t>(k)] =
        ray ? (projectPoint(moved, Eigen::Vector3d(ray->x(), ray->y(), 1.0)) - corners[k]).norm()
            : std::numeric_limits<double>::quiet_NaN();
  }
  return shifts;
}

std::vector<Eigen::Vector2d> projectTarget(const CameraModel& model, const Eigen::Isometry3d& camera_T_target,
                                           const std::vector<Eigen::Vector3d>& target_points) {
  std::vector<Eigen::Vector2d> pixels;
  pixels.reserve(target_points.size());
  for (const auto& p : target_points) pixels.push_back(projectPoint(model, camera_T_target * p));
  return pixels;
}

}  // namespace handeye_ata
