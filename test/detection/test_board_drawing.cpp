// Printable boards (src/detection/board_drawing.cpp): physical size in PNG, SVG and PDF, and the PNG is the
// configured target: detected as an orthographic view, it gives the target frame where the page says it is.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <regex>
#include <sstream>

#include "detection_test_util.h"
#include "handeye_ata/core/error.h"
#include "handeye_ata/detection/board_drawing.h"

using namespace handeye_ata;
using namespace handeye_ata::test;

namespace {

std::string tempPath(const std::string& name) {
  return (std::filesystem::temp_directory_path() / ("handeye_ata_board_" + std::to_string(getpid()) + "_" + name))
      .string();
}

std::string readBytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

uint32_t bigEndian(const std::string& s, size_t at) {
  return (uint32_t(uint8_t(s[at])) << 24) | (uint32_t(uint8_t(s[at + 1])) << 16) | (uint32_t(uint8_t(s[at + 2])) << 8) |
         uint32_t(uint8_t(s[at + 3]));
}

}  // namespace

TEST(BoardDrawing, PngIsTheTargetAtItsDpi) {
  for (const Target& target : {smallChessboard(), smallGrid()}) {
    BoardDrawingOptions o;
    o.dpi = 400.0;
    const std::string path = tempPath("board.png");
    writeBoard(target, path, o);
    const BoardPage page = boardPage(target, o);
    const cv::Mat image = cv::imread(path, cv::IMREAD_GRAYSCALE);
    ASSERT_FALSE(image.empty());
    const double px_per_m = o.dpi / 0.0254;
    EXPECT_EQ(image.cols, std::lround(page.width_m * px_per_m));
    EXPECT_EQ(image.rows, std::lround(page.height_m * px_per_m));
    // The pHYs chunk records the resolution in pixels per metre.
    const std::string bytes = readBytes(path);
    const size_t phys = bytes.find("pHYs");
    ASSERT_NE(phys, std::string::npos);
    EXPECT_EQ(bigEndian(bytes, phys + 4), static_cast<uint32_t>(std::lround(px_per_m)));
    EXPECT_EQ(uint8_t(bytes[phys + 12]), 1);  // unit: metre
    // Seen by a camera 1 m away whose pixels are the page's pixels (f = 1 m in page pixels, principal point
    // at the page's target origin), the target must sit exactly at the identity rotation, 1 m ahead.
    const PinholeCamera ortho = makePinholeCamera(image.cols, image.rows, px_per_m, px_per_m,
                                                  page.origin_x_m * px_per_m - 0.5, page.origin_y_m * px_per_m - 0.5);
    const Detection d = TargetDetector(target).detect(image, ortho);
    ASSERT_TRUE(d.ok()) << toString(target.type) << ": " << d.reason;
    EXPECT_EQ(d.corners, target.pointCount());
    EXPECT_LT(d.rms_px, 0.2);
    const Eigen::Isometry3d expected = makePose(Eigen::Vector3d::Zero(), Eigen::Vector3d(0, 0, 1));
    // 0.2 px of a 400 dpi page is 13 um; the depth of a face-on view is less certain.
    EXPECT_LT(std::abs(d.camera_T_target.translation().x()), 2e-5) << toString(target.type);
    EXPECT_LT(std::abs(d.camera_T_target.translation().y()), 2e-5) << toString(target.type);
    EXPECT_LT(poseError(d.camera_T_target, expected).translation, 0.003) << toString(target.type);
    EXPECT_LT(deg(poseError(d.camera_T_target, expected).rotation_rad), 0.5) << toString(target.type);
    std::filesystem::remove(path);
  }
}

TEST(BoardDrawing, SvgIsInMillimetres) {
  const Target target = smallChessboard();
  const std::string path = tempPath("board.svg");
  writeBoard(target, path);
  const BoardPage page = boardPage(target);
  const std::string svg = readBytes(path);
  std::smatch m;
  ASSERT_TRUE(std::regex_search(svg, m, std::regex("width=\"([0-9.]+)mm\" height=\"([0-9.]+)mm\"")));
  EXPECT_NEAR(std::stod(m[1]), page.width_m * 1000.0, 0.01);
  EXPECT_NEAR(std::stod(m[2]), page.height_m * 1000.0, 0.01);
  EXPECT_NE(svg.find("viewBox=\"0 0 "), std::string::npos);
  std::filesystem::remove(path);
}

TEST(BoardDrawing, PdfPageHasThePhysicalSize) {
  const Target target = smallGrid();
  const std::string path = tempPath("board.pdf");
  writeBoard(target, path);
  const BoardPage page = boardPage(target);
  const std::string pdf = readBytes(path);
  ASSERT_EQ(pdf.rfind("%PDF-", 0), 0u);
  std::smatch m;
  ASSERT_TRUE(std::regex_search(pdf, m, std::regex("/MediaBox \\[ ?0 0 ([0-9.]+) ([0-9.]+) ?\\]")));
  EXPECT_NEAR(std::stod(m[1]), page.width_m / 0.0254 * 72.0, 0.01);
  EXPECT_NEAR(std::stod(m[2]), page.height_m / 0.0254 * 72.0, 0.01);
  std::filesystem::remove(path);
}

TEST(BoardDrawing, PageGeometryAndBadPaths) {
  const Target target = smallChessboard();
  BoardDrawingOptions o;
  o.margin_m = 0.005;
  o.annotate = false;
  const BoardPage bare = boardPage(target, o);
  const Rect e = boardLayout(target).extent;
  EXPECT_NEAR(bare.width_m, e.x1 - e.x0 + 0.01, 1e-12);
  EXPECT_NEAR(bare.height_m, e.y1 - e.y0 + 0.01, 1e-12);
  EXPECT_NEAR(bare.origin_x_m, 0.005 - e.x0, 1e-12);
  o.annotate = true;
  EXPECT_GT(boardPage(target, o).height_m, bare.height_m);  // room for the dimensions
  const std::string path = tempPath("board.bmp");
  EXPECT_THROW(writeBoard(target, path), HandEyeError);
  EXPECT_FALSE(std::filesystem::exists(path));
  const std::string file = tempPath("plain_file");
  std::ofstream(file) << "not a directory";
  EXPECT_THROW(writeBoard(target, file + "/board.png"), HandEyeError);
  std::filesystem::remove(file);
}
