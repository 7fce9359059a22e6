// detect_target: the target's pose in still images, offline (no ROS master), with the same detector the
// target_detector node runs. Prints a YAML list, one entry per image in order (detection/detection_io.h); with
// --poses, also writes the samples file of the images and their robot poses (io/image_poses.h).
#include <unistd.h>

#include <boost/program_options.hpp>
#include <filesystem>
#include <iostream>
#include <opencv2/core/utils/logger.hpp>
#include <opencv2/imgcodecs.hpp>
#include <string>
#include <vector>

#include "command_line.h"
#include "handeye_ata/core/error.h"
#include "handeye_ata/core/yaml_util.h"
#include "handeye_ata/detection/camera_model.h"
#include "handeye_ata/detection/detection_io.h"
#include "handeye_ata/detection/detector.h"
#include "handeye_ata/detection/overlay.h"
#include "handeye_ata/io/image_poses.h"
#include "handeye_ata/io/yaml_io.h"
#include "handeye_ata/ros/camera_models.h"

namespace po = boost::program_options;
using namespace handeye_ata;

int run(int argc, char** argv) {
  std::string camera_path, target_path, config_path, debug_dir, poses_path, samples_out;
  bool verbose = false;
  std::vector<std::string> images;
  po::options_description desc(
      "detect_target: pose of a calibration target in still images.\n"
      "Usage: detect_target --camera CAMERA.yaml --target TARGET.yaml [options] IMAGE...\n"
      "       detect_target --camera CAMERA.yaml --target TARGET.yaml --poses POSES.yaml --samples-out SAMPLES.yaml\n"
      "Prints a YAML list with one entry per image, in order:\n"
      "  - {image: PATH, ok: true, pose: {translation: [x, y, z], rotation: [qx, qy, qz, qw]}, rms_px: R, corners: N}\n"
      "  - {image: PATH, ok: false, reason: TEXT}\n"
      "pose = pose of the target in the camera optical frame (metres), as a samples file's `camera` field.\n"
      "With --poses (images with the robot pose of each: setup, frames, samples: [{image, robot}], image paths\n"
      "relative to that file) the images are those of the file, and --samples-out gets the samples file for\n"
      "handeye_calibrate: per detected image its robot pose, the target pose, its covariance and the corners,\n"
      "with the target's points and the camera model (images without the target are left out).\n"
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
    ("debug-dir", po::value(&debug_dir), "also write each image with corners and axes drawn to DIR/NAME_detection.png")
    ("poses", po::value(&poses_path), "image poses file: the images and the robot pose of each (replaces IMAGE...)")
    ("samples-out", po::value(&samples_out), "with --poses: write the samples file here")
    ("verbose", po::bool_switch(&verbose), "let the image libraries (OpenCV, libpng) print their warnings");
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
  if (poses_path.empty() != samples_out.empty()) {
    return tools::usageError("detect_target", "--poses and --samples-out go together");
  }
  if (!poses_path.empty() && !images.empty()) return tools::usageError("detect_target", "--poses replaces IMAGE...");
  if (images.empty() && poses_path.empty()) return tools::usageError("detect_target", "no IMAGE given");
  PinholeCamera camera;
  Target target;
  DetectorOptions options;
  ImagePoses poses;
  try {
    if (!poses_path.empty()) {
      poses = loadImagePoses(poses_path);
      for (const auto& p : poses.images) images.push_back(p.image);
      if (images.empty()) throw HandEyeError(poses_path + ": samples: no image listed");
    }
    target = loadTarget(target_path);
    camera = loadPinholeCamera(camera_path, vm["rectified"].as<bool>());
    if (!config_path.empty()) options = loadDetectorOptions(config_path);
    if (!debug_dir.empty()) std::filesystem::create_directories(debug_dir);
  } catch (const std::exception& e) {
    std::cerr << "detect_target: " << tools::oneLine(e.what()) << "\n";
    return 1;
  }

  const TargetDetector detector(target, options);
  if (!verbose) cv::utils::logging::setLogLevel(cv::utils::logging::LOG_LEVEL_SILENT);
  int unreadable = 0;
  SampleSet set;
  set.setup = poses.setup;
  set.frames = poses.frames;
  for (const auto& p : allTargetPoints(target)) set.target_points.emplace_back(p.x, p.y, p.z);
  // Every image gets its entry, whatever happens to it.
  for (size_t i = 0; i < images.size(); ++i) {
    const std::string& path = images[i];
    try {
      checkInputFile(path, kMaxImageFileBytes);  // never blocks on a named pipe, never reads a device
      cv::Mat image;
      {
        // libpng and libjpeg print their warnings on stderr themselves; the entry says what matters.
        const tools::QuietStderr quiet(!verbose);
        image = cv::imread(path, cv::IMREAD_GRAYSCALE);
      }
      if (image.empty()) {
        std::cout << failureEntry(path, "cannot decode the image") << std::flush;
        ++unreadable;
        continue;
      }
      const Detection d = detector.detect(image, camera);
      std::cout << detectionEntry(path, d) << std::flush;
      if (!poses_path.empty() && d.ok()) {
        CameraModel model;
        Sample sample = sampleFromDetection(d, camera, target, &model);
        sample.base_T_effector = poses.images[i].base_T_effector;
        set.camera_info = model;
        set.samples.push_back(sample);
      }
      if (!debug_dir.empty()) {
        const std::string name = std::filesystem::path(path).stem().string() + "_detection.png";
        cv::imwrite((std::filesystem::path(debug_dir) / name).string(), drawDetection(image, d, camera, target));
      }
    } catch (const std::exception& e) {  // HandEyeError (wrong size, 16-bit) or anything OpenCV refuses
      std::cout << failureEntry(path, tools::oneLine(e.what())) << std::flush;
      ++unreadable;
    }
  }
  if (!samples_out.empty()) {
    try {
      saveSamples(samples_out, set);
      std::cerr << "detect_target: " << set.samples.size() << " samples of " << images.size() << " images written to "
                << samples_out << "\n";
    } catch (const HandEyeError& e) {
      std::cerr << "detect_target: " << e.what() << "\n";
      return 1;
    }
  }
  if (unreadable > 0) {
    std::cerr << "detect_target: " << unreadable << " of " << images.size()
              << " images could not be used (see their reason)\n";
    return 1;
  }
  return 0;
}

int main(int argc, char** argv) {
  return tools::runMain("detect_target", [&] { return run(argc, argv); });
}
