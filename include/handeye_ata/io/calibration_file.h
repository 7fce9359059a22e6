// Reading a hand-eye result for deployment (the publisher node): handeye_ata's own result file, the YAML
// written by easy_handeye or the .calib file of easy_handeye2, so that users can switch without calibrating again.
//
// easy_handeye layouts read (the transform is the pose of the tracking/camera frame in the parent frame,
// the same meaning as our result's `transform`; quaternion [qx, qy, qz, qw]):
//   before 0.3.0 (flat): eye_on_hand: bool, robot_effector_frame | robot_base_frame, tracking_base_frame,
//                        transformation: {x, y, z, qx, qy, qz, qw}
//   0.3.0 and later:     parameters: {eye_on_hand, robot_base_frame, robot_effector_frame, tracking_base_frame, ...},
//                        transformation: {x, y, z, qx, qy, qz, qw}
// The parent frame is robot_effector_frame for eye_on_hand (our eye_in_hand) and robot_base_frame
// otherwise; the child frame is tracking_base_frame.
// easy_handeye2 (ROS 2) .calib files, an easy_handeye2_msgs/HandeyeCalibration as YAML:
//   parameters: {name, calibration_type: eye_in_hand | eye_on_base, robot_base_frame, robot_effector_frame,
//                tracking_base_frame, tracking_marker_frame, ...},
//   transform: {translation: {x, y, z}, rotation: {x, y, z, w}}
// with the same meaning (parent robot_effector_frame for eye_in_hand, robot_base_frame for eye_on_base).
#pragma once

#include <string>

#include "handeye_ata/io/yaml_io.h"

namespace handeye_ata {

/// The file's layout, detected from its content: `format: handeye_ata/result-1`, or easy_handeye's.
ResultFile loadDeployedCalibration(const std::string& path);
ResultFile parseDeployedCalibration(const std::string& yaml_text, const std::string& source);

/// easy_handeye's YAML, either layout; throws HandEyeError "SOURCE: FIELD: reason".
ResultFile parseEasyHandeye(const std::string& yaml_text, const std::string& source);

/// easy_handeye2's .calib file; throws HandEyeError "SOURCE: FIELD: reason".
ResultFile parseEasyHandeye2(const std::string& yaml_text, const std::string& source);

}  // namespace handeye_ata
