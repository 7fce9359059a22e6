// The stereo extrinsic of a calibrated stereo pair from its rectification, as ROS camera_info holds it
// (camera_calibration's cameracalibrator.py, OpenCV's stereoRectify): each camera's rectification rotation R
// and rectified projection matrix P.
//
// Frames: camera = a camera's own (unrectified) optical frame, rect = its rectified frame, X_rect = R X_camera.
// The two rectified frames differ by a translation only, which the right P holds: P_right = K' [I | t] with
// t = the left rectified origin in the right rectified frame (t = (-baseline, 0, 0) for a horizontal pair, so
// P_right(0, 3) = -fx' * baseline). Hence
//   left_T_right = left_T_rect_left * rect_left_T_rect_right * rect_right_T_right = [R1^T | 0] [I | -t] [R2 | 0].
// With R1 = R2 = I (a pair whose raw images are already rectified) this is the baseline alone.
#pragma once

#include <Eigen/Geometry>
#include <optional>
#include <string>

namespace handeye_ata {

/// Pose of the right camera in the left camera frame (their own optical frames, not the rectified ones) from
/// the left rectification R1, the right rectification R2 and the right projection matrix P2. nullopt with
/// *why set when the inputs cannot describe a calibrated pair: R1 or R2 not a rotation, P2's left 3 x 3 not an
/// upper-triangular camera matrix with positive focal lengths, or no baseline (P2's last column zero: a left
/// camera, or an uncalibrated one).
std::optional<Eigen::Isometry3d> leftTRightFromRectification(const Eigen::Matrix3d& R1, const Eigen::Matrix3d& R2,
                                                             const Eigen::Matrix<double, 3, 4>& P2,
                                                             std::string* why = nullptr);

}  // namespace handeye_ata
