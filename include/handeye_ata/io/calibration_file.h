// Reading a hand-eye result for deployment (the publisher node): handeye_ata's own result file or the
// YAML written by easy_handeye, so that users can switch without calibrating again.
//
// easy_handeye layouts read (the transform is the pose of the tracking/camera frame in the parent frame,
// the same meaning as our result's `transform`; quaternion [qx, qy, qz, qw]):
//   pre-0.4 (flat):  eye_on_hand: bool, robot_effector_frame | robot_base_frame, tracking_base_frame,
//                    transformation: {x, y, z, qx, qy, qz, qw}
//   0.4 and later:   parameters: {eye_on_hand, robot_base_frame, robot_effector_frame, tracking_base_frame, ...},
//                    transformation: {x, y, z, qx, qy, qz, qw}
// The parent frame is robot_effector_frame for eye_on_hand (our eye_in_hand) and robot_base_frame
// otherwise; the child frame is tracking_base_frame.
#pragma once

#include <string>

#include "handeye_ata/io/yaml_io.h"

namespace handeye_ata {

/// The file's layout, detected from its content: `format: handeye_ata/result-1`, or easy_handeye's.
ResultFile loadDeployedCalibration(const std::string& path);
ResultFile parseDeployedCalibration(const std::string& yaml_text, const std::string& source);

/// easy_handeye's YAML, either layout; throws HandEyeError "SOURCE: FIELD: reason".
ResultFile parseEasyHandeye(const std::string& yaml_text, const std::string& source);

}  // namespace handeye_ata
