// StereoPairer (ros/stereo_pairing.h): left and right images paired by stamp, passed on as soon as the pair is certain.
#include <gtest/gtest.h>

#include <vector>

#include "handeye_ata/core/error.h"
#include "handeye_ata/ros/stereo_pairing.h"

using namespace handeye_ata;

namespace {

sensor_msgs::ImageConstPtr image(double stamp) {
  sensor_msgs::ImagePtr m(new sensor_msgs::Image);
  m->header.stamp = ros::Time(stamp);
  return m;
}

struct Pairs {
  std::vector<std::pair<double, double>> stamps;  // (left, right) of each pair passed on
  StereoPairer::Callback callback() {
    return [this](const sensor_msgs::ImageConstPtr& l, const sensor_msgs::ImageConstPtr& r) {
      stamps.emplace_back(l->header.stamp.toSec(), r->header.stamp.toSec());
    };
  }
};

DetectorSettings settings(StereoSync sync, double max_interval_s) {
  DetectorSettings s;
  s.sync = sync;
  s.sync_max_interval_s = max_interval_s;
  return s;
}

}  // namespace

TEST(StereoPairer, ApproximatePairsPassOnWhenTheirSecondImageComes) {
  Pairs pairs;
  StereoPairer pairer(settings(StereoSync::Approximate, 0.005), pairs.callback());
  // 30 Hz, the right channel 2 ms late, then 1 ms early: each pair is out when its second image is in.
  for (int k = 0; k < 5; ++k) {
    const double t = 10.0 + k / 30.0, dt = k % 2 ? -0.001 : 0.002;
    const bool right_first = dt < 0;
    pairer.add(image(right_first ? t + dt : t), right_first, ros::Time(t + 0.03));
    EXPECT_EQ(pairs.stamps.size(), static_cast<size_t>(k));
    pairer.add(image(right_first ? t : t + dt), !right_first, ros::Time(t + 0.031));
    ASSERT_EQ(pairs.stamps.size(), static_cast<size_t>(k + 1)) << "pair " << k << " waits";
    EXPECT_NEAR(pairs.stamps.back().first, t, 1e-9);
    EXPECT_NEAR(pairs.stamps.back().second, t + dt, 1e-9);
  }
  // An image without a partner within sync_max_interval_s is never paired.
  pairer.add(image(20.0), false, ros::Time(20.03));
  pairer.add(image(20.01), true, ros::Time(20.04));
  pairer.add(image(20.1), false, ros::Time(20.13));
  pairer.add(image(20.101), true, ros::Time(20.131));
  ASSERT_EQ(pairs.stamps.size(), 6u);
  EXPECT_DOUBLE_EQ(pairs.stamps.back().first, 20.1);
}

TEST(StereoPairer, ExactPairsOnlyEqualStamps) {
  Pairs pairs;
  StereoPairer pairer(settings(StereoSync::Exact, 0.005), pairs.callback());
  pairer.add(image(1.0), false, ros::Time(1.03));
  pairer.add(image(1.001), true, ros::Time(1.031));
  EXPECT_TRUE(pairs.stamps.empty());
  pairer.add(image(1.1), true, ros::Time(1.13));
  pairer.add(image(1.1), false, ros::Time(1.131));
  ASSERT_EQ(pairs.stamps.size(), 1u);
  EXPECT_DOUBLE_EQ(pairs.stamps[0].first, 1.1);
}

TEST(StereoPairer, WithoutALimitAPairWaitsForTheNextImage) {
  // sync_max_interval_s 0: ApproximateTime's own rule, which cannot tell a pair optimal before a later image comes.
  Pairs pairs;
  StereoPairer pairer(settings(StereoSync::Approximate, 0.0), pairs.callback());
  pairer.add(image(1.0), false, ros::Time(1.03));
  pairer.add(image(1.002), true, ros::Time(1.031));
  EXPECT_TRUE(pairs.stamps.empty());
  pairer.add(image(1.0333), false, ros::Time(1.063));
  ASSERT_EQ(pairs.stamps.size(), 1u);
  EXPECT_DOUBLE_EQ(pairs.stamps[0].second, 1.002);
}
