// Left and right images paired by their stamps, for the target_detector node and handeye_from_bag's image mode
// alike (so that both detect in the same pairs): message_filters' ExactTime (sync: exact) or ApproximateTime
// (sync: approximate, at most sync_max_interval_s apart) with sync_queue_size messages per camera.
//
// ApproximateTime passes a pair on only once it is sure no later image could make a better one, which by itself
// means waiting for the next image of the camera that came first: one frame of latency (33 ms at 30 Hz, 200 ms at
// 5 Hz) and a pair that is no longer the newest when it is detected. Here it is told that a camera's images come
// at least 2 sync_max_interval_s apart (a camera of up to 100 Hz for the default 5 ms), which proves a pair within
// sync_max_interval_s optimal as soon as its second image arrives. Two images of one camera closer than that could
// not be told apart by the pairing anyway. With sync_max_interval_s 0 (no limit) the wait stays.
#pragma once

#include <message_filters/sync_policies/approximate_time.h>
#include <message_filters/sync_policies/exact_time.h>
#include <message_filters/synchronizer.h>
#include <sensor_msgs/Image.h>

#include <cstdint>
#include <functional>
#include <memory>

#include "handeye_ata/detection/detector_settings.h"

namespace handeye_ata {

class StereoPairer {
 public:
  using Callback = std::function<void(const sensor_msgs::ImageConstPtr& left, const sensor_msgs::ImageConstPtr& right)>;
  /// `callback` gets each pair, on the thread that adds its second image.
  StereoPairer(const DetectorSettings& settings, Callback callback);
  /// An image of the left (right = false) or right camera, received at `receipt`.
  void add(const sensor_msgs::ImageConstPtr& image, bool right, const ros::Time& receipt);

 private:
  using Image = sensor_msgs::Image;
  using ExactPolicy = message_filters::sync_policies::ExactTime<Image, Image>;
  using ApproximatePolicy = message_filters::sync_policies::ApproximateTime<Image, Image>;
  void onPair(const sensor_msgs::ImageConstPtr& left, const sensor_msgs::ImageConstPtr& right);
  Callback callback_;
  std::unique_ptr<message_filters::Synchronizer<ExactPolicy>> exact_;
  std::unique_ptr<message_filters::Synchronizer<ApproximatePolicy>> approximate_;
};

}  // namespace handeye_ata
