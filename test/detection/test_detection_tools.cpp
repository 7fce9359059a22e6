// detect_target, make_target and render_target as a user runs them: output parsed back, --help, one-line
// errors and exit codes.
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <yaml-cpp/yaml.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <vector>

#include "../common/run_command.h"
#include "detection_test_util.h"
#include "handeye_ata/detection/board_drawing.h"
#include "handeye_ata/detection/overlay.h"
#include "handeye_ata/io/yaml_io.h"
#include "handeye_ata/pipeline/calibration.h"

using namespace handeye_ata;
using namespace handeye_ata::test;

namespace {

CommandRun run(const std::string& command) { return runCommand(command, false); }

int lines(const std::string& s) { return static_cast<int>(std::count(s.begin(), s.end(), '\n')); }

const std::string kDetect = handeye_ata::test::toolPath("detect_target");
const std::string kMake = handeye_ata::test::toolPath("make_target");
const std::string kRender = handeye_ata::test::toolPath("render_target");
const std::string kCamera = packageDir() + "/test/data/camera_640x480.yaml";
const std::string kChess = packageDir() + "/config/targets/chessboard_9x6_8mm.yaml";
const std::string kGrid = packageDir() + "/config/targets/apriltag_grid_4x3_12mm.yaml";

class ToolsTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = std::filesystem::temp_directory_path() / ("handeye_ata_tools5_" + std::to_string(getpid()));
    std::filesystem::create_directories(dir_);
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  std::string path(const std::string& name) const { return (dir_ / name).string(); }
  std::filesystem::path dir_;
};

}  // namespace

TEST_F(ToolsTest, DetectTargetPrintsOneEntryPerImageInOrder) {
  const Target target = smallChessboard();
  const PinholeCamera camera = testCamera();
  const TargetRenderer renderer(target, testRenderOptions());
  const std::vector<Eigen::Isometry3d> truth = {viewOf(target, {0, 0, 0.15}, 30, 20, 0),
                                                viewOf(target, {0.01, -0.01, 0.22}, 45, 120, 30)};
  cv::imwrite(path("a.png"), renderer.render(camera, truth[0]));
  cv::imwrite(path("b b.png"), renderer.render(camera, truth[1]));  // a space in the name
  cv::imwrite(path("empty.png"), cv::Mat(480, 640, CV_8UC1, cv::Scalar(90)));
  const CommandRun r = run(kDetect + " --camera " + kCamera + " --target " + kChess + " " + path("a.png") + " '" +
                           path("b b.png") + "' " + path("empty.png"));
  ASSERT_EQ(r.code, 0) << r.out << r.err;
  EXPECT_EQ(lines(r.out), 3) << r.out;  // one line per image
  const YAML::Node list = YAML::Load(r.out);
  ASSERT_TRUE(list.IsSequence());
  ASSERT_EQ(list.size(), 3u);
  for (int i = 0; i < 2; ++i) {
    const YAML::Node e = list[i];
    EXPECT_EQ(e["image"].as<std::string>(), path(i == 0 ? "a.png" : "b b.png"));
    EXPECT_TRUE(e["ok"].as<bool>());
    EXPECT_EQ(e["corners"].as<int>(), 54);
    EXPECT_LT(e["rms_px"].as<double>(), 0.2);
    EXPECT_EQ(e.size(), 5u);  // image, ok, pose, rms_px, corners
    // The pose is a samples file's `camera` field: {translation, rotation [qx, qy, qz, qw]}.
    const Eigen::Isometry3d pose = parsePose(e["pose"], "pose");
    EXPECT_LT(poseError(pose, truth[i]).translation, 0.0005);
    EXPECT_LT(deg(poseError(pose, truth[i]).rotation_rad), 0.1);
  }
  EXPECT_EQ(list[2]["image"].as<std::string>(), path("empty.png"));
  EXPECT_FALSE(list[2]["ok"].as<bool>());
  EXPECT_EQ(list[2]["reason"].as<std::string>(), "no 9 x 6 chessboard found");
  EXPECT_EQ(list[2].size(), 3u);  // image, ok, reason
}

// An image set with the robot pose of each image (eye-in-hand, known hand-eye transform) becomes a samples file
// with corners, covariances and the camera model, which calibrates back to the transform.
TEST_F(ToolsTest, DetectTargetWritesTheSamplesFileOfAnImageSet) {
  const Target target = smallCharuco();
  const PinholeCamera camera = testCamera();
  const TargetRenderer renderer(target, testRenderOptions());
  const Eigen::Isometry3d effector_T_camera =
      makePose(Eigen::Vector3d(0.1, -0.2, 0.3), Eigen::Vector3d(0.02, 0.01, 0.05));
  const Eigen::Isometry3d base_T_target = makePose(Eigen::Vector3d(0.0, 0.3, 0.1), Eigen::Vector3d(0.5, 0.1, 0.0));
  std::ofstream poses(path("poses.yaml"));
  poses << "# images of a ChArUco board\nsetup: eye_in_hand\nframes: {robot_base: b, robot_effector: e, camera: c}\n"
           "samples:\n";
  const double views[][5] = {{0.0, 0.0, 0.15, 25, 0},       {0.01, 0.005, 0.17, 30, 70}, {-0.01, 0.0, 0.16, 35, 150},
                             {0.005, -0.01, 0.14, 20, 230}, {0.0, 0.01, 0.18, 40, 300},  {0.01, 0.0, 0.15, 15, 30}};
  for (int i = 0; i < 6; ++i) {
    const Eigen::Isometry3d camera_T_target =
        viewOf(target, {views[i][0], views[i][1], views[i][2]}, views[i][3], views[i][4], 20.0 * i);
    cv::imwrite(path("img" + std::to_string(i) + ".png"), renderer.render(camera, camera_T_target, 40 + i));
    const Eigen::Isometry3d base_T_effector = base_T_target * camera_T_target.inverse() * effector_T_camera.inverse();
    const Eigen::Quaterniond q(base_T_effector.linear());
    const Eigen::Vector3d t = base_T_effector.translation();
    poses << "  - image: img" << i << ".png\n    robot: {translation: [" << t.x() << ", " << t.y() << ", " << t.z()
          << "], rotation: [" << q.x() << ", " << q.y() << ", " << q.z() << ", " << q.w() << "]}\n";
  }
  cv::imwrite(path("empty.png"), cv::Mat(480, 640, CV_8UC1, cv::Scalar(90)));
  poses << "  - image: empty.png\n    robot: {translation: [0, 0, 0], rotation: [0, 0, 0, 1]}\n";
  poses.close();
  const std::string charuco = packageDir() + "/config/targets/charuco_5x7_8mm.yaml";
  const CommandRun r = run(kDetect + " --camera " + kCamera + " --target " + charuco + " --poses " +
                           path("poses.yaml") + " --samples-out " + path("samples.yaml"));
  ASSERT_EQ(r.code, 0) << r.out << r.err;
  EXPECT_EQ(lines(r.out), 7) << r.out;
  EXPECT_NE(r.err.find("6 samples of 7 images written to"), std::string::npos) << r.err;
  const SampleSet set = loadSamples(path("samples.yaml"));
  EXPECT_EQ(set.frames.robot_effector, "e");
  ASSERT_EQ(set.samples.size(), 6u);
  ASSERT_EQ(set.target_points.size(), 24u);
  ASSERT_TRUE(set.camera_info.has_value());
  EXPECT_EQ(set.camera_info->width, 640);
  EXPECT_DOUBLE_EQ(set.camera_info->K(0, 0), camera.K(0, 0));
  for (const Sample& s : set.samples) {
    ASSERT_TRUE(s.camera_covariance.has_value());
    EXPECT_EQ(cornersProblem(set, s), "");
    EXPECT_GE(s.corners.size(), 8u);  // partial views too: markers of 1 mm cells at 0.18 m do not all decode
  }
  CalibrationOptions options;
  options.method = "ata";
  const CalibrationResult result = calibrate(set, options);
  const PoseError e = poseError(result.parent_T_camera, effector_T_camera);
  EXPECT_LT(deg(e.rotation_rad), 0.15);
  EXPECT_LT(e.translation, 0.0005);
  ASSERT_TRUE(result.validation && result.validation->median_pixels);
  EXPECT_LT(*result.validation->median_pixels, 1.0);
  // --poses and --samples-out go together; IMAGE... is not given with --poses.
  EXPECT_EQ(run(kDetect + " --camera " + kCamera + " --target " + charuco + " --poses " + path("poses.yaml")).code, 2);
  EXPECT_EQ(run(kDetect + " --camera " + kCamera + " --target " + charuco + " --poses " + path("poses.yaml") +
                " --samples-out " + path("s.yaml") + " " + path("img0.png"))
                .code,
            2);
  std::ofstream(path("bad.yaml")) << "setup: eye_in_hand\nsamples:\n  - image: img0.png\n";
  const CommandRun bad = run(kDetect + " --camera " + kCamera + " --target " + charuco + " --poses " +
                             path("bad.yaml") + " --samples-out " + path("s.yaml"));
  EXPECT_EQ(bad.code, 1);
  EXPECT_NE(bad.err.find("bad.yaml: samples[0].robot: missing"), std::string::npos) << bad.err;
}

// Stereo pairs of a symmetric chessboard (8 x 6 inner corners, cols + rows even) seen at every roll: the samples file
// has both cameras' poses, corners and models and every sample marked symmetric; some images are read the other way
// (left, right or both), and the calibration turns them so that every sample is in one target frame, for both
// cameras' hand-eye transforms.
TEST_F(ToolsTest, DetectTargetWritesStereoSamplesOfASymmetricBoard) {
  std::ofstream(path("board.yaml")) << "type: chessboard\ncols: 8\nrows: 6\nsquare_size: 0.008\n";
  const Target target = loadTarget(path("board.yaml"));
  const std::string right_file = packageDir() + "/test/data/camera_right_640x480.yaml";
  const PinholeCamera left = testCamera();
  const PinholeCamera right = makePinholeCamera(640, 480, 605.0, 603.0, 322.0, 238.0, {-0.18, 0.04, 0.0, 0.0, 0.0});
  // The test stereo head (test/ros/target_detector.test): the right camera 60 mm to the right, turned -3 deg about y.
  const Eigen::Isometry3d left_T_right =
      makePose(Eigen::Vector3d(0.0, -3.0 * M_PI / 180.0, 0.0), Eigen::Vector3d(0.06, 0.0, 0.002));
  const Eigen::Isometry3d effector_T_left =
      makePose(Eigen::Vector3d(0.1, -0.2, 0.3), Eigen::Vector3d(0.02, 0.01, 0.05));
  const Eigen::Isometry3d base_T_target = makePose(Eigen::Vector3d(0.0, 0.3, 0.1), Eigen::Vector3d(0.5, 0.1, 0.0));
  const TargetRenderer renderer(target, testRenderOptions());
  std::ofstream poses(path("poses.yaml"));
  poses << "setup: eye_in_hand\nframes: {robot_base: b, robot_effector: e, camera: l, camera_right: r}\nsamples:\n";
  const int n = 8;
  for (int i = 0; i < n; ++i) {
    // The board 0.25 m ahead between the cameras, tilted about axes all round, at rolls over the whole turn.
    const Eigen::Isometry3d left_T_target = viewOf(target, {0.03, 0.0, 0.25}, 15.0 + 3.0 * i, 45.0 * i, 47.0 * i);
    const Eigen::Isometry3d right_T_target = left_T_right.inverse() * left_T_target;
    ASSERT_TRUE(patternInView(target, left_T_target, left) && patternInView(target, right_T_target, right)) << i;
    const std::string name = "pair" + std::to_string(i);
    cv::imwrite(path(name + "_left.png"), renderer.render(left, left_T_target, 60 + i));
    cv::imwrite(path(name + "_right.png"), renderer.render(right, right_T_target, 80 + i));
    const Eigen::Isometry3d base_T_effector = base_T_target * left_T_target.inverse() * effector_T_left.inverse();
    const Eigen::Quaterniond q(base_T_effector.linear());
    const Eigen::Vector3d t = base_T_effector.translation();
    poses << "  - image: " << name << "_left.png\n    image_right: " << name << "_right.png\n    robot: {translation: ["
          << t.x() << ", " << t.y() << ", " << t.z() << "], rotation: [" << q.x() << ", " << q.y() << ", " << q.z()
          << ", " << q.w() << "]}\n";
  }
  poses.close();
  const std::string base = kDetect + " --camera " + kCamera + " --target " + path("board.yaml") + " --poses " +
                           path("poses.yaml") + " --samples-out " + path("samples.yaml");
  const CommandRun r = run(base + " --right-camera " + right_file);
  ASSERT_EQ(r.code, 0) << r.out << r.err;
  EXPECT_EQ(lines(r.out), 2 * n) << r.out;  // an entry per image, left then right
  EXPECT_NE(r.err.find("8 samples of 8 stereo pairs written to"), std::string::npos) << r.err;
  const YAML::Node list = YAML::Load(r.out);
  EXPECT_EQ(list[1]["image"].as<std::string>(), path("pair0_right.png"));
  EXPECT_TRUE(list[1]["symmetric"].IsMap());
  const SampleSet set = loadSamples(path("samples.yaml"));
  EXPECT_EQ(set.frames.camera_right, "r");
  ASSERT_EQ(set.samples.size(), static_cast<size_t>(n));
  ASSERT_TRUE(set.camera_info_right.has_value());
  EXPECT_DOUBLE_EQ(set.camera_info_right->K(0, 0), 605.0);
  int turned_left = 0, turned_right = 0;
  std::vector<int> other_left, rest_left;
  std::vector<bool> other_right;
  for (int i = 0; i < n; ++i) {
    const Sample& s = set.samples[static_cast<size_t>(i)];
    ASSERT_TRUE(s.target_T_turned && s.camera_right_T_target && s.camera_right_covariance) << i;
    EXPECT_EQ(cornersProblem(set, s, true), "") << i;
    EXPECT_EQ(s.corners_right.size(), 48u) << i;
    // Each camera's reading is the true pose or the true pose turned.
    const Eigen::Isometry3d left_T_target = viewOf(target, {0.03, 0.0, 0.25}, 15.0 + 3.0 * i, 45.0 * i, 47.0 * i);
    const Eigen::Isometry3d right_T_target = left_T_right.inverse() * left_T_target;
    const auto other = [&](const Eigen::Isometry3d& read, const Eigen::Isometry3d& truth) {
      const bool turned = deg(poseError(read, truth).rotation_rad) > 90.0;
      EXPECT_LT(deg(poseError(turned ? read * *s.target_T_turned : read, truth).rotation_rad), 0.5) << i;
      return turned;
    };
    const bool left_other = other(s.camera_T_target, left_T_target);
    (left_other ? other_left : rest_left).push_back(i);
    other_right.push_back(other(*s.camera_right_T_target, right_T_target));
    turned_left += left_other;
    turned_right += other_right.back();
  }
  EXPECT_GT(turned_left, 0);  // both readings occur, else the test tests nothing
  EXPECT_LT(turned_left, n);
  CalibrationOptions options;
  options.method = "ata";
  const CalibrationResult result = calibrate(set, options);
  EXPECT_EQ(result.symmetry.marked, n);
  // The samples turned are those read the other way from the rest (either frame on a tie); each right reading is
  // first set to agree with its left one.
  const std::vector<int>& turned = result.symmetry.turned;
  if (2 * turned_left <= n) {
    EXPECT_TRUE(turned == other_left || 2 * turned_left == n) << result.symmetry.note;
  }
  if (2 * turned_left >= n) {
    EXPECT_TRUE(turned == rest_left || 2 * turned_left == n) << result.symmetry.note;
  }
  EXPECT_TRUE(turned == other_left || turned == rest_left) << result.symmetry.note;
  const std::vector<int>& right_first = result.symmetry.turned_right;
  for (int i = 0; i < n; ++i) {
    const bool right_as_left = other_right[static_cast<size_t>(i)] !=
                               (std::find(right_first.begin(), right_first.end(), i) != right_first.end());
    EXPECT_EQ(right_as_left, std::find(other_left.begin(), other_left.end(), i) != other_left.end()) << i;
  }
  ASSERT_TRUE(result.stereo && result.parent_T_camera_right);
  const PoseError e = poseError(result.parent_T_camera, effector_T_left);
  EXPECT_LT(deg(e.rotation_rad), 0.2);
  EXPECT_LT(e.translation, 0.001);
  const PoseError e_right = poseError(*result.parent_T_camera_right, effector_T_left * left_T_right);
  EXPECT_LT(deg(e_right.rotation_rad), 0.2);
  EXPECT_LT(e_right.translation, 0.001);
  std::cout << "symmetric stereo pairs: " << turned_left << " left and " << turned_right << " right readings of " << n
            << " turned; " << result.symmetry.note << "; error " << deg(e.rotation_rad) << " deg, "
            << e.translation * 1000 << " mm\n";
  // --right-camera and image_right go together; --right-camera needs --poses.
  const CommandRun mono = run(base);
  EXPECT_EQ(mono.code, 1);
  EXPECT_NE(mono.err.find("poses.yaml: samples[0].image_right: given, but no --right-camera"), std::string::npos)
      << mono.err;
  EXPECT_EQ(run(kDetect + " --camera " + kCamera + " --target " + path("board.yaml") + " --right-camera " + right_file +
                " " + path("pair0_left.png"))
                .code,
            2);
  std::ofstream(path("mixed.yaml"))
      << "setup: eye_in_hand\nsamples:\n"
         "  - {image: pair0_left.png, image_right: pair0_right.png, robot: "
         "{translation: [0, 0, 0], rotation: [0, 0, 0, 1]}}\n"
         "  - {image: pair1_left.png, robot: {translation: [0, 0, 0], rotation: [0, 0, 0, 1]}}\n";
  const CommandRun mixed =
      run(kDetect + " --camera " + kCamera + " --target " + path("board.yaml") + " --poses " + path("mixed.yaml") +
          " --samples-out " + path("s.yaml") + " --right-camera " + right_file);
  EXPECT_EQ(mixed.code, 1);
  EXPECT_NE(mixed.err.find("mixed.yaml: samples[1].image_right: missing (samples[0] has one"), std::string::npos)
      << mixed.err;
}

TEST_F(ToolsTest, DetectTargetErrors) {
  CommandRun r = run(kDetect + " --help");
  EXPECT_EQ(r.code, 0);
  EXPECT_NE(r.out.find("Usage: detect_target --camera CAMERA.yaml --target TARGET.yaml"), std::string::npos);
  // Usage errors: exit 2, one line.
  for (const std::string& args : std::vector<std::string>{"", "--camera " + kCamera + " x.png",
                                                          "--camera " + kCamera + " --target " + kChess, "--bogus"}) {
    r = run(kDetect + " " + args);
    EXPECT_EQ(r.code, 2) << args;
    EXPECT_EQ(lines(r.err), 1) << args << ": " << r.err;
    EXPECT_TRUE(r.out.empty());
  }
  // Bad files: exit 1, one line naming the file, nothing on stdout.
  std::ofstream(path("bad_target.yaml")) << "type: chessboard\ncols: 9\nrows: 6\n";
  r = run(kDetect + " --camera " + kCamera + " --target " + path("bad_target.yaml") + " x.png");
  EXPECT_EQ(r.code, 1);
  EXPECT_EQ(lines(r.err), 1);
  EXPECT_NE(r.err.find("bad_target.yaml: square_size: missing"), std::string::npos) << r.err;
  r = run(kDetect + " --camera /nonexistent/cam.yaml --target " + kChess + " x.png");
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("/nonexistent/cam.yaml: cannot open"), std::string::npos) << r.err;
  // An image that cannot be read gets its entry like one that cannot be decoded, and the images after it theirs:
  // a missing file, a named pipe (never waited on), a device, a PNG whose header claims 100000 x 100000 pixels.
  const std::string fifo = path("pipe.png");
  ASSERT_EQ(mkfifo(fifo.c_str(), 0600), 0);
  std::string png;
  {
    cv::Mat small(4, 4, CV_8UC1, cv::Scalar(128));
    std::vector<uchar> bytes;
    cv::imencode(".png", small, bytes);
    png.assign(bytes.begin(), bytes.end());
    // IHDR width and height, big-endian at bytes 16-23 (the CRC is left wrong: OpenCV checks the size first).
    for (int k : {16, 20}) png.replace(k, 4, std::string("\x00\x01\x86\xa0", 4));
    std::ofstream(path("huge.png"), std::ios::binary) << png;
  }
  const Target target = smallChessboard();
  cv::imwrite(
      path("good.png"),
      TargetRenderer(target, testRenderOptions()).render(testCamera(), viewOf(target, {0, 0, 0.15}, 30, 20, 0)));
  r = run(kDetect + " --camera " + kCamera + " --target " + kChess + " " + path("missing.png") + " " + fifo +
          " /dev/zero " + path("huge.png") + " " + path("good.png"));
  EXPECT_EQ(r.code, 1);
  EXPECT_EQ(lines(r.err), 1) << r.err;
  EXPECT_NE(r.err.find("4 of 5 images could not be used"), std::string::npos) << r.err;
  const YAML::Node entries = YAML::Load(r.out);
  ASSERT_EQ(entries.size(), 5u) << r.out;
  EXPECT_NE(entries[0]["reason"].as<std::string>().find("missing.png: cannot open"), std::string::npos);
  EXPECT_NE(entries[1]["reason"].as<std::string>().find("not a regular file (a named pipe)"), std::string::npos);
  EXPECT_NE(entries[2]["reason"].as<std::string>().find("not a regular file (a character device)"), std::string::npos);
  EXPECT_FALSE(entries[3]["ok"].as<bool>());
  EXPECT_TRUE(entries[4]["ok"].as<bool>()) << r.out;
  std::ofstream(path("config.yaml")) << "detection:\n  max_rms: 1\n";
  r = run(kDetect + " --camera " + kCamera + " --target " + kChess + " --config " + path("config.yaml") + " x.png");
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("detection.max_rms: unknown key"), std::string::npos) << r.err;
  // Images that cannot be used: an entry with the reason, in order, and exit 1.
  std::ofstream(path("text.png")) << "not an image";
  cv::imwrite(path("small.png"), cv::Mat(240, 320, CV_8UC1, cv::Scalar(0)));
  r = run(kDetect + " --camera " + kCamera + " --target " + kChess + " " + path("text.png") + " " + path("small.png"));
  EXPECT_EQ(r.code, 1);
  const YAML::Node list = YAML::Load(r.out);
  ASSERT_EQ(list.size(), 2u);
  EXPECT_EQ(list[0]["reason"].as<std::string>(), "cannot decode the image");
  EXPECT_NE(list[1]["reason"].as<std::string>().find("camera calibration is for 640 x 480"), std::string::npos);
}

TEST_F(ToolsTest, DetectTargetConfigAndDebugImages) {
  const Target target = smallGrid();
  const PinholeCamera camera = testCamera();
  const Eigen::Isometry3d truth = viewOf(target, {0, 0, 0.15}, 20, 0, 0);
  cv::imwrite(path("g.png"), TargetRenderer(target, testRenderOptions()).render(camera, truth));
  // The shipped node configuration works as a detector settings file.
  const CommandRun r = run(kDetect + " --camera " + kCamera + " --target " + kGrid + " --config " + packageDir() +
                           "/config/target_detector.yaml --debug-dir " + path("debug") + " " + path("g.png"));
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(YAML::Load(r.out)[0]["ok"].as<bool>());
  EXPECT_EQ(YAML::Load(r.out)[0]["corners"].as<int>(), 48);
  const cv::Mat drawn = cv::imread(path("debug/g_detection.png"));
  EXPECT_EQ(drawn.cols, 640);
}

TEST_F(ToolsTest, MakeTargetWritesEveryFormat) {
  for (const std::string ext : {"png", "svg", "pdf"}) {
    const CommandRun r = run(kMake + " " + kGrid + " --out " + path("board." + ext) + " --dpi 200");
    EXPECT_EQ(r.code, 0) << r.err;
    EXPECT_NE(r.out.find("wrote " + path("board." + ext)), std::string::npos);
    EXPECT_GT(std::filesystem::file_size(path("board." + ext)), 500u);
  }
  EXPECT_EQ(cv::imread(path("board.png")).cols, std::lround(boardPage(smallGrid()).width_m / 0.0254 * 200));
  CommandRun r = run(kMake + " --help");
  EXPECT_EQ(r.code, 0);
  EXPECT_NE(r.out.find("Usage: make_target TARGET.yaml --out"), std::string::npos);
  r = run(kMake + " " + kGrid);
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(lines(r.err), 1);
  r = run(kMake + " " + kGrid + " --out " + path("board.jpg"));
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("unknown image format 'jpg'"), std::string::npos) << r.err;
  r = run(kMake + " /nonexistent/t.yaml --out " + path("x.png"));
  EXPECT_EQ(r.code, 1);
  EXPECT_EQ(lines(r.err), 1);
}

TEST_F(ToolsTest, RenderTargetImagesDetectBackToTheirPoses) {
  const Target target = smallChessboard();
  const Eigen::Isometry3d a = viewOf(target, {0, 0, 0.15}, 30, 20, 0), b = viewOf(target, {0.01, 0, 0.2}, 40, 200, 10);
  // One pose on the command line.
  const Eigen::Quaterniond q(a.linear());
  char pose[256];
  std::snprintf(pose, sizeof(pose), "%.9f %.9f %.9f %.12f %.12f %.12f %.12f", a.translation().x(), a.translation().y(),
                a.translation().z(), q.x(), q.y(), q.z(), q.w());
  CommandRun r = run(kRender + " --camera " + kCamera + " --target " + kChess + " --pose '" + pose + "' --out " +
                     path("one.png") + " --blur 1 --noise 2");
  ASSERT_EQ(r.code, 0) << r.err;
  // A list of poses.
  YAML::Emitter out;
  out << YAML::BeginSeq;
  emitPose(out, a);
  emitPose(out, b);
  out << YAML::EndSeq;
  std::ofstream(path("poses.yaml")) << out.c_str();
  r = run(kRender + " --camera " + kCamera + " --target " + kChess + " --poses " + path("poses.yaml") + " --out-dir " +
          path("many"));
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.out, path("many/image_0000.png") + "\n" + path("many/image_0001.png") + "\n");
  r = run(kDetect + " --camera " + kCamera + " --target " + kChess + " " + path("one.png") + " " +
          path("many/image_0000.png") + " " + path("many/image_0001.png"));
  ASSERT_EQ(r.code, 0) << r.err;
  const YAML::Node list = YAML::Load(r.out);
  ASSERT_EQ(list.size(), 3u);
  const Eigen::Isometry3d truth[3] = {a, a, b};
  for (int i = 0; i < 3; ++i) {
    ASSERT_TRUE(list[i]["ok"].as<bool>()) << r.out;
    EXPECT_LT(poseError(parsePose(list[i]["pose"], "pose"), truth[i]).translation, 0.0005) << i;
  }
  // Errors.
  r = run(kRender + " --camera " + kCamera + " --target " + kChess + " --pose '1 2 3' --out " + path("x.png"));
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("expected 7 numbers"), std::string::npos);
  r = run(kRender + " --camera " + kCamera + " --target " + kChess + " --out " + path("x.png"));
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(lines(r.err), 1);
  std::ofstream(path("bad_poses.yaml")) << "- {translation: [0, 0, 1], rotation: [0, 0, 0, 3]}\n";
  r = run(kRender + " --camera " + kCamera + " --target " + kChess + " --poses " + path("bad_poses.yaml") +
          " --out-dir " + path("bad"));
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("poses[0].rotation"), std::string::npos) << r.err;
  EXPECT_EQ(run(kRender + " --help").code, 0);
}
