// handeye_overlay: the calibration's predicted target over the detected one (see
// include/handeye_ata/ros/calibration_overlay.h and config/handeye_overlay.yaml).
#include <ros/ros.h>

#include "handeye_ata/ros/calibration_overlay.h"

int main(int argc, char** argv) {
  ros::init(argc, argv, "handeye_overlay");
  ros::NodeHandle nh, pnh("~");
  try {
    handeye_ata::CalibrationOverlayNode node(nh, pnh);
    ros::spin();
  } catch (const std::exception& e) {
    // Only unusable parameters get here (bad input at run time is reported, never thrown).
    ROS_FATAL_STREAM("handeye_overlay: " << e.what());
    return 1;
  }
  return 0;
}
