#include "handeye_ata/ros/stereo_pairing.h"

namespace handeye_ata {

StereoPairer::StereoPairer(const DetectorSettings& settings, Callback callback) : callback_(std::move(callback)) {
  if (settings.sync == StereoSync::Exact) {
    exact_ = std::make_unique<message_filters::Synchronizer<ExactPolicy>>(ExactPolicy(settings.sync_queue_size));
    exact_->registerCallback(&StereoPairer::onPair, this);
    return;
  }
  ApproximatePolicy policy(settings.sync_queue_size);
  if (settings.sync_max_interval_s > 0.0) {
    policy.setMaxIntervalDuration(ros::Duration(settings.sync_max_interval_s));
    policy.setInterMessageLowerBound(ros::Duration(2.0 * settings.sync_max_interval_s));
  }
  approximate_ = std::make_unique<message_filters::Synchronizer<ApproximatePolicy>>(policy);
  approximate_->registerCallback(&StereoPairer::onPair, this);
}

void StereoPairer::onPair(const sensor_msgs::ImageConstPtr& left, const sensor_msgs::ImageConstPtr& right) {
  callback_(left, right);
}

void StereoPairer::add(const sensor_msgs::ImageConstPtr& image, bool right, const ros::Time& receipt) {
  const ros::MessageEvent<Image const> event(image, receipt);
  if (exact_) {
    right ? exact_->add<1>(event) : exact_->add<0>(event);
  } else {
    right ? approximate_->add<1>(event) : approximate_->add<0>(event);
  }
}

}  // namespace handeye_ata
