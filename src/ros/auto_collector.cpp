#include "handeye_ata/ros/auto_collector.h"

#include <ros/serialization.h>

#include <chrono>
#include <cmath>

#include "handeye_ata/ComputeHandEye.h"
#include "handeye_ata/ListSamples.h"
#include "handeye_ata/core/error.h"
#include "handeye_ata/core/text.h"
#include "handeye_ata/core/workspace.h"

namespace handeye_ata {

namespace {

std::vector<double> listParam(const ros::NodeHandle& pnh, const std::string& key, bool required) {
  std::vector<double> v;
  if (!pnh.hasParam(key)) {
    if (required) throw HandEyeError("~" + key + ": required (see config/auto_collect.yaml)");
    return v;
  }
  if (!pnh.getParam(key, v)) throw HandEyeError("~" + key + ": expected a list of numbers");
  for (double x : v) {
    if (!std::isfinite(x)) throw HandEyeError("~" + key + ": not a finite number");
  }
  return v;
}

std::string jointsText(const std::vector<double>& q) {
  std::string s = "[";
  for (size_t k = 0; k < q.size(); ++k) s += (k ? ", " : "") + formatFixed(q[k], 4);
  return s + "]";
}

}  // namespace

AutoCollectSettings readAutoCollectSettings(const ros::NodeHandle& pnh) {
  AutoCollectSettings s;
  pnh.param("arm", s.arm, s.arm);
  pnh.param("calibrator", s.calibrator, s.calibrator);
  pnh.param("compute_service", s.compute_service, s.compute_service);
  pnh.param("require_operating_state", s.require_operating_state, s.require_operating_state);
  pnh.param("move_timeout_s", s.move_timeout_s, s.move_timeout_s);
  pnh.param("settle_s", s.settle_s, s.settle_s);
  pnh.param("pose_budget", s.pose_budget, s.pose_budget);
  pnh.param("take_attempts", s.take_attempts, s.take_attempts);
  pnh.param("max_missed_poses", s.max_missed_poses, s.max_missed_poses);
  s.joint_lower = listParam(pnh, "joint_lower", true);
  s.joint_upper = listParam(pnh, "joint_upper", true);
  s.max_step = listParam(pnh, "max_step", true);
  s.tolerance = listParam(pnh, "tolerance", true);
  s.box_min = listParam(pnh, "box_min", false);
  s.box_max = listParam(pnh, "box_max", false);
  const size_t n = s.joint_lower.size();
  if (n == 0) throw HandEyeError("~joint_lower: empty");
  if (s.joint_upper.size() != n || s.max_step.size() != n || s.tolerance.size() != n) {
    throw HandEyeError("~joint_lower, ~joint_upper, ~max_step and ~tolerance: expected one value per joint each");
  }
  for (size_t k = 0; k < n; ++k) {
    if (!(s.joint_lower[k] <= s.joint_upper[k]))
      throw HandEyeError("~joint_lower: above ~joint_upper for joint " + std::to_string(k));
    if (!(s.max_step[k] > 0.0)) throw HandEyeError("~max_step: not positive for joint " + std::to_string(k));
    if (!(s.tolerance[k] > 0.0)) throw HandEyeError("~tolerance: not positive for joint " + std::to_string(k));
  }
  if (!s.box_min.empty() || !s.box_max.empty()) {
    if (s.box_min.size() != 3 || s.box_max.size() != 3)
      throw HandEyeError("~box_min, ~box_max: expected [x, y, z] each (m)");
  }
  if (!(s.move_timeout_s > 0.0)) throw HandEyeError("~move_timeout_s: must be positive");
  if (!(s.settle_s >= 0.0)) throw HandEyeError("~settle_s: must not be negative");
  if (s.pose_budget < 3) throw HandEyeError("~pose_budget: at least 3 (a calibration needs 3 samples)");
  if (s.take_attempts < 1) throw HandEyeError("~take_attempts: at least 1");
  if (s.max_missed_poses < 1) throw HandEyeError("~max_missed_poses: at least 1");
  return s;
}

AutoCollector::AutoCollector(ros::NodeHandle nh, ros::NodeHandle pnh, AutoCollectSettings settings)
    : nh_(nh), pnh_(pnh), settings_(std::move(settings)) {
  move_pub_ = nh_.advertise<sensor_msgs::JointState>(settings_.arm + "/move_jp", 1);
  status_pub_ = pnh_.advertise<std_msgs::String>("status", 10, true);
  subscribers_.push_back(nh_.subscribe(settings_.arm + "/measured_js", 10, &AutoCollector::onJoints, this));
  subscribers_.push_back(nh_.subscribe(settings_.arm + "/operating_state", 10, &AutoCollector::onOperatingState, this));
  services_.push_back(pnh_.advertiseService("start", &AutoCollector::onStart, this));
  services_.push_back(pnh_.advertiseService("stop", &AutoCollector::onStop, this));
  say("idle: call " + pnh_.resolveName("start") + " to move the arm (" + nh_.resolveName(settings_.arm + "/move_jp") +
      ") through the next-best poses");
}

AutoCollector::~AutoCollector() {
  stop_ = true;
  changed_.notify_all();
  if (worker_.joinable()) worker_.join();
}

void AutoCollector::say(const std::string& line, bool error) {
  if (error) {
    ROS_ERROR_STREAM("auto_collect: " << line);
  } else {
    ROS_INFO_STREAM("auto_collect: " << line);
  }
  std_msgs::String m;
  m.data = line;
  status_pub_.publish(m);
}

void AutoCollector::onJoints(const sensor_msgs::JointState::ConstPtr& msg) {
  if (msg->position.size() != msg->name.size() && !msg->name.empty()) return;
  std::lock_guard<std::mutex> lock(mutex_);
  names_ = msg->name;
  positions_ = msg->position;
  joints_stamp_ = msg->header.stamp;
  changed_.notify_all();
}

void AutoCollector::onOperatingState(const topic_tools::ShapeShifter::ConstPtr& msg) {
  const std::string expected = ros::message_traits::MD5Sum<OperatingState>::value();
  std::lock_guard<std::mutex> lock(mutex_);
  if (msg->getMD5Sum() != expected) {
    state_problem_ = nh_.resolveName(settings_.arm + "/operating_state") + ": type " + msg->getDataType() +
                     " (md5sum " + msg->getMD5Sum() + ") is not crtk_msgs/OperatingState (md5sum " + expected + ")";
    ROS_ERROR_STREAM_THROTTLE(10.0, "auto_collect: " << state_problem_);
    return;
  }
  // Decoded as handeye_ata/OperatingState: the same fields, whatever package name the arm's message has.
  std::vector<uint8_t> buffer(msg->size());
  ros::serialization::OStream out(buffer.data(), static_cast<uint32_t>(buffer.size()));
  msg->write(out);
  OperatingState state;
  ros::serialization::IStream in(buffer.data(), static_cast<uint32_t>(buffer.size()));
  ros::serialization::deserialize(in, state);
  state_ = state;
  state_problem_.clear();
  changed_.notify_all();
}

std::vector<double> AutoCollector::measured() const { return positions_; }

std::string AutoCollector::readyProblem() const {
  if (positions_.empty()) return "no joint positions on " + nh_.resolveName(settings_.arm + "/measured_js") + " yet";
  if (positions_.size() != settings_.joint_lower.size()) {
    return nh_.resolveName(settings_.arm + "/measured_js") + " has " + std::to_string(positions_.size()) +
           " joints, the joint limits " + std::to_string(settings_.joint_lower.size());
  }
  if (settings_.require_operating_state) {
    if (!state_problem_.empty()) return state_problem_;
    if (!state_) return "no " + nh_.resolveName(settings_.arm + "/operating_state") + " yet";
    if (state_->state != "ENABLED") return "the arm is " + state_->state + " (ENABLED needed)";
    if (!state_->is_homed) return "the arm is not homed";
  }
  return "";
}

bool AutoCollector::onStart(std_srvs::Trigger::Request&, std_srvs::Trigger::Response& res) {
  if (running_) {
    res.success = false;
    res.message = "already running";
    return true;
  }
  {
    std::lock_guard<std::mutex> lock(mutex_);
    const std::string problem = readyProblem();
    if (!problem.empty()) {
      res.success = false;
      res.message = "not started: " + problem;
      say(res.message, true);
      return true;
    }
  }
  if (worker_.joinable()) worker_.join();
  stop_ = false;
  running_ = true;
  worker_ = std::thread(&AutoCollector::run, this);
  res.success = true;
  res.message = "started";
  return true;
}

void AutoCollector::hold() {
  std::lock_guard<std::mutex> lock(mutex_);
  if (positions_.empty()) return;
  sensor_msgs::JointState m;
  m.header.stamp = ros::Time::now();
  m.name = names_;
  m.position = positions_;
  move_pub_.publish(m);  // a new goal where the arm is replaces the one it was moving to
}

bool AutoCollector::onStop(std_srvs::Trigger::Request&, std_srvs::Trigger::Response& res) {
  const bool was = running_;
  stop_ = true;
  changed_.notify_all();
  hold();
  res.success = true;
  res.message = was ? "stopped: the arm holds where it is" : "not running";
  say(res.message);
  return true;
}

bool AutoCollector::moveTo(const std::vector<double>& goal, std::string* error) {
  std::unique_lock<std::mutex> lock(mutex_);
  // Published under the lock, after a last look at stop_: ~stop's hold (under the same lock) then either follows this
  // command and replaces it, or comes first and this one is never sent.
  if (stop_) {
    *error = "stopped";
    return false;
  }
  sensor_msgs::JointState m;
  m.name = names_;
  m.header.stamp = ros::Time::now();
  m.position = goal;
  move_pub_.publish(m);
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(settings_.move_timeout_s);
  double off = 0.0;
  int worst = -1;
  while (true) {
    if (stop_) {
      *error = "stopped";
      return false;
    }
    if (settings_.require_operating_state && state_ && (state_->state == "FAULT" || state_->state == "DISABLED")) {
      *error = "the arm went " + state_->state + " during the move";
      return false;
    }
    off = 0.0;
    worst = -1;
    bool there = positions_.size() == goal.size();
    for (size_t k = 0; there && k < goal.size(); ++k) {
      const double d = std::abs(positions_[k] - goal[k]);
      if (d > settings_.tolerance[k]) there = false;
      if (d / settings_.tolerance[k] > off) {
        off = d / settings_.tolerance[k];
        worst = static_cast<int>(k);
      }
    }
    const bool busy = settings_.require_operating_state && state_ && state_->is_busy;
    if (there && !busy) return true;
    if (changed_.wait_until(lock, deadline) == std::cv_status::timeout) {
      *error = "move_jp to " + jointsText(goal) + " did not complete within " +
               formatFixed(settings_.move_timeout_s, 1) + " s (" + (busy ? "is_busy still true; " : "") + "joint " +
               std::to_string(worst) + " " + formatFixed(off, 1) + " tolerances from its goal)";
      return false;
    }
  }
}

bool AutoCollector::takeSample(std::string* why) {
  const std::string take_name = settings_.calibrator + "/take_sample";
  bool taken = false;
  for (int attempt = 0; attempt < settings_.take_attempts && !taken && !stop_; ++attempt) {
    std_srvs::Trigger take;
    if (!ros::service::call(take_name, take)) {
      *why = "service " + take_name + " is not available";
      break;
    }
    taken = take.response.success;
    *why = take.response.message;
  }
  return taken;
}

std::string AutoCollector::goalProblem(const SuggestNextPose::Response& r, const std::vector<std::string>& names,
                                       std::vector<double>* goal) const {
  // The suggested joints in the order measured_js names them.
  for (const std::string& name : names) {
    size_t k = 0;
    while (k < r.joint_names.size() && r.joint_names[k] != name) ++k;
    if (k == r.joint_names.size() || k >= r.joint_positions.size()) {
      return "the suggestion has no joint '" + name + "' (it names " + std::to_string(r.joint_names.size()) +
             " joints; set next_pose.rcm.joint_names as measured_js names them)";
    }
    goal->push_back(r.joint_positions[k]);
  }
  for (size_t k = 0; k < goal->size(); ++k) {
    const double g = (*goal)[k];
    if (g < settings_.joint_lower[k] || g > settings_.joint_upper[k]) {
      return "the suggested " + names[k] + " " + formatFixed(g, 4) + " is outside the joint limits [" +
             formatFixed(settings_.joint_lower[k], 4) + ", " + formatFixed(settings_.joint_upper[k], 4) + "]";
    }
  }
  std::string problem;
  if (settings_.box_min.size() == 3) {
    const auto& p = r.pose.pose.position;
    const double v[3] = {p.x, p.y, p.z};
    for (int k = 0; k < 3; ++k) {
      if (v[k] < settings_.box_min[k] || v[k] > settings_.box_max[k]) {
        problem = "the suggested pose is outside the taught box along " + std::string(1, "xyz"[k]);
      }
    }
  }
  return problem;
}

std::optional<std::string> AutoCollector::collectAt(int moves, int* samples, int* missed) {
  std::string why;
  const bool taken = takeSample(&why);
  if (stop_) return std::string("stopped");
  if (taken) {
    ++*samples;
    *missed = 0;
    say("pose " + std::to_string(moves) + ": " + why);
  } else {
    say("pose " + std::to_string(moves) + ": no sample (" + why + "); the next pose avoids it", true);
    if (moves == 0) return "no sample at the start pose: " + why;
    if (++*missed >= settings_.max_missed_poses) {
      return "no sample at " + std::to_string(*missed) + " poses in a row (last: " + why +
             "): check the target's view and the detector";
    }
  }
  if (*samples >= 3) {
    ComputeHandEye compute;
    if (ros::service::call(settings_.compute_service, compute)) {
      say(std::string(compute.response.success ? "calibrated: " : "calibration failed: ") + compute.response.message);
    }
  }
  return std::nullopt;
}

std::optional<AutoCollector::Ending> AutoCollector::moveToSuggestion(int* moves) {
  const std::string suggest_name = settings_.calibrator + "/suggest_next_pose";
  SuggestNextPose suggest;
  if (!ros::service::call(suggest_name, suggest)) return Ending{"service " + suggest_name + " is not available", true};
  const auto& r = suggest.response;
  if (!r.success) return Ending{"no next pose: " + r.message, true};
  if (r.goal_reached) return Ending{r.message, false};  // "goal reached (1-sigma ...)"
  if (r.from_result && !r.more_samples_help) {
    return Ending{"more samples would not help (predicted gain " + formatFixed(100.0 * r.gain, 1) + " %)", false};
  }
  std::vector<double> goal, now;
  std::vector<std::string> names;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    names = names_;
    now = positions_;
  }
  const std::string problem = goalProblem(r, names, &goal);
  if (!problem.empty()) return Ending{"refused to move: " + problem, true};
  std::vector<std::vector<double>> waypoints;
  try {
    waypoints = splitMove(now, goal, settings_.max_step);
  } catch (const HandEyeError& e) {
    return Ending{std::string("refused to move: ") + e.what(), true};
  }
  ++*moves;
  say("moving to pose " + std::to_string(*moves) + " (" + std::to_string(waypoints.size()) + " step" +
      (waypoints.size() == 1 ? "" : "s") + "): " + r.hint);
  std::string error;
  for (const auto& w : waypoints) {
    if (!moveTo(w, &error)) {
      hold();
      if (error == "stopped") return Ending{"stopped", false};
      return Ending{error + ": stopped, the arm holds where it is", true};
    }
  }
  return std::nullopt;
}

void AutoCollector::run() {
  Ending end{"finished", false};
  auto pause = [&](double seconds) {
    std::unique_lock<std::mutex> lock(mutex_);
    changed_.wait_for(lock, std::chrono::duration<double>(seconds), [&] { return stop_.load(); });
  };
  ListSamples list;
  int samples = ros::service::call(settings_.calibrator + "/list_samples", list)
                    ? static_cast<int>(list.response.samples.size())
                    : 0;
  int moves = 0, missed = 0;
  while (!stop_ && ros::ok()) {
    pause(settings_.settle_s);
    if (stop_) break;
    if (const auto failure = collectAt(moves, &samples, &missed)) {
      if (*failure != "stopped") end = Ending{*failure, true};
      break;
    }
    if (samples >= settings_.pose_budget) {
      end = Ending{"pose budget reached (" + std::to_string(samples) + " samples)", false};
      break;
    }
    if (const auto ending = moveToSuggestion(&moves)) {
      end = *ending;
      break;
    }
  }
  if (stop_ && end.what == "finished") end.what = "stopped";
  running_ = false;
  say("done: " + end.what + "; " + std::to_string(samples) + " samples", end.failed);
}

}  // namespace handeye_ata
