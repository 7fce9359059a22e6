// handeye_bench_detection: detection time per image (corners + PnP) for each target type at 640x480 and
// 1920x1080, on rendered images with a fixed seed. A measurement, not a test (see README, "Target detection").
#include <algorithm>
#include <boost/program_options.hpp>
#include <chrono>
#include <cstdio>
#include <iostream>
#include <random>
#include <string>
#include <vector>

#include "command_line.h"
#include "handeye_ata/core/se3.h"
#include "handeye_ata/detection/detector.h"
#include "handeye_ata/detection/render.h"

namespace po = boost::program_options;
using namespace handeye_ata;

int run(int argc, char** argv) {
  int images = 10;
  uint64_t seed = 7;
  std::string config;
  po::options_description desc(
      "handeye_bench_detection: target detection time per image, for each target type at 640x480 and 1920x1080.\n"
      "Renders IMAGES views per case (0.1-0.3 m, up to 50 deg oblique, blur 1 px, noise 2 grey levels), then\n"
      "times TargetDetector::detect on each (rendering is not timed); also reports the largest pose error.\n"
      "Targets: config/targets/chessboard_9x6_8mm.yaml and apriltag_grid_4x3_12mm.yaml.\n\n"
      "Options");
  desc.add_options()("help,h", "print this help and exit")("images,n", po::value(&images)->default_value(images),
                                                           "views per case")(
      "seed", po::value(&seed)->default_value(seed), "pose and noise seed")(
      "config", po::value(&config),
      "detector settings (the `detection:` block of a file like config/target_detector.yaml)");
  po::variables_map vm;
  if (const auto code = tools::parseCommandLine(argc, argv, "handeye_bench_detection", desc, vm)) return *code;
  DetectorOptions options;
  try {
    if (!config.empty()) options = loadDetectorOptions(config);
  } catch (const std::exception& e) {
    std::cerr << "handeye_bench_detection: " << tools::oneLine(e.what()) << "\n";
    return 1;
  }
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
  std::printf("%-14s %-10s %6s %8s %8s %10s %8s %12s %12s\n", "target", "image", "found", "corners", "mean_ms",
              "median_ms", "max_ms", "max_err_mm", "max_err_deg");
  for (const Target& target : {chessboard, grid}) {
    for (const auto& [w, h] : {std::pair<int, int>{640, 480}, std::pair<int, int>{1920, 1080}}) {
      // Same field of view at both sizes: f = 0.94 x width (56 deg horizontally).
      const double f = 600.0 * w / 640.0;
      const PinholeCamera camera = makePinholeCamera(w, h, f, f, (w - 1) / 2.0, (h - 1) / 2.0, {-0.2, 0.05, 0, 0, 0});
      RenderOptions ro;
      ro.blur_sigma_px = 1.0 * w / 640.0;
      ro.noise_sigma = 2.0;
      ro.supersample = w > 1000 ? 2 : 4;
      const TargetRenderer renderer(target, ro);
      const TargetDetector detector(target, options);
      const Rect e = boardLayout(target).extent;
      const Eigen::Vector3d centre(0.5 * (e.x0 + e.x1), 0.5 * (e.y0 + e.y1), 0.0);
      std::mt19937_64 rng(seed);
      std::uniform_real_distribution<double> u(0.0, 1.0);
      std::vector<double> ms;
      int found = 0, corners = 0;
      double max_mm = 0.0, max_deg = 0.0;
      for (int i = 0; i < images; ++i) {
        const double z = 0.1 + 0.2 * u(rng), tilt = 50.0 * u(rng) * kDegToRad, phi = 2 * M_PI * u(rng);
        Eigen::Isometry3d camera_T_target =
            makePose(Eigen::Vector3d(tilt * std::cos(phi), tilt * std::sin(phi), 0.5 * (u(rng) - 0.5)),
                     Eigen::Vector3d(0.0, 0.0, z));
        camera_T_target.translation() -= camera_T_target.linear() * centre;
        const cv::Mat image = renderer.render(camera, camera_T_target, seed + i);
        const auto t0 = std::chrono::steady_clock::now();
        const Detection d = detector.detect(image, camera);
        ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
        if (d.ok()) {
          ++found;
          corners += d.corners;
          const PoseError e = poseError(d.camera_T_target, camera_T_target);
          max_mm = std::max(max_mm, e.translation * 1000.0);
          max_deg = std::max(max_deg, e.rotation_rad * kRadToDeg);
        }
      }
      std::vector<double> sorted = ms;
      std::sort(sorted.begin(), sorted.end());
      double mean = 0.0;
      for (double m : ms) mean += m / ms.size();
      char size[16];
      std::snprintf(size, sizeof(size), "%dx%d", w, h);
      std::printf("%-14s %-10s %3d/%-3d %8.1f %8.1f %10.1f %8.1f %12.3f %12.4f\n", toString(target.type).c_str(), size,
                  found, images, found ? double(corners) / found : 0.0, mean, sorted[sorted.size() / 2], sorted.back(),
                  max_mm, max_deg);
    }
  }
  return 0;
}

int main(int argc, char** argv) {
  return tools::runMain("handeye_bench_detection", [&] { return run(argc, argv); });
}
