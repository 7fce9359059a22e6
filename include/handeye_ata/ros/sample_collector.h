// Turns the messages of a calibration session into samples: the part the live node and handeye_from_bag
// share, so that both take the same samples from the same messages.
//
// TF messages go into a tf2::BufferCore. With robot_source: tf, every /tf message is followed by a
// lookup of robot_base -> robot_effector at the latest time the chain is known, and a newer result
// becomes a robot pose of the pairing; with target_source: tf, every transform whose child is the target
// frame becomes a camera observation (camera -> target at its stamp). Pose topics feed the pairing
// directly: poses (PoseStamped, TransformStamped), poses with covariance (PoseWithCovarianceStamped) or the
// detector's handeye_ata/TargetDetection, whose covariance, corners and camera model go into the samples. The core
// SamplePairer (core/pairing.h) decides and averages each pause; process() stores what it takes, with the
// corners renumbered into the session's target points and the camera models of the first corners stored.
//
// Frames of pose messages (leading '/' dropped, core/types.h normalizedFrame): a robot pose whose frame_id is not
// robot_base is used, with a warning that lasts until the frames agree (check_robot_pose_frame); a target pose
// whose frame_id is not its camera's frame is rejected as wrong_frame, or brought into the camera frame through
// TF at its stamp (transform_target_poses; its corners, which belong to the detector's camera frame, are then not
// kept). An empty frame_id is taken as the expected frame.
#pragma once

#include <sensor_msgs/CameraInfo.h>
#include <tf2/buffer_core.h>
#include <tf2_msgs/TFMessage.h>

#include <Eigen/Geometry>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "handeye_ata/core/pairing.h"
#include "handeye_ata/io/node_settings.h"
#include "handeye_ata/io/sample_store.h"
#include "handeye_ata/ros/conversions.h"

namespace handeye_ata {

class SampleCollector {
 public:
  explicit SampleCollector(const NodeSettings& settings);

  /// `now`: the caller's clock in seconds (ROS time live; the message's record time in a bag). When the
  /// clock jumps back by more than a second (a bag played again), the TF buffer starts over, as
  /// tf2_ros's listener does, keeping the static transforms, and so do the pairing's buffers. A transform
  /// stamped more than max_future_s ahead of the clock never enters the TF buffer (where it would hide every
  /// later one as old data): it is counted as a robot pose from the future.
  void onTf(const tf2_msgs::TFMessage& message, bool is_static, double now);
  void onRobotPose(const StampedPose& base_T_effector, double now);
  void onTargetPose(const StampedPose& camera_T_target, bool right, double now);
  /// A message of a target topic (conversions.h targetFromAnyMessage), with the frame checks of onTargetPose.
  /// Corners whose camera model differs from the one of the session's first corners are dropped (cornersProblem
  /// says so); the pose is kept.
  void onTargetMessage(const TargetMessage& message, bool right, double now);
  /// camera_info of the left (right = false) or right camera: the stereo extrinsic from their rectification.
  void onCameraInfo(const sensor_msgs::CameraInfo& info, bool right);

  /// Lets the pairing decide what the stamps seen so far allow (core/pairing.h), appends the samples it takes to
  /// `store` (which writes them to disk) and sets the store's stereo extrinsic once it is known. Returns the samples
  /// taken. A failed write leaves the sample in the store's memory and is reported in *write_error.
  std::vector<Sample> process(double now, SampleStore* store, std::string* write_error = nullptr);
  /// The input ended (the end of a bag, or a calibration is asked for): the waiting observations are decided, the
  /// current pause is ended and its sample stored as process() does (SamplePairer::finish). Returns the samples
  /// taken.
  std::vector<Sample> finish(SampleStore* store, std::string* write_error = nullptr);

  /// Drops the robot poses, the pending observations and the TF buffer (static transforms kept).
  void clearBuffers();

  /// The stereo extrinsic (right camera in the left frame) from the best source available: TF between
  /// the camera frames, else both cameras' camera_info (their rectification, core/rectification.h), else
  /// stereo_baseline_m.
  std::optional<Eigen::Isometry3d> stereoExtrinsic(std::string* source) const;

  SamplePairer& pairer() { return pairer_; }
  const SamplePairer& pairer() const { return pairer_; }
  /// The TF lookup failures of the robot and of the target poses (frames not connected yet, ...), each kept until
  /// that lookup succeeds, joined for the status; empty when fine.
  std::string tfProblem() const;
  /// Every input problem that lasts until solved (TF lookups, a robot pose in another frame than robot_base, a
  /// camera_info pair that holds no stereo extrinsic, corners of another camera model, pauses waiting for the stereo
  /// extrinsic, samples averaged without the stereo check), for the status warnings.
  std::vector<std::string> problems() const;
  /// Whether a camera_info of the left / right camera has arrived.
  bool hasCameraInfo(bool right) const { return right ? right_info_.has_value() : left_info_.has_value(); }
  /// Where the store's stereo extrinsic came from ("" until known).
  const std::string& stereoSource() const { return stereo_source_; }
  /// Why corners were not kept (a camera model other than the session's), for the status; empty when fine.
  const std::string& cornersProblem() const { return corners_problem_; }

 private:
  NodeSettings settings_;
  SamplePairer pairer_;
  tf2::BufferCore tf_;
  double last_robot_stamp_ = -1.0;
  int clock_jumps_seen_ = 0;  // the pairing's clock_jumps_back the TF buffer has followed
  std::map<std::string, geometry_msgs::TransformStamped> statics_;  // by child frame, to restore after a clear
  std::optional<sensor_msgs::CameraInfo> left_info_, right_info_;
  std::string robot_tf_problem_, target_tf_problem_, robot_frame_problem_;
  std::optional<Eigen::Isometry3d> info_left_T_right_;  // from the two camera_infos, when they hold one
  std::string camera_info_problem_;                     // why they do not
  std::string stereo_source_;
  std::optional<CameraModel> camera_model_[2];  // of the corners received, left and right
  std::string corners_problem_;

  std::vector<Sample> store(const std::vector<Sample>& taken, SampleStore* store, std::string* write_error);
  // The session's stereo extrinsic into the store when it has none yet (from stereoExtrinsic()), and its source.
  void storeStereoExtrinsic(SampleStore* store, std::string* write_error);
  // A sample's corners of one camera: its model becomes the session's when the store has none; corners of another
  // model than the session's are not kept (cornersProblem() says so).
  void keepCornersOfSessionModel(bool right, Sample* sample, SampleStore* store, std::string* write_error);
  // Gives the pairing the stereo extrinsic the session uses (the samples file's, else stereoExtrinsic()), if any.
  void syncStereoExtrinsic(const SampleStore& store);

  void restartTf();         // clears the TF buffer, keeping the static transforms
  void followClockJumps();  // restartTf() when the pairing saw the clock jump back
};

}  // namespace handeye_ata
