#include "handeye_ata/detection/target.h"

#include <yaml-cpp/yaml.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <sstream>

#include "apriltag_family.h"
#include "aruco_dictionary.h"
#include "handeye_ata/core/error.h"
#include "yaml_fields.h"

namespace handeye_ata {

using namespace detail;

std::string toString(TargetType type) {
  switch (type) {
    case TargetType::Chessboard:
      return "chessboard";
    case TargetType::AprilTagGrid:
      return "apriltag_grid";
    case TargetType::Charuco:
      return "charuco";
  }
  return "unknown";
}

const std::vector<std::string>& arucoDictionaries() { return arucoDictionaryNames(); }

int Target::pointCount() const {
  switch (type) {
    case TargetType::Chessboard:
      return cols * rows;
    case TargetType::AprilTagGrid:
      return 4 * cols * rows;
    case TargetType::Charuco:
      return (cols - 1) * (rows - 1);
  }
  return 0;
}

void Target::markerSquare(int k, int* x, int* y) const {
  int index = 0;
  for (int r = 0; r < rows; ++r) {
    for (int c = 0; c < cols; ++c) {
      if ((c + r) % 2 == 0) continue;  // black square
      if (index++ == k) {
        *x = c;
        *y = r;
        return;
      }
    }
  }
  *x = *y = -1;
}

int Target::tagIndex(int id) const {
  const int k = id - first_id;
  return (k >= 0 && k < cols * rows) ? k : -1;
}

namespace {

constexpr int kMaxCorners = 100;      // inner corners along a chessboard side
constexpr double kMaxLengthM = 10.0;  // no printed target is larger

void checkLength(double v, const std::string& where) {
  if (v > kMaxLengthM) {
    throw HandEyeError(where + ": " + std::to_string(v) + " m is larger than any printed target (at most " +
                       std::to_string(static_cast<int>(kMaxLengthM)) + " m)");
  }
}

void validateChessboard(const Target& t, const std::string& where) {
  // OpenCV's chessboard detectors need at least 3 inner corners along each side.
  if (t.cols < 3 || t.rows < 3 || t.cols > kMaxCorners || t.rows > kMaxCorners) {
    throw HandEyeError(where + "cols, rows: a chessboard needs 3 to " + std::to_string(kMaxCorners) +
                       " inner corners along each side (got " + std::to_string(t.cols) + " x " +
                       std::to_string(t.rows) + ")");
  }
  checkLength(t.square_size, where + "square_size");
  // cols + rows even is accepted (symmetric: two readings the motions decide between); a square board would have
  // four, which nothing here resolves.
  if (t.cols == t.rows) {
    throw HandEyeError(where + "cols, rows: " + std::to_string(t.cols) + " x " + std::to_string(t.rows) +
                       " inner corners look the same turned by 90 deg, so the pose would be ambiguous; use a "
                       "board with cols != rows (e.g. 9 x 6 or 8 x 6)");
  }
}

void validateCharuco(const Target& t, const std::string& where) {
  if (t.cols < 3 || t.rows < 3 || t.cols > kMaxCorners || t.rows > kMaxCorners) {
    throw HandEyeError(where + "cols, rows: a ChArUco board needs 3 to " + std::to_string(kMaxCorners) +
                       " squares along each side");
  }
  checkLength(t.square_size, where + "square_size");
  if (t.rows % 2 == 0) {
    throw HandEyeError(where + "rows: " + std::to_string(t.rows) +
                       " is even: OpenCV lays out ChArUco boards with an even number of rows differently before "
                       "4.6 and after, so a printed one is ambiguous; use a board with an odd number of rows "
                       "(turn it: cols and rows swapped)");
  }
  if (t.marker_size >= t.square_size) {
    throw HandEyeError(where + "marker_size: must be smaller than square_size (the marker sits inside its square)");
  }
  cv::Ptr<cv::aruco::Dictionary> dictionary;
  try {
    dictionary = arucoDictionary(t.dictionary);
  } catch (const HandEyeError& e) {
    throw HandEyeError(where + "dictionary: " + e.what());
  }
  const int last = t.first_id + t.markerCount() - 1;
  if (t.first_id < 0 || last >= dictionary->bytesList.rows) {
    throw HandEyeError(where + "first_id: marker ids " + std::to_string(t.first_id) + ".." + std::to_string(last) +
                       " do not fit dictionary " + t.dictionary + " (ids 0.." +
                       std::to_string(dictionary->bytesList.rows - 1) + ")");
  }
}

void validateAprilGrid(const Target& t, const std::string& where) {
  if (t.cols < 1 || t.rows < 1 || t.cols > 1000 || t.rows > 1000) {
    throw HandEyeError(where + "cols, rows: need 1 to 1000 tags along each side");
  }
  checkLength(t.tag_size, where + "tag_size");
  if (t.tag_spacing > kMaxLengthM) checkLength(t.tag_spacing, where + "tag_spacing");
  FamilyPtr family;
  try {
    family = createFamily(t.family);
  } catch (const HandEyeError& e) {
    throw HandEyeError(where + "family: " + e.what());
  }
  const int last = t.first_id + t.cols * t.rows - 1;
  if (t.first_id < 0 || static_cast<uint32_t>(last) >= family->ncodes) {
    throw HandEyeError(where + "first_id: ids " + std::to_string(t.first_id) + ".." + std::to_string(last) +
                       " do not fit family " + t.family + " (ids 0.." + std::to_string(family->ncodes - 1) + ")");
  }
  // Neighbouring tags' drawings (black square plus white border / outer data ring) must not overlap.
  const double cell = t.tag_size / family->width_at_border;
  const double min_spacing = (family->total_width - family->width_at_border) * cell;
  if (t.tag_spacing < min_spacing * (1.0 - 1e-9)) {
    std::ostringstream s;
    s << where << "tag_spacing: " << t.tag_spacing << " m is less than the " << min_spacing
      << " m the tags' white borders need (" << family->total_width - family->width_at_border << " cells of " << cell
      << " m for " << t.family << ")";
    throw HandEyeError(s.str());
  }
}

void validate(const Target& t, const std::string& source) {
  const std::string where = source + ": ";
  if (t.type == TargetType::Chessboard) {
    validateChessboard(t, where);
  } else if (t.type == TargetType::Charuco) {
    validateCharuco(t, where);
  } else {
    validateAprilGrid(t, where);
  }
}

Target parseTargetNode(const YAML::Node& root, const std::string& source) {
  const std::string where = source + ": ";
  const std::string type = text(requiredKey(root, "type", source), where + "type");
  Target t;
  const auto intKey = [&](const char* k) { return integer(requiredKey(root, k, source), where + k); };
  const auto lengthKey = [&](const char* k) { return positiveNumber(requiredKey(root, k, source), where + k); };
  if (type == "chessboard") {
    checkKeys(root, {"type", "cols", "rows", "square_size", "name"}, source);
    t.type = TargetType::Chessboard;
    t.cols = intKey("cols");
    t.rows = intKey("rows");
    t.square_size = lengthKey("square_size");
  } else if (type == "apriltag_grid") {
    checkKeys(root, {"type", "family", "cols", "rows", "tag_size", "tag_spacing", "first_id", "name"}, source);
    t.type = TargetType::AprilTagGrid;
    t.family = text(requiredKey(root, "family", source), where + "family");
    t.cols = intKey("cols");
    t.rows = intKey("rows");
    t.tag_size = lengthKey("tag_size");
    t.tag_spacing = (t.cols == 1 && t.rows == 1 && !root["tag_spacing"])
                        ? 0.0
                        : nonNegativeNumber(requiredKey(root, "tag_spacing", source), where + "tag_spacing");
    t.first_id = root["first_id"] ? integer(root["first_id"], where + "first_id") : 0;
  } else if (type == "charuco") {
    checkKeys(root, {"type", "cols", "rows", "square_size", "marker_size", "dictionary", "first_id", "name"}, source);
    t.type = TargetType::Charuco;
    t.cols = intKey("cols");
    t.rows = intKey("rows");
    t.square_size = lengthKey("square_size");
    t.marker_size = lengthKey("marker_size");
    t.dictionary = text(requiredKey(root, "dictionary", source), where + "dictionary");
    t.first_id = root["first_id"] ? integer(root["first_id"], where + "first_id") : 0;
  } else {
    throw HandEyeError(where + "type: unknown target type '" + type +
                       "' (expected chessboard, apriltag_grid or charuco)");
  }
  validate(t, source);
  return t;
}

}  // namespace

Target parseTarget(const std::string& yaml_text, const std::string& source) {
  try {
    return parseTargetNode(loadMapping(yaml_text, source), source);
  } catch (const YAML::Exception& e) {
    throw HandEyeError(source + ": unexpected structure (" + e.what() + ")");
  }
}

Target loadTarget(const std::string& path) { return parseTarget(readTextFile(path, kMaxSettingsFileBytes), path); }

std::string targetToYaml(const Target& t) {
  YAML::Emitter out;
  out << YAML::BeginMap << YAML::Key << "type" << YAML::Value << toString(t.type);
  if (t.type == TargetType::Chessboard) {
    out << YAML::Key << "cols" << YAML::Value << t.cols << YAML::Key << "rows" << YAML::Value << t.rows;
    out << YAML::Key << "square_size" << YAML::Value << t.square_size;
  } else if (t.type == TargetType::Charuco) {
    out << YAML::Key << "cols" << YAML::Value << t.cols << YAML::Key << "rows" << YAML::Value << t.rows;
    out << YAML::Key << "square_size" << YAML::Value << t.square_size;
    out << YAML::Key << "marker_size" << YAML::Value << t.marker_size;
    out << YAML::Key << "dictionary" << YAML::Value << t.dictionary;
    out << YAML::Key << "first_id" << YAML::Value << t.first_id;
  } else {
    out << YAML::Key << "family" << YAML::Value << t.family;
    out << YAML::Key << "cols" << YAML::Value << t.cols << YAML::Key << "rows" << YAML::Value << t.rows;
    out << YAML::Key << "tag_size" << YAML::Value << t.tag_size;
    out << YAML::Key << "tag_spacing" << YAML::Value << t.tag_spacing;
    out << YAML::Key << "first_id" << YAML::Value << t.first_id;
  }
  out << YAML::EndMap;
  return std::string(out.c_str()) + "\n";
}

std::string describeTarget(const Target& t) {
  std::ostringstream s;
  s.precision(4);
  if (t.type == TargetType::Chessboard) {
    s << "chessboard " << t.cols << " x " << t.rows << " inner corners, square " << t.square_size * 1000.0 << " mm";
  } else if (t.type == TargetType::Charuco) {
    s << "charuco " << t.cols << " x " << t.rows << " squares of " << t.square_size * 1000.0 << " mm, markers "
      << t.marker_size * 1000.0 << " mm " << t.dictionary << " ids " << t.first_id << ".."
      << t.first_id + t.markerCount() - 1;
  } else {
    s << "apriltag_grid " << t.family << " " << t.cols << " x " << t.rows << " tags, ids " << t.first_id << ".."
      << t.first_id + t.cols * t.rows - 1 << ", tag " << t.tag_size * 1000.0 << " mm, spacing "
      << t.tag_spacing * 1000.0 << " mm";
  }
  return s.str();
}

bool isSymmetric(const Target& t) { return t.type == TargetType::Chessboard && (t.cols + t.rows) % 2 == 0; }

Eigen::Isometry3d targetTurn(const Target& t) {
  // x -> (cols - 1) s - x, y -> (rows - 1) s - y, z -> z: corner (c, r) onto (cols-1-c, rows-1-r).
  Eigen::Isometry3d target_T_turned = Eigen::Isometry3d::Identity();
  target_T_turned.linear() = Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  target_T_turned.translation() = Eigen::Vector3d((t.cols - 1) * t.square_size, (t.rows - 1) * t.square_size, 0.0);
  return target_T_turned;
}

Eigen::Vector3d chessboardCorner(const Target& t, int c, int r) {
  return Eigen::Vector3d(c * t.square_size, r * t.square_size, 0.0);
}

Eigen::Vector3d charucoCorner(const Target& t, int c, int r) {
  return Eigen::Vector3d((c + 1) * t.square_size, (r + 1) * t.square_size, 0.0);
}

Eigen::Vector3d charucoMarkerCorner(const Target& t, int marker, int k) {
  int x, y;
  t.markerSquare(marker, &x, &y);
  const double inset = 0.5 * (t.square_size - t.marker_size);
  const double x0 = x * t.square_size + inset, y0 = y * t.square_size + inset, m = t.marker_size;
  switch (k) {
    case 0:
      return Eigen::Vector3d(x0, y0, 0.0);
    case 1:
      return Eigen::Vector3d(x0 + m, y0, 0.0);
    case 2:
      return Eigen::Vector3d(x0 + m, y0 + m, 0.0);
    default:
      return Eigen::Vector3d(x0, y0 + m, 0.0);
  }
}

Eigen::Vector3d tagCorner(const Target& t, int c, int r, int k) {
  const double x0 = c * t.tagPitch(), y0 = r * t.tagPitch(), s = t.tag_size;
  switch (k) {
    case 0:
      return Eigen::Vector3d(x0, y0 + s, 0.0);
    case 1:
      return Eigen::Vector3d(x0 + s, y0 + s, 0.0);
    case 2:
      return Eigen::Vector3d(x0 + s, y0, 0.0);
    default:
      return Eigen::Vector3d(x0, y0, 0.0);
  }
}

namespace {

// The black cells of a size x size bitmap (row-major) with its top-left at (x0, y0), `cell` m each, as one
// rectangle per horizontal run of black cells: the drawing stays small and free of seams.
void addCellRuns(const std::vector<bool>& black, int size, double x0, double y0, double cell, BoardLayout* layout) {
  for (int y = 0; y < size; ++y) {
    for (int x = 0; x < size;) {
      if (!black[y * size + x]) {
        ++x;
        continue;
      }
      int end = x;
      while (end < size && black[y * size + end]) ++end;
      layout->black.push_back({x0 + x * cell, y0 + y * cell, x0 + end * cell, y0 + (y + 1) * cell});
      x = end;
    }
  }
}

}  // namespace

BoardLayout boardLayout(const Target& t) {
  BoardLayout layout;
  if (t.type == TargetType::Chessboard) {
    const double s = t.square_size;
    // Squares (i, j), i = 0..cols, j = 0..rows, span [(i-1) s, i s] x [(j-1) s, j s]; black when i + j is even,
    // so the squares diagonally around the origin corner are black.
    for (int j = 0; j <= t.rows; ++j) {
      for (int i = 0; i <= t.cols; ++i) {
        if ((i + j) % 2 == 0) layout.black.push_back({(i - 1) * s, (j - 1) * s, i * s, j * s});
      }
    }
    layout.extent = {-2 * s, -2 * s, (t.cols + 1) * s, (t.rows + 1) * s};
    return layout;
  }
  if (t.type == TargetType::Charuco) {
    const double s = t.square_size;
    for (int y = 0; y < t.rows; ++y) {
      for (int x = 0; x < t.cols; ++x) {
        if ((x + y) % 2 == 0) layout.black.push_back({x * s, y * s, (x + 1) * s, (y + 1) * s});
      }
    }
    const cv::Ptr<cv::aruco::Dictionary> dictionary = arucoDictionary(t.dictionary);
    for (int k = 0; k < t.markerCount(); ++k) {
      const MarkerBitmap bitmap = markerBitmap(*dictionary, t.first_id + k);
      const Eigen::Vector3d origin = charucoMarkerCorner(t, k, 0);
      addCellRuns(bitmap.black, bitmap.size, origin.x(), origin.y(), t.marker_size / bitmap.size, &layout);
    }
    layout.extent = {-0.5 * s, -0.5 * s, (t.cols + 0.5) * s, (t.rows + 0.5) * s};
    return layout;
  }
  const FamilyPtr family = createFamily(t.family);
  const double cell = t.tag_size / family->width_at_border;
  int offset = 0, size = 0;
  for (int r = 0; r < t.rows; ++r) {
    for (int c = 0; c < t.cols; ++c) {
      const TagBitmap bitmap = tagBitmap(family.get(), t.tagId(c, r));
      offset = bitmap.offset;
      size = bitmap.size;
      const double x0 = c * t.tagPitch() - bitmap.offset * cell, y0 = r * t.tagPitch() - bitmap.offset * cell;
      addCellRuns(bitmap.black, bitmap.size, x0, y0, cell, &layout);
    }
  }
  const double outside = (offset + 1) * cell;  // the tag's own border ring plus one cell of quiet zone
  const double inside = (size - offset) * cell + cell;
  layout.extent = {-outside, -outside, (t.cols - 1) * t.tagPitch() + inside, (t.rows - 1) * t.tagPitch() + inside};
  return layout;
}

}  // namespace handeye_ata
