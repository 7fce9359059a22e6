// handeye_calibrator: the calibration node (CalibratorNode; parameters in config/handeye_calibrator.yaml).
#include <ros/ros.h>

#include "handeye_ata/core/error.h"
#include "handeye_ata/ros/calibrator_node.h"

int main(int argc, char** argv) {
  ros::init(argc, argv, "handeye_calibrator");
  ros::NodeHandle nh, pnh("~");
  try {
    handeye_ata::CalibratorNode node(nh, pnh);
    ros::spin();
  } catch (const handeye_ata::HandEyeError& e) {
    ROS_FATAL_STREAM("handeye_calibrator: " << e.what());
    return 1;
  }
  return 0;
}
