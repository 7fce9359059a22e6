// auto_collect: drives a CRTK arm through the calibrator's next-best poses (ros/auto_collector.h).
#include <ros/ros.h>

#include <cstring>
#include <exception>
#include <iostream>

#include "handeye_ata/core/error.h"
#include "handeye_ata/ros/auto_collector.h"

int main(int argc, char** argv) {
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--help") == 0 || std::strcmp(argv[i], "-h") == 0) {
      std::cout
          << "auto_collect: moves a CRTK arm (move_jp, measured_js, operating_state) through the next-best poses\n"
             "of handeye_calibrator (~suggest_next_pose), taking a sample and calibrating at each, until the\n"
             "predicted 1-sigma reaches the goal or the pose budget is spent. It moves only after ~start;\n"
             "~stop halts at once. Parameters: config/auto_collect.yaml (launch/demo_auto.launch uses it).\n";
      return 0;
    }
  }
  ros::init(argc, argv, "auto_collect");
  ros::NodeHandle nh, pnh("~");
  try {
    handeye_ata::AutoCollector node(nh, pnh, handeye_ata::readAutoCollectSettings(pnh));
    ros::AsyncSpinner spinner(2);
    spinner.start();
    ros::waitForShutdown();
  } catch (const std::exception& e) {
    ROS_FATAL_STREAM("auto_collect: " << e.what());
    return 1;
  }
  return 0;
}
