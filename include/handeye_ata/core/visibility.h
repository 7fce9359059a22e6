// Whether a camera sees the whole target well enough to detect it: every target point (and the printed pattern's
// corners) in front of the camera and a margin inside the image, and the target not seen too obliquely. The same
// test the simulator applies when it draws poses (handeye_ata.simulation.scene.Camera.sees).
#pragma once

#include <Eigen/Geometry>
#include <vector>

#include "handeye_ata/core/types.h"

namespace handeye_ata {

struct ViewLimits {
  double margin_px = 12.0;          // every point at least this far inside the image
  double max_obliquity_deg = 55.0;  // angle between the line of sight to the target centre and the target normal
  double min_depth_m = 0.01;        // every point at least this far in front of the camera
};

/// The points a view test projects: the target's points and the corners of what is printed around them, with
/// their centre (all in the target frame, metres; target z is its normal).
struct TargetOutline {
  std::vector<Eigen::Vector3d> points;
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
};

/// The outline of a planar point set: the points and their centroid.
TargetOutline outlineOf(const std::vector<Eigen::Vector3d>& points);

/// Angle (rad) between the line of sight to the target centre and the target normal (0: face-on).
double viewObliquity(const Eigen::Isometry3d& camera_T_target, const Eigen::Vector3d& centre);

/// True when the camera (width and height known) sees every outline point within the limits.
bool targetInView(const CameraModel& camera, const Eigen::Isometry3d& camera_T_target, const TargetOutline& outline,
                  const ViewLimits& limits);

}  // namespace handeye_ata
