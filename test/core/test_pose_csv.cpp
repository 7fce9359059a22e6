// Pose streams in CSV files (src/io/pose_csv.cpp): the layout, the inversion for a camera's pose in the target
// frame, and every bad line named by file and line.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "handeye_ata/core/error.h"
#include "handeye_ata/core/se3.h"
#include "handeye_ata/io/pose_csv.h"
#include "test_util.h"

using namespace handeye_ata;

namespace {

std::string errorOf(const std::string& text) {
  try {
    parsePoseCsv(text, "poses.csv");
  } catch (const HandEyeError& e) {
    return e.what();
  }
  return "no error";
}

}  // namespace

TEST(PoseCsv, ReadsStampsPosesCommentsAndBlanksWithCommasOrSpaces) {
  const double h = std::sqrt(0.5);
  const std::string text =
      "# t, x, y, z, qx, qy, qz, qw\n"
      "10.0, 0.1, 0.2, 0.3, 0, 0, 0, 1\n"
      "\n"
      "10.5 1 2 3 0 0 " +
      std::to_string(h) + " " + std::to_string(h) + "\r\n";
  const PoseStream s = parsePoseCsv(text, "poses.csv");
  ASSERT_EQ(s.size(), 2u);
  EXPECT_DOUBLE_EQ(s[0].stamp, 10.0);
  EXPECT_TRUE(s[0].pose.translation().isApprox(Eigen::Vector3d(0.1, 0.2, 0.3)));
  EXPECT_DOUBLE_EQ(s[1].stamp, 10.5);
  // [qx, qy, qz, qw] = a quarter turn about z.
  EXPECT_POSE_NEAR(s[1].pose, makePose(Eigen::Vector3d(0, 0, M_PI / 2), Eigen::Vector3d(1, 2, 3)), 1e-6, 1e-12);
  const PoseStream inverted = parsePoseCsv(text, "poses.csv", true);
  EXPECT_POSE_NEAR(inverted[1].pose, s[1].pose.inverse(), 1e-12, 1e-12);
}

TEST(PoseCsv, BadLinesNameTheFileTheLineAndTheProblem) {
  EXPECT_NE(errorOf("1, 0, 0, 0, 0, 0, 0\n").find("poses.csv:1: 7 values, expected 8"), std::string::npos);
  EXPECT_NE(errorOf("1 0 0 0 0 0 0 1 9\n").find("poses.csv:1: more than 8 values"), std::string::npos);
  EXPECT_NE(errorOf("# h\n1, 0, 0, x, 0, 0, 0, 1\n").find("poses.csv:2: 'x' is not a number"), std::string::npos);
  EXPECT_NE(errorOf("1, nan, 0, 0, 0, 0, 0, 1\n").find("poses.csv:1: a NaN or infinite value"), std::string::npos);
  EXPECT_NE(errorOf("1, 0, 0, 0, 0, 0, 0, 2\n").find("poses.csv:1: the quaternion [qx, qy, qz, qw] has norm 2"),
            std::string::npos);
  EXPECT_NE(
      errorOf("2, 0, 0, 0, 0, 0, 0, 1\n1, 0, 0, 0, 0, 0, 0, 1\n").find("poses.csv:2: stamp 1.000000 is not after"),
      std::string::npos);
  EXPECT_NE(errorOf("# only a comment\n").find("poses.csv: no pose"), std::string::npos);
  EXPECT_THROW(loadPoseCsv("/nonexistent/poses.csv"), HandEyeError);
}
