// target_detector: target pose from camera images (see include/handeye_ata/ros/target_detector.h and
// config/target_detector.yaml).
#include <ros/ros.h>

#include "handeye_ata/ros/target_detector.h"

int main(int argc, char** argv) {
  ros::init(argc, argv, "target_detector");
  ros::NodeHandle nh, pnh("~");
  try {
    handeye_ata::TargetDetectorNode node(nh, pnh);
    ros::spin();
  } catch (const std::exception& e) {
    // Only unusable parameters get here (bad input at run time is counted, never thrown).
    ROS_FATAL_STREAM("target_detector: " << e.what());
    return 1;
  }
  return 0;
}
