// handeye_publisher: publishes a calibration file as a static TF (ResultPublisher).
#include <ros/ros.h>

#include "handeye_ata/core/error.h"
#include "handeye_ata/ros/result_publisher.h"

int main(int argc, char** argv) {
  ros::init(argc, argv, "handeye_publisher");
  ros::NodeHandle pnh("~");
  try {
    handeye_ata::ResultPublisher publisher(pnh);
    ros::spin();
  } catch (const handeye_ata::HandEyeError& e) {
    ROS_FATAL_STREAM("handeye_publisher: " << e.what());
    return 1;
  }
  return 0;
}
