// handeye_synth: write a synthetic samples file by the paper's protocol (Eqs. 25-26) and its ground truth.
#include <boost/program_options.hpp>
#include <cmath>
#include <iostream>
#include <sstream>
#include <string>

#include "command_line.h"
#include "handeye_ata/core/error.h"
#include "handeye_ata/core/synthetic.h"
#include "handeye_ata/io/yaml_io.h"
#include "handeye_ata/pipeline/calibration.h"

namespace po = boost::program_options;
using namespace handeye_ata;

namespace {

constexpr const char* kProgram = "handeye_synth";

// A flag's value within [lo, hi] (finite); "--FLAG: must be in [lo, hi], got V" otherwise.
void checkRange(const char* flag, double value, double lo, double hi) {
  if (std::isfinite(value) && value >= lo && value <= hi) return;
  std::ostringstream s;
  s << "--" << flag << ": must be in [" << lo << ", " << hi << "], got " << value;
  throw HandEyeError(s.str());
}

int run(int argc, char** argv) {
  SyntheticOptions o;
  std::string out_path, truth_path, setup = "eye_in_hand";
  double motion_translation_mm = 10.0, robot_noise_mm = 0.0, camera_noise_mm = 0.0, stereo_noise_mm = 0.0;
  po::options_description desc(
      "handeye_synth: synthetic hand-eye samples by the paper's protocol (Eqs. 25-26), seeded.\n"
      "Usage: handeye_synth --out SAMPLES.yaml [--truth TRUTH.yaml] [options]\n\nOptions");
  // clang-format off
  desc.add_options()
    ("help,h", "print this help and exit")
    ("out,o", po::value(&out_path), "samples file to write (required)")
    ("truth,t", po::value(&truth_path), "write the ground truth here, as a result file (method: ground_truth)")
    ("setup", po::value(&setup)->default_value(setup), "eye_in_hand|eye_on_base")
    ("poses,n", po::value(&o.num_poses)->default_value(o.num_poses), "number of poses")
    ("motion-rotation-deg", po::value(&o.motion_rotation_deg)->default_value(o.motion_rotation_deg),
     "robot pose rotation spread: std per rotation-vector axis (deg)")
    ("motion-translation-mm", po::value(&motion_translation_mm)->default_value(motion_translation_mm),
     "robot pose translation spread: std per axis (mm)")
    ("robot-noise-deg", po::value(&o.robot_noise_rotation_deg)->default_value(0.0), "robot rotation noise (deg)")
    ("robot-noise-mm", po::value(&robot_noise_mm)->default_value(0.0), "robot translation noise (mm)")
    ("camera-noise-deg", po::value(&o.camera_noise_rotation_deg)->default_value(0.0), "camera rotation noise (deg)")
    ("camera-noise-mm", po::value(&camera_noise_mm)->default_value(0.0), "camera translation noise (mm)")
    ("stereo", po::bool_switch(&o.stereo), "also write right-camera poses and the stereo extrinsic")
    ("stereo-noise-deg", po::value(&o.stereo_noise_rotation_deg)->default_value(0.0), "stereo extrinsic rotation noise (deg)")
    ("stereo-noise-mm", po::value(&stereo_noise_mm)->default_value(0.0), "stereo extrinsic translation noise (mm)")
    ("corrupt", po::value(&o.corrupted)->default_value(0),
     "give this many samples a wrong robot pose (outliers; their indices are printed)")
    ("pixels", po::bool_switch(&o.pixels),
     "also write a camera model, an 8x6 target grid (20 mm) and each sample's projected corners")
    ("seed", po::value(&o.seed)->default_value(o.seed), "random seed");
  // clang-format on
  po::variables_map vm;
  if (const auto code = tools::parseCommandLine(argc, argv, kProgram, desc, vm)) return *code;
  if (out_path.empty()) return tools::usageError(kProgram, "--out FILE is required");
  try {
    // Noise beyond these is no longer a pose error of a robot or camera; spreads beyond them leave the workspace.
    checkRange("poses", o.num_poses, 3, 1e6);
    checkRange("motion-rotation-deg", o.motion_rotation_deg, 0, 180);
    checkRange("motion-translation-mm", motion_translation_mm, 0, 1e5);
    checkRange("robot-noise-deg", o.robot_noise_rotation_deg, 0, 90);
    checkRange("robot-noise-mm", robot_noise_mm, 0, 1e4);
    checkRange("camera-noise-deg", o.camera_noise_rotation_deg, 0, 90);
    checkRange("camera-noise-mm", camera_noise_mm, 0, 1e4);
    checkRange("stereo-noise-deg", o.stereo_noise_rotation_deg, 0, 90);
    checkRange("stereo-noise-mm", stereo_noise_mm, 0, 1e4);
    checkRange("corrupt", o.corrupted, 0, o.num_poses);
    try {
      o.setup = parseSetup(setup);
    } catch (const HandEyeError& e) {
      throw HandEyeError(std::string("--setup: ") + e.what());
    }
  } catch (const HandEyeError& e) {
    return tools::usageError(kProgram, e.what());
  }
  o.motion_translation_m = motion_translation_mm / 1000.0;
  o.robot_noise_translation_m = robot_noise_mm / 1000.0;
  o.camera_noise_translation_m = camera_noise_mm / 1000.0;
  o.stereo_noise_translation_m = stereo_noise_mm / 1000.0;
  SyntheticData d = generateSynthetic(o);
  try {
    validateSamples(d.samples);  // what is written must read back
  } catch (const HandEyeError& e) {
    // The settings, not a file, made these samples: say which ones can.
    throw HandEyeError(std::string(e.what()) +
                       ": the motion and noise settings (--motion-rotation-deg, "
                       "--motion-translation-mm, --*-noise-*) move the target out of view of the --pixels camera");
  }
  d.samples.frames.robot_base = "base";
  d.samples.frames.robot_effector = "effector";
  d.samples.frames.camera = "camera_left";
  d.samples.frames.camera_right = "camera_right";
  saveSamples(out_path, d.samples);
  std::cout << "wrote " << d.samples.samples.size() << " samples to " << out_path << "\n";
  if (!d.corrupted.empty()) {
    std::cout << "samples with a wrong robot pose:";
    for (int i : d.corrupted) std::cout << " " << i;
    std::cout << "\n";
  }
  if (!truth_path.empty()) {
    CalibrationResult truth;
    truth.setup = o.setup;
    truth.parent_frame = parentFrame(d.samples);
    truth.child_frame = d.samples.frames.camera;
    truth.anchor_frame = o.setup == Setup::EyeInHand ? d.samples.frames.robot_base : d.samples.frames.robot_effector;
    truth.parent_T_camera = d.parent_T_camera;
    truth.anchor_T_target = d.anchor_T_target;
    truth.method = "ground_truth";
    truth.stereo = o.stereo;
    truth.samples_used = o.num_poses;
    if (o.stereo) {
      truth.child_frame_right = d.samples.frames.camera_right;
      truth.left_T_right = d.left_T_right;
      truth.stereo_extrinsic_source = "ground truth";
      truth.parent_T_camera_right = d.parent_T_camera * d.left_T_right;
    }
    saveResult(truth_path, truth);
    std::cout << "wrote the ground truth to " << truth_path << "\n";
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  return tools::runMain(kProgram, [&] { return run(argc, argv); });
}
