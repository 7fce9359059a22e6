// The calibration node: subscribes to the robot and target poses, takes samples through the shared
// SampleCollector, keeps them on disk (SampleStore), and answers /compute_handeye with the core's
// calibrate(). Parameters: config/handeye_calibrator.yaml.
//
// Threads: messages and the status timer run on the global callback queue (one thread, ros::spin in
// main); services run on their own queue and kServiceThreads threads, so that ~take_sample can wait for the
// next valid pair while messages keep arriving and other services are answered, and a long /compute_handeye
// stalls neither the subscriptions nor the other services. Files are read and the solver runs without the
// lock on the session.
//
// Samples the disk refuses (full, gone) stay in memory: ~status counts only what the file holds, says why
// the rest is not written, and the write is retried at every status period.
#pragma once

#include <ros/callback_queue.h>
#include <ros/ros.h>
#include <std_srvs/Trigger.h>
#include <tf2_msgs/TFMessage.h>
#include <tf2_ros/static_transform_broadcaster.h>
#include <topic_tools/shape_shifter.h>

#include <condition_variable>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>

#include "handeye_ata/ComputeHandEye.h"
#include "handeye_ata/FileOperation.h"
#include "handeye_ata/ListSamples.h"
#include "handeye_ata/RemoveSample.h"
#include "handeye_ata/core/pose_stream.h"
#include "handeye_ata/io/node_settings.h"
#include "handeye_ata/io/sample_store.h"
#include "handeye_ata/pipeline/calibration.h"
#include "handeye_ata/ros/next_pose_advisor.h"
#include "handeye_ata/ros/sample_collector.h"

namespace handeye_ata {

/// Reads the node's private parameters into NodeSettings (the same parser handeye_from_bag uses);
/// throws HandEyeError naming the parameter.
NodeSettings readNodeSettings(const ros::NodeHandle& private_nh);

class CalibratorNode {
 public:
  /// Throws HandEyeError on invalid parameters (main() reports it and exits).
  CalibratorNode(ros::NodeHandle nh, ros::NodeHandle private_nh);
  ~CalibratorNode();

 private:
  // The constructor's steps.
  void openSamplesFile();    // opens the samples file (resumed when asked), or says why the samples stay in memory
  void applyTimeOffset();    // the time offset setting into the pairing, and where it came from for ~status
  void subscribe();          // TF, the pose topics and the camera_infos the settings read
  void advertiseServices();  // the compute service and the private ones, on their own queue and threads

  void onTf(const tf2_msgs::TFMessage::ConstPtr& msg, bool is_static);
  void onRobotPose(const topic_tools::ShapeShifter::ConstPtr& msg);
  void onTargetPose(const topic_tools::ShapeShifter::ConstPtr& msg, bool right, const std::string& topic);
  void onCameraInfo(const sensor_msgs::CameraInfo::ConstPtr& msg, bool right);
  void onStatusTimer(const ros::WallTimerEvent&);
  // Runs the pairing at the current time (or ends the current pause) and stores what it takes. Caller holds mutex_.
  void processLocked(bool end_pause = false);
  void publishStatusLocked();
  // Logs the collector's input problems that are new since the last call. Caller holds mutex_.
  void warnNewProblemsLocked();
  // The topics and TF frames nothing has come from yet, for ~status. Caller holds mutex_.
  std::vector<std::string> waitingForLocked() const;
  // The robot's latest pose, if any. Caller holds mutex_.
  std::optional<Eigen::Isometry3d> currentPoseLocked() const;

  bool onCompute(ComputeHandEye::Request& req, ComputeHandEye::Response& res);
  // What /compute_handeye takes from the session under the lock, after ending the pause (processLocked(true)): a
  // copy of the samples (the stereo extrinsic stored when known by now), and what the time offset estimate needs.
  struct ComputeInput {
    SampleSet set;
    bool right_in_tf = false;  // TF holds the right camera's pose (the stereo extrinsic came from it)
    PoseStream robot_stream, camera_stream;
    double applied_offset_s = 0.0;
  };
  ComputeInput computeInput();
  // The time offset report into `result` (with estimate_time_offset, the estimate, applied from then on with
  // time_offset_s auto); returns what the answer says of it.
  std::string estimateTimeOffsetForCompute(const ComputeInput& in, const CalibrationOptions& options,
                                           CalibrationResult* result);
  // The result's static TF (the right camera's too, unless TF holds it).
  void publishStaticTf(const ComputeHandEye::Response& res, bool right_in_tf);
  // The result file written and the answer's summary (or why the file could not be written).
  void writeComputeResult(const CalibrationResult& result, const std::string& offset_summary,
                          ComputeHandEye::Response* res);
  bool refuseContradicted(const CalibrationResult& result, ComputeHandEye::Response* res);
  bool onTakeSample(std_srvs::Trigger::Request& req, std_srvs::Trigger::Response& res);
  bool onRemoveSample(RemoveSample::Request& req, RemoveSample::Response& res);
  bool onReset(std_srvs::Trigger::Request& req, std_srvs::Trigger::Response& res);
  bool onSaveSamples(FileOperation::Request& req, FileOperation::Response& res);
  bool onLoadSamples(FileOperation::Request& req, FileOperation::Response& res);
  bool onSaveCalibration(FileOperation::Request& req, FileOperation::Response& res);
  bool onListSamples(ListSamples::Request& req, ListSamples::Response& res);

  void warnWrongType(const std::string& topic, const std::string& type, bool target);

  ros::NodeHandle nh_, pnh_;
  NodeSettings settings_;

  static constexpr int kServiceThreads = 4;

  std::mutex take_mutex_;  // one ~take_sample at a time (each waits for its own next pair)
  std::mutex tf_mutex_;    // the static broadcaster, shared by concurrent /compute_handeye calls
  std::mutex mutex_;       // guards everything below except the ROS handles
  std::condition_variable taken_cv_;
  SampleCollector collector_;
  SampleStore store_;
  int taken_count_ = 0;  // samples taken in this run (wakes ~take_sample)
  int clock_jumps_reported_ = 0;
  std::optional<CalibrationResult> last_result_;
  std::string last_write_error_;
  std::map<std::string, std::string> type_problems_;  // pose topic -> why its messages are refused (wrong type)
  std::vector<std::string> logged_problems_;          // the collector's problems as last logged

  std::vector<ros::Subscriber> subscribers_;
  ros::Publisher status_pub_;
  ros::WallTimer status_timer_;  // wall time: the status keeps coming while a bag's clock is paused
  tf2_ros::StaticTransformBroadcaster static_broadcaster_;

  ros::CallbackQueue service_queue_;
  std::unique_ptr<ros::AsyncSpinner> service_spinner_;
  std::vector<ros::ServiceServer> services_;
  std::unique_ptr<NextPoseAdvisor> advisor_;  // the next-best pose (its own thread and lock)
  std::string compute_service_;               // the compute service's resolved name
  std::string time_offset_source_;            // ~status: where the pairing's time offset came from (Status.msg)
  std::vector<std::string> diagnosis_;        // ~status: the last compute's setup mistakes, one line each
};

}  // namespace handeye_ata
