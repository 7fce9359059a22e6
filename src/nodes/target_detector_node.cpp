// target_detector: target pose from camera images (see include/handeye_ata/ros/target_detector.h and
// config/target_detector.yaml).
#include "handeye_ata/ros/target_detector.h"
#include "node_main.h"

int main(int argc, char** argv) {
  return handeye_ata::nodes::runNode(
      argc, argv, "target_detector",
      "target_detector: the calibration target's pose in camera images (chessboard or AprilTag grid, mono or\n"
      "stereo), published as ~target_pose for handeye_calibrator.\n"
      "Parameters: config/target_detector.yaml (target_file, camera files or camera_info, detection settings).",
      [](ros::NodeHandle& nh, ros::NodeHandle& pnh) {
        return std::make_unique<handeye_ata::TargetDetectorNode>(nh, pnh);
      });
}
