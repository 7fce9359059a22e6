// handeye_overlay: the calibration's predicted target over the detected one (see
// include/handeye_ata/ros/calibration_overlay.h and config/handeye_overlay.yaml).
#include "handeye_ata/ros/calibration_overlay.h"
#include "node_main.h"

int main(int argc, char** argv) {
  return handeye_ata::nodes::runNode(
      argc, argv, "handeye_overlay",
      "handeye_overlay: draws the target as the calibration predicts it (Eq. 30) over the detected one, and\n"
      "publishes the reprojection error. Parameters: config/handeye_overlay.yaml.",
      [](ros::NodeHandle& nh, ros::NodeHandle& pnh) {
        return std::make_unique<handeye_ata::CalibrationOverlayNode>(nh, pnh);
      });
}
