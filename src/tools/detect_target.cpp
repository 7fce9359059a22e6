// detect_target: the target's pose in still images, offline (no ROS master), with the same detector the
// target_detector node runs. Prints a YAML list, one entry per image in order (detection/detection_io.h); with
// --poses, also writes the samples file of the images and their robot poses (io/image_poses.h).
#include <unistd.h>

#include <boost/program_options.hpp>
#include <filesystem>
#include <iostream>
#include <opencv2/core/utils/logger.hpp>
#include <opencv2/imgcodecs.hpp>
#include <optional>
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

namespace {

constexpr const char* kUsage =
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
    "Stereo: with --right-camera every entry of --poses also names its right image (image_right); each pair\n"
    "prints two entries (left, right) and gives a stereo sample when the target is found in both images.\n"
    "Exit status: 0 when every image was read (whether or not the target was found), 1 when a file could\n"
    "not be read or does not fit the camera, 2 on a usage error.\n\nOptions";

// The command line.
struct Arguments {
  std::string camera_path, right_camera_path, target_path, config_path, debug_dir, poses_path, samples_out;
  bool verbose = false;
  std::vector<std::string> images, right_images;  // right_images: stereo, one per image
};

void addOptions(po::options_description* desc, Arguments* a) {
  // clang-format off
  desc->add_options()
    ("help,h", "print this help and exit")
    ("camera,c", po::value(&a->camera_path), "camera calibration in ROS camera_calibration YAML (required)")
    ("right-camera", po::value(&a->right_camera_path),
     "with --poses: the right camera of a stereo pair (its entries' image_right), the same format")
    ("target,t", po::value(&a->target_path), "target description, config/targets/*.yaml (required)")
    ("rectified", po::bool_switch(), "images are rectified: use the projection matrix P and no distortion")
    ("config", po::value(&a->config_path),
     "detector settings: the `detection:` block of a file like config/target_detector.yaml")
    ("debug-dir", po::value(&a->debug_dir), "also write each image with corners and axes drawn to DIR/NAME_detection.png")
    ("poses", po::value(&a->poses_path), "image poses file: the images and the robot pose of each (replaces IMAGE...)")
    ("samples-out", po::value(&a->samples_out), "with --poses: write the samples file here")
    ("verbose", po::bool_switch(&a->verbose), "let the image libraries (OpenCV, libpng) print their warnings");
  // clang-format on
}

// What the options cannot check themselves: the usage error's exit code, or nullopt.
std::optional<int> usageProblem(const Arguments& a) {
  if (a.camera_path.empty() || a.target_path.empty())
    return tools::usageError("detect_target", "--camera and --target are required");
  if (a.poses_path.empty() != a.samples_out.empty()) {
    return tools::usageError("detect_target", "--poses and --samples-out go together");
  }
  if (!a.right_camera_path.empty() && a.poses_path.empty()) {
    return tools::usageError("detect_target", "--right-camera needs --poses (its entries name the right images)");
  }
  if (!a.poses_path.empty() && !a.images.empty())
    return tools::usageError("detect_target", "--poses replaces IMAGE...");
  if (a.images.empty() && a.poses_path.empty()) return tools::usageError("detect_target", "no IMAGE given");
  return std::nullopt;
}

// The files the detection needs.
struct Inputs {
  PinholeCamera camera;
  std::optional<PinholeCamera> right_camera;  // stereo
  Target target;
  DetectorOptions options;
  ImagePoses poses;
};

// Reads the inputs (the images of --poses into a->images) and makes --debug-dir; false, with the message on
// stderr, when one cannot be read.
bool readInputs(bool rectified, Arguments* a, Inputs* in) {
  try {
    if (!a->poses_path.empty()) {
      in->poses = loadImagePoses(a->poses_path);
      for (const auto& p : in->poses.images) a->images.push_back(p.image);
      if (a->images.empty()) throw HandEyeError(a->poses_path + ": samples: no image listed");
      const bool pairs = !in->poses.images.front().image_right.empty();
      if (pairs != !a->right_camera_path.empty()) {
        throw HandEyeError(a->poses_path + (pairs ? ": samples[0].image_right: given, but no --right-camera"
                                                  : ": samples[0].image_right: missing (--right-camera given)"));
      }
      if (pairs)
        for (const auto& p : in->poses.images) a->right_images.push_back(p.image_right);
    }
    if (!a->right_camera_path.empty()) in->right_camera = loadPinholeCamera(a->right_camera_path, rectified);
    in->target = loadTarget(a->target_path);
    in->camera = loadPinholeCamera(a->camera_path, rectified);
    if (!a->config_path.empty()) in->options = loadDetectorOptions(a->config_path);
    if (!a->debug_dir.empty()) std::filesystem::create_directories(a->debug_dir);
  } catch (const std::exception& e) {
    std::cerr << "detect_target: " << tools::oneLine(e.what()) << "\n";
    return false;
  }
  return true;
}

// Detects the target in the image at `path` and prints its entry; with --debug-dir its drawing goes into that folder.
// nullopt (its entry a failure) when the image could not be used.
std::optional<Detection> detectFile(const std::string& path, const Arguments& a, const PinholeCamera& camera,
                                    const Target& target, const TargetDetector& detector) {
  try {
    checkInputFile(path, kMaxImageFileBytes);  // never blocks on a named pipe, never reads a device
    cv::Mat image;
    {
      // libpng and libjpeg print their warnings on stderr themselves; the entry says what matters.
      const tools::QuietStderr quiet(!a.verbose);
      image = cv::imread(path, cv::IMREAD_GRAYSCALE);
    }
    if (image.empty()) {
      std::cout << failureEntry(path, "cannot decode the image") << std::flush;
      return std::nullopt;
    }
    const Detection d = detector.detect(image, camera);
    std::cout << detectionEntry(path, d) << std::flush;
    if (!a.debug_dir.empty()) {
      const std::string name = std::filesystem::path(path).stem().string() + "_detection.png";
      cv::imwrite((std::filesystem::path(a.debug_dir) / name).string(), drawDetection(image, d, camera, target));
    }
    return d;
  } catch (const std::exception& e) {  // HandEyeError (wrong size, 16-bit) or anything OpenCV refuses
    std::cout << failureEntry(path, tools::oneLine(e.what())) << std::flush;
    return std::nullopt;
  }
}

// A stereo sample's right camera: its pose, covariance and corners (in the right camera's samples-file model).
void addRightCamera(const Detection& right, const Inputs& in, Sample* sample, SampleSet* set) {
  CameraModel model;
  Sample r = sampleFromDetection(right, *in.right_camera, in.target, &model);
  sample->camera_right_T_target = r.camera_T_target;
  sample->camera_right_covariance = r.camera_covariance;
  sample->corners_right = std::move(r.corners);
  sample->corner_ids_right = std::move(r.corner_ids);
  set->camera_info_right = model;
}

// Detects the target in image i (and, stereo, its right image) and prints their entries; with --poses a detected
// image's (pair's) sample goes into `set`. False when an image could not be used.
bool detectImage(size_t i, const Arguments& a, const Inputs& in, const TargetDetector& detector, SampleSet* set) {
  const std::optional<Detection> left = detectFile(a.images[i], a, in.camera, in.target, detector);
  std::optional<Detection> right;
  const bool stereo = !a.right_images.empty();
  if (stereo) right = detectFile(a.right_images[i], a, *in.right_camera, in.target, detector);
  if (!left || (stereo && !right)) return false;
  if (a.poses_path.empty() || !left->ok() || (stereo && !right->ok())) return true;
  try {
    CameraModel model;
    Sample sample = sampleFromDetection(*left, in.camera, in.target, &model);
    sample.base_T_effector = in.poses.images[i].base_T_effector;
    if (stereo) addRightCamera(*right, in, &sample, set);
    set->camera_info = model;
    set->samples.push_back(sample);
  } catch (const std::exception& e) {
    std::cerr << "detect_target: " << a.images[i] << ": " << tools::oneLine(e.what()) << "\n";
    return false;
  }
  return true;
}

// --samples-out: the samples of the detected images; false, with the message on stderr, when it cannot be written.
bool writeSamples(const Arguments& a, const SampleSet& set) {
  try {
    saveSamples(a.samples_out, set);
    std::cerr << "detect_target: " << set.samples.size() << " samples of " << a.images.size()
              << (a.right_images.empty() ? " images" : " stereo pairs") << " written to " << a.samples_out << "\n";
  } catch (const HandEyeError& e) {
    std::cerr << "detect_target: " << e.what() << "\n";
    return false;
  }
  return true;
}

}  // namespace

int run(int argc, char** argv) {
  Arguments a;
  po::options_description desc(kUsage);
  addOptions(&desc, &a);
  po::options_description hidden;
  hidden.add_options()("image", po::value(&a.images));
  po::positional_options_description positional;
  positional.add("image", -1);
  po::variables_map vm;
  if (const auto code = tools::parseCommandLine(argc, argv, "detect_target", desc, vm, &positional, &hidden))
    return *code;
  if (const auto code = usageProblem(a)) return *code;
  Inputs in;
  if (!readInputs(vm["rectified"].as<bool>(), &a, &in)) return 1;

  const TargetDetector detector(in.target, in.options);
  if (!a.verbose) cv::utils::logging::setLogLevel(cv::utils::logging::LOG_LEVEL_SILENT);
  int unreadable = 0;
  SampleSet set;
  set.setup = in.poses.setup;
  set.frames = in.poses.frames;
  for (const auto& p : allTargetPoints(in.target)) set.target_points.emplace_back(p.x, p.y, p.z);
  // Every image gets its entry, whatever happens to it.
  for (size_t i = 0; i < a.images.size(); ++i) {
    if (!detectImage(i, a, in, detector, &set)) ++unreadable;
  }
  if (!a.samples_out.empty() && !writeSamples(a, set)) return 1;
  if (unreadable > 0) {
    std::cerr << "detect_target: " << unreadable << " of " << a.images.size()
              << (a.right_images.empty() ? " images" : " stereo pairs") << " could not be used (see their reason)\n";
    return 1;
  }
  return 0;
}

int main(int argc, char** argv) {
  return tools::runMain("detect_target", [&] { return run(argc, argv); });
}
