// Reading a calibration session from a bag file, with no ROS master: the messages go through the same
// SampleCollector the live node uses, in the bag's record order, with the record time as the clock, so
// that handeye_from_bag takes the samples the node takes when the bag is played to it.
#pragma once

#include <optional>
#include <string>

#include "handeye_ata/core/pairing.h"
#include "handeye_ata/core/pose_stream.h"
#include "handeye_ata/core/types.h"
#include "handeye_ata/detection/detector_settings.h"
#include "handeye_ata/io/node_settings.h"

namespace handeye_ata {

struct BagCollection {
  SampleSet samples;
  PairingStats stats;
  std::string stereo_source;                 // where the stereo extrinsic came from ("" = none)
  std::string tf_problem;                    // the TF lookup failures left at the end (robot, target), if any
  std::vector<std::string> problems;         // every input problem left at the end (SampleCollector::problems)
  int messages_read = 0;                     // messages on the topics the settings name
  int wrong_type = 0;                        // pose-topic messages of a type the topic does not take
  std::string wrong_type_problem;            // why the last of them was refused
  double first_time = 0.0, last_time = 0.0;  // record times of the messages read
  // Images (BagImages): what the offline detector saw, counted as the target_detector node counts them.
  bool stereo_images = false;
  int images = 0;             // images (mono) or synchronised pairs (stereo) detected in
  int detections_ok = 0;      // poses fed to the pairing (stereo: pairs whose both poses passed)
  int detections_failed = 0;  // images (pairs) without an accepted pose
  int image_problems = 0;     // images that could not be detected in (encoding, size, no camera_info, ...)
  std::string last_image_problem;
  // Both pose streams as the pairing received them, when the settings record them (pairing.record_streams_s): the
  // robot's poses and the left camera's observations, raw stamps (core/pose_stream.h).
  PoseStream robot_stream, camera_stream;
};

/// Images in the bag instead of target poses: the target is detected offline with the target_detector node's
/// code (ros/image_detection.h, DetectorSettings from the node's parameter file), stereo pairs are formed by the
/// same message_filters policy, and the detections feed the pairing as the node's ~detection messages would (pose,
/// covariance and corners), at the record time of the image (of the pair's later image).
struct BagImages {
  DetectorSettings detector;      // stereo when right_image_topic is set
  std::string image_topic;        // mono image, or the left one
  std::string right_image_topic;  // "" = mono
  std::string info_topic;         // "" = camera_info beside the image topic (image_transport's convention)
  std::string right_info_topic;
};

/// Throws HandEyeError when the bag cannot be read. Topic names of the settings are matched as global
/// names (a relative name "target_pose" reads "/target_pose").
/// With `images`, the target poses come from the images (the settings' target pose topics are not read); the
/// settings must be stereo (camera_right_frame set) when right images are given.
BagCollection collectFromBag(const std::string& bag_path, const NodeSettings& settings,
                             const std::optional<BagImages>& images = std::nullopt);

}  // namespace handeye_ata
