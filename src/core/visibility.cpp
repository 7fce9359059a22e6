#include "handeye_ata/core/visibility.h"

#include <algorithm>
#include <cmath>

#include "handeye_ata/core/projection.h"
#include "handeye_ata/core/se3.h"

namespace handeye_ata {

TargetOutline outlineOf(const std::vector<Eigen::Vector3d>& points) {
  TargetOutline o;
  o.points = points;
  for (const auto& p : points) o.centre += p;
  if (!points.empty()) o.centre /= static_cast<double>(points.size());
  return o;
}

double viewObliquity(const Eigen::Isometry3d& camera_T_target, const Eigen::Vector3d& centre) {
  const Eigen::Vector3d sight = camera_T_target * centre;
  const Eigen::Vector3d normal = camera_T_target.linear().col(2);
  const double n = sight.norm();
  if (!(n > 0.0)) return M_PI / 2;
  return std::acos(std::min(1.0, std::abs(normal.dot(sight)) / n));
}

bool targetInView(const CameraModel& camera, const Eigen::Isometry3d& camera_T_target, const TargetOutline& outline,
                  const ViewLimits& limits) {
  if (camera.width <= 0 || camera.height <= 0 || outline.points.empty()) return false;
  const double m = limits.margin_px;
  for (const Eigen::Vector3d& p : outline.points) {
    const Eigen::Vector3d c = camera_T_target * p;
    if (!(c.z() >= limits.min_depth_m)) return false;
    const Eigen::Vector2d px = projectPoint(camera, c);
    if (!(px.x() >= m && px.y() >= m && px.x() <= camera.width - 1 - m && px.y() <= camera.height - 1 - m)) {
      return false;
    }
  }
  return viewObliquity(camera_T_target, outline.centre) <= limits.max_obliquity_deg * kDegToRad;
}

}  // namespace handeye_ata
