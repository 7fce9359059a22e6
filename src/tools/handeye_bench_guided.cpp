// handeye_bench_guided: guided collection (the next-best pose) against random poses and easy_handeye's pattern on the
// simulated ECM of a simulator profile (bench/guided_bench.h); a measurement for docs/benchmarks.md, not a test.
#include <yaml-cpp/yaml.h>

#include <boost/program_options.hpp>
#include <filesystem>
#include <iostream>

#include "handeye_ata/bench/guided_bench.h"
#include "handeye_ata/core/error.h"
#include "handeye_ata/core/se3.h"
#include "handeye_ata/core/yaml_util.h"
#include "handeye_ata/detection/view_model.h"
#include "handeye_ata/ros/camera_models.h"
#include "handeye_ata/ros/conversions.h"

namespace po = boost::program_options;
namespace fs = std::filesystem;
using namespace handeye_ata;

namespace {

YAML::Node key(const YAML::Node& node, const std::string& path, const std::string& source) {
  YAML::Node n = YAML::Clone(node);
  std::string rest = path;
  while (!rest.empty()) {
    const size_t dot = rest.find('.');
    const std::string k = rest.substr(0, dot);
    if (!n.IsMap() || !n[k]) throw HandEyeError(source + ": " + path + ": missing");
    n = n[k];
    rest = dot == std::string::npos ? "" : rest.substr(dot + 1);
  }
  return n;
}

double number(const YAML::Node& root, const std::string& path, const std::string& source) {
  return yamlDouble(key(root, path, source), source + ": " + path);
}

CameraModel camera(const std::string& path) { return coreCameraModel(fromCameraInfo(readCameraFile(path), path)); }

// The simulator's target pose (handeye_ata.simulation.session.Session.target_pose): z turned onto the normal, then the
// tilt about base x and the yaw about the normal; the printed pattern's centre at position_mm.
Eigen::Isometry3d targetPose(const YAML::Node& root, const std::string& source, const Eigen::Vector3d& centre) {
  const Eigen::Vector3d normal =
      yamlVector<3>(key(root, "target.normal", source), source + ": target.normal").normalized();
  const Eigen::Matrix3d R0 = Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(), normal).toRotationMatrix();
  const Eigen::Matrix3d R =
      Eigen::AngleAxisd(number(root, "target.tilt_deg", source) * kDegToRad, Eigen::Vector3d::UnitX()) * R0 *
      Eigen::AngleAxisd(number(root, "target.yaw_deg", source) * kDegToRad, Eigen::Vector3d::UnitZ());
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = R;
  T.translation() = yamlVector<3>(key(root, "target.position_mm", source), source) / 1000.0 - R * centre;
  return T;
}

// The scene of a simulator profile (robot.model ecm): joint ranges and errors, the truth, the cameras and the target;
// the view limits into the advisor's options.
GuidedScene sceneFromProfile(const std::string& profile, GuidedBenchOptions* o) {
  const YAML::Node root = loadYamlMapping(readTextFile(profile), profile);
  const fs::path package = fs::absolute(profile).parent_path().parent_path().parent_path();
  auto file = [&](const std::string& path) {
    const std::string p = key(root, path, profile).as<std::string>();
    return fs::path(p).is_absolute() ? p : (package / p).string();
  };
  if (key(root, "robot.model", profile).as<std::string>() != "ecm")
    throw HandEyeError(profile + ": robot.model: ecm expected");
  GuidedScene scene;
  const double yaw = number(root, "robot.yaw_deg", profile) * kDegToRad;
  const double pitch = number(root, "robot.pitch_deg", profile) * kDegToRad;
  const Eigen::Vector2d insertion = yamlVector<2>(key(root, "robot.insertion_mm", profile), profile) / 1000.0;
  const double roll = number(root, "robot.roll_deg", profile) * kDegToRad;
  scene.limits.lower = Vector4d(-yaw, -pitch, insertion(0), -roll);
  scene.limits.upper = Vector4d(yaw, pitch, insertion(1), roll);
  scene.start = 0.5 * (scene.limits.lower + scene.limits.upper);
  const Vector4d e = yamlVector<4>(key(root, "robot.joint_error", profile), profile);
  scene.joint_error = Vector4d(e(0) * kDegToRad, e(1) * kDegToRad, e(2) / 1000.0, e(3) * kDegToRad);
  scene.parent_T_camera = parsePose(key(root, "hand_eye", profile), profile + ": hand_eye");
  scene.left_T_right = parsePose(key(root, "camera.left_T_right", profile), profile + ": camera.left_T_right");
  scene.left = camera(file("camera.left_file"));
  if (!key(root, "camera.right_file", profile).as<std::string>().empty())
    scene.right = camera(file("camera.right_file"));
  scene.target = targetOutline(loadTarget(file("target.file")));
  scene.base_T_target = targetPose(root, profile, scene.target.centre);
  o->next.view.margin_px = number(root, "camera.margin_px", profile);
  o->next.view.max_obliquity_deg = number(root, "camera.max_obliquity_deg", profile);
  return scene;
}

}  // namespace

int main(int argc, char** argv) {
  std::string out_dir = ".", profile, criterion = "a_optimal";
  GuidedBenchOptions o;
  double camera_rotation_deg = GuidedScene().camera_noise_rotation_deg;
  double camera_translation_mm = 1000.0 * GuidedScene().camera_noise_translation_m;
  double pose_rotation_deg = 0.0, pose_translation_mm = 0.0;
  bool validation = false;
  po::options_description desc(
      "handeye_bench_guided: guided poses (the next-best pose) against random poses and easy_handeye's 17-pose\n"
      "pattern adapted to the RCM, on the simulated ECM of a simulator profile; writes guided_trials.csv and\n"
      "guided_summary.md into --out-dir (docs/benchmarks.md)");
  desc.add_options()("help,h", "this help")("profile", po::value(&profile)->required(),
                                            "simulator profile with robot.model ecm (config/simulation/ecm.yaml)")(
      "out-dir", po::value(&out_dir)->default_value(out_dir), "output directory")(
      "seeds", po::value(&o.seeds)->default_value(o.seeds), "seeds (trials per strategy)")(
      "first-seed", po::value(&o.first_seed)->default_value(o.first_seed), "the first seed")(
      "max-poses", po::value(&o.max_poses)->default_value(o.max_poses), "poses per trial (guided and random)")(
      "candidates", po::value(&o.candidates)->default_value(o.candidates), "candidates per suggestion")(
      "criterion", po::value(&criterion)->default_value(criterion), "a_optimal | d_optimal | balanced")(
      "workspace-poses", po::value(&o.workspace_poses)->default_value(o.workspace_poses),
      "> 0: a fixed workspace of this many poses in view per seed, for guided and random")(
      "systematic", po::bool_switch(&o.systematic),
      "each visit of a workspace pose repeats its first visit's errors (needs --workspace-poses)")(
      "revisit-correlation", po::value(&o.next.revisit_correlation)->default_value(o.next.revisit_correlation),
      "the advisor's next_pose.revisit_correlation (0..1)")(
      "camera-noise-rotation-deg", po::value(&camera_rotation_deg)->default_value(camera_rotation_deg),
      "1-sigma of each camera pose's rotation per axis, deg")(
      "camera-noise-translation-mm", po::value(&camera_translation_mm)->default_value(camera_translation_mm),
      "1-sigma of each camera pose's translation per axis, mm")(
      "pose-error-rotation-deg", po::value(&pose_rotation_deg)->default_value(0.0),
      "1-sigma per pose and axis of an error of the reported effector pose in its own frame, on top of the "
      "profile's joint errors, deg")("pose-error-translation-mm", po::value(&pose_translation_mm)->default_value(0.0),
                                     "likewise in translation, mm")(
      "validation", po::bool_switch(&validation),
      "calibrate with the Eq. 30 checks on (validation.enabled, as the node does; off by default here for speed)");
  po::variables_map vm;
  try {
    po::store(po::parse_command_line(argc, argv, desc), vm);
    if (vm.count("help")) {
      std::cout << desc << "\n";
      return 0;
    }
    po::notify(vm);
  } catch (const po::error& e) {
    std::cerr << "handeye_bench_guided: " << e.what() << " (--help lists the options)\n";
    return 2;
  }
  try {
    o.next.criterion = parseDesignCriterion(criterion);
    if (o.seeds < 1 || o.max_poses < 3 || o.candidates < 1)
      throw HandEyeError("--seeds, --max-poses (>= 3), --candidates: too small");
    if (o.systematic && o.workspace_poses <= 0) throw HandEyeError("--systematic needs --workspace-poses");
    GuidedScene scene = sceneFromProfile(profile, &o);
    if (!(camera_rotation_deg >= 0.0) || !(camera_translation_mm >= 0.0) || !(pose_rotation_deg >= 0.0) ||
        !(pose_translation_mm >= 0.0)) {
      throw HandEyeError(
          "--camera-noise-rotation-deg, --camera-noise-translation-mm, --pose-error-rotation-deg, "
          "--pose-error-translation-mm: must be 0 or more");
    }
    scene.camera_noise_rotation_deg = camera_rotation_deg;
    scene.camera_noise_translation_m = camera_translation_mm / 1000.0;
    scene.pose_error_rotation_rad = pose_rotation_deg * kDegToRad;
    scene.pose_error_translation_m = pose_translation_mm / 1000.0;
    // The nominal mount: the camera turned 90 deg about the shaft (config/demo_auto.yaml's prior_hand_eye).
    scene.prior_guess = makePose(Eigen::Vector3d(0.0, 0.0, M_PI / 2), Eigen::Vector3d::Zero());
    o.next.prior_rotation_deg = 2.0;  // and how far it may be off (config/demo_auto.yaml)
    o.next.prior_translation_mm = 5.0;
    o.calibration.validation.enabled = validation;
    // The same revisit model in the calibration's covariance as in the advisor's scoring.
    o.calibration.revisits.correlation = o.next.revisit_correlation;
    o.calibration.revisits.repeat_rotation_deg = o.next.repeat_rotation_deg;
    o.calibration.revisits.repeat_translation_mm = o.next.repeat_translation_mm;
    fs::create_directories(out_dir);
    runGuidedBench(scene, o, out_dir);
  } catch (const std::exception& e) {
    std::cerr << "handeye_bench_guided: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
