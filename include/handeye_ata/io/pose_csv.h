// Pose streams in CSV files, one pose per line: "t, x, y, z, qx, qy, qz, qw" (seconds, metres, a Hamilton unit
// quaternion), the layout of ethz-asl/hand_eye_calibration's time-stamped pose files.
#pragma once

#include <string>

#include "handeye_ata/core/pose_stream.h"

namespace handeye_ata {

/// Reads a stream; blank lines and lines starting with '#' are skipped. `invert`: each line holds the inverse of
/// the pose wanted (a camera's pose in the target frame read as camera_T_target). Throws HandEyeError
/// "SOURCE:LINE: reason": not 8 numbers, a non-finite value, a quaternion whose norm is not 1 (within
/// kQuaternionNormTolerance), stamps that do not increase, no pose at all.
PoseStream parsePoseCsv(const std::string& text, const std::string& source, bool invert = false);
PoseStream loadPoseCsv(const std::string& path, bool invert = false);

}  // namespace handeye_ata
