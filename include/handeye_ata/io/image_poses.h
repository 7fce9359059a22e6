// The image poses file: still images of the target, each with the robot pose it was taken at, from which
// detect_target --poses makes a samples file (docs/file_formats.md):
//
//   setup: eye_on_base                       # or eye_in_hand
//   frames: {robot_base: base, robot_effector: wrist, camera: camera, target: target}   # optional
//   samples:
//     - image: images/0.png                  # relative to the file's folder, or absolute
//       image_right: images/0_right.png      # optional: a stereo pair's right image (every entry or none)
//       robot: {translation: [x, y, z], rotation: [qx, qy, qz, qw]}   # pose of robot_effector in robot_base
//
// Unknown keys are ignored (other tools may add fields), as in a samples file.
#pragma once

#include <Eigen/Geometry>
#include <string>
#include <vector>

#include "handeye_ata/core/types.h"

namespace handeye_ata {

struct ImagePose {
  std::string image;        // resolved: absolute, or relative to the working directory
  std::string image_right;  // a stereo pair's right image, resolved the same way; empty = mono
  Eigen::Isometry3d base_T_effector = Eigen::Isometry3d::Identity();
};

struct ImagePoses {
  Setup setup = Setup::EyeInHand;
  Frames frames;
  std::vector<ImagePose> images;
};

/// Throws HandEyeError "PATH: FIELD: reason" for a malformed file (image_right given for some entries only among
/// them).
ImagePoses loadImagePoses(const std::string& path);

}  // namespace handeye_ata
