#include "handeye_ata/ros/calibrator_node.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <set>
#include <sstream>

#include "handeye_ata/core/error.h"
#include "handeye_ata/io/yaml_io.h"
#include "handeye_ata/pipeline/next_pose.h"
#include "handeye_ata/pipeline/time_offset.h"
#include "handeye_ata/ros/conversions.h"

namespace handeye_ata {

namespace {

std::string fmt(const char* format, double v) {
  char buf[64];
  std::snprintf(buf, sizeof(buf), format, v);
  return buf;
}

// A service's answer to what went wrong: the message of a HandEyeError (bad input), in words otherwise.
std::string errorText(const std::exception& e) {
  if (dynamic_cast<const HandEyeError*>(&e)) return e.what();
  if (dynamic_cast<const std::bad_alloc*>(&e)) return "out of memory";
  return std::string("internal error: ") + e.what();
}

// The start-up log's account of the inputs: setup, mode, where the robot and target poses come from.
std::string inputsSummary(const NodeSettings& s, const ros::NodeHandle& nh) {
  std::ostringstream out;
  out << toString(s.setup) << ", mode " << toString(s.pairing.mode) << ", robot " << s.frames.robot_base << " -> "
      << s.frames.robot_effector << " from "
      << (s.robot_source == PoseSource::Tf ? std::string("tf") : "topic " + nh.resolveName(s.robot_pose_topic))
      << ", target from "
      << (s.target_source == PoseSource::Tf ? "tf " + s.frames.camera + " -> " + s.frames.target
                                            : "topic " + nh.resolveName(s.target_pose_topic))
      << (s.stereo() ? " and " + nh.resolveName(s.target_pose_right_topic) : "");
  return out.str();
}

// The request's method, refinement and stereo mode on top of the node's solver settings; false, with the answer
// saying why, when one is not known.
bool requestOptions(const ComputeHandEye::Request& req, CalibrationOptions* options, ComputeHandEye::Response* res) {
  try {
    if (!req.method.empty()) {
      findSolver(req.method);
      options->method = req.method;
    }
    if (!req.refine.empty()) options->refine = parseRefinement(req.refine);
    if (!req.stereo.empty()) options->stereo = parseStereoMode(req.stereo);
  } catch (const HandEyeError& e) {
    res->success = false;
    res->message = std::string("bad request: ") + e.what();
    return false;
  }
  return true;
}

// The calibration of `set`; none, with the answer and the log saying why, when it fails.
std::optional<CalibrationResult> calibrateOrAnswer(const SampleSet& set, const CalibrationOptions& options,
                                                   const std::string& service, ComputeHandEye::Response* res) {
  try {
    return calibrate(set, options);
  } catch (const HandEyeError& e) {
    res->success = false;
    res->message = e.what();
    ROS_WARN_STREAM("handeye_calibrator: " << service << ": " << e.what());
  } catch (const std::exception& e) {
    res->success = false;
    res->message = errorText(e);
    ROS_ERROR_STREAM("handeye_calibrator: " << service << ": " << res->message);
  }
  return std::nullopt;
}

}  // namespace

NodeSettings readNodeSettings(const ros::NodeHandle& private_nh) {
  XmlRpc::XmlRpcValue params;
  if (!ros::param::get(private_nh.getNamespace(), params)) return parseNodeSettings("", private_nh.getNamespace());
  return parseNodeSettings(toYaml(params), "parameters of " + private_nh.getNamespace());
}

CalibratorNode::CalibratorNode(ros::NodeHandle nh, ros::NodeHandle private_nh)
    : nh_(nh),
      pnh_(private_nh),
      settings_(readNodeSettings(private_nh)),
      collector_(settings_),
      store_(settings_.sessionHeader(), settings_.samples_file) {
  openSamplesFile();
  applyTimeOffset();
  if (store_.set().left_T_right) {
    // A resumed session keeps its stereo extrinsic.
    ROS_INFO("handeye_calibrator: stereo extrinsic from the resumed samples file");
  }
  subscribe();
  status_pub_ = pnh_.advertise<Status>("status", 10);
  status_timer_ =
      nh_.createWallTimer(ros::WallDuration(1.0 / settings_.status_rate_hz), &CalibratorNode::onStatusTimer, this);
  advertiseServices();
  advisor_ = std::make_unique<NextPoseAdvisor>(nh_, pnh_, settings_, [this] {
    std::lock_guard<std::mutex> lock(mutex_);
    return currentPoseLocked();
  });
  advisor_->update(store_.set());
  ROS_INFO_STREAM("handeye_calibrator: " << inputsSummary(settings_, nh_) << "; " << store_.samples().size()
                                         << " samples");
}

void CalibratorNode::openSamplesFile() {
  try {
    ROS_INFO_STREAM("handeye_calibrator: " << store_.open(settings_.resume));
  } catch (const HandEyeError& e) {
    ROS_ERROR_STREAM("handeye_calibrator: cannot write the samples file: " << e.what()
                                                                           << " (samples are kept in memory)");
  }
}

void CalibratorNode::applyTimeOffset() {
  const std::string offset_note = resolveTimeOffset(&settings_, settings_.resume);
  if (!offset_note.empty()) {
    collector_.pairer().setTimeOffset(settings_.pairing.time_offset_s);
    ROS_INFO_STREAM("handeye_calibrator: " << offset_note);
    time_offset_source_ = offset_note;
  } else if (settings_.pairing.time_offset_s != 0.0) {
    time_offset_source_ = "parameter time_offset_s";
  }
}

void CalibratorNode::subscribe() {
  const auto hints = ros::TransportHints().tcpNoDelay();
  const bool need_tf = settings_.robot_source == PoseSource::Tf || settings_.target_source == PoseSource::Tf ||
                       settings_.transform_target_poses;
  if (need_tf) {
    subscribers_.push_back(nh_.subscribe<tf2_msgs::TFMessage>(
        "/tf", 1000, [this](const tf2_msgs::TFMessage::ConstPtr& m) { onTf(m, false); }, ros::VoidConstPtr(), hints));
  }
  subscribers_.push_back(nh_.subscribe<tf2_msgs::TFMessage>(
      "/tf_static", 100, [this](const tf2_msgs::TFMessage::ConstPtr& m) { onTf(m, true); }, ros::VoidConstPtr(),
      hints));
  if (settings_.robot_source == PoseSource::Topic) {
    subscribers_.push_back(nh_.subscribe<topic_tools::ShapeShifter>(
        settings_.robot_pose_topic, 1000, [this](const topic_tools::ShapeShifter::ConstPtr& m) { onRobotPose(m); },
        ros::VoidConstPtr(), hints));
  }
  if (settings_.target_source == PoseSource::Topic) {
    const std::string left = settings_.target_pose_topic;
    subscribers_.push_back(nh_.subscribe<topic_tools::ShapeShifter>(
        left, 100, [this, left](const topic_tools::ShapeShifter::ConstPtr& m) { onTargetPose(m, false, left); },
        ros::VoidConstPtr(), hints));
    if (settings_.stereo()) {
      const std::string right = settings_.target_pose_right_topic;
      subscribers_.push_back(nh_.subscribe<topic_tools::ShapeShifter>(
          right, 100, [this, right](const topic_tools::ShapeShifter::ConstPtr& m) { onTargetPose(m, true, right); },
          ros::VoidConstPtr(), hints));
    }
  }
  if (settings_.stereo()) {
    for (const bool right : {false, true}) {
      const std::string& topic = right ? settings_.camera_right_info_topic : settings_.camera_info_topic;
      if (topic.empty()) continue;
      subscribers_.push_back(nh_.subscribe<sensor_msgs::CameraInfo>(
          topic, 1, [this, right](const sensor_msgs::CameraInfo::ConstPtr& m) { onCameraInfo(m, right); }));
    }
  }
}

void CalibratorNode::advertiseServices() {
  // Services on their own queue and thread (see the header).
  ros::NodeHandle snh(nh_), spnh(pnh_);
  snh.setCallbackQueue(&service_queue_);
  spnh.setCallbackQueue(&service_queue_);
  // A NodeHandle takes no ~names: a private compute service goes on the private handle.
  const std::string& compute = settings_.compute_service;
  if (compute[0] == '~') {
    const std::string name = compute.substr(compute.size() > 1 && compute[1] == '/' ? 2 : 1);
    compute_service_ = pnh_.resolveName(name);
    services_.push_back(spnh.advertiseService(name, &CalibratorNode::onCompute, this));
  } else {
    compute_service_ = nh_.resolveName(compute);
    services_.push_back(snh.advertiseService(compute, &CalibratorNode::onCompute, this));
  }
  services_.push_back(spnh.advertiseService("take_sample", &CalibratorNode::onTakeSample, this));
  services_.push_back(spnh.advertiseService("remove_sample", &CalibratorNode::onRemoveSample, this));
  services_.push_back(spnh.advertiseService("reset", &CalibratorNode::onReset, this));
  services_.push_back(spnh.advertiseService("save_samples", &CalibratorNode::onSaveSamples, this));
  services_.push_back(spnh.advertiseService("load_samples", &CalibratorNode::onLoadSamples, this));
  services_.push_back(spnh.advertiseService("save_calibration", &CalibratorNode::onSaveCalibration, this));
  services_.push_back(spnh.advertiseService("list_samples", &CalibratorNode::onListSamples, this));
  service_spinner_ = std::make_unique<ros::AsyncSpinner>(kServiceThreads, &service_queue_);
  service_spinner_->start();
}

CalibratorNode::~CalibratorNode() {
  if (service_spinner_) service_spinner_->stop();
}

// ---- messages ------------------------------------------------------------------------------------

void CalibratorNode::onTf(const tf2_msgs::TFMessage::ConstPtr& msg, bool is_static) {
  std::lock_guard<std::mutex> lock(mutex_);
  collector_.onTf(*msg, is_static, ros::Time::now().toSec());
  warnNewProblemsLocked();
  processLocked();
}

void CalibratorNode::warnWrongType(const std::string& topic, const std::string& type, bool target) {
  const std::string problem = poseTypeProblem(nh_.resolveName(topic), type, target);
  ROS_ERROR_STREAM_THROTTLE(5.0, "handeye_calibrator: " << problem);
  std::lock_guard<std::mutex> lock(mutex_);
  type_problems_[topic] = problem;
}

void CalibratorNode::onRobotPose(const topic_tools::ShapeShifter::ConstPtr& msg) {
  const auto pose = poseFromAnyMessage(*msg);
  if (!pose) return warnWrongType(settings_.robot_pose_topic, msg->getDataType(), false);
  std::lock_guard<std::mutex> lock(mutex_);
  type_problems_.erase(settings_.robot_pose_topic);
  collector_.onRobotPose(*pose, ros::Time::now().toSec());
  warnNewProblemsLocked();
  processLocked();
}

void CalibratorNode::onTargetPose(const topic_tools::ShapeShifter::ConstPtr& msg, bool right,
                                  const std::string& topic) {
  const TargetMessage target = targetFromAnyMessage(*msg);
  if (!target.recognised) return warnWrongType(topic, msg->getDataType(), true);
  std::lock_guard<std::mutex> lock(mutex_);
  type_problems_.erase(topic);
  collector_.onTargetMessage(target, right, ros::Time::now().toSec());
  warnNewProblemsLocked();
  processLocked();
}

void CalibratorNode::onCameraInfo(const sensor_msgs::CameraInfo::ConstPtr& msg, bool right) {
  std::lock_guard<std::mutex> lock(mutex_);
  collector_.onCameraInfo(*msg, right);
  warnNewProblemsLocked();
}

void CalibratorNode::warnNewProblemsLocked() {
  const std::vector<std::string> now = collector_.problems();
  for (const std::string& p : now) {
    if (std::find(logged_problems_.begin(), logged_problems_.end(), p) == logged_problems_.end()) {
      ROS_WARN_STREAM("handeye_calibrator: " << p);
    }
  }
  logged_problems_ = now;
}

void CalibratorNode::onStatusTimer(const ros::WallTimerEvent&) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (store_.behind() && store_.retry()) {
    ROS_INFO_STREAM("handeye_calibrator: the samples file is written again: " << store_.stored() << " samples in "
                                                                              << store_.path());
    last_write_error_.clear();
  }
  // No pause ends here: the pairing decides by the stamps of the messages (core/pairing.h), so that the node takes
  // what handeye_from_bag takes from the same messages; a pause still open when they stop ends with
  // /compute_handeye. This only notices a clock that jumped back while no message came.
  processLocked();
  publishStatusLocked();
}

void CalibratorNode::processLocked(bool end_pause) {
  std::string write_error;
  const auto taken = end_pause ? collector_.finish(&store_, &write_error)
                               : collector_.process(ros::Time::now().toSec(), &store_, &write_error);
  const int jumps = collector_.pairer().stats().clock_jumps_back;
  if (jumps != clock_jumps_reported_) {
    clock_jumps_reported_ = jumps;
    ROS_WARN(
        "handeye_calibrator: the clock jumped back (a bag played again, a simulation restarted): the robot "
        "poses, pending observations and TF buffer were cleared");
  }
  if (!write_error.empty() && write_error != last_write_error_) {
    ROS_ERROR_STREAM("handeye_calibrator: " << write_error
                                            << " (the samples are kept in memory; the write is retried at every "
                                               "status period)");
  }
  if (!write_error.empty()) last_write_error_ = write_error;
  if (taken.empty()) return;
  const auto& stats = collector_.pairer().stats();
  for (size_t i = 0; i < taken.size(); ++i) {
    ROS_INFO(
        "handeye_calibrator: sample %zu taken at %.3f (the average of %d observations of the pause; robot pose "
        "interpolated %.1f ms from the nearest); %zu samples, %zu on disk",
        store_.samples().size() - taken.size() + i, taken[i].stamp, taken[i].observations, stats.last_skew_s * 1000.0,
        store_.samples().size(), store_.stored());
  }
  taken_count_ += static_cast<int>(taken.size());
  taken_cv_.notify_all();
  if (advisor_) advisor_->update(store_.set());
  publishStatusLocked();
}

void CalibratorNode::publishStatusLocked() {
  Status s;
  s.header.stamp = ros::Time::now();
  s.mode = toString(settings_.pairing.mode);
  s.samples = static_cast<int>(store_.stored());
  s.samples_in_memory = static_cast<int>(store_.samples().size());
  s.distinct_poses = distinctPoses(store_.samples(), settings_.solver.revisits.repeat_rotation_deg,
                                   settings_.solver.revisits.repeat_translation_mm);
  s.write_error = store_.writeError();
  s.samples_file = store_.path();
  s.pending = static_cast<int>(collector_.pairer().pending());
  s.pause_observations = static_cast<int>(collector_.pairer().pauseObservations());
  const PairingStats& stats = collector_.pairer().stats();
  s.robot_still = stats.robot_poses > 0 && collector_.pairer().robotStill();  // no pose yet is not "moving"
  s.sample_requested = collector_.pairer().requestPending();
  fillStatus(stats, motionDiversity(store_.set(), settings_.solver.motions), &s);
  for (const std::string& p : collector_.problems()) s.warnings.push_back(p);
  for (const auto& kv : type_problems_) s.warnings.push_back(kv.second);
  s.waiting_for = waitingForLocked();
  if (store_.behind()) {
    s.warnings.push_back(std::to_string(store_.samples().size()) + " samples in memory, " +
                         std::to_string(store_.stored()) + " in " + store_.path() + ": the rest are not written (" +
                         store_.writeError() + "); the write is retried at every status period");
  }
  s.time_offset_s = collector_.pairer().options().time_offset_s;
  s.time_offset_source = time_offset_source_;
  s.stereo_extrinsic_source = store_.set().left_T_right ? collector_.stereoSource() : "";
  if (store_.set().left_T_right && s.stereo_extrinsic_source.empty()) s.stereo_extrinsic_source = "samples_file";
  if (advisor_) advisor_->fillStatus(currentPoseLocked(), &s);
  s.setup = toString(settings_.setup);
  s.compute_service = compute_service_;
  s.method = settings_.solver.method;
  s.refine = toString(settings_.solver.refine);
  s.stereo = toString(settings_.solver.stereo);
  s.methods = solverNames();
  s.diagnosis = diagnosis_;
  status_pub_.publish(s);
}

std::optional<Eigen::Isometry3d> CalibratorNode::currentPoseLocked() const {
  const RobotPoseBuffer& poses = collector_.pairer().robotPoses();
  if (poses.empty()) return std::nullopt;
  const auto at = poses.at(poses.newest(), settings_.pairing.max_gap_s);
  if (at.rejection) return std::nullopt;
  return at.pose;
}

std::vector<std::string> CalibratorNode::waitingForLocked() const {
  std::vector<std::string> out;
  const PairingStats& stats = collector_.pairer().stats();
  const Frames& f = settings_.frames;
  const std::string pose_types = "geometry_msgs/PoseStamped or TransformStamped";
  const std::string target_types =
      "geometry_msgs/PoseStamped, TransformStamped, PoseWithCovarianceStamped or handeye_ata/TargetDetection";
  if (stats.robot_poses == 0) {
    out.push_back(settings_.robot_source == PoseSource::Tf
                      ? "robot poses from TF " + f.robot_base + " -> " + f.robot_effector
                      : "robot poses on " + nh_.resolveName(settings_.robot_pose_topic) + " (" + pose_types +
                            ", frame " + f.robot_base + ")");
  }
  if (stats.observations == 0) {
    out.push_back(settings_.target_source == PoseSource::Tf
                      ? "target poses from TF " + f.camera + " -> " + f.target
                      : "target poses on " + nh_.resolveName(settings_.target_pose_topic) + " (" + target_types +
                            ", frame " + f.camera + ")");
  }
  if (settings_.stereo() && stats.right_observations == 0) {
    out.push_back("right target poses on " + nh_.resolveName(settings_.target_pose_right_topic) + " (" + target_types +
                  ", frame " + f.camera_right + ")");
  }
  if (settings_.stereo() && !store_.set().left_T_right && !collector_.stereoExtrinsic(nullptr)) {
    std::string infos;
    for (const bool right : {false, true}) {
      const std::string& topic = right ? settings_.camera_right_info_topic : settings_.camera_info_topic;
      if (!topic.empty() && !collector_.hasCameraInfo(right)) {
        infos += (infos.empty() ? "" : " and ") + nh_.resolveName(topic);
      }
    }
    out.push_back("the stereo extrinsic: TF " + f.camera + " -> " + f.camera_right +
                  (infos.empty() ? "" : ", or sensor_msgs/CameraInfo on " + infos));
  }
  return out;
}

// ---- services ------------------------------------------------------------------------------------

CalibratorNode::ComputeInput CalibratorNode::computeInput() {
  ComputeInput in;
  std::lock_guard<std::mutex> lock(mutex_);
  // The input so far is all there is: the waiting observations are decided and a pause still open is over, as at
  // the end of a bag in handeye_from_bag (its observations so far become its sample, if it is one to take).
  processLocked(true);
  in.applied_offset_s = collector_.pairer().options().time_offset_s;
  if (const StreamRecorder* recorder = collector_.pairer().recorder()) {
    in.robot_stream = recorder->robot();
    in.camera_stream = recorder->camera();
  }
  if (settings_.stereo() && !store_.set().left_T_right) {
    std::string source;
    if (const auto left_T_right = collector_.stereoExtrinsic(&source)) {
      try {
        store_.setStereoExtrinsic(*left_T_right);
      } catch (const HandEyeError& e) {
        ROS_ERROR_STREAM("handeye_calibrator: " << e.what());
      }
    }
  }
  in.set = store_.set();  // a copy: the solver runs without the lock, samples keep coming
  in.right_in_tf = collector_.stereoSource() == "tf";
  return in;
}

std::string CalibratorNode::estimateTimeOffsetForCompute(const ComputeInput& in, const CalibrationOptions& options,
                                                         CalibrationResult* result) {
  std::string offset_summary;
  if (settings_.estimate_time_offset || settings_.time_offset_auto || in.applied_offset_s != 0.0) {
    result->time_offset = TimeOffsetReport{in.applied_offset_s, std::nullopt};
  }
  if (!settings_.estimate_time_offset) return offset_summary;
  try {
    const TimeOffsetEstimate e =
        estimateTimeOffset(in.robot_stream, in.camera_stream, settings_.setup, options, settings_.time_offset);
    result->time_offset->estimate = e;
    offset_summary = "; time offset " + describe(e);
    for (const auto& w : e.warnings) result->diagnostics.warnings.push_back("time offset: " + w);
    if (settings_.time_offset_auto) {
      std::lock_guard<std::mutex> lock(mutex_);
      collector_.pairer().setTimeOffset(e.offset_s);
      time_offset_source_ = "estimated by " + compute_service_ + ": " + describe(e);
      offset_summary += ", applied from now on";
      publishStatusLocked();
    }
  } catch (const HandEyeError& e) {
    result->diagnostics.warnings.push_back(std::string("time offset not estimated: ") + e.what());
  }
  return offset_summary;
}

void CalibratorNode::publishStaticTf(const ComputeHandEye::Response& res, bool right_in_tf) {
  std::vector<geometry_msgs::TransformStamped> transforms = {res.transform};
  // The right camera's TF only when TF does not hold it already (from camera_frame, the stereo calibration's
  // TF the extrinsic came from): a second parent would make its pose depend on which message came last.
  if (res.stereo && !right_in_tf) transforms.push_back(res.transform_right);
  std::lock_guard<std::mutex> tf_lock(tf_mutex_);
  static_broadcaster_.sendTransform(transforms);
}

void CalibratorNode::writeComputeResult(const CalibrationResult& result, const std::string& offset_summary,
                                        ComputeHandEye::Response* res) {
  char summary[256];
  std::snprintf(summary, sizeof(summary),
                "%s -> %s from %d samples (%s + %s refinement): residual RMS %.3f deg, %.3f mm",
                result.parent_frame.c_str(), result.child_frame.c_str(), result.samples_used, result.method.c_str(),
                toString(result.refine).c_str(), result.rms_rotation_deg, result.rms_translation_mm);
  const std::string forced = result.contradicted()
                                 ? "published as forced, although the samples contradict the setup (" +
                                       describeDiagnosis(result.diagnosis) + "): "
                                 : "";
  try {
    CalibrationResult written = result;  // with the paths of the refined camera models' camera_info files
    saveResultAndCameraInfo(settings_.result_file, &written);
    res->result_file = settings_.result_file;
    res->success = true;
    const std::string symmetric = result.symmetry.note.empty() ? "" : "; symmetric target: " + result.symmetry.note;
    res->message = forced + summary + symmetric + offset_summary + "; written to " + settings_.result_file +
                   (settings_.publish_tf ? "; static TF published" : "");
    ROS_INFO_STREAM("handeye_calibrator: " << res->message);
  } catch (const HandEyeError& e) {
    res->success = false;
    res->message = std::string(summary) + ", but the result file could not be written: " + e.what() +
                   " (call ~save_calibration with another path)";
    ROS_ERROR_STREAM("handeye_calibrator: " << res->message);
  }
}

bool CalibratorNode::onCompute(ComputeHandEye::Request& req, ComputeHandEye::Response& res) {
  CalibrationOptions options = settings_.solver;
  if (!requestOptions(req, &options, &res)) return true;
  const ComputeInput in = computeInput();
  std::optional<CalibrationResult> solved = calibrateOrAnswer(in.set, options, compute_service_, &res);
  if (!solved) return true;
  CalibrationResult& result = *solved;
  const std::string offset_summary = estimateTimeOffsetForCompute(in, options, &result);
  const ros::Time now = ros::Time::now();
  fillResponse(result, now, &res);
  {
    std::lock_guard<std::mutex> lock(mutex_);
    diagnosis_ = diagnosisLines(result.diagnosis);
    last_result_ = result;
    publishStatusLocked();
  }
  if (result.contradicted() && !req.force) return refuseContradicted(result, &res);
  if (settings_.publish_tf) publishStaticTf(res, in.right_in_tf);
  advisor_->fillCompute(in.set, result, &res);
  writeComputeResult(result, offset_summary, &res);
  for (const auto& w : result.diagnostics.warnings) ROS_WARN_STREAM("handeye_calibrator: " << w);
  return true;
}

// A result the samples contradict (a setup mistake, pipeline/diagnosis.h): no static TF, no result file; the
// mistake and its fix in the answer, the log and ~status. ~save_calibration still writes it when asked (marked).
bool CalibratorNode::refuseContradicted(const CalibrationResult& result, ComputeHandEye::Response* res) {
  res->success = false;
  res->result_file.clear();
  std::string fixes;
  for (const DiagnosedCause& c : result.diagnosis.causes)
    for (const std::string& f : c.fix) fixes += (fixes.empty() ? "" : "; ") + f;
  res->message = "the samples contradict the setup, so nothing was published nor written to " + settings_.result_file +
                 ": " + describeDiagnosis(result.diagnosis) + ". Fix: " + fixes +
                 " (force: true publishes and writes the result anyway)";
  ROS_ERROR_STREAM("handeye_calibrator: " << compute_service_ << ": " << res->message);
  return true;
}

bool CalibratorNode::onTakeSample(std_srvs::Trigger::Request&, std_srvs::Trigger::Response& res) {
  std::lock_guard<std::mutex> one_at_a_time(take_mutex_);
  std::unique_lock<std::mutex> lock(mutex_);
  const int before = taken_count_;
  collector_.pairer().requestSample(ros::Time::now().toSec());
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(settings_.take_timeout_s);
  const bool taken = taken_cv_.wait_until(lock, deadline, [&] { return taken_count_ > before || !ros::ok(); });
  if (taken && taken_count_ > before) {
    const Sample& s = store_.samples().back();
    const std::string which =
        "sample " + std::to_string(store_.samples().size() - 1) + " taken at " + fmt("%.3f", s.stamp);
    if (store_.behind()) {
      // Not on disk: the user must know before moving on.
      res.success = false;
      res.message = which + " but not written to " + store_.path() + " (" + store_.writeError() +
                    "): it is kept in memory and the write is retried at every status period; " +
                    std::to_string(store_.stored()) + " of " + std::to_string(store_.samples().size()) +
                    " samples are on disk";
      return true;
    }
    res.success = true;
    res.message = which + " (robot pose interpolated " + fmt("%.1f", collector_.pairer().stats().last_skew_s * 1000.0) +
                  " ms from the nearest); " + std::to_string(store_.samples().size()) + " samples";
    return true;
  }
  collector_.pairer().cancelRequest();
  const auto& stats = collector_.pairer().stats();
  res.success = false;
  res.message = "no valid pair within " + fmt("%.1f", settings_.take_timeout_s) + " s: ";
  if (stats.observations == 0) {
    res.message += "no camera observation received yet";
  } else if (stats.robot_poses == 0) {
    res.message +=
        "no robot pose received yet" + (collector_.tfProblem().empty() ? "" : " (" + collector_.tfProblem() + ")");
  } else if (collector_.pairer().pausesWaiting() > 0) {
    res.message += "the pause waits for the stereo extrinsic to check its left and right poses";
  } else if (!stats.last_rejection.empty()) {
    res.message += "last rejection: " + stats.last_rejection;
  } else {
    res.message += "no camera observation arrived after the request";
  }
  // The next-pose search leaves this pose out from now on (the target was not seen where the estimate put it).
  const std::optional<Eigen::Isometry3d> here = currentPoseLocked();
  if (advisor_ && here && stats.observations > 0) advisor_->noSampleAt(*here);
  return true;
}

bool CalibratorNode::onRemoveSample(RemoveSample::Request& req, RemoveSample::Response& res) {
  std::lock_guard<std::mutex> lock(mutex_);
  try {
    store_.remove(req.index);
    res.success = true;
    res.message = "removed sample " + std::to_string(req.index);
  } catch (const std::exception& e) {
    res.success = false;
    res.message = errorText(e);
  }
  res.samples = static_cast<int>(store_.samples().size());
  publishStatusLocked();
  return true;
}

bool CalibratorNode::onReset(std_srvs::Trigger::Request&, std_srvs::Trigger::Response& res) {
  std::lock_guard<std::mutex> lock(mutex_);
  try {
    const std::string backup = store_.reset();
    collector_.clearBuffers();  // a fresh start for the pairing too (the counters stay)
    res.success = true;
    res.message = backup.empty() ? "no samples to clear" : "samples cleared; the previous ones are kept in " + backup;
    advisor_->reset(store_.set());
    ROS_INFO_STREAM("handeye_calibrator: " << res.message);
  } catch (const std::exception& e) {
    res.success = false;
    res.message = errorText(e);
  }
  publishStatusLocked();
  return true;
}

bool CalibratorNode::onSaveSamples(FileOperation::Request& req, FileOperation::Response& res) {
  std::lock_guard<std::mutex> lock(mutex_);
  res.path = req.path.empty() ? store_.path() : sessionPath(req.path, "");
  try {
    store_.save(res.path);
    res.success = true;
    res.message = std::to_string(store_.samples().size()) + " samples written to " + res.path;
  } catch (const std::exception& e) {
    res.success = false;
    res.message = errorText(e);
  }
  return true;
}

bool CalibratorNode::onLoadSamples(FileOperation::Request& req, FileOperation::Response& res) {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    res.path = req.path.empty() ? store_.path() : sessionPath(req.path, "");
  }
  try {
    // Read and checked without the lock: messages and the other services go on meanwhile.
    const SampleSet loaded = loadSamples(res.path);
    std::lock_guard<std::mutex> lock(mutex_);
    const std::string backup = store_.replace(loaded, res.path);
    res.success = true;
    res.message = "loaded " + std::to_string(store_.samples().size()) + " samples from " + res.path +
                  (backup.empty() ? "" : "; the previous ones are kept in " + backup);
    ROS_INFO_STREAM("handeye_calibrator: " << res.message);
    publishStatusLocked();
  } catch (const std::exception& e) {
    res.success = false;
    res.message = errorText(e);
    ROS_WARN_STREAM("handeye_calibrator: ~load_samples: " << res.message);
  }
  return true;
}

bool CalibratorNode::onSaveCalibration(FileOperation::Request& req, FileOperation::Response& res) {
  std::lock_guard<std::mutex> lock(mutex_);
  res.path = req.path.empty() ? settings_.result_file : sessionPath(req.path, "");
  if (!last_result_) {
    res.success = false;
    res.message = "no calibration computed yet (call " + compute_service_ + ")";
    return true;
  }
  try {
    CalibrationResult written = *last_result_;
    saveResultAndCameraInfo(res.path, &written);
    res.success = true;
    res.message = "result written to " + res.path;
  } catch (const std::exception& e) {
    res.success = false;
    res.message = errorText(e);
  }
  return true;
}

bool CalibratorNode::onListSamples(ListSamples::Request&, ListSamples::Response& res) {
  std::lock_guard<std::mutex> lock(mutex_);
  for (size_t i = 0; i < store_.samples().size(); ++i) {
    res.samples.push_back(toSampleInfo(store_.samples()[i], static_cast<int>(i)));
  }
  res.samples_file = store_.path();
  return true;
}

}  // namespace handeye_ata
