// What every node's main() does: answer --help without starting anything, start the node, spin, and turn
// whatever escapes the node (unusable parameters, a samples file the store cannot check) into one clear line
// and exit code 1. Bad input at run time never gets here: nodes report it and go on.
#pragma once

#include <ros/ros.h>

#include <cstring>
#include <exception>
#include <iostream>
#include <memory>
#include <new>
#include <string>

namespace handeye_ata {
namespace nodes {

/// `usage`: what the node does, its parameter file and its topics and services, printed by --help / -h.
/// `start(nh, private_nh)` creates the node object, which lives until shutdown.
template <class Start>
int runNode(int argc, char** argv, const char* name, const std::string& usage, Start&& start) {
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--help") == 0 || std::strcmp(argv[i], "-h") == 0) {
      std::cout << usage << "\n"
                << "Usage: rosrun handeye_ata " << name << " [__name:=NAME] [_PARAM:=VALUE ...] [TOPIC:=REMAPPED ...]\n"
                << "(or a launch file of the package); parameters are the node's private ones.\n";
      return 0;
    }
  }
  try {
    ros::init(argc, argv, name);
    ros::NodeHandle nh, pnh("~");
    const auto node = start(nh, pnh);
    ros::spin();
  } catch (const std::bad_alloc&) {
    // On stderr itself: the node handles are gone here, and with them ROS's logging (ros::shutdown).
    std::cerr << name << ": out of memory" << std::endl;
    return 1;
  } catch (const std::exception& e) {
    std::cerr << name << ": " << e.what() << std::endl;
    return 1;
  }
  return 0;
}

}  // namespace nodes
}  // namespace handeye_ata
