#include "handeye_ata/core/types.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "handeye_ata/core/error.h"
#include "handeye_ata/core/text.h"

namespace handeye_ata {

std::string toString(Setup setup) { return setup == Setup::EyeInHand ? "eye_in_hand" : "eye_on_base"; }

Setup parseSetup(const std::string& text) {
  if (text == "eye_in_hand") return Setup::EyeInHand;
  if (text == "eye_on_base") return Setup::EyeOnBase;
  throw HandEyeError("unknown setup '" + text + "' (expected eye_in_hand or eye_on_base)");
}

std::string cornersProblem(const SampleSet& set, const Sample& sample, bool right) {
  const std::vector<Eigen::Vector2d>& corners = right ? sample.corners_right : sample.corners;
  const std::vector<int>& ids = right ? sample.corner_ids_right : sample.corner_ids;
  const std::string name = right ? "corner_ids_right" : "corner_ids";
  const size_t n = set.target_points.size();
  if (ids.empty()) {
    if (corners.empty() || corners.size() == n) return "";
    return std::to_string(corners.size()) + " corners for " + std::to_string(n) + " target_points";
  }
  if (ids.size() != corners.size()) {
    return std::to_string(ids.size()) + " " + name + " for " + std::to_string(corners.size()) + " corners";
  }
  std::vector<bool> seen(n, false);
  for (size_t k = 0; k < ids.size(); ++k) {
    const std::string where = name + "[" + std::to_string(k) + "]: ";
    if (ids[k] < 0 || static_cast<size_t>(ids[k]) >= n) {
      return where + std::to_string(ids[k]) + " is not a target point (" + std::to_string(n) + " target_points)";
    }
    if (seen[ids[k]]) return where + std::to_string(ids[k]) + " appears twice";
    seen[ids[k]] = true;
  }
  return "";
}

std::vector<Eigen::Vector3d> cornerTargetPoints(const SampleSet& set, const Sample& sample, bool right) {
  const std::vector<Eigen::Vector2d>& corners = right ? sample.corners_right : sample.corners;
  const std::vector<int>& ids = right ? sample.corner_ids_right : sample.corner_ids;
  if (corners.empty() || !cornersProblem(set, sample, right).empty()) return {};
  if (ids.empty()) return set.target_points;
  std::vector<Eigen::Vector3d> points;
  points.reserve(ids.size());
  for (const int id : ids) points.push_back(set.target_points[id]);
  return points;
}

namespace {

int findOrAddPoint(std::vector<Eigen::Vector3d>* table, const Eigen::Vector3d& point) {
  for (size_t k = 0; k < table->size(); ++k) {
    if (((*table)[k] - point).norm() <= 1e-9) return static_cast<int>(k);
  }
  table->push_back(point);
  return static_cast<int>(table->size()) - 1;
}

void remapCorners(SampleSet* set, const std::vector<Eigen::Vector3d>& points,
                  const std::vector<Eigen::Vector2d>& corners, std::vector<int>* ids) {
  if (corners.empty()) {
    ids->clear();
    return;
  }
  std::vector<int> mapped;
  for (size_t k = 0; k < corners.size(); ++k) {
    const int from = ids->empty() ? static_cast<int>(k) : (*ids)[k];
    mapped.push_back(findOrAddPoint(&set->target_points, points.at(from)));
  }
  *ids = mapped;
}

}  // namespace

void addSampleWithCorners(SampleSet* set, Sample sample, const std::vector<Eigen::Vector3d>& points) {
  remapCorners(set, points, sample.corners, &sample.corner_ids);
  remapCorners(set, points, sample.corners_right, &sample.corner_ids_right);
  // Drop ids that only say "every point, in order" (after both cameras added theirs).
  const auto whole = [&](const std::vector<int>& ids) {
    if (ids.size() != set->target_points.size()) return false;
    for (size_t k = 0; k < ids.size(); ++k)
      if (ids[k] != static_cast<int>(k)) return false;
    return true;
  };
  if (whole(sample.corner_ids)) sample.corner_ids.clear();
  if (whole(sample.corner_ids_right)) sample.corner_ids_right.clear();
  set->samples.push_back(sample);
}

namespace {

constexpr double kPointMatchM = 1e-7;           // a turned target point is this close to the point it is
constexpr double kHalfTurnToleranceDeg = 0.01;  // a half turn's angle is this close to 180 deg

// A right-multiplied pose error e (types.h) of camera_T_target, seen on the axes of camera_T_target * M: the
// turned pose carries exp(e) M = M exp(Ad(M^-1) e), rotation R_M^T w, translation R_M^T (v + w x t_M).
Matrix6d turnedCovariance(const Matrix6d& covariance, const Eigen::Isometry3d& M) {
  const Eigen::Matrix3d Rt = M.linear().transpose();
  const Eigen::Vector3d t = M.translation();
  Eigen::Matrix3d t_cross;
  t_cross << 0, -t.z(), t.y(), t.z(), 0, -t.x(), -t.y(), t.x(), 0;
  Matrix6d J = Matrix6d::Zero();
  J.topLeftCorner<3, 3>() = Rt;
  J.bottomLeftCorner<3, 3>() = -Rt * t_cross;
  J.bottomRightCorner<3, 3>() = Rt;
  return J * covariance * J.transpose();
}

// The corners' ids in the turned frame: the index of each corner's point, turned, in the set's table.
std::vector<int> turnedCornerIds(const SampleSet& set, int index, const Sample& sample, bool right,
                                 const Eigen::Isometry3d& turned_T_target) {
  const std::vector<Eigen::Vector2d>& corners = right ? sample.corners_right : sample.corners;
  const std::vector<int>& ids = right ? sample.corner_ids_right : sample.corner_ids;
  if (corners.empty()) return ids;
  const std::string problem = cornersProblem(set, sample, right);
  if (!problem.empty()) throw HandEyeError("sample " + std::to_string(index) + ": " + problem);
  std::vector<int> turned;
  turned.reserve(corners.size());
  for (size_t k = 0; k < corners.size(); ++k) {
    const int from = ids.empty() ? static_cast<int>(k) : ids[k];
    const Eigen::Vector3d point = turned_T_target * set.target_points[static_cast<size_t>(from)];
    int to = -1;
    for (size_t j = 0; j < set.target_points.size() && to < 0; ++j) {
      if ((set.target_points[j] - point).norm() <= kPointMatchM) to = static_cast<int>(j);
    }
    if (to < 0) {
      throw HandEyeError("sample " + std::to_string(index) + ": target point " + std::to_string(from) +
                         " turned by target_T_turned is not a target point, so the target is not symmetric by that "
                         "turn");
    }
    turned.push_back(to);
  }
  return turned;
}

}  // namespace

void turnReading(const SampleSet& set, int index, bool right, Sample* sample) {
  if (!sample->target_T_turned) {
    throw HandEyeError("sample " + std::to_string(index) + ": not marked symmetric, it has one reading");
  }
  const Eigen::Isometry3d M = *sample->target_T_turned;
  if (right && !sample->camera_right_T_target) {
    throw HandEyeError("sample " + std::to_string(index) + ": no right camera pose to turn");
  }
  std::vector<int> ids = turnedCornerIds(set, index, *sample, right, M.inverse());
  Eigen::Isometry3d& pose = right ? *sample->camera_right_T_target : sample->camera_T_target;
  pose = pose * M;
  std::optional<Matrix6d>& covariance = right ? sample->camera_right_covariance : sample->camera_covariance;
  if (covariance) covariance = turnedCovariance(*covariance, M);
  std::optional<Matrix6d>& scatter = right ? sample->camera_right_scatter : sample->camera_scatter;
  if (scatter) scatter = turnedCovariance(*scatter, M);
  (right ? sample->corner_ids_right : sample->corner_ids) = std::move(ids);
}

std::string symmetricTurnProblem(const SampleSet& set, const Eigen::Isometry3d& M) {
  if (!M.matrix().allFinite()) return "not a finite pose";
  const Eigen::AngleAxisd turn(M.linear());
  const double angle_deg = turn.angle() * 180.0 / M_PI;
  if (std::abs(angle_deg - 180.0) > kHalfTurnToleranceDeg) {
    return "a rotation by " + formatFixed(angle_deg, 3) +
           " deg, not a half turn (180 deg about an axis): a symmetric target's two readings are a half turn apart";
  }
  // A half turn about an axis through c has translation (I - R) c, across the axis: turned twice, the original.
  const double along_axis_m = std::abs(turn.axis().dot(M.translation()));
  if (along_axis_m > kPointMatchM * 10.0) {
    return "the half turn also moves " + formatFixed(along_axis_m * 1000.0, 3) +
           " mm along its axis, so turning twice is not the original reading";
  }
  for (size_t k = 0; k < set.target_points.size(); ++k) {
    const Eigen::Vector3d point = M.inverse() * set.target_points[k];
    double nearest = std::numeric_limits<double>::infinity();
    for (const Eigen::Vector3d& p : set.target_points) nearest = std::min(nearest, (p - point).norm());
    if (nearest > kPointMatchM) {
      return "target_points[" + std::to_string(k) + "] turned is " + formatFixed(nearest * 1000.0, 3) +
             " mm from every target point, so the target is not symmetric by this turn";
    }
  }
  return "";
}

std::string normalizedFrame(const std::string& frame) {
  const size_t first = frame.find_first_not_of('/');
  return first == std::string::npos ? std::string() : frame.substr(first);
}

std::string parentFrame(const SampleSet& set) {
  return set.setup == Setup::EyeInHand ? set.frames.robot_effector : set.frames.robot_base;
}

Eigen::Isometry3d anchorTParent(Setup setup, const Eigen::Isometry3d& base_T_effector) {
  return setup == Setup::EyeInHand ? base_T_effector : base_T_effector.inverse();
}

}  // namespace handeye_ata
