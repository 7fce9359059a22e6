// auto_collect: drives a CRTK arm (dVRK 2.x: /ECM/move_jp, measured_js, operating_state) through the calibrator's
// next-best poses: move, wait until the arm is no longer busy and has settled, take a sample (~take_sample), calibrate
// (/compute_handeye), ask for the next pose (~suggest_next_pose), until the predicted 1-sigma reaches the goal or the
// pose budget is spent. It never moves before ~start is called; ~stop halts at once (the arm is commanded to hold
// where it is). Safety: every commanded joint within joint_lower / joint_upper, moves split into steps of at most
// max_step, a goal outside the taught box refused. Parameters: config/auto_collect.yaml.
//
// operating_state is crtk_msgs/OperatingState (crtk_msgs/operating_state before crtk_msgs 1.1.0), which Debian does not
// package: it is received as any message whose md5sum is that of handeye_ata/OperatingState (the same fields, so the
// same md5sum) and decoded as such; a message with another md5sum is refused with a one-line error.
#pragma once

#include <ros/ros.h>
#include <sensor_msgs/JointState.h>
#include <std_msgs/String.h>
#include <std_srvs/Trigger.h>
#include <topic_tools/shape_shifter.h>

#include <atomic>
#include <condition_variable>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "handeye_ata/OperatingState.h"
#include "handeye_ata/SuggestNextPose.h"

namespace handeye_ata {

struct AutoCollectSettings {
  std::string arm = "/ECM";                        // namespace of move_jp, measured_js, operating_state
  std::string calibrator = "/handeye_calibrator";  // the calibrator node's name (its ~ services)
  std::string compute_service = "/compute_handeye";
  std::vector<double> joint_lower, joint_upper;  // rad, m, in measured_js order (required)
  std::vector<double> max_step;                  // per joint, rad or m, per move_jp
  std::vector<double> tolerance;                 // per joint: settled when measured_js is this close to the goal
  bool require_operating_state = true;           // refuse to move without ENABLED, homed operating_state
  double move_timeout_s = 20.0;                  // per move_jp: not complete by then = stop, error
  double settle_s = 0.5;                         // still at the goal this long before a sample
  int pose_budget = 20;                          // most samples to take (those already taken count)
  int take_attempts = 3;                         // ~take_sample calls per pose before giving up on it
  int max_missed_poses = 3;                      // poses in a row without a sample: the collection stops
  std::vector<double> box_min, box_max;          // optional: the effector's goal position within (m, base frame)
};

/// Reads the private parameters; throws HandEyeError naming the parameter.
AutoCollectSettings readAutoCollectSettings(const ros::NodeHandle& pnh);

class AutoCollector {
 public:
  AutoCollector(ros::NodeHandle nh, ros::NodeHandle pnh, AutoCollectSettings settings);
  ~AutoCollector();

 private:
  void onJoints(const sensor_msgs::JointState::ConstPtr& msg);
  void onOperatingState(const topic_tools::ShapeShifter::ConstPtr& msg);
  bool onStart(std_srvs::Trigger::Request& req, std_srvs::Trigger::Response& res);
  bool onStop(std_srvs::Trigger::Request& req, std_srvs::Trigger::Response& res);
  void run();
  // How a collection ended: why, and whether that is a failure (logged as an error).
  struct Ending {
    std::string what;
    bool failed = false;
  };
  // ~take_sample at the current pose (up to take_attempts calls); false with `why` when none was taken.
  bool takeSample(std::string* why);
  // Takes a sample where the arm is and calibrates once there are 3; returns why the collection must end (a
  // failure; "stopped" on ~stop), or nothing.
  std::optional<std::string> collectAt(int moves, int* samples, int* missed);
  // Asks for the next pose and moves there; returns how the collection ends instead, or nothing.
  std::optional<Ending> moveToSuggestion(int* moves);
  // The suggestion's joints in the order of `names` into `goal`; why they must not be commanded ("" when fine).
  std::string goalProblem(const SuggestNextPose::Response& r, const std::vector<std::string>& names,
                          std::vector<double>* goal) const;
  // One move_jp to `goal` and the wait for it; false (with `error`) on a stop, a timeout or a fault.
  bool moveTo(const std::vector<double>& goal, std::string* error);
  // Joints in the order of the measured_js names (empty when none yet).
  std::vector<double> measured() const;
  void hold();
  void say(const std::string& line, bool error = false);
  std::string readyProblem() const;

  ros::NodeHandle nh_, pnh_;
  AutoCollectSettings settings_;
  ros::Publisher move_pub_, status_pub_;
  std::vector<ros::Subscriber> subscribers_;
  std::vector<ros::ServiceServer> services_;

  mutable std::mutex mutex_;
  std::condition_variable changed_;
  std::vector<std::string> names_;
  std::vector<double> positions_;
  ros::Time joints_stamp_;
  std::optional<OperatingState> state_;
  std::string state_problem_;
  std::atomic<bool> stop_{false};
  std::atomic<bool> running_{false};
  std::thread worker_;
};

}  // namespace handeye_ata
