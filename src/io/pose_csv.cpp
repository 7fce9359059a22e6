#include "handeye_ata/io/pose_csv.h"

#include <cmath>
#include <sstream>

#include "handeye_ata/core/error.h"
#include "handeye_ata/core/se3.h"
#include "handeye_ata/core/text.h"
#include "handeye_ata/core/yaml_util.h"

namespace handeye_ata {

PoseStream parsePoseCsv(const std::string& text, const std::string& source, bool invert) {
  PoseStream out;
  std::istringstream in(text);
  std::string line;
  for (int number = 1; std::getline(in, line); ++number) {
    const std::string where = source + ":" + std::to_string(number) + ": ";
    const size_t first = line.find_first_not_of(" \t\r");
    if (first == std::string::npos || line[first] == '#') continue;
    for (char& c : line)
      if (c == ',') c = ' ';
    std::istringstream fields(line);
    double v[8];
    int n = 0;
    std::string token;
    while (fields >> token) {
      if (n == 8) throw HandEyeError(where + "more than 8 values (expected t, x, y, z, qx, qy, qz, qw)");
      try {
        size_t used = 0;
        v[n] = std::stod(token, &used);
        if (used != token.size()) throw std::invalid_argument(token);
      } catch (const std::exception&) {
        throw HandEyeError(where + "'" + token + "' is not a number (expected t, x, y, z, qx, qy, qz, qw)");
      }
      ++n;
    }
    if (n != 8) throw HandEyeError(where + std::to_string(n) + " values, expected 8: t, x, y, z, qx, qy, qz, qw");
    for (double x : v)
      if (!std::isfinite(x)) throw HandEyeError(where + "a NaN or infinite value");
    const Eigen::Quaterniond q(v[7], v[4], v[5], v[6]);
    if (std::abs(q.norm() - 1.0) > kQuaternionNormTolerance) {
      throw HandEyeError(where + "the quaternion [qx, qy, qz, qw] has norm " + formatFixed(q.norm(), 6) + ", not 1");
    }
    if (!out.empty() && !(v[0] > out.back().stamp)) {
      throw HandEyeError(where + "stamp " + formatFixed(v[0], 6) + " is not after the previous one (" +
                         formatFixed(out.back().stamp, 6) + ")");
    }
    const Eigen::Isometry3d T = makePose(q.normalized(), Eigen::Vector3d(v[1], v[2], v[3]));
    out.push_back({v[0], invert ? T.inverse() : T});
  }
  if (out.empty()) throw HandEyeError(source + ": no pose (expected lines t, x, y, z, qx, qy, qz, qw)");
  return out;
}

PoseStream loadPoseCsv(const std::string& path, bool invert) { return parsePoseCsv(readTextFile(path), path, invert); }

}  // namespace handeye_ata
