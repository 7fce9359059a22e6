#include "handeye_ata/core/pose_stream.h"

#include <algorithm>
#include <cmath>

#include "handeye_ata/core/error.h"
#include "handeye_ata/core/se3.h"
#include "handeye_ata/core/text.h"

namespace handeye_ata {

void checkStream(const PoseStream& stream, const std::string& what) {
  for (size_t i = 0; i < stream.size(); ++i) {
    const StampedTransform& p = stream[i];
    const std::string where = what + ": pose " + std::to_string(i) + " at " + formatFixed(p.stamp, 6) + ": ";
    if (!std::isfinite(p.stamp) || !p.pose.matrix().allFinite()) throw HandEyeError(where + "not finite");
    if (!isRotation(p.pose.linear(), 1e-6)) throw HandEyeError(where + "the rotation is not a rotation matrix");
    if (i > 0 && !(p.stamp > stream[i - 1].stamp)) {
      throw HandEyeError(where + "stamps must increase (the pose before is at " + formatFixed(stream[i - 1].stamp, 6) +
                         ")");
    }
  }
}

void StreamRecorder::clear() {
  robot_.clear();
  camera_.clear();
}

void StreamRecorder::add(std::deque<StampedTransform>* stream, double stamp, const Eigen::Isometry3d& pose) {
  if (!stream->empty() && stamp < stream->back().stamp - duration_s_) clear();  // time jumped back
  auto it = stream->end();
  while (it != stream->begin() && std::prev(it)->stamp >= stamp) --it;  // usually none: messages come in order
  if (it != stream->end() && it->stamp == stamp) {
    it->pose = pose;
  } else {
    stream->insert(it, StampedTransform{stamp, pose});
  }
  const double oldest_kept = stream->back().stamp - duration_s_;
  while (stream->size() > 1 && stream->front().stamp < oldest_kept) stream->pop_front();
}

}  // namespace handeye_ata
