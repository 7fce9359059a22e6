#include "handeye_ata/ros/bag_collection.h"

#include <rosbag/bag.h>
#include <rosbag/view.h>
#include <sensor_msgs/CameraInfo.h>
#include <tf2_msgs/TFMessage.h>

#include "handeye_ata/core/error.h"
#include "handeye_ata/io/sample_store.h"
#include "handeye_ata/ros/conversions.h"
#include "handeye_ata/ros/sample_collector.h"

namespace handeye_ata {

namespace {
std::string global(const std::string& name) { return name.empty() || name[0] == '/' ? name : "/" + name; }
}  // namespace

BagCollection collectFromBag(const std::string& bag_path, const NodeSettings& settings) {
  rosbag::Bag bag;
  try {
    bag.open(bag_path, rosbag::bagmode::Read);
  } catch (const rosbag::BagException& e) {
    throw HandEyeError(bag_path + ": cannot read the bag (" + e.what() + ")");
  }
  const bool tf_input = settings.robot_source == PoseSource::Tf || settings.target_source == PoseSource::Tf;
  const std::string robot_topic = settings.robot_source == PoseSource::Topic ? global(settings.robot_pose_topic) : "";
  const std::string left_topic = settings.target_source == PoseSource::Topic ? global(settings.target_pose_topic) : "";
  const std::string right_topic =
      settings.target_source == PoseSource::Topic && settings.stereo() ? global(settings.target_pose_right_topic) : "";
  const std::string info_topic = settings.stereo() ? global(settings.camera_right_info_topic) : "";

  std::vector<std::string> topics = {"/tf_static"};
  if (tf_input) topics.push_back("/tf");
  for (const auto& t : {robot_topic, left_topic, right_topic, info_topic}) {
    if (!t.empty()) topics.push_back(t);
  }

  SampleCollector collector(settings);
  SampleStore store(settings.sessionHeader(), "");  // in memory; the tool writes its output at the end
  store.open(false);
  BagCollection out;
  try {
    rosbag::View view(bag, rosbag::TopicQuery(topics));
    bool first = true;
    for (const rosbag::MessageInstance& m : view) {
      const double now = m.getTime().toSec();
      if (first) out.first_time = now;
      first = false;
      out.last_time = now;
      ++out.messages_read;
      const std::string& topic = m.getTopic();
      if (topic == "/tf" || topic == "/tf_static") {
        if (const auto tf = m.instantiate<tf2_msgs::TFMessage>()) collector.onTf(*tf, topic == "/tf_static", now);
      } else if (topic == info_topic) {
        if (const auto info = m.instantiate<sensor_msgs::CameraInfo>()) collector.onRightCameraInfo(*info);
      } else {
        const auto pose = poseFromAnyMessage(m);
        if (!pose) {
          ++out.wrong_type;
          continue;
        }
        if (topic == robot_topic) {
          collector.onRobotPose(*pose);
        } else {
          collector.onTargetPose(*pose, topic == right_topic, now);
        }
      }
      collector.process(now, &store);
    }
  } catch (const rosbag::BagException& e) {
    throw HandEyeError(bag_path + ": error while reading (" + e.what() + ")");
  }
  out.samples = store.set();
  out.stats = collector.pairer().stats();
  out.stereo_source = collector.stereoSource();
  out.tf_problem = collector.tfProblem();
  return out;
}

}  // namespace handeye_ata
