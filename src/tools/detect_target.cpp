// detect_target: the target's pose in still images, offline (no ROS master), with the same detector the
// target_detector node runs. Prints a YAML list, one entry per image in order (detection/detection_io.h).
#include <unistd.h>

#include <boost/program_options.hpp>
#include <filesystem>
#include <iostream>
#include <opencv2/imgcodecs.hpp>
#include <string>
#include <vector>

#include "command_line.h"
#include "handeye_ata/core/error.h"
#include "handeye_ata/detection/camera_model.h"
#include "handeye_ata/ros/camera_models.h"
#include "handeye_ata/detection/detection_io.h"
#include "handeye_ata/detection/detector.h"

namespace po = boost::program_options;
using namespace handeye_ata;

int main(int argc, char** argv) {
  std::string camera_path, target_path, config_path, debug_dir;
  std::vector<std::string> images;
  po::options_description desc(
      "detect_target: pose of a calibration target in still images.\n"
      "Usage: detect_target --camera CAMERA.yaml --target TARGET.yaml [options] IMAGE...\n"
      "Prints a YAML list with one entry per image, in order:\n"
      "  - {image: PATH, ok: true, pose: {translation: [x, y, z], rotation: [qx, qy, qz, qw]}, rms_px: R, corners: N}\n"
      "  - {image: PATH, ok: false, reason: TEXT}\n"
      "pose = pose of the target in the camera optical frame (metres), as a samples file's `camera` field.\n"
      "Exit status: 0 when every image was read (whether or not the target was found), 1 when a file could\n"
      "not be read or does not fit the camera, 2 on a usage error.\n\nOptions");
  // clang-format off
  desc.add_options()
    ("help,h", "print this help and exit")
    ("camera,c", po::value(&camera_path), "camera calibration in ROS camera_calibration YAML (required)")
    ("target,t", po::value(&target_path), "target description, config/targets/*.yaml (required)")
    ("rectified", po::bool_switch(), "images are rectified: use the projection matrix P and no distortion")
    ("config", po::value(&config_path),
     "detector settings: the `detection:` block of a file like config/target_detector.yaml")
    ("debug-dir", po::value(&debug_dir), "also write each image with corners and axes drawn to DIR/NAME_detection.png");
  // clang-format on
  po::options_description hidden;
  hidden.add_options()("image", po::value(&images));
  po::positional_options_description positional;
  positional.add("image", -1);
  po::variables_map vm;
  if (const auto code = tools::parseCommandLine(argc, argv, "detect_target", desc, vm, &positional, &hidden))
    return *code;
  if (camera_path.empty() || target_path.empty())
    return tools::usageError("detect_target", "--camera and --target are required");
  if (images.empty()) return tools::usageError("detect_target", "no IMAGE given");
  PinholeCamera camera;
  Target target;
  DetectorOptions options;
  try {
    target = loadTarget(target_path);
    camera = loadPinholeCamera(camera_path, vm["rectified"].as<bool>());
    if (!config_path.empty()) options = loadDetectorOptions(config_path);
    for (const auto& image : images) {
      if (access(image.c_str(), R_OK) != 0) throw HandEyeError(image + ": cannot read the image file");
    }
    if (!debug_dir.empty()) std::filesystem::create_directories(debug_dir);
  } catch (const std::exception& e) {
    std::cerr << "detect_target: " << e.what() << "\n";
    return 1;
  }

  const TargetDetector detector(target, options);
  int unreadable = 0;
  for (const auto& path : images) {
    const cv::Mat image = cv::imread(path, cv::IMREAD_GRAYSCALE);
    if (image.empty()) {
      std::cout << failureEntry(path, "cannot decode the image") << std::flush;
      ++unreadable;
      continue;
    }
    try {
      const Detection d = detector.detect(image, camera);
      std::cout << detectionEntry(path, d) << std::flush;
      if (!debug_dir.empty()) {
        const std::string name = std::filesystem::path(path).stem().string() + "_detection.png";
        cv::imwrite((std::filesystem::path(debug_dir) / name).string(), drawDetection(image, d, camera, target));
      }
    } catch (const std::exception& e) {  // HandEyeError (wrong size, 16-bit) or anything OpenCV refuses
      std::cout << failureEntry(path, e.what()) << std::flush;
      ++unreadable;
    }
  }
  if (unreadable > 0) {
    std::cerr << "detect_target: " << unreadable << " of " << images.size()
              << " images could not be used (see their reason)\n";
    return 1;
  }
  return 0;
}
