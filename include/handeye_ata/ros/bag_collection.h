// Reading a calibration session from a bag file, with no ROS master: the messages go through the same
// SampleCollector the live node uses, in the bag's record order, with the record time as the clock, so
// that handeye_from_bag takes the samples the node takes when the bag is played to it.
#pragma once

#include <string>

#include "handeye_ata/core/pairing.h"
#include "handeye_ata/core/types.h"
#include "handeye_ata/io/node_settings.h"

namespace handeye_ata {

struct BagCollection {
  SampleSet samples;
  PairingStats stats;
  std::string stereo_source;  // where the stereo extrinsic came from ("" = none)
  std::string tf_problem;     // the last TF lookup failure, if any
  int messages_read = 0;      // messages on the topics the settings name
  int wrong_type = 0;         // pose-topic messages neither PoseStamped nor TransformStamped
  double first_time = 0.0, last_time = 0.0;  // record times of the messages read
};

/// Throws HandEyeError when the bag cannot be read. Topic names of the settings are matched as global
/// names (a relative name "target_pose" reads "/target_pose").
BagCollection collectFromBag(const std::string& bag_path, const NodeSettings& settings);

}  // namespace handeye_ata
