#include "handeye_ata/detection/view_model.h"

#include "handeye_ata/detection/overlay.h"

namespace handeye_ata {

TargetOutline targetOutline(const Target& target) {
  TargetOutline o;
  for (const cv::Point3d& p : allTargetPoints(target)) o.points.emplace_back(p.x, p.y, p.z);
  const Rect e = boardLayout(target).extent;
  for (const auto& corner : {Eigen::Vector3d(e.x0, e.y0, 0), Eigen::Vector3d(e.x1, e.y0, 0),
                             Eigen::Vector3d(e.x1, e.y1, 0), Eigen::Vector3d(e.x0, e.y1, 0)}) {
    o.points.push_back(corner);
  }
  o.centre = Eigen::Vector3d(0.5 * (e.x0 + e.x1), 0.5 * (e.y0 + e.y1), 0.0);
  return o;
}

CameraModel coreCameraModel(const CameraCalibration& c) {
  CameraModel m;
  m.width = c.image_width;
  m.height = c.image_height;
  m.K = c.K;
  m.distortion_model = c.distortion_model;
  m.D = c.D;
  return m;
}

}  // namespace handeye_ata
