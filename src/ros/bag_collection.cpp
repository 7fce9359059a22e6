#include "handeye_ata/ros/bag_collection.h"

#include <image_transport/camera_common.h>
#include <message_filters/sync_policies/approximate_time.h>
#include <message_filters/sync_policies/exact_time.h>
#include <message_filters/synchronizer.h>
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

namespace handeye_ata {

namespace {

std::string global(const std::string& name) { return name.empty() || name[0] == '/' ? name : "/" + name; }

// The target_detector node's steps (src/ros/target_detector.cpp) on images read from a bag: the same checks,
// camera models, detector and stereo pairing policy; every detection goes to the pairing as the node's ~detection
// messages (handeye_ata/TargetDetection with the image's header: pose, covariance, corners) would, and the
// pairing takes the accepted ones.
class OfflineDetector {
 public:
  using Image = sensor_msgs::Image;
  using ExactPolicy = message_filters::sync_policies::ExactTime<Image, Image>;
  using ApproximatePolicy = message_filters::sync_policies::ApproximateTime<Image, Image>;

  OfflineDetector(const BagImages& images, SampleCollector* collector, BagCollection* out)
      : in_(images),
        detector_(images.detector.target, images.detector.detection),
        throttle_(images.detector.max_rate_hz),
        collector_(collector),
        out_(out) {
    const DetectorSettings& d = in_.detector;
    const bool stereo = !in_.right_image_topic.empty();
    const std::string& left_file = stereo ? d.left_camera_file : d.camera_file;
    if (!left_file.empty()) left_.setFile(left_file, d.rectified);
    if (stereo && !d.right_camera_file.empty()) right_.setFile(d.right_camera_file, d.rectified);
    if (!stereo) return;
    if (d.sync == StereoSync::Exact) {
      exact_ = std::make_unique<message_filters::Synchronizer<ExactPolicy>>(ExactPolicy(d.sync_queue_size));
      exact_->registerCallback(&OfflineDetector::onPair, this);
    } else {
      approximate_ =
          std::make_unique<message_filters::Synchronizer<ApproximatePolicy>>(ApproximatePolicy(d.sync_queue_size));
      if (d.sync_max_interval_s > 0.0) approximate_->setMaxIntervalDuration(ros::Duration(d.sync_max_interval_s));
      approximate_->registerCallback(&OfflineDetector::onPair, this);
    }
  }

  void onCameraInfo(const sensor_msgs::CameraInfo& info, bool right, const std::string& topic) {
    (right ? right_ : left_).onCameraInfo(info, topic, in_.detector.rectified);
  }

  void onImage(const sensor_msgs::ImageConstPtr& image, bool right, double now) {
    now_ = now;
    if (in_.right_image_topic.empty()) {
      ++out_->images;
      if (throttle_.skip(image->header.stamp.toSec())) return;
      const auto d = detect(left_, image, "image", in_.info_topic);
      if (!d) return;
      count(d->ok());
      feed(*d, *left_.model(), image, "");
      return;
    }
    const ros::MessageEvent<Image const> event(image, ros::Time(now));
    if (exact_) {
      right ? exact_->add<1>(event) : exact_->add<0>(event);
    } else {
      right ? approximate_->add<1>(event) : approximate_->add<0>(event);
    }
  }

 private:
  void onPair(const sensor_msgs::ImageConstPtr& left, const sensor_msgs::ImageConstPtr& right) {
    ++out_->images;
    if (throttle_.skip(left->header.stamp.toSec())) return;
    const auto l = detect(left_, left, "left image", in_.info_topic);
    const auto r = detect(right_, right, "right image", in_.right_info_topic);
    if (!l || !r) return;
    StereoDetection pair;
    pair.left = *l;
    pair.right = *r;
    checkStereoConsistency(pair, in_.detector.stereo_check);
    count(pair.ok);
    feed(pair.left, *left_.model(), left, "left");
    feed(pair.right, *right_.model(), right, "right");
  }

  std::optional<Detection> detect(const CameraSource& camera, const sensor_msgs::ImageConstPtr& image,
                                  const std::string& who, const std::string& info_topic) {
    ImageDetection d = detectInImage(detector_, image, camera, who, info_topic);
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
  TargetDetector detector_;
  CameraSource left_, right_;
  StampThrottle throttle_;
  SampleCollector* collector_;
  BagCollection* out_;
  double now_ = 0.0;
  std::unique_ptr<message_filters::Synchronizer<ExactPolicy>> exact_;
  std::unique_ptr<message_filters::Synchronizer<ApproximatePolicy>> approximate_;
};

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
  std::optional<BagImages> images = images_in;
  if (images) {
    if (images->image_topic.empty()) throw HandEyeError("images: no image topic given");
    images->image_topic = global(images->image_topic);
    images->right_image_topic = global(images->right_image_topic);
    if (images->info_topic.empty()) images->info_topic = image_transport::getCameraInfoTopic(images->image_topic);
    if (!images->right_image_topic.empty() && images->right_info_topic.empty()) {
      images->right_info_topic = image_transport::getCameraInfoTopic(images->right_image_topic);
    }
    images->info_topic = global(images->info_topic);
    images->right_info_topic = global(images->right_info_topic);
    if (!images->right_image_topic.empty() && !settings.stereo()) {
      throw HandEyeError(
          "right images given but the parameters are mono: set camera_right_frame and "
          "target_pose_right_topic");
    }
    if (images->right_image_topic.empty() && settings.stereo()) {
      throw HandEyeError(
          "the parameters are stereo (camera_right_frame, target_pose_right_topic) but no right "
          "image topic is given");
    }
  }
  const bool target_topics = settings.target_source == PoseSource::Topic && !images;
  const bool tf_input =
      settings.robot_source == PoseSource::Tf || (settings.target_source == PoseSource::Tf && !images);
  const std::string robot_topic = settings.robot_source == PoseSource::Topic ? global(settings.robot_pose_topic) : "";
  const std::string left_topic = target_topics ? global(settings.target_pose_topic) : "";
  const std::string right_topic = target_topics && settings.stereo() ? global(settings.target_pose_right_topic) : "";
  // The stereo extrinsic from the cameras' rectification: both camera_infos.
  const std::string info_topic = settings.stereo() ? global(settings.camera_right_info_topic) : "";
  const std::string left_info_topic = settings.stereo() ? global(settings.camera_info_topic) : "";
  const std::string image_topic = images ? images->image_topic : "";
  const std::string right_image_topic = images ? images->right_image_topic : "";
  const std::string image_info_topic = images ? images->info_topic : "";
  const std::string right_image_info_topic = images ? images->right_info_topic : "";

  std::vector<std::string> topics = {"/tf_static"};
  if (tf_input) topics.push_back("/tf");
  for (const auto& t : {robot_topic, left_topic, right_topic, info_topic, left_info_topic, image_topic,
                        right_image_topic, image_info_topic, right_image_info_topic}) {
    if (!t.empty() && std::find(topics.begin(), topics.end(), t) == topics.end()) topics.push_back(t);
  }

  SampleCollector collector(settings);
  SampleStore store(settings.sessionHeader(), "");  // in memory; the tool writes its output at the end
  store.open(false);
  BagCollection out;
  std::unique_ptr<OfflineDetector> detector;
  if (images) detector = std::make_unique<OfflineDetector>(*images, &collector, &out);
  out.stereo_images = images && !images->right_image_topic.empty();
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
      } else if (detector && (topic == image_topic || topic == right_image_topic)) {
        if (const auto image = m.instantiate<sensor_msgs::Image>()) {
          detector->onImage(image, topic == right_image_topic, now);
        } else {
          ++out.wrong_type;
        }
      } else if ((detector && (topic == image_info_topic || topic == right_image_info_topic)) || topic == info_topic ||
                 topic == left_info_topic) {
        const auto cam = m.instantiate<sensor_msgs::CameraInfo>();
        if (!cam) {
          ++out.wrong_type;
          continue;
        }
        if (detector && (topic == image_info_topic || topic == right_image_info_topic)) {
          detector->onCameraInfo(*cam, topic == right_image_info_topic, topic);
        }
        if (topic == info_topic || topic == left_info_topic) collector.onCameraInfo(*cam, topic == info_topic);
      } else if (topic == robot_topic) {
        const auto pose = poseFromAnyMessage(m);
        if (!pose) {
          ++out.wrong_type;
          out.wrong_type_problem = poseTypeProblem(topic, m.getDataType());
          continue;
        }
        collector.onRobotPose(*pose, now);
      } else {
        const TargetMessage target = targetFromAnyMessage(m);
        if (!target.recognised) {
          ++out.wrong_type;
          out.wrong_type_problem = poseTypeProblem(topic, m.getDataType(), true);
          continue;
        }
        collector.onTargetMessage(target, topic == right_topic, now);
      }
      collector.process(now, &store);
    }
  } catch (const rosbag::BagException& e) {
    throw HandEyeError(bag_path + ": error while reading (" + e.what() + ")");
  }
  collector.finish(&store);  // the bag ended during the last pause
  out.samples = store.set();
  out.stats = collector.pairer().stats();
  out.stereo_source = collector.stereoSource();
  out.tf_problem = collector.tfProblem();
  out.problems = collector.problems();
  if (const StreamRecorder* recorder = collector.pairer().recorder()) {
    out.robot_stream = recorder->robot();
    out.camera_stream = recorder->camera();
  }
  return out;
}

}  // namespace handeye_ata
