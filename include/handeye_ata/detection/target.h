// Calibration targets (config/targets/*.yaml): what is printed, and where each detectable point lies in the
// target frame.
//
// Target frame (metres), for every type: z = 0 is the printed surface, x runs along the target's columns,
// y along its rows, z = x cross y points INTO the board (away from a camera that sees the printed side), so
// a camera looking at the board from the front sees x to the right and y downwards when the board is
// upright (first row at the top), as in an image.
//   chessboard:     origin at the inner corner in column 0, row 0. The square diagonally outside it (and
//                   the one diagonally inside it) is black. A board with cols + rows even (8 x 6, 11 x 9)
//                   looks the same turned by 180 deg about its centre normal: it is symmetric (isSymmetric),
//                   each image has two readings, the detector reports one and the turn to the other
//                   (targetTurn), and the calibration picks the reading the robot motion agrees with. Square
//                   boards (cols == rows) are refused: they also look the same turned by 90 deg.
//   apriltag_grid:  origin at the outer corner of the black square of tag (column 0, row 0) that lies
//                   nearest the tag's top-left pixel (tags are printed upright: first pixel row at -y).
//                   Tag (c, r) has id first_id + r * cols + c; its black square spans
//                   [c * pitch, c * pitch + tag_size] x [r * pitch, r * pitch + tag_size],
//                   pitch = tag_size + tag_spacing.
//   charuco:        OpenCV's ChArUco board (CharucoBoard_create of OpenCV 4.6 and later: the same frame and layout):
//                   cols x rows squares, origin at the outer corner of square (0, 0), which is black; square
//                   (x, y) spans [x s, (x + 1) s] x [y s, (y + 1) s] and is black when x + y is even; the others
//                   hold the markers, ids first_id, first_id + 1, ... in row-major order, each marker's black
//                   square centred in its square. Inner corner (c, r), c < cols - 1, r < rows - 1, has id
//                   r (cols - 1) + c and lies at ((c + 1) s, (r + 1) s). rows must be odd: boards with an even
//                   number of rows are laid out differently by OpenCV before 4.6 and after, so a printed one is
//                   ambiguous.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <string>
#include <vector>

namespace handeye_ata {

enum class TargetType { Chessboard, AprilTagGrid, Charuco };

std::string toString(TargetType type);

/// The AprilTag families libapriltag (Debian's libapriltag-dev) draws and detects here: those with a
/// square black border (tag36h11, tag36h10, tag25h9, tag16h5, tagStandard41h12, tagStandard52h13).
const std::vector<std::string>& aprilTagFamilies();

/// OpenCV's predefined ArUco dictionaries by name (DICT_4X4_50 ... DICT_7X7_1000, DICT_ARUCO_ORIGINAL,
/// DICT_APRILTAG_*): what a charuco target's `dictionary` may be.
const std::vector<std::string>& arucoDictionaries();

struct Target {
  TargetType type = TargetType::Chessboard;
  int cols = 0;  // chessboard: inner corners along x; apriltag_grid: tags along x; charuco: squares along x
  int rows = 0;  // chessboard: inner corners along y; apriltag_grid: tags along y; charuco: squares along y
  // chessboard, charuco
  double square_size = 0.0;  // metres
  // charuco
  double marker_size = 0.0;                 // metres, edge of a marker's black square
  std::string dictionary = "DICT_6X6_250";  // OpenCV predefined dictionary
  // apriltag_grid
  std::string family = "tag36h11";
  double tag_size = 0.0;     // metres, edge of the tag's black square
  double tag_spacing = 0.0;  // metres between neighbouring tags' black squares
  int first_id = 0;          // id of the first tag / marker; ids increase along x, then y

  /// Corner points a full view yields: cols * rows (chessboard), 4 * cols * rows (apriltag_grid),
  /// (cols - 1) * (rows - 1) (charuco).
  int pointCount() const;
  /// charuco: markers on the board (one per white square), and the square (x, y) of marker index k.
  int markerCount() const { return (cols * rows) / 2; }
  void markerSquare(int k, int* x, int* y) const;
  /// Distance between neighbouring tags' origins (apriltag_grid).
  double tagPitch() const { return tag_size + tag_spacing; }
  /// Id of tag (c, r) and its inverse; tagIndex returns -1 for an id not on this board.
  int tagId(int c, int r) const { return first_id + r * cols + c; }
  int tagIndex(int id) const;
};

/// Parses a target file's text; throws HandEyeError "SOURCE: KEY: reason" on a missing, unknown or invalid
/// key (unknown keys are errors so that a typo never passes silently).
Target parseTarget(const std::string& yaml_text, const std::string& source);
Target loadTarget(const std::string& path);
/// The YAML text of a target (the keys parseTarget reads).
std::string targetToYaml(const Target& target);
/// One line such as "chessboard 9 x 6 inner corners, square 23.6 mm".
std::string describeTarget(const Target& target);

/// True for a target that looks the same turned by 180 deg about its centre normal (a chessboard with cols + rows
/// even): an image of it has two readings.
bool isSymmetric(const Target& target);
/// For a symmetric target: the pose of the other reading's target frame in this reading's (target_T_turned), the
/// half turn about the z axis through the board's centre, which maps corner (c, r) onto (cols-1-c, rows-1-r). A
/// camera that reads camera_T_target reads camera_T_target * target_T_turned the other way.
Eigen::Isometry3d targetTurn(const Target& target);

/// Target-frame point of chessboard inner corner (c, r), index r * cols + c.
Eigen::Vector3d chessboardCorner(const Target& target, int c, int r);
/// Target-frame point of ChArUco inner corner (c, r), id r * (cols - 1) + c.
Eigen::Vector3d charucoCorner(const Target& target, int c, int r);
/// Target-frame point of corner k of ChArUco marker index k_marker (id first_id + k_marker), in OpenCV's marker
/// corner order: 0 = top-left, 1 = top-right, 2 = bottom-right, 3 = bottom-left (y down, as in an image).
Eigen::Vector3d charucoMarkerCorner(const Target& target, int marker, int k);
/// Target-frame point of corner k (0..3) of tag (c, r)'s black square, in libapriltag's corner order
/// (apriltag_detection_t::p): 0 = (left, bottom), 1 = (right, bottom), 2 = (right, top), 3 = (left, top),
/// with "top" the tag's first pixel row (smaller y).
Eigen::Vector3d tagCorner(const Target& target, int c, int r, int k);

/// What is printed, in target-frame metres: black axis-aligned rectangles on white paper. `extent` is the
/// printed pattern including the white quiet zone detectors need around it (one square for a chessboard,
/// one tag cell beyond each tag's own white border for a grid, half a square around a ChArUco board).
struct Rect {
  double x0, y0, x1, y1;  // x0 < x1, y0 < y1
};
struct BoardLayout {
  std::vector<Rect> black;
  Rect extent;
};
BoardLayout boardLayout(const Target& target);

}  // namespace handeye_ata
