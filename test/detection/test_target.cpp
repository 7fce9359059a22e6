// Target files (config/targets/*.yaml) and the layout of what is printed (src/detection/target.cpp).
#include <gtest/gtest.h>

#include <opencv2/aruco/charuco.hpp>

#include "detection_test_util.h"
#include "handeye_ata/core/error.h"
#include "handeye_ata/detection/target.h"

using namespace handeye_ata;
using namespace handeye_ata::test;

namespace {

std::string errorOf(const std::string& yaml) {
  return thrownMessage([&] { parseTarget(yaml, "t.yaml"); });
}

// Is the target-frame point (x, y) inside a black rectangle of the layout?
bool inkAt(const BoardLayout& layout, double x, double y) {
  for (const Rect& r : layout.black)
    if (x > r.x0 && x < r.x1 && y > r.y0 && y < r.y1) return true;
  return false;
}

}  // namespace

TEST(TargetFile, ShippedFilesParse) {
  const Target c = loadTarget(packageDir() + "/config/targets/chessboard_9x6.yaml");
  EXPECT_EQ(c.type, TargetType::Chessboard);
  EXPECT_EQ(c.cols, 9);
  EXPECT_EQ(c.rows, 6);
  EXPECT_DOUBLE_EQ(c.square_size, 0.0236);
  EXPECT_EQ(c.pointCount(), 54);
  const Target g = loadTarget(packageDir() + "/config/targets/apriltag_grid_6x4.yaml");
  EXPECT_EQ(g.type, TargetType::AprilTagGrid);
  EXPECT_EQ(g.family, "tag36h11");
  EXPECT_EQ(g.cols, 6);
  EXPECT_EQ(g.rows, 4);
  EXPECT_DOUBLE_EQ(g.tag_size, 0.030);
  EXPECT_DOUBLE_EQ(g.tag_spacing, 0.0075);
  EXPECT_EQ(g.first_id, 0);
  EXPECT_EQ(g.pointCount(), 96);
  const Target s = loadTarget(packageDir() + "/config/targets/apriltag_single.yaml");
  EXPECT_EQ(s.cols * s.rows, 1);
  EXPECT_EQ(smallGrid().first_id, 10);
}

TEST(TargetFile, IssueExamplesParseExactly) {
  const Target c = parseTarget("type: chessboard\ncols: 9\nrows: 6\nsquare_size: 0.0236\n", "c");
  EXPECT_EQ(c.cols, 9);
  const Target g = parseTarget(
      "type: apriltag_grid\nfamily: tag36h11\ncols: 1\nrows: 1\ntag_size: 0.048\ntag_spacing: 0.012\nfirst_id: 10\n",
      "g");
  EXPECT_EQ(g.first_id, 10);
  EXPECT_EQ(g.tagIndex(10), 0);
  EXPECT_EQ(g.tagIndex(11), -1);
  EXPECT_EQ(g.tagIndex(9), -1);
}

TEST(TargetFile, RoundTripThroughYaml) {
  for (const Target& t : {smallChessboard(), smallGrid(), smallCharuco()}) {
    const Target back = parseTarget(targetToYaml(t), "back");
    EXPECT_EQ(back.type, t.type);
    EXPECT_EQ(back.cols, t.cols);
    EXPECT_EQ(back.rows, t.rows);
    EXPECT_DOUBLE_EQ(back.square_size, t.square_size);
    EXPECT_DOUBLE_EQ(back.tag_size, t.tag_size);
    EXPECT_DOUBLE_EQ(back.tag_spacing, t.tag_spacing);
    EXPECT_EQ(back.first_id, t.first_id);
    EXPECT_EQ(back.family, t.family);
    EXPECT_DOUBLE_EQ(back.marker_size, t.marker_size);
    EXPECT_EQ(back.dictionary, t.dictionary);
  }
}

TEST(TargetFile, BadFilesNameTheProblem) {
  const std::string chess = "type: chessboard\ncols: 9\nrows: 6\n";
  EXPECT_NE(errorOf(chess).find("t.yaml: square_size: missing"), std::string::npos) << errorOf(chess);
  EXPECT_NE(errorOf(chess + "square_size: 0.02\nsquare_sise: 1\n").find("square_sise: unknown key"), std::string::npos);
  EXPECT_NE(errorOf(chess + "square_size: -0.02\n").find("square_size: must be positive"), std::string::npos);
  EXPECT_NE(errorOf(chess + "square_size: abc\n").find("square_size: expected a number"), std::string::npos);
  EXPECT_NE(errorOf("type: chessboard\ncols: 7\nrows: 7\nsquare_size: 0.02\n").find("turned by 90 deg"),
            std::string::npos);
  EXPECT_NE(errorOf("type: chessboard\ncols: 9.5\nrows: 6\nsquare_size: 0.02\n").find("cols: expected a whole number"),
            std::string::npos);
  EXPECT_NE(errorOf("type: circles\n").find("type: unknown target type 'circles'"), std::string::npos);
  EXPECT_NE(errorOf("cols: 3\n").find("type: missing"), std::string::npos);
  EXPECT_NE(errorOf("[1, 2]").find("not a YAML mapping"), std::string::npos);
  EXPECT_NE(errorOf("type: [unclosed").find("invalid YAML"), std::string::npos);
  const std::string grid = "type: apriltag_grid\ncols: 2\nrows: 2\ntag_size: 0.04\ntag_spacing: 0.01\n";
  EXPECT_NE(errorOf(grid).find("family: missing"), std::string::npos);
  EXPECT_NE(errorOf(grid + "family: tag99h99\n").find("unknown AprilTag family 'tag99h99'"), std::string::npos);
  EXPECT_NE(errorOf(grid + "family: tag36h11\nfirst_id: 585\n").find("first_id: ids 585..588 do not fit"),
            std::string::npos);
  EXPECT_NE(errorOf("type: apriltag_grid\nfamily: tag36h11\ncols: 2\nrows: 2\ntag_size: 0.04\ntag_spacing: 0.005\n")
                .find("tag_spacing: 0.005 m is less than"),
            std::string::npos);
  EXPECT_NE(errorOf(grid + "family: tag36h11\nsquare_size: 0.02\n").find("square_size: unknown key"),
            std::string::npos);
  EXPECT_THROW(loadTarget("/nonexistent/target.yaml"), HandEyeError);
  const std::string charuco = "type: charuco\ncols: 5\nsquare_size: 0.03\nmarker_size: 0.02\n";
  EXPECT_NE(errorOf(charuco + "rows: 7\n").find("dictionary: missing"), std::string::npos);
  EXPECT_NE(errorOf(charuco + "rows: 7\ndictionary: DICT_9X9_1\n").find("unknown ArUco dictionary 'DICT_9X9_1'"),
            std::string::npos);
  EXPECT_NE(errorOf(charuco + "rows: 6\ndictionary: DICT_4X4_50\n").find("rows: 6 is even"), std::string::npos);
  EXPECT_NE(errorOf(charuco + "rows: 7\ndictionary: DICT_4X4_50\nfirst_id: 40\n")
                .find("first_id: marker ids 40..56 do not fit dictionary DICT_4X4_50 (ids 0..49)"),
            std::string::npos);
  EXPECT_NE(errorOf("type: charuco\ncols: 5\nrows: 7\nsquare_size: 0.02\nmarker_size: 0.02\ndictionary: DICT_4X4_50\n")
                .find("marker_size: must be smaller than square_size"),
            std::string::npos);
  EXPECT_NE(errorOf(charuco + "rows: 7\ndictionary: DICT_4X4_50\ntag_size: 1\n").find("tag_size: unknown key"),
            std::string::npos);
  // Geometry OpenCV's detectors cannot take is refused at load, not at every image.
  EXPECT_EQ(errorOf("type: chessboard\ncols: 2\nrows: 3\nsquare_size: 0.02\n"),
            "t.yaml: cols, rows: a chessboard needs 3 to 100 inner corners along each side (got 2 x 3)");
  EXPECT_NE(errorOf("type: chessboard\ncols: 1000001\nrows: 6\nsquare_size: 0.02\n").find("3 to 100 inner corners"),
            std::string::npos);
  EXPECT_NE(errorOf("type: chessboard\ncols: 9\nrows: 6\nsquare_size: 1e6\n").find("larger than any printed target"),
            std::string::npos);
  EXPECT_NE(errorOf("type: apriltag_grid\nfamily: tag36h11\ncols: 5000\nrows: 2\ntag_size: 0.04\n"
                    "tag_spacing: 0.01\n")
                .find("need 1 to 1000 tags"),
            std::string::npos);
  EXPECT_NE(errorOf("type: chessboard\ncols: 9\ncols: 7\nrows: 6\nsquare_size: 0.02\n").find("duplicate key 'cols'"),
            std::string::npos);
}

TEST(TargetFile, ShippedCharucoFilesParse) {
  const Target c = loadTarget(packageDir() + "/config/targets/charuco_5x7.yaml");
  EXPECT_EQ(c.type, TargetType::Charuco);
  EXPECT_EQ(c.pointCount(), 24);
  EXPECT_EQ(c.markerCount(), 17);
  EXPECT_EQ(c.dictionary, "DICT_5X5_100");
  EXPECT_EQ(smallCharuco().pointCount(), 24);
  EXPECT_NE(describeTarget(c).find("charuco 5 x 7 squares of 35 mm, markers 26 mm DICT_5X5_100 ids 0..16"),
            std::string::npos)
      << describeTarget(c);
}

// The board frame, corner ids, marker places and marker corner order are OpenCV's (CharucoBoard::create, OpenCV
// 4.6 and later), so that boards printed by OpenCV and data recorded with it mean the same here.
TEST(TargetLayout, CharucoIsOpenCvsBoard) {
  for (const Target& t : {smallCharuco(), loadTarget(packageDir() + "/config/targets/charuco_5x7.yaml")}) {
    const cv::Ptr<cv::aruco::CharucoBoard> board = cv::aruco::CharucoBoard::create(
        t.cols, t.rows, static_cast<float>(t.square_size), static_cast<float>(t.marker_size),
        cv::aruco::getPredefinedDictionary(t.dictionary == "DICT_4X4_50" ? cv::aruco::DICT_4X4_50
                                                                         : cv::aruco::DICT_5X5_100));
    ASSERT_EQ(static_cast<int>(board->chessboardCorners.size()), t.pointCount());
    for (int id = 0; id < t.pointCount(); ++id) {
      const cv::Point3f& p = board->chessboardCorners[id];
      const Eigen::Vector3d q = charucoCorner(t, id % (t.cols - 1), id / (t.cols - 1));
      EXPECT_NEAR((q - Eigen::Vector3d(p.x, p.y, p.z)).norm(), 0.0, 1e-7) << "corner " << id;
    }
    ASSERT_EQ(static_cast<int>(board->ids.size()), t.markerCount());
    for (int k = 0; k < t.markerCount(); ++k) {
      EXPECT_EQ(board->ids[k], t.first_id + k);
      for (int j = 0; j < 4; ++j) {
        const cv::Point3f& p = board->objPoints[k][j];
        EXPECT_NEAR((charucoMarkerCorner(t, k, j) - Eigen::Vector3d(p.x, p.y, p.z)).norm(), 0.0, 1e-7)
            << "marker " << k << " corner " << j;
      }
    }
  }
}

TEST(TargetLayout, CharucoSquaresAndMarkersAreWhereTheBoardSaysAndDrawnAsOpenCvDraws) {
  const Target t = smallCharuco();
  const double s = t.square_size;
  const BoardLayout layout = boardLayout(t);
  EXPECT_TRUE(inkAt(layout, 0.5 * s, 0.5 * s));     // square (0, 0) is black
  EXPECT_FALSE(inkAt(layout, -0.25 * s, 0.5 * s));  // quiet zone
  EXPECT_TRUE(inkAt(layout, 2.5 * s, 0.5 * s));
  // Around each marker a white margin inside its square; just inside its corners the marker's black border.
  const double eps = 0.1 * (s - t.marker_size);
  for (int k = 0; k < t.markerCount(); ++k) {
    const Eigen::Vector3d tl = charucoMarkerCorner(t, k, 0), br = charucoMarkerCorner(t, k, 2);
    EXPECT_TRUE(inkAt(layout, tl.x() + eps, tl.y() + eps)) << k;
    EXPECT_FALSE(inkAt(layout, tl.x() - eps, tl.y() - eps)) << k;
    EXPECT_TRUE(inkAt(layout, br.x() - eps, br.y() - eps)) << k;
    EXPECT_FALSE(inkAt(layout, br.x() + eps, br.y() + eps)) << k;
  }
  // The pattern, rasterised from the layout, is OpenCV's own drawing of the board: 6 mm markers of 6 cells in 8 mm
  // squares, drawn at 0.5 mm per pixel so that every edge falls on a pixel edge.
  Target whole = t;
  whole.marker_size = 0.006;
  const BoardLayout exact = boardLayout(whole);
  const cv::Ptr<cv::aruco::CharucoBoard> board = cv::aruco::CharucoBoard::create(
      whole.cols, whole.rows, static_cast<float>(s), static_cast<float>(whole.marker_size),
      cv::aruco::getPredefinedDictionary(cv::aruco::DICT_4X4_50));
  const double px = 0.0005;
  cv::Mat drawn;
  board->draw(
      cv::Size(static_cast<int>(std::lround(whole.cols * s / px)), static_cast<int>(std::lround(whole.rows * s / px))),
      drawn, 0, 1);
  int differ = 0;
  for (int y = 0; y < drawn.rows; ++y)
    for (int x = 0; x < drawn.cols; ++x)
      differ += (drawn.at<uint8_t>(y, x) < 128) != inkAt(exact, (x + 0.5) * px, (y + 0.5) * px);
  EXPECT_EQ(differ, 0) << differ << " of " << drawn.total() << " pixels differ";
}

TEST(TargetLayout, ChessboardSquaresAroundTheOriginAreBlack) {
  const Target t = smallChessboard();
  const double s = t.square_size;
  const BoardLayout layout = boardLayout(t);
  EXPECT_EQ(layout.black.size(), 35u);             // 10 x 7 squares, half of them black
  EXPECT_TRUE(inkAt(layout, -0.5 * s, -0.5 * s));  // diagonally outside the origin corner
  EXPECT_TRUE(inkAt(layout, 0.5 * s, 0.5 * s));    // diagonally inside
  EXPECT_FALSE(inkAt(layout, 0.5 * s, -0.5 * s));
  EXPECT_FALSE(inkAt(layout, -0.5 * s, 0.5 * s));
  EXPECT_TRUE(inkAt(layout, (t.cols - 0.5) * s, (t.rows - 0.5) * s) == ((t.cols + t.rows) % 2 == 0));
  EXPECT_FALSE(inkAt(layout, -1.5 * s, 0.5 * s));  // quiet zone
  EXPECT_DOUBLE_EQ(layout.extent.x0, -2 * s);
  EXPECT_DOUBLE_EQ(layout.extent.x1, (t.cols + 1) * s);
  EXPECT_EQ(chessboardCorner(t, 3, 2), Eigen::Vector3d(3 * s, 2 * s, 0));
}

TEST(TargetLayout, TagCornersAreTheBlackSquaresCorners) {
  const Target t = smallGrid();
  const BoardLayout layout = boardLayout(t);
  const double cell = t.tag_size / 8.0, eps = 0.1 * cell;  // tag36h11: 8 cells across the black square
  for (int r = 0; r < t.rows; ++r) {
    for (int c = 0; c < t.cols; ++c) {
      const Eigen::Vector3d tl = tagCorner(t, c, r, 3), br = tagCorner(t, c, r, 1);
      EXPECT_NEAR((br - tl).x(), t.tag_size, 1e-12);
      EXPECT_NEAR((br - tl).y(), t.tag_size, 1e-12);
      EXPECT_NEAR(tl.x(), c * t.tagPitch(), 1e-12);
      // Just inside each corner is ink (the black border), just outside is paper (the white border).
      for (int k = 0; k < 4; ++k) {
        const Eigen::Vector3d p = tagCorner(t, c, r, k);
        const double sx = p.x() > tl.x() + 0.5 * t.tag_size ? -1 : 1, sy = p.y() > tl.y() + 0.5 * t.tag_size ? -1 : 1;
        EXPECT_TRUE(inkAt(layout, p.x() + sx * eps, p.y() + sy * eps)) << c << r << k;
        EXPECT_FALSE(inkAt(layout, p.x() - sx * eps, p.y() - sy * eps)) << c << r << k;
      }
    }
  }
  // libapriltag's order: 0 = (left, bottom), 1 = (right, bottom), 2 = (right, top), 3 = (left, top).
  EXPECT_GT(tagCorner(t, 0, 0, 0).y(), tagCorner(t, 0, 0, 3).y());
  EXPECT_GT(tagCorner(t, 0, 0, 1).x(), tagCorner(t, 0, 0, 0).x());
  EXPECT_LT(layout.extent.x0, -cell);
}

TEST(TargetSymmetry, ChessboardsWithColsPlusRowsEvenHaveTwoReadings) {
  const Target even = parseTarget("type: chessboard\ncols: 8\nrows: 6\nsquare_size: 0.02\n", "t.yaml");
  const Target odd = parseTarget("type: chessboard\ncols: 9\nrows: 6\nsquare_size: 0.02\n", "t.yaml");
  EXPECT_TRUE(isSymmetric(even));
  EXPECT_FALSE(isSymmetric(odd));
  // The turn maps every corner (c, r) onto (cols-1-c, rows-1-r), and is its own inverse.
  const Eigen::Isometry3d turn = targetTurn(even);
  for (int r = 0; r < even.rows; ++r) {
    for (int c = 0; c < even.cols; ++c) {
      const Eigen::Vector3d there = turn * chessboardCorner(even, c, r);
      EXPECT_LT((there - chessboardCorner(even, even.cols - 1 - c, even.rows - 1 - r)).norm(), 1e-12);
    }
  }
  EXPECT_LT(((turn * turn).matrix() - Eigen::Matrix4d::Identity()).norm(), 1e-12);
  // The printed squares map onto squares of the same colour: the board does look the same turned.
  const BoardLayout layout = boardLayout(even);
  for (const Rect& b : layout.black) {
    const Eigen::Vector3d centre = turn * Eigen::Vector3d(0.5 * (b.x0 + b.x1), 0.5 * (b.y0 + b.y1), 0.0);
    bool found = false;
    for (const Rect& o : layout.black)
      found |= std::abs(0.5 * (o.x0 + o.x1) - centre.x()) < 1e-9 && std::abs(0.5 * (o.y0 + o.y1) - centre.y()) < 1e-9;
    EXPECT_TRUE(found);
  }
}
