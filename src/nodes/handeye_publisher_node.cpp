// handeye_publisher: publishes a calibration file as a static TF (ResultPublisher).
#include "handeye_ata/ros/result_publisher.h"
#include "node_main.h"

int main(int argc, char** argv) {
  return handeye_ata::nodes::runNode(
      argc, argv, "handeye_publisher",
      "handeye_publisher: publishes a calibration file (handeye_ata result or easy_handeye) as a static TF.\n"
      "Parameters: config/handeye_publisher.yaml (calibration_file, parent_frame, child_frame, publish_right).",
      [](ros::NodeHandle&, ros::NodeHandle& pnh) { return std::make_unique<handeye_ata::ResultPublisher>(pnh); });
}
