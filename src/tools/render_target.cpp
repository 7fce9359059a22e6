// render_target: synthetic camera images of a target from known poses (for simulators and tests), through
// the camera model with its lens distortion, plus blur and noise (detection/render.h).
#include <yaml-cpp/yaml.h>

#include <boost/program_options.hpp>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <opencv2/imgcodecs.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "command_line.h"
#include "handeye_ata/core/error.h"
#include "handeye_ata/core/se3.h"
#include "handeye_ata/core/yaml_util.h"
#include "handeye_ata/detection/camera_model.h"
#include "handeye_ata/detection/render.h"
#include "handeye_ata/io/yaml_io.h"
#include "handeye_ata/ros/camera_models.h"

namespace po = boost::program_options;
using namespace handeye_ata;

namespace {

Eigen::Isometry3d parsePoseText(const std::string& text) {
  std::string t = text;
  for (char& c : t)
    if (c == ',') c = ' ';
  std::istringstream in(t);
  double v[7];
  for (double& x : v)
    if (!(in >> x)) throw HandEyeError("--pose: expected 7 numbers \"x y z qx qy qz qw\"");
  std::string rest;
  if (in >> rest) throw HandEyeError("--pose: expected 7 numbers \"x y z qx qy qz qw\"");
  const Eigen::Quaterniond q(v[6], v[3], v[4], v[5]);
  if (std::abs(q.norm() - 1.0) > kQuaternionNormTolerance) throw HandEyeError("--pose: quaternion norm is not 1");
  return makePose(q, Eigen::Vector3d(v[0], v[1], v[2]));
}

std::vector<Eigen::Isometry3d> loadPoses(const std::string& path) {
  YAML::Node root = loadYaml(readTextFile(path, kMaxDataFileBytes), path);
  if (root.IsMap() && root["poses"]) root = root["poses"];
  if (!root.IsSequence()) throw HandEyeError(path + ": expected a list of {translation, rotation} (or poses: [...])");
  std::vector<Eigen::Isometry3d> poses;
  for (size_t i = 0; i < root.size(); ++i) {
    try {
      poses.push_back(parsePose(root[i], "poses[" + std::to_string(i) + "]"));
    } catch (const HandEyeError& e) {
      throw HandEyeError(path + ": " + e.what());
    }
  }
  return poses;
}

}  // namespace

int run(int argc, char** argv) {
  std::string camera_path, target_path, pose_text, poses_path, out, out_dir;
  RenderOptions ro;
  uint64_t seed = 1;
  po::options_description desc(
      "render_target: synthetic images of a target seen from known poses.\n"
      "Usage: render_target --camera CAMERA.yaml --target TARGET.yaml --pose \"x y z qx qy qz qw\" --out IMAGE.png\n"
      "       render_target --camera CAMERA.yaml --target TARGET.yaml --poses POSES.yaml --out-dir DIR\n"
      "A pose is camera_T_target: the target's pose in the camera optical frame, metres, quaternion\n"
      "[qx, qy, qz, qw]. POSES.yaml is a list of {translation: [x, y, z], rotation: [qx, qy, qz, qw]} (or a\n"
      "mapping with such a list under `poses`); image i goes to DIR/image_NNNN.png and its path is printed.\n"
      "Images are 8-bit mono PNG of the camera calibration's size.\n\nOptions");
  // clang-format off
  desc.add_options()
    ("help,h", "print this help and exit")
    ("camera,c", po::value(&camera_path), "camera calibration in ROS camera_calibration YAML (required)")
    ("target,t", po::value(&target_path), "target description, config/targets/*.yaml (required)")
    ("rectified", po::bool_switch(), "render the rectified image (projection matrix P, no distortion)")
    ("pose", po::value(&pose_text), "one pose: \"x y z qx qy qz qw\" (with --out)")
    ("out,o", po::value(&out), "output image for --pose")
    ("poses", po::value(&poses_path), "a YAML file of poses (with --out-dir)")
    ("out-dir", po::value(&out_dir), "output directory for --poses")
    ("noise", po::value(&ro.noise_sigma)->default_value(ro.noise_sigma), "Gaussian intensity noise sigma (grey levels)")
    ("blur", po::value(&ro.blur_sigma_px)->default_value(ro.blur_sigma_px), "Gaussian blur sigma (px)")
    ("supersample", po::value(&ro.supersample)->default_value(ro.supersample), "rays per pixel along each axis")
    ("white", po::value(&ro.white)->default_value(ro.white), "grey level of the paper")
    ("black", po::value(&ro.black)->default_value(ro.black), "grey level of the ink")
    ("background", po::value(&ro.background)->default_value(ro.background), "grey level around the board")
    ("seed", po::value(&seed)->default_value(seed), "noise seed (image i of --poses uses seed + i)");
  // clang-format on
  po::variables_map vm;
  if (const auto code = tools::parseCommandLine(argc, argv, "render_target", desc, vm)) return *code;
  const bool single = !pose_text.empty() && !out.empty() && poses_path.empty() && out_dir.empty();
  const bool many = pose_text.empty() && out.empty() && !poses_path.empty() && !out_dir.empty();
  if (camera_path.empty() || target_path.empty() || (!single && !many)) {
    return tools::usageError("render_target",
                             "give --camera, --target and either --pose with --out or --poses with --out-dir");
  }
  try {
    const Target target = loadTarget(target_path);
    const PinholeCamera camera = loadPinholeCamera(camera_path, vm["rectified"].as<bool>());
    const std::vector<Eigen::Isometry3d> poses =
        single ? std::vector<Eigen::Isometry3d>{parsePoseText(pose_text)} : loadPoses(poses_path);
    const TargetRenderer renderer(target, ro);
    if (many) std::filesystem::create_directories(out_dir);
    for (size_t i = 0; i < poses.size(); ++i) {
      char name[32];
      std::snprintf(name, sizeof(name), "image_%04zu.png", i);
      const std::string path = single ? out : (std::filesystem::path(out_dir) / name).string();
      const cv::Mat image = renderer.render(camera, poses[i], seed + i);
      // Written beside the destination and renamed, so that a reader never sees half an image.
      const std::string tmp = path + ".tmp.png";
      if (!cv::imwrite(tmp, image)) throw HandEyeError(path + ": cannot write the image");
      std::filesystem::rename(tmp, path);
      std::printf("%s\n", path.c_str());
    }
  } catch (const std::exception& e) {
    std::cerr << "render_target: " << tools::oneLine(e.what()) << "\n";
    return 1;
  }
  return 0;
}

int main(int argc, char** argv) {
  return tools::runMain("render_target", [&] { return run(argc, argv); });
}
