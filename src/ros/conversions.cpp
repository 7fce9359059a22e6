#include "handeye_ata/ros/conversions.h"

#include <tf2_eigen/tf2_eigen.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <limits>

#include "handeye_ata/core/error.h"
#include "handeye_ata/core/se3.h"
#include "handeye_ata/core/yaml_util.h"

namespace handeye_ata {

namespace {

StampedPose raw(const std_msgs::Header& header, double tx, double ty, double tz, double qx, double qy, double qz,
                double qw) {
  StampedPose p;
  p.stamp = header.stamp.toSec();
  p.frame_id = normalizedFrame(header.frame_id);
  p.translation = Eigen::Vector3d(tx, ty, tz);
  p.rotation_xyzw = Eigen::Vector4d(qx, qy, qz, qw);
  return p;
}

}  // namespace

StampedPose toStampedPose(const geometry_msgs::PoseStamped& m) {
  const auto& p = m.pose.position;
  const auto& q = m.pose.orientation;
  return raw(m.header, p.x, p.y, p.z, q.x, q.y, q.z, q.w);
}

StampedPose toStampedPose(const geometry_msgs::TransformStamped& m) {
  const auto& t = m.transform.translation;
  const auto& q = m.transform.rotation;
  return raw(m.header, t.x, t.y, t.z, q.x, q.y, q.z, q.w);
}

std::string poseTypeProblem(const std::string& topic, const std::string& type, bool target) {
  if (type == "geometry_msgs/Pose") {
    return topic +
           " has type geometry_msgs/Pose, which carries no stamp: it cannot be paired with the camera by "
           "time and is refused; use the robot's TF (robot_source: tf) or a PoseStamped / TransformStamped "
           "topic (a dVRK 1.7 console without -c v1_3_0 publishes PoseStamped)";
  }
  return topic + " has type " + type + "; expected geometry_msgs/PoseStamped or TransformStamped" +
         (target ? ", PoseWithCovarianceStamped or handeye_ata/TargetDetection" : "");
}

namespace {

// [x y z rotX rotY rotZ] (parent frame) = M [w; v] (child frame), M = [0 R; R 0].
Matrix6d rosFromCore(const Eigen::Isometry3d& parent_T_pose) {
  Matrix6d M = Matrix6d::Zero();
  M.topRightCorner<3, 3>() = parent_T_pose.linear();
  M.bottomLeftCorner<3, 3>() = parent_T_pose.linear();
  return M;
}

}  // namespace

boost::array<double, 36> toRosCovariance(const Matrix6d& covariance, const Eigen::Isometry3d& parent_T_pose) {
  const Matrix6d M = rosFromCore(parent_T_pose);
  const Eigen::Matrix<double, 6, 6, Eigen::RowMajor> C = M * covariance * M.transpose();
  boost::array<double, 36> out;
  for (int k = 0; k < 36; ++k) out[k] = C.data()[k];
  return out;
}

Matrix6d fromRosCovariance(const boost::array<double, 36>& covariance, const Eigen::Isometry3d& parent_T_pose) {
  const Matrix6d C = Eigen::Map<const Eigen::Matrix<double, 6, 6, Eigen::RowMajor>>(covariance.data());
  const Matrix6d M = rosFromCore(parent_T_pose);
  return M.transpose() * C * M;
}

geometry_msgs::PoseWithCovarianceStamped toPoseWithCovarianceStamped(const Eigen::Isometry3d& frame_T_pose,
                                                                     const Matrix6d& covariance,
                                                                     const std_msgs::Header& header) {
  geometry_msgs::PoseWithCovarianceStamped m;
  m.header = header;
  m.pose.pose = toPoseStamped(frame_T_pose, header.frame_id, header.stamp).pose;
  m.pose.covariance = toRosCovariance(covariance, frame_T_pose);
  return m;
}

TargetMessage toTargetMessage(const geometry_msgs::PoseWithCovarianceStamped& msg) {
  TargetMessage out;
  out.recognised = true;
  geometry_msgs::PoseStamped pose;
  pose.header = msg.header;
  pose.pose = msg.pose.pose;
  out.observation = TargetObservation();
  out.observation->pose = toStampedPose(pose);
  bool zero = true;
  for (const double v : msg.pose.covariance) zero = zero && v == 0.0;
  Eigen::Isometry3d T;
  if (!zero && !checkPose(out.observation->pose, 1e-3, &T)) {
    out.observation->covariance = fromRosCovariance(msg.pose.covariance, T);
  }
  return out;
}

PinholeCamera cameraOf(const TargetDetection& msg) {
  PinholeCamera camera;
  camera.width = static_cast<int>(msg.image_width);
  camera.height = static_cast<int>(msg.image_height);
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) {
      camera.K(r, c) = msg.K[3 * r + c];
      camera.camera_R_image(r, c) = msg.camera_R_image[3 * r + c];
    }
  camera.D.assign(msg.D.begin(), msg.D.end());
  return camera;
}

TargetMessage toTargetMessage(const TargetDetection& msg) {
  TargetMessage out;
  out.recognised = true;
  if (!msg.ok || !msg.has_pose) return out;
  geometry_msgs::PoseStamped pose;
  pose.header = msg.header;
  pose.pose = msg.pose;
  TargetObservation obs;
  obs.pose = toStampedPose(pose);
  if (msg.has_covariance) {
    Matrix6d C = Eigen::Map<const Eigen::Matrix<double, 6, 6, Eigen::RowMajor>>(msg.covariance.data());
    if (isCovariance(C)) obs.covariance = C;
  }
  if (msg.symmetric) {
    geometry_msgs::PoseStamped turn;
    turn.pose = msg.target_T_turned;
    Eigen::Isometry3d target_T_turned;
    // A turn that is no rigid transform leaves the observation with its one reading (the calibration then has
    // nothing to choose between).
    if (!checkPose(toStampedPose(turn), kQuaternionNormTolerance, &target_T_turned)) {
      obs.target_T_turned = target_T_turned;
    }
  }
  const PinholeCamera camera = cameraOf(msg);
  if (msg.image_points.size() == msg.target_points.size() && !msg.image_points.empty() && camera.K(0, 0) > 0.0 &&
      camera.K(1, 1) > 0.0) {
    std::vector<cv::Point2d> pixels;
    for (const auto& p : msg.image_points) pixels.emplace_back(p.x, p.y);
    ModelCorners corners = cornersInSampleModel(camera, pixels);
    obs.corners = std::move(corners.pixels);
    for (const auto& X : msg.target_points) obs.corner_points.emplace_back(X.x, X.y, X.z);
    out.camera = corners.model;
  }
  out.observation = obs;
  return out;
}

Eigen::Isometry3d toIsometry(const geometry_msgs::Transform& msg) { return tf2::transformToEigen(msg); }

Eigen::Isometry3d toIsometry(const geometry_msgs::Pose& msg) {
  Eigen::Isometry3d pose;
  tf2::fromMsg(msg, pose);
  return pose;
}

geometry_msgs::Transform toTransformMsg(const Eigen::Isometry3d& pose) {
  geometry_msgs::Transform t = tf2::eigenToTransform(pose).transform;
  // The canonical sign (qw >= 0) of the files, so that the message and the YAML agree number for number.
  const Eigen::Quaterniond q = canonicalQuaternion(pose.linear());
  t.rotation.x = q.x();
  t.rotation.y = q.y();
  t.rotation.z = q.z();
  t.rotation.w = q.w();
  return t;
}

geometry_msgs::TransformStamped toTransformStamped(const Eigen::Isometry3d& parent_T_child, const std::string& parent,
                                                   const std::string& child, const ros::Time& stamp) {
  geometry_msgs::TransformStamped t;
  t.header.stamp = stamp;
  t.header.frame_id = parent;
  t.child_frame_id = child;
  t.transform = toTransformMsg(parent_T_child);
  return t;
}

geometry_msgs::TransformStamped toTransformStamped(const ResultFile& result, const ros::Time& stamp) {
  return toTransformStamped(result.parent_T_child, result.parent_frame, result.child_frame, stamp);
}

geometry_msgs::PoseStamped toPoseStamped(const Eigen::Isometry3d& frame_T_pose, const std::string& frame,
                                         const ros::Time& stamp) {
  geometry_msgs::PoseStamped p;
  p.header.frame_id = frame;
  p.header.stamp = stamp;
  const geometry_msgs::Transform t = toTransformMsg(frame_T_pose);
  p.pose.position.x = t.translation.x;
  p.pose.position.y = t.translation.y;
  p.pose.position.z = t.translation.z;
  p.pose.orientation = t.rotation;
  return p;
}

YAML::Node toYamlNode(const XmlRpc::XmlRpcValue& v) {
  // XmlRpcValue's accessors are non-const; the value is not changed.
  XmlRpc::XmlRpcValue& value = const_cast<XmlRpc::XmlRpcValue&>(v);
  switch (value.getType()) {
    case XmlRpc::XmlRpcValue::TypeBoolean:
      return YAML::Node(static_cast<bool>(value));
    case XmlRpc::XmlRpcValue::TypeInt:
      return YAML::Node(static_cast<int>(value));
    case XmlRpc::XmlRpcValue::TypeDouble:
      return YAML::Node(static_cast<double>(value));
    case XmlRpc::XmlRpcValue::TypeString:
      return YAML::Node(static_cast<std::string>(value));
    case XmlRpc::XmlRpcValue::TypeArray: {
      YAML::Node seq(YAML::NodeType::Sequence);
      for (int i = 0; i < value.size(); ++i) seq.push_back(toYamlNode(value[i]));
      return seq;
    }
    case XmlRpc::XmlRpcValue::TypeStruct: {
      YAML::Node map(YAML::NodeType::Map);
      for (auto it = value.begin(); it != value.end(); ++it) map[it->first] = toYamlNode(it->second);
      return map;
    }
    default:
      return YAML::Node();
  }
}

std::string toYaml(const XmlRpc::XmlRpcValue& value) {
  YAML::Emitter out;
  out.SetDoublePrecision(17);
  out << toYamlNode(value);
  return out.c_str();
}

SampleInfo toSampleInfo(const Sample& sample, int index) {
  SampleInfo info;
  info.index = index;
  info.stamp = sample.stamp;
  info.robot = toTransformMsg(sample.base_T_effector);
  info.camera = toTransformMsg(sample.camera_T_target);
  info.has_right = sample.camera_right_T_target.has_value();
  info.symmetric = sample.target_T_turned.has_value();
  info.camera_right = toTransformMsg(sample.camera_right_T_target.value_or(Eigen::Isometry3d::Identity()));
  return info;
}

void fillStatus(const PairingStats& stats, const MotionDiagnostics& diversity, Status* s) {
  auto rejected = [&](Rejection r) { return stats.rejected[static_cast<int>(r)]; };
  s->robot_poses = stats.robot_poses;
  s->observations = stats.observations;
  s->valid_pairs = stats.valid_pairs;
  s->skipped_close = stats.skipped_close;
  s->rejected_not_finite = rejected(Rejection::NotFinite);
  s->rejected_non_unit_quaternion = rejected(Rejection::NonUnitQuaternion);
  s->rejected_stale = rejected(Rejection::Stale);
  s->rejected_extrapolation = rejected(Rejection::Extrapolation);
  s->rejected_gap_too_large = rejected(Rejection::GapTooLarge);
  s->rejected_moving = rejected(Rejection::Moving);
  s->rejected_no_right_match = rejected(Rejection::NoRightMatch);
  s->rejected_wrong_frame = rejected(Rejection::WrongFrame);
  s->rejected_stereo_inconsistent = rejected(Rejection::StereoInconsistent);
  s->rejected_inconsistent = rejected(Rejection::Inconsistent);
  s->rejected_short_pause = rejected(Rejection::ShortPause);
  s->pauses_refused = stats.pauses_refused;
  s->robot_poses_rejected = 0;
  for (int v : stats.robot_rejected) s->robot_poses_rejected += v;
  s->robot_poses_future = stats.robot_rejected[static_cast<int>(Rejection::Future)];
  s->rejected_future = rejected(Rejection::Future);
  s->last_rejection = stats.last_rejection;
  s->last_skew_s = stats.last_skew_s;
  s->last_gap_s = stats.last_gap_s;
  s->last_pause_observations = stats.last_pause_observations;
  s->last_jitter_rotation_deg = stats.last_jitter_rotation_deg;
  s->last_jitter_translation_mm = stats.last_jitter_translation_mm;
  s->axis_spread_deg = diversity.axis_spread_deg;
  s->max_rotation_deg = diversity.max_rotation_deg;
  s->max_translation_mm = diversity.max_translation_mm;
  s->warnings = diversity.warnings;
}

handeye_ata::SetupMistake toDiagnosisMsg(const DiagnosedCause& c) {
  handeye_ata::SetupMistake m;
  m.cause = c.cause;
  m.same_as = c.same_as;
  m.summary = c.summary;
  m.fix = c.fix;
  m.has_factor = c.factor.has_value();
  m.factor = c.factor.value_or(0.0);
  m.factor_sigma = c.factor_sigma.value_or(0.0);
  m.has_shift = c.shift.has_value();
  m.shift = c.shift.value_or(0);
  m.has_time_offset = c.time_offset_s.has_value();
  m.time_offset_s = c.time_offset_s.value_or(0.0);
  m.samples = c.samples;
  // One list of names for both readings, NaN where one has none.
  for (const auto* figures : {&c.given, &c.reread}) {
    for (const Figure& f : *figures) {
      if (std::find(m.figures.begin(), m.figures.end(), f.first) == m.figures.end()) m.figures.push_back(f.first);
    }
  }
  const auto valueOf = [](const std::vector<Figure>& figures, const std::string& name) {
    for (const Figure& f : figures)
      if (f.first == name) return f.second;
    return std::numeric_limits<double>::quiet_NaN();
  };
  for (const std::string& name : m.figures) {
    m.given.push_back(valueOf(c.given, name));
    m.reread.push_back(valueOf(c.reread, name));
  }
  m.difference_sigmas = c.difference_sigmas;
  return m;
}

void fillResponse(const CalibrationResult& r, const ros::Time& stamp, ComputeHandEye::Response* res) {
  res->transform = toTransformStamped(r.parent_T_camera, r.parent_frame, r.child_frame, stamp);
  res->residual_rotation_deg = r.rms_rotation_deg;
  res->residual_translation_mm = r.rms_translation_mm;
  res->has_uncertainty = r.uncertainty.has_value();
  if (r.uncertainty) {
    for (int k = 0; k < 3; ++k) {
      res->sigma_rotation_deg[k] = r.uncertainty->sigma_rotation_deg(k);
      res->sigma_translation_mm[k] = r.uncertainty->sigma_translation_mm(k);
    }
  }
  res->samples_used = r.samples_used;
  res->samples_rejected = static_cast<int>(r.rejected.size());
  res->motions_used = r.motions.used;
  res->motions_left_out = r.motions.leftOut();
  res->warnings = r.diagnostics.warnings;
  // SampleResidual and RejectedSample carry the same three fields.
  const auto toResiduals = [](const auto& samples) {
    std::vector<handeye_ata::Residual> out;
    for (const auto& s : samples) {
      handeye_ata::Residual m;
      m.index = s.index;
      m.rotation_deg = s.rotation_deg;
      m.translation_mm = s.translation_mm;
      out.push_back(m);
    }
    return out;
  };
  res->residuals = toResiduals(r.residuals);
  res->rejected = toResiduals(r.rejected);
  res->stereo = r.stereo && r.parent_T_camera_right.has_value();
  if (res->stereo) {
    res->transform_right = toTransformStamped(*r.parent_T_camera_right, r.parent_frame, r.child_frame_right, stamp);
  }
  res->verdict = r.diagnostics.verdict;
  res->symmetric_samples = r.symmetry.marked;
  res->turned = r.symmetry.turned;
  res->turned_right = r.symmetry.turned_right;
  res->fits_neither = r.symmetry.fits_neither;
  for (const DiagnosedCause& c : r.diagnosis.causes) res->diagnosis.push_back(toDiagnosisMsg(c));
  if (r.validation) {
    const Validation& v = *r.validation;
    handeye_ata::CrossValidation& m = res->validation;
    m.scheme = v.scheme;
    m.folds = v.folds;
    m.failed_folds = v.failed_folds;
    m.median_rotation_deg = v.median_rotation_deg;
    m.median_translation_mm = v.median_translation_mm;
    m.max_rotation_deg = v.max_rotation_deg;
    m.max_translation_mm = v.max_translation_mm;
    m.has_pixels = v.median_pixels.has_value();
    m.median_pixels = v.median_pixels.value_or(0.0);
    m.max_pixels = v.max_pixels.value_or(0.0);
    m.predictions = toResiduals(v.predictions);
  }
}

// ---- detection ----

geometry_msgs::Pose toPoseMsg(const Eigen::Isometry3d& pose) { return tf2::toMsg(pose); }

CameraCalibration fromCameraInfo(const sensor_msgs::CameraInfo& info, const std::string& source) {
  if (info.binning_x > 1 || info.binning_y > 1 || info.roi.width != 0 || info.roi.height != 0) {
    throw HandEyeError(source + ": binning and regions of interest are not supported; publish full-resolution images");
  }
  return cameraFromArrays(static_cast<int>(info.width), static_cast<int>(info.height), info.distortion_model, info.D,
                          std::vector<double>(info.K.begin(), info.K.end()),
                          std::vector<double>(info.R.begin(), info.R.end()),
                          std::vector<double>(info.P.begin(), info.P.end()), source);
}

TargetDetection toDetectionMsg(const Detection& d, const std_msgs::Header& header, const PinholeCamera& camera) {
  TargetDetection m;
  m.header = header;
  m.ok = d.ok();
  m.status = toString(d.status);
  m.reason = d.reason;
  m.has_pose = d.has_pose;
  if (d.has_pose)
    m.pose = toPoseMsg(d.camera_T_target);
  else
    m.pose.orientation.w = 1.0;
  m.has_covariance = d.has_pose && d.covariance.has_value();
  if (m.has_covariance) {
    const Eigen::Matrix<double, 6, 6, Eigen::RowMajor> C = *d.covariance;
    for (int k = 0; k < 36; ++k) m.covariance[k] = C.data()[k];
  }
  m.symmetric = d.target_T_turned.has_value();
  if (m.symmetric)
    m.target_T_turned = toPoseMsg(*d.target_T_turned);
  else
    m.target_T_turned.orientation.w = 1.0;
  m.sigma_px = d.sigma_px;
  m.rms_px = d.rms_px;
  m.obliquity_deg = d.obliquity_deg;
  m.corners = static_cast<uint32_t>(d.corners);
  m.tags = static_cast<uint32_t>(d.tags);
  for (size_t i = 0; i < d.image_points.size(); ++i) {
    geometry_msgs::Point p, X;
    p.x = d.image_points[i].x;
    p.y = d.image_points[i].y;
    m.image_points.push_back(p);
    if (i < d.target_points.size()) {
      X.x = d.target_points[i].x;
      X.y = d.target_points[i].y;
      X.z = d.target_points[i].z;
      m.target_points.push_back(X);
    }
    if (i < d.point_ids.size()) m.point_ids.push_back(static_cast<uint32_t>(d.point_ids[i]));
  }
  m.image_width = static_cast<uint32_t>(camera.width);
  m.image_height = static_cast<uint32_t>(camera.height);
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) {
      m.K[3 * r + c] = camera.K(r, c);
      m.camera_R_image[3 * r + c] = camera.camera_R_image(r, c);
    }
  m.D = camera.D;
  return m;
}

StereoTargetDetection toStereoDetectionMsg(const StereoDetection& pair, const std_msgs::Header& left_header,
                                           const std_msgs::Header& right_header, const PinholeCamera& left_camera,
                                           const PinholeCamera& right_camera) {
  StereoTargetDetection m;
  m.header = left_header;
  m.left = toDetectionMsg(pair.left, left_header, left_camera);
  m.right = toDetectionMsg(pair.right, right_header, right_camera);
  m.ok = pair.ok;
  m.reason = pair.reason;
  m.checked = pair.checked;
  m.rotation_difference_deg = pair.rotation_difference_deg;
  m.translation_difference_m = pair.translation_difference_m;
  return m;
}

}  // namespace handeye_ata
