// make_test_bag: writes a bag of a synthetic calibration session for the rostests (never committed).
//
// The robot pauses at the poses of a seeded synthetic data set (core/synthetic.h, noise-free) and moves
// smoothly between them (test/common/trajectory.h). TF carries the robot at --tf-rate as a static
// robot_base -> mount and a moving mount -> robot_effector (so the node composes a chain), recorded 1 ms
// after its stamp; the target pose in the camera (Eq. 25, plus Eq. 26 noise) comes at --camera-rate on a
// PoseStamped topic, stamped at capture and recorded after --latency with jitter. --bad adds one of each
// bad message (NaN, non-unit quaternion, stale stamp, future stamp, an outlier while moving), a gap in the
// TF stream and a glitch (the first still observation of pause 8 detected 10 mm off), and writes how many of
// each to --expect.
#include <rosbag/bag.h>
#include <sensor_msgs/CameraInfo.h>
#include <tf2_msgs/TFMessage.h>

#include <algorithm>
#include <boost/make_shared.hpp>
#include <boost/program_options.hpp>
#include <cmath>
#include <fstream>
#include <iostream>
#include <random>

#include "../common/trajectory.h"
#include "handeye_ata/core/se3.h"
#include "handeye_ata/core/synthetic.h"
#include "handeye_ata/io/yaml_io.h"
#include "handeye_ata/pipeline/calibration.h"
#include "handeye_ata/ros/conversions.h"

namespace po = boost::program_options;
using namespace handeye_ata;

namespace {

geometry_msgs::PoseStamped poseMsg(const Eigen::Isometry3d& T, const std::string& frame, double stamp) {
  return toPoseStamped(T, frame, ros::Time(stamp));
}

}  // namespace

int main(int argc, char** argv) {
  std::string out, truth_path, expect_path, setup = "eye_in_hand", robot_topic, right_topic, right_info_topic,
                                            left_info_topic;
  std::string base = "base", mount = "mount", tool = "tool", camera = "camera", camera_right = "camera_right",
              target = "target", camera_topic = "/target_pose";
  int poses = 12;
  uint64_t seed = 11;
  double tf_rate = 200.0, camera_rate = 20.0, latency = 0.04, noise_deg = 0.05, noise_mm = 0.2, pause = 1.0, move = 0.5,
         start = 100.0, baseline = 0.005, stamp_offset = 0.0;
  bool bad = false, stereo_tf = false, target_tf = false, with_covariance = false;
  po::options_description desc("make_test_bag: a synthetic calibration session as a bag (for the tests)\nOptions");
  // clang-format off
  desc.add_options()
    ("help,h", "print this help")
    ("out,o", po::value(&out), "bag file to write (required)")
    ("truth", po::value(&truth_path), "write the true hand-eye transform here (result-1 format)")
    ("expect", po::value(&expect_path), "write the numbers of injected bad messages here (YAML)")
    ("setup", po::value(&setup)->default_value(setup), "eye_in_hand|eye_on_base")
    ("poses", po::value(&poses)->default_value(poses), "robot poses (pauses)")
    ("seed", po::value(&seed)->default_value(seed), "random seed")
    ("tf-rate", po::value(&tf_rate)->default_value(tf_rate), "robot TF rate, Hz")
    ("camera-rate", po::value(&camera_rate)->default_value(camera_rate), "camera rate, Hz")
    ("latency", po::value(&latency)->default_value(latency), "camera message latency, s")
    ("stamp-offset", po::value(&stamp_offset)->default_value(stamp_offset),
     "camera stamps late by this, s (the time offset to estimate); recorded after max(latency, this)")
    ("noise-deg", po::value(&noise_deg)->default_value(noise_deg), "camera rotation noise, deg")
    ("noise-mm", po::value(&noise_mm)->default_value(noise_mm), "camera translation noise, mm")
    ("pause", po::value(&pause)->default_value(pause), "time still at each pose, s")
    ("move", po::value(&move)->default_value(move), "time to move between poses, s")
    ("start", po::value(&start)->default_value(start), "time of the first pause, s")
    ("robot-topic", po::value(&robot_topic), "publish the robot pose as TransformStamped on this topic instead of TF")
    ("camera-topic", po::value(&camera_topic)->default_value(camera_topic), "target pose topic (PoseStamped)")
    ("right-topic", po::value(&right_topic), "also the right camera's target pose (stereo) on this topic")
    ("right-info-topic", po::value(&right_info_topic), "right camera_info of a rectified pair (baseline in P)")
    ("left-info-topic", po::value(&left_info_topic), "left camera_info of that pair (R = I)")
    ("stereo-tf", po::bool_switch(&stereo_tf), "publish the stereo extrinsic as static TF camera -> camera_right")
    ("baseline", po::value(&baseline)->default_value(baseline), "stereo baseline, m")
    ("target-tf", po::bool_switch(&target_tf), "the target pose as TF camera -> target (as aruco_ros does), not a topic")
    ("covariance", po::bool_switch(&with_covariance),
     "the target pose as PoseWithCovarianceStamped with the noise's covariance (ROS convention)")
    ("bad", po::bool_switch(&bad), "inject bad messages and a TF gap");
  // clang-format on
  po::variables_map vm;
  try {
    po::store(po::parse_command_line(argc, argv, desc), vm);
    po::notify(vm);
  } catch (const po::error& e) {
    std::cerr << "make_test_bag: " << e.what() << "\n";
    return 2;
  }
  if (vm.count("help") || out.empty()) {
    std::cout << desc << "\n";
    return out.empty() && !vm.count("help") ? 2 : 0;
  }

  SyntheticOptions so;
  so.setup = parseSetup(setup);
  so.num_poses = poses;
  so.motion_rotation_deg = 15.0;
  so.motion_translation_m = 0.03;
  so.seed = seed;
  const SyntheticData data = generateSynthetic(so);
  test::PausingTrajectory traj;
  for (const auto& s : data.truth) traj.poses.push_back(s.base_T_effector);
  traj.start_s = start;
  traj.pause_s = pause;
  traj.move_s = move;
  const Eigen::Isometry3d left_T_right(Eigen::Translation3d(baseline, 0.0, 0.0));
  const Eigen::Isometry3d base_T_mount = makePose(Eigen::Vector3d(0, 0, 0.3), Eigen::Vector3d(0.1, 0.0, 0.05));

  std::mt19937_64 rng(seed * 7919 + 1);
  std::normal_distribution<double> n01(0.0, 1.0);
  std::uniform_real_distribution<double> jitter(-0.005, 0.005);
  auto noise = [&]() {
    const Eigen::Vector3d r(n01(rng), n01(rng), n01(rng)), t(n01(rng), n01(rng), n01(rng));
    return makePose(Eigen::Vector3d(r * noise_deg * M_PI / 180.0), Eigen::Vector3d(t * noise_mm * 1e-3));  // Eq. 26
  };
  auto cameraTTarget = [&](double t) {  // Eq. 25
    return data.parent_T_camera.inverse() * anchorTParent(so.setup, traj.at(t)).inverse() * data.anchor_T_target;
  };

  rosbag::Bag bag;
  bag.open(out, rosbag::bagmode::Write);
  const double t0 = start - 1.0, t1 = traj.end() + 0.3;
  // TF gap: 0.3 s in the middle of pause 6's still time, after its sample is taken.
  const double gap0 = traj.pauseStart(6) + 0.45, gap1 = gap0 + 0.3;
  int gap_messages = 0;

  tf2_msgs::TFMessage statics;
  statics.transforms.push_back(toTransformStamped(base_T_mount, base, mount, ros::Time(t0)));
  if (stereo_tf) statics.transforms.push_back(toTransformStamped(left_T_right, camera, camera_right, ros::Time(t0)));
  // Latched, as a recorded /tf_static is, so that rosbag play latches it too.
  auto latched = boost::make_shared<ros::M_string>();
  (*latched)["latching"] = "1";
  (*latched)["type"] = ros::message_traits::datatype<tf2_msgs::TFMessage>();
  (*latched)["md5sum"] = ros::message_traits::md5sum<tf2_msgs::TFMessage>();
  (*latched)["message_definition"] = ros::message_traits::definition<tf2_msgs::TFMessage>();
  (*latched)["callerid"] = "/make_test_bag";
  bag.write("/tf_static", ros::Time(t0), statics, latched);

  const int tf_count = static_cast<int>(std::floor((t1 - t0) * tf_rate));
  for (int k = 0; k <= tf_count; ++k) {
    const double t = t0 + k / tf_rate;
    if (bad && t >= gap0 && t < gap1) {
      ++gap_messages;
      continue;
    }
    const Eigen::Isometry3d base_T_tool = traj.at(t);
    if (robot_topic.empty()) {
      tf2_msgs::TFMessage m;
      m.transforms.push_back(toTransformStamped(base_T_mount.inverse() * base_T_tool, mount, tool, ros::Time(t)));
      bag.write("/tf", ros::Time(t + 0.001), m);
    } else {
      bag.write(robot_topic, ros::Time(t + 0.001), toTransformStamped(base_T_tool, base, tool, ros::Time(t)));
    }
  }

  int nan = 0, non_unit = 0, stale = 0, future = 0, outlier = 0, observations = 0, glitch = 0;
  const int cam_count = static_cast<int>(std::floor((traj.end() - start) * camera_rate));
  for (int k = 0; k <= cam_count; ++k) {
    const double t = start + 0.013 + k / camera_rate;  // capture, on the robot's clock
    const double record = t + std::max(latency, stamp_offset) + jitter(rng);
    const double stamp = t + stamp_offset;
    Eigen::Isometry3d left = cameraTTarget(t) * noise();
    if (bad && std::abs(t - (traj.pauseStart(8) + 0.113)) < 1e-6) {
      left = left * makePose(Eigen::Vector3d::Zero(), Eigen::Vector3d(0.0, 0.01, 0.0));
      ++glitch;
    }
    if (target_tf) {
      tf2_msgs::TFMessage m;
      m.transforms.push_back(toTransformStamped(left, camera, target, ros::Time(stamp)));
      bag.write("/tf", ros::Time(record), m);
    } else if (with_covariance) {
      // The noise model above as a covariance in the samples' convention, published in ROS's.
      Matrix6d C = Matrix6d::Zero();
      C.topLeftCorner<3, 3>().diagonal().setConstant(std::pow(noise_deg * M_PI / 180.0, 2));
      C.bottomRightCorner<3, 3>().diagonal().setConstant(std::pow(noise_mm * 1e-3, 2));
      std_msgs::Header header;
      header.frame_id = camera;
      header.stamp = ros::Time(stamp);
      bag.write(camera_topic, ros::Time(record), toPoseWithCovarianceStamped(left, C, header));
    } else {
      bag.write(camera_topic, ros::Time(record), poseMsg(left, camera, stamp));
    }
    ++observations;
    if (!right_topic.empty()) {
      const double tr = t + 0.001;  // the right channel a millisecond later
      bag.write(right_topic, ros::Time(record + 0.001),
                poseMsg(left_T_right.inverse() * cameraTTarget(tr) * noise(), camera_right, tr + stamp_offset));
    }
  }
  for (const bool right : {false, true}) {
    const std::string& topic = right ? right_info_topic : left_info_topic;
    if (topic.empty()) continue;
    sensor_msgs::CameraInfo info;
    info.header.frame_id = right ? camera_right : camera;
    info.width = 640;
    info.height = 480;
    const double fx = 800.0;
    info.K = {fx, 0, 320, 0, fx, 240, 0, 0, 1};
    info.R = {1, 0, 0, 0, 1, 0, 0, 0, 1};
    info.P = {fx, 0, 320, right ? -fx * baseline : 0.0, 0, fx, 240, 0, 0, 0, 1, 0};
    for (double t = t0; t < t1; t += 0.5) {
      info.header.stamp.fromSec(t);
      bag.write(topic, ros::Time(t), info);
    }
  }
  if (bad) {
    // Each during a different pause, 0.6 s in (after the pause's sample), with its own stamp.
    auto at = [&](int pause_index) { return traj.pauseStart(pause_index) + 0.6 + 0.021; };
    geometry_msgs::PoseStamped m = poseMsg(cameraTTarget(at(2)), camera, at(2));
    m.pose.position.y = std::nan("");
    bag.write(camera_topic, ros::Time(at(2) + latency), m);
    ++nan;
    m = poseMsg(cameraTTarget(at(3)), camera, at(3));
    m.pose.orientation.w *= 1.2;
    m.pose.orientation.x *= 1.2;
    bag.write(camera_topic, ros::Time(at(3) + latency), m);
    ++non_unit;
    m = poseMsg(cameraTTarget(at(4) - 2.0), camera, at(4) - 2.0);  // 2 s old when it arrives
    bag.write(camera_topic, ros::Time(at(4) + latency), m);
    ++stale;
    m = poseMsg(cameraTTarget(at(5)), camera, at(5) + 30.0);  // a clock 30 s ahead
    bag.write(camera_topic, ros::Time(at(5) + latency), m);
    ++future;
    const double moving = traj.pauseStart(7) - 0.25 + 0.021;  // mid-move, 5 cm off
    m = poseMsg(cameraTTarget(moving) * makePose(Eigen::Vector3d::Zero(), Eigen::Vector3d(0.05, 0, 0)), camera, moving);
    bag.write(camera_topic, ros::Time(moving + latency), m);
    ++outlier;
    observations += nan + non_unit + stale + future + outlier;
  }
  bag.close();

  if (!truth_path.empty()) {
    CalibrationResult truth;
    truth.setup = so.setup;
    truth.parent_frame = so.setup == Setup::EyeInHand ? tool : base;
    truth.child_frame = camera;
    truth.parent_T_camera = data.parent_T_camera;
    truth.anchor_T_target = data.anchor_T_target;
    truth.anchor_frame = so.setup == Setup::EyeInHand ? base : tool;
    truth.method = "ground_truth";
    truth.samples_used = poses;
    saveResult(truth_path, truth);
  }
  if (!expect_path.empty()) {
    std::ofstream e(expect_path);
    e << "poses: " << poses << "\nobservations: " << observations << "\nnot_finite: " << nan
      << "\nnon_unit_quaternion: " << non_unit << "\nstale: " << stale << "\nfuture: " << future
      << "\noutlier_while_moving: " << outlier << "\ninconsistent: " << glitch << "\ntf_gap_messages: " << gap_messages
      << "\ncamera_stamp_offset_s: 0.013\ntime_offset_s: " << stamp_offset << "\npause_s: " << pause
      << "\nmove_s: " << move << "\nstart_s: " << start << "\n";
  }
  return 0;
}
