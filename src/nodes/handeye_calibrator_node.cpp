// handeye_calibrator: the calibration node (CalibratorNode; parameters in config/handeye_calibrator.yaml).
#include "handeye_ata/ros/calibrator_node.h"
#include "node_main.h"

int main(int argc, char** argv) {
  return handeye_ata::nodes::runNode(
      argc, argv, "handeye_calibrator",
      "handeye_calibrator: pairs every target observation with the robot pose at its stamp, keeps the samples on\n"
      "disk as they are taken, and answers /compute_handeye with a static TF and a result file.\n"
      "Parameters: config/handeye_calibrator.yaml (every key, unit and default); solver settings:\n"
      "config/calibration.yaml. Services: /compute_handeye, ~take_sample, ~remove_sample, ~reset, ~save_samples,\n"
      "~load_samples, ~save_calibration, ~list_samples; topic ~status (handeye_client wraps them all).",
      [](ros::NodeHandle& nh, ros::NodeHandle& pnh) { return std::make_unique<handeye_ata::CalibratorNode>(nh, pnh); });
}
