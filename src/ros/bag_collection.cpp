#include "handeye_ata/ros/bag_collection.h"

#include <image_transport/camera_common.h>
#include <rosbag/bag.h>
#include <rosbag/view.h>
#include <sensor_msgs/CameraInfo.h>
#include <sensor_msgs/Image.h>
#include <tf2_msgs/TFMessage.h>

#include <algorithm>
#include <memory>

#include "handeye_ata/core/error.h"
#include "handeye_ata/io/sample_store.h"
#include "handeye_ata/ros/conversions.h"
#include "handeye_ata/ros/image_detection.h"
#include "handeye_ata/ros/sample_collector.h"
#include "handeye_ata/ros/stereo_pairing.h"

namespace handeye_ata {

namespace {

std::string global(const std::string& name) { return name.empty() || name[0] == '/' ? name : "/" + name; }

// The target_detector node's steps (src/ros/target_detector.cpp) on images read from a bag: the same checks,
// camera models, detectors (each camera tracking its board) and stereo pairing; every detection goes to the pairing
// as the node's ~detection messages (handeye_ata/TargetDetection with the image's header: pose, covariance,
// corners) would, and the pairing takes the accepted ones. Every image is detected in, in the bag's order: what
// the node does when it keeps up with the stream (when it does not, it drops the older images, ~status dropped).
class OfflineDetector {
 public:
  OfflineDetector(const BagImages& images, SampleCollector* collector, BagCollection* out)
      : in_(images),
        left_(images.detector, images.right_image_topic.empty() ? "image" : "left image"),
        right_(images.detector, "right image"),
        throttle_(images.detector.max_rate_hz),
        collector_(collector),
        out_(out) {
    const DetectorSettings& d = in_.detector;
    const bool stereo = !in_.right_image_topic.empty();
    const std::string& left_file = stereo ? d.left_camera_file : d.camera_file;
    if (!left_file.empty()) left_.source().setFile(left_file, d.rectified);
    if (stereo && !d.right_camera_file.empty()) right_.source().setFile(d.right_camera_file, d.rectified);
    if (!stereo) return;
    pairer_ = std::make_unique<StereoPairer>(
        d, [this](const sensor_msgs::ImageConstPtr& l, const sensor_msgs::ImageConstPtr& r) { onPair(l, r); });
  }

  void onCameraInfo(const sensor_msgs::CameraInfo& info, bool right, const std::string& topic) {
    (right ? right_ : left_).source().onCameraInfo(info, topic, in_.detector.rectified);
  }

  void onImage(const sensor_msgs::ImageConstPtr& image, bool right, double now) {
    now_ = now;
    if (in_.right_image_topic.empty()) {
      ++out_->images;
      if (throttle_.skip(image->header.stamp.toSec())) return;
      const auto d = usable(left_.detect(image, in_.info_topic));
      if (!d) return;
      count(d->ok());
      feed(*d, *left_.source().model(), image, "");
      return;
    }
    pairer_->add(image, right, ros::Time(now));
  }

 private:
  void onPair(const sensor_msgs::ImageConstPtr& left, const sensor_msgs::ImageConstPtr& right) {
    ++out_->images;
    if (throttle_.skip(left->header.stamp.toSec())) return;
    const StereoImageDetection d =
        detectStereoImages(left_, left, in_.info_topic, right_, right, in_.right_info_topic, in_.detector.stereo_check);
    for (const ImageDetection* image : {&d.left, &d.right}) usable(*image);
    if (!d.detected) return;
    count(d.pair.ok);
    feed(d.pair.left, *left_.source().model(), left, "left");
    feed(d.pair.right, *right_.source().model(), right, "right");
  }

  // The image's detection, or nullopt (counted) when the image could not be detected in.
  std::optional<Detection> usable(const ImageDetection& d) {
    if (d.problem == ImageProblem::None) return d.detection;
    ++out_->image_problems;
    out_->last_image_problem = d.what;
    return std::nullopt;
  }

  void count(bool ok) { ++(ok ? out_->detections_ok : out_->detections_failed); }

  // `camera`: "" (mono), "left" or "right", as the node names its cameras. The detection as the node's ~detection
  // message (TargetDetection in the node's reported frame), which the pairing takes when it is accepted.
  void feed(const Detection& d, const PinholeCamera& model, const sensor_msgs::ImageConstPtr& image,
            const std::string& camera) {
    std_msgs::Header header = image->header;
    header.frame_id = reportedFrame(in_.detector, camera, image->header.frame_id);
    collector_->onTargetMessage(toTargetMessage(toDetectionMsg(d, header, model)), camera == "right", now_);
  }

  const BagImages& in_;
  CameraDetector left_, right_;
  StampThrottle throttle_;
  SampleCollector* collector_;
  BagCollection* out_;
  double now_ = 0.0;
  std::unique_ptr<StereoPairer> pairer_;
};

// Image mode's topics as global names, each camera_info beside its image topic unless given; the images must be
// mono or stereo as the parameters are.
BagImages checkedImages(const BagImages& images_in, const NodeSettings& settings) {
  BagImages images = images_in;
  if (images.image_topic.empty()) throw HandEyeError("images: no image topic given");
  images.image_topic = global(images.image_topic);
  images.right_image_topic = global(images.right_image_topic);
  if (images.info_topic.empty()) images.info_topic = image_transport::getCameraInfoTopic(images.image_topic);
  if (!images.right_image_topic.empty() && images.right_info_topic.empty()) {
    images.right_info_topic = image_transport::getCameraInfoTopic(images.right_image_topic);
  }
  images.info_topic = global(images.info_topic);
  images.right_info_topic = global(images.right_info_topic);
  if (!images.right_image_topic.empty() && !settings.stereo()) {
    throw HandEyeError(
        "right images given but the parameters are mono: set camera_right_frame and "
        "target_pose_right_topic");
  }
  if (images.right_image_topic.empty() && settings.stereo()) {
    throw HandEyeError(
        "the parameters are stereo (camera_right_frame, target_pose_right_topic) but no right "
        "image topic is given");
  }
  return images;
}

// The topics read from the bag, as global names ("" when not read), and which input each one is.
struct BagTopics {
  BagTopics(const NodeSettings& settings, const std::optional<BagImages>& images) {
    const bool target_topics = settings.target_source == PoseSource::Topic && !images;
    tf_input = settings.robot_source == PoseSource::Tf || (settings.target_source == PoseSource::Tf && !images);
    robot_topic = settings.robot_source == PoseSource::Topic ? global(settings.robot_pose_topic) : "";
    left_topic = target_topics ? global(settings.target_pose_topic) : "";
    right_topic = target_topics && settings.stereo() ? global(settings.target_pose_right_topic) : "";
    // The stereo extrinsic from the cameras' rectification: both camera_infos.
    info_topic = settings.stereo() ? global(settings.camera_right_info_topic) : "";
    left_info_topic = settings.stereo() ? global(settings.camera_info_topic) : "";
    image_topic = images ? images->image_topic : "";
    right_image_topic = images ? images->right_image_topic : "";
    image_info_topic = images ? images->info_topic : "";
    right_image_info_topic = images ? images->right_info_topic : "";
  }
  // Every topic to read, each once: TF (static, and the stream when an input is on TF) and those above.
  std::vector<std::string> all() const {
    std::vector<std::string> topics = {"/tf_static"};
    if (tf_input) topics.push_back("/tf");
    for (const auto& t : {robot_topic, left_topic, right_topic, info_topic, left_info_topic, image_topic,
                          right_image_topic, image_info_topic, right_image_info_topic}) {
      if (!t.empty() && std::find(topics.begin(), topics.end(), t) == topics.end()) topics.push_back(t);
    }
    return topics;
  }
  bool tf_input;
  std::string robot_topic, left_topic, right_topic;  // robot and target poses
  std::string info_topic, left_info_topic;           // camera_info of the right and left cameras (stereo)
  std::string image_topic, right_image_topic, image_info_topic, right_image_info_topic;  // image mode
};

// A camera_info message to the detector (of the images) and to the collector (the stereo extrinsic); false when it is
// of the wrong type (counted).
bool onCameraInfo(const rosbag::MessageInstance& m, const BagTopics& t, SampleCollector* collector,
                  OfflineDetector* detector, BagCollection* out) {
  const std::string& topic = m.getTopic();
  const auto cam = m.instantiate<sensor_msgs::CameraInfo>();
  if (!cam) {
    ++out->wrong_type;
    return false;
  }
  if (detector && (topic == t.image_info_topic || topic == t.right_image_info_topic)) {
    detector->onCameraInfo(*cam, topic == t.right_image_info_topic, topic);
  }
  if (topic == t.info_topic || topic == t.left_info_topic) collector->onCameraInfo(*cam, topic == t.info_topic);
  return true;
}

// A robot or target pose message to the collector; false when it is of a type no pose is read from (counted, its
// problem kept).
bool onPose(const rosbag::MessageInstance& m, double now, const BagTopics& t, SampleCollector* collector,
            BagCollection* out) {
  const std::string& topic = m.getTopic();
  if (topic == t.robot_topic) {
    const auto pose = poseFromAnyMessage(m);
    if (!pose) {
      ++out->wrong_type;
      out->wrong_type_problem = poseTypeProblem(topic, m.getDataType());
      return false;
    }
    collector->onRobotPose(*pose, now);
    return true;
  }
  const TargetMessage target = targetFromAnyMessage(m);
  if (!target.recognised) {
    ++out->wrong_type;
    out->wrong_type_problem = poseTypeProblem(topic, m.getDataType(), true);
    return false;
  }
  collector->onTargetMessage(target, topic == t.right_topic, now);
  return true;
}

// One message of the bag to its reader; false when the pairing is not to run after it (a camera_info or pose message
// of the wrong type).
bool onMessage(const rosbag::MessageInstance& m, double now, const BagTopics& t, SampleCollector* collector,
               OfflineDetector* detector, BagCollection* out) {
  const std::string& topic = m.getTopic();
  if (topic == "/tf" || topic == "/tf_static") {
    if (const auto tf = m.instantiate<tf2_msgs::TFMessage>()) collector->onTf(*tf, topic == "/tf_static", now);
  } else if (detector && (topic == t.image_topic || topic == t.right_image_topic)) {
    if (const auto image = m.instantiate<sensor_msgs::Image>()) {
      detector->onImage(image, topic == t.right_image_topic, now);
    } else {
      ++out->wrong_type;
    }
  } else if ((detector && (topic == t.image_info_topic || topic == t.right_image_info_topic)) ||
             topic == t.info_topic || topic == t.left_info_topic) {
    return onCameraInfo(m, t, collector, detector, out);
  } else {
    return onPose(m, now, t, collector, out);
  }
  return true;
}

// Every message of the topics, in the bag's order, each followed by the pairing (as the node's callbacks are).
void readMessages(const rosbag::Bag& bag, const BagTopics& t, SampleCollector* collector, SampleStore* store,
                  OfflineDetector* detector, BagCollection* out) {
  rosbag::View view(bag, rosbag::TopicQuery(t.all()));
  bool first = true;
  for (const rosbag::MessageInstance& m : view) {
    const double now = m.getTime().toSec();
    if (first) out->first_time = now;
    first = false;
    out->last_time = now;
    ++out->messages_read;
    if (onMessage(m, now, t, collector, detector, out)) collector->process(now, store);
  }
}

// What the collection took: the samples, the pairing's counts and problems, the stereo extrinsic's source, and the
// recorded streams (for the time offset).
void takeOutcome(const SampleCollector& collector, const SampleStore& store, BagCollection* out) {
  out->samples = store.set();
  out->stats = collector.pairer().stats();
  out->stereo_source = collector.stereoSource();
  out->tf_problem = collector.tfProblem();
  out->problems = collector.problems();
  if (const StreamRecorder* recorder = collector.pairer().recorder()) {
    out->robot_stream = recorder->robot();
    out->camera_stream = recorder->camera();
  }
}

}  // namespace

BagCollection collectFromBag(const std::string& bag_path, const NodeSettings& settings,
                             const std::optional<BagImages>& images_in) {
  rosbag::Bag bag;
  try {
    bag.open(bag_path, rosbag::bagmode::Read);
  } catch (const rosbag::BagException& e) {
    throw HandEyeError(bag_path + ": cannot read the bag (" + e.what() + ")");
  }
  // Image mode: the detections replace the target pose topics (and TF as their source).
  std::optional<BagImages> images;
  if (images_in) images = checkedImages(*images_in, settings);
  const BagTopics topics(settings, images);

  SampleCollector collector(settings);
  SampleStore store(settings.sessionHeader(), "");  // in memory; the tool writes its output at the end
  store.open(false);
  BagCollection out;
  std::unique_ptr<OfflineDetector> detector;
  if (images) detector = std::make_unique<OfflineDetector>(*images, &collector, &out);
  out.stereo_images = images && !images->right_image_topic.empty();
  try {
    readMessages(bag, topics, &collector, &store, detector.get(), &out);
  } catch (const rosbag::BagException& e) {
    throw HandEyeError(bag_path + ": error while reading (" + e.what() + ")");
  }
  collector.finish(&store);  // the bag ended during the last pause
  takeOutcome(collector, store, &out);
  return out;
}

}  // namespace handeye_ata
