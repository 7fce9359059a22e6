// The deployment node: loads a calibration (our result file, easy_handeye's YAML or easy_handeye2's .calib) at
// start-up and publishes it as a static TF parent -> child (or its inverse), what users run every day after
// calibrating.
// Parameters: config/handeye_publisher.yaml.
#pragma once

#include <ros/ros.h>
#include <tf2_ros/static_transform_broadcaster.h>

#include "handeye_ata/io/yaml_io.h"

namespace handeye_ata {

class ResultPublisher {
 public:
  /// Throws HandEyeError when ~calibration_file is missing, cannot be read, or is not of ~expected_setup.
  explicit ResultPublisher(ros::NodeHandle private_nh);
  const ResultFile& calibration() const { return calibration_; }

 private:
  ResultFile calibration_;
  tf2_ros::StaticTransformBroadcaster broadcaster_;
};

}  // namespace handeye_ata
