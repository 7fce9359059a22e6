// handeye_bench_detection: the target_detector node's time per stereo pair, end to end in its code (image messages
// in, detection messages out; ros/image_detection.h), and the pose errors, for the chessboard and the AprilTag grid
// at 640x480, 720x486 (SD) and 1920x1080 (HD), on rendered images with fixed seeds. A measurement, not a test (see
// docs/detection.md, "Measured accuracy and speed").
#include <sensor_msgs/CameraInfo.h>
#include <sensor_msgs/Image.h>

#include <algorithm>
#include <boost/program_options.hpp>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <opencv2/core.hpp>
#include <random>
#include <string>
#include <vector>

#include "command_line.h"
#include "handeye_ata/core/se3.h"
#include "handeye_ata/detection/detector.h"
#include "handeye_ata/detection/render.h"
#include "handeye_ata/ros/conversions.h"
#include "handeye_ata/ros/image_detection.h"

namespace po = boost::program_options;
using namespace handeye_ata;

namespace {

using Clock = std::chrono::steady_clock;

double msSince(Clock::time_point t0) { return std::chrono::duration<double, std::milli>(Clock::now() - t0).count(); }

// The q-quantile (0..1) of `values` by linear interpolation; 0 when empty.
double quantile(std::vector<double> values, double q) {
  if (values.empty()) return 0.0;
  std::sort(values.begin(), values.end());
  const double at = q * (values.size() - 1);
  const size_t i = static_cast<size_t>(at);
  if (i + 1 >= values.size()) return values.back();
  return values[i] + (at - i) * (values[i + 1] - values[i]);
}

std::string loadAverage() {
  std::ifstream in("/proc/loadavg");
  std::string one, five, fifteen;
  in >> one >> five >> fifteen;
  return one + " " + five + " " + fifteen;
}

// The targets: config/targets/chessboard_9x6_8mm.yaml and apriltag_grid_4x3_12mm.yaml.
std::vector<Target> benchTargets() {
  Target chessboard;
  chessboard.type = TargetType::Chessboard;
  chessboard.cols = 9;
  chessboard.rows = 6;
  chessboard.square_size = 0.008;
  Target grid;
  grid.type = TargetType::AprilTagGrid;
  grid.cols = 4;
  grid.rows = 3;
  grid.tag_size = 0.012;
  grid.tag_spacing = 0.003;
  return {chessboard, grid};
}

// A stereo rig of two like cameras, the right one 5 mm to the right (an endoscope's baseline), with the same field
// of view at every size: f = 0.94 x width (56 deg horizontally), barrel distortion.
struct Rig {
  PinholeCamera camera;
  Eigen::Isometry3d left_T_right = Eigen::Isometry3d::Identity();
};

Rig benchRig(int w, int h) {
  Rig rig;
  const double f = 600.0 * w / 640.0;
  rig.camera = makePinholeCamera(w, h, f, f, (w - 1) / 2.0, (h - 1) / 2.0, {-0.2, 0.05, 0, 0, 0});
  rig.left_T_right.translation() = Eigen::Vector3d(0.005, 0.0, 0.0);
  return rig;
}

// The camera_info a driver would publish for the camera (raw images: K, D; R identity, P = [K | 0]).
sensor_msgs::CameraInfo cameraInfo(const PinholeCamera& c) {
  sensor_msgs::CameraInfo info;
  info.width = c.width;
  info.height = c.height;
  info.distortion_model = "plumb_bob";
  info.D = c.D;
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) {
      info.K[3 * i + j] = c.K(i, j);
      info.P[4 * i + j] = c.K(i, j);
      info.R[3 * i + j] = i == j ? 1.0 : 0.0;
    }
  }
  return info;
}

// A view of the board: 0.1-0.3 m away, tilted up to 50 deg about a random axis, rolled up to +-0.25 rad, its
// pattern centred on the left camera's axis (the views of the earlier single-image benchmark, same seed).
std::vector<Eigen::Isometry3d> benchViews(const Target& target, int views, uint64_t seed) {
  const Rect e = boardLayout(target).extent;
  const Eigen::Vector3d centre(0.5 * (e.x0 + e.x1), 0.5 * (e.y0 + e.y1), 0.0);
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<Eigen::Isometry3d> out;
  for (int i = 0; i < views; ++i) {
    const double z = 0.1 + 0.2 * u(rng), tilt = 50.0 * u(rng) * kDegToRad, phi = 2 * M_PI * u(rng);
    Eigen::Isometry3d camera_T_target = makePose(
        Eigen::Vector3d(tilt * std::cos(phi), tilt * std::sin(phi), 0.5 * (u(rng) - 0.5)), Eigen::Vector3d(0, 0, z));
    camera_T_target.translation() -= camera_T_target.linear() * centre;
    out.push_back(camera_T_target);
  }
  return out;
}

sensor_msgs::ImagePtr imageMessage(const cv::Mat& image, double stamp) {
  sensor_msgs::ImagePtr m(new sensor_msgs::Image);
  m->header.stamp = ros::Time(stamp);
  m->header.frame_id = "camera";
  m->width = image.cols;
  m->height = image.rows;
  m->encoding = "mono8";
  m->step = image.cols;
  m->data.assign(image.datastart, image.dataend);
  return m;
}

// One view held still for `frames` stereo pairs at 30 Hz (a pause of the arm), each pair with its own image noise
// (2 grey levels) on the rendered view.
struct Pair {
  sensor_msgs::ImagePtr left, right;
};
std::vector<Pair> heldView(const cv::Mat& left, const cv::Mat& right, int frames, double t0, uint64_t seed) {
  std::vector<Pair> out;
  cv::RNG rng(seed);
  for (int k = 0; k < frames; ++k) {
    cv::Mat l, r, noise(left.size(), CV_16S);
    rng.fill(noise, cv::RNG::NORMAL, 0.0, 2.0);
    cv::add(left, noise, l, cv::noArray(), CV_8U);
    rng.fill(noise, cv::RNG::NORMAL, 0.0, 2.0);
    cv::add(right, noise, r, cv::noArray(), CV_8U);
    out.push_back({imageMessage(l, t0 + k / 30.0), imageMessage(r, t0 + k / 30.0)});
  }
  return out;
}

struct Figures {
  int pairs = 0, pairs_ok = 0, corners = 0, tracked = 0;
  std::vector<double> pair_ms, cold_ms, error_mm, error_deg;
  double busy_ms = 0.0;        // time of the back-to-back detection of every pair
  double track_diff_px = 0.0;  // largest corner difference between a tracked detection and the whole search's
};

void addError(Figures& f, const Detection& d, const Eigen::Isometry3d& truth) {
  if (!d.ok()) return;
  const PoseError e = poseError(d.camera_T_target, truth);
  f.error_mm.push_back(e.translation * 1000.0);
  f.error_deg.push_back(e.rotation_rad * kRadToDeg);
  f.corners += d.corners;
}

// The largest distance between the corners of a tracked detection and those of the whole image's search.
double trackedDifference(const TargetDetector& whole, const ImageDetection& tracked, const PinholeCamera& camera) {
  if (!tracked.detection.tracked) return 0.0;
  const Detection d = whole.detect(tracked.gray, camera);
  if (d.point_ids != tracked.detection.point_ids) return 1e9;  // other corners found: a different answer
  double worst = 0.0;
  for (size_t i = 0; i < d.image_points.size(); ++i) {
    worst = std::max(worst, cv::norm(d.image_points[i] - tracked.detection.image_points[i]));
  }
  return worst;
}

// What the node does with one pair (TargetDetectorNode::processPair): both images detected at once on two
// threads, the stereo check, and the detection messages it publishes.
StereoImageDetection nodePair(CameraDetector& left, CameraDetector& right, const Pair& p,
                              const DetectorSettings& settings) {
  StereoImageDetection d =
      detectStereoImages(left, p.left, "left/camera_info", right, p.right, "right/camera_info", settings.stereo_check);
  if (!d.detected) return d;
  toDetectionMsg(d.pair.left, p.left->header, *left.source().model());
  toDetectionMsg(d.pair.right, p.right->header, *right.source().model());
  toStereoDetectionMsg(d.pair, p.left->header, p.right->header, *left.source().model(), *right.source().model());
  return d;
}

// The accuracy of a pair's detections, and the tracked ones against the whole image's search.
void assess(Figures& f, const StereoImageDetection& d, const Eigen::Isometry3d& left_T_target,
            const Eigen::Isometry3d& right_T_target, const TargetDetector& whole, const PinholeCamera& camera) {
  ++f.pairs;
  f.pairs_ok += d.pair.left.ok() && d.pair.right.ok();
  addError(f, d.pair.left, left_T_target);
  addError(f, d.pair.right, right_T_target);
  for (const ImageDetection* image : {&d.left, &d.right}) {
    f.tracked += image->detection.tracked;
    f.track_diff_px = std::max(f.track_diff_px, trackedDifference(whole, *image, camera));
  }
}

Figures benchCase(const Target& target, int w, int h, int views, int frames, uint64_t seed,
                  const DetectorOptions& options) {
  const Rig rig = benchRig(w, h);
  RenderOptions ro;
  ro.blur_sigma_px = 1.0 * w / 640.0;
  ro.supersample = w > 1000 ? 2 : 4;
  const TargetRenderer renderer(target, ro);
  DetectorSettings settings;
  settings.target = target;
  settings.detection = options;
  CameraDetector left(settings, "left image"), right(settings, "right image");
  left.source().onCameraInfo(cameraInfo(rig.camera), "left/camera_info", false);
  right.source().onCameraInfo(cameraInfo(rig.camera), "right/camera_info", false);
  const TargetDetector whole(target, options);
  Figures f;
  int i = 0;
  for (const Eigen::Isometry3d& left_T_target : benchViews(target, views, seed)) {
    const Eigen::Isometry3d right_T_target = rig.left_T_right.inverse() * left_T_target;
    const std::vector<Pair> pairs =
        heldView(renderer.render(rig.camera, left_T_target), renderer.render(rig.camera, right_T_target), frames,
                 100.0 + i, seed * 1000 + i);
    std::vector<StereoImageDetection> detections;
    std::vector<double> ms;
    const Clock::time_point batch = Clock::now();
    for (const Pair& p : pairs) {
      const Clock::time_point t0 = Clock::now();
      detections.push_back(nodePair(left, right, p, settings));
      ms.push_back(msSince(t0));
    }
    f.busy_ms += msSince(batch);
    f.cold_ms.push_back(ms.front());
    f.pair_ms.insert(f.pair_ms.end(), ms.begin(), ms.end());
    for (const StereoImageDetection& d : detections) assess(f, d, left_T_target, right_T_target, whole, rig.camera);
    ++i;
  }
  return f;
}

}  // namespace

int run(int argc, char** argv) {
  int views = 20, frames = 10;
  uint64_t seed = 7;
  std::string config;
  po::options_description desc(
      "handeye_bench_detection: the target_detector node's time per stereo pair and its pose errors, for the\n"
      "chessboard (config/targets/chessboard_9x6_8mm.yaml) and the AprilTag grid (apriltag_grid_4x3_12mm.yaml) at\n"
      "640x480, 720x486 and 1920x1080. Renders VIEWS views of the board per case (0.1-0.3 m, up to 50 deg oblique,\n"
      "blur 1 px at 640 wide) for a stereo pair 5 mm apart, each held for FRAMES pairs at 30 Hz with fresh image "
      "noise\n"
      "(2 grey levels), then times the node's code on each pair: both image messages detected at once on two threads\n"
      "(each camera tracking its board from its previous image), the stereo check and the detection messages.\n"
      "Rendering is not timed. Columns: pairs with both poses ok; corners per image; the median and 95th percentile\n"
      "time per pair (ms); cold_ms: the median of each view's first pair (the board elsewhere in the previous one);\n"
      "pairs_s: the sustained rate, pairs per second back to back; the pose errors of every image's detection\n"
      "(median, 95th percentile, largest; mm and deg); tracked: images whose board was found in the tracked\n"
      "region; track_px: the largest corner difference between those and the whole image's search of the same\n"
      "image. The load average is printed before and after: the machine must be quiet for the times to mean much.\n\n"
      "Options");
  desc.add_options()("help,h", "print this help and exit")("views,n", po::value(&views)->default_value(views),
                                                           "views per case")(
      "frames", po::value(&frames)->default_value(frames), "stereo pairs per view (30 Hz)")(
      "seed", po::value(&seed)->default_value(seed), "view and noise seed")(
      "config", po::value(&config),
      "detector settings (the `detection:` block of a file like config/target_detector.yaml)");
  po::variables_map vm;
  if (const auto code = tools::parseCommandLine(argc, argv, "handeye_bench_detection", desc, vm)) return *code;
  if (views < 1 || frames < 1) return tools::usageError("handeye_bench_detection", "--views and --frames: at least 1");
  DetectorOptions options;
  try {
    if (!config.empty()) options = loadDetectorOptions(config);
  } catch (const std::exception& e) {
    std::cerr << "handeye_bench_detection: " << tools::oneLine(e.what()) << "\n";
    return 1;
  }
  std::printf("load average (1, 5, 15 min) before: %s\n", loadAverage().c_str());
  std::printf("%-13s %-9s %9s %7s %9s %7s %7s %7s %21s %22s %9s %8s\n", "target", "image", "pairs", "corners",
              "median_ms", "p95_ms", "cold_ms", "pairs_s", "err_mm med/p95/max", "err_deg med/p95/max", "tracked",
              "track_px");
  for (const Target& target : benchTargets()) {
    for (const auto& [w, h] : {std::pair<int, int>{640, 480}, {720, 486}, {1920, 1080}}) {
      const Figures f = benchCase(target, w, h, views, frames, seed, options);
      char size[16];
      std::snprintf(size, sizeof(size), "%dx%d", w, h);
      std::printf("%-13s %-9s %4d/%-4d %7.1f %9.1f %7.1f %7.1f %7.1f %6.3f/%.3f/%.3f %7.4f/%.4f/%.4f %4d/%-4d %8.4f\n",
                  toString(target.type).c_str(), size, f.pairs_ok, f.pairs,
                  f.error_mm.empty() ? 0.0 : double(f.corners) / f.error_mm.size(), quantile(f.pair_ms, 0.5),
                  quantile(f.pair_ms, 0.95), quantile(f.cold_ms, 0.5), 1000.0 * f.pairs / f.busy_ms,
                  quantile(f.error_mm, 0.5), quantile(f.error_mm, 0.95), quantile(f.error_mm, 1.0),
                  quantile(f.error_deg, 0.5), quantile(f.error_deg, 0.95), quantile(f.error_deg, 1.0), f.tracked,
                  2 * f.pairs, f.track_diff_px);
      std::fflush(stdout);
    }
  }
  std::printf("load average (1, 5, 15 min) after: %s\n", loadAverage().c_str());
  return 0;
}

int main(int argc, char** argv) {
  return tools::runMain("handeye_bench_detection", [&] { return run(argc, argv); });
}
