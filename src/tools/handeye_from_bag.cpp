// handeye_from_bag: the calibration node's pairing and solving straight from a bag file, no ROS master.
#include <yaml-cpp/yaml.h>

#include <boost/program_options.hpp>
#include <cstdio>
#include <iostream>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "command_line.h"
#include "handeye_ata/core/error.h"
#include "handeye_ata/core/se3.h"
#include "handeye_ata/core/yaml_util.h"
#include "handeye_ata/io/node_settings.h"
#include "handeye_ata/io/yaml_io.h"
#include "handeye_ata/pipeline/calibration.h"
#include "handeye_ata/pipeline/time_offset.h"
#include "handeye_ata/ros/bag_collection.h"
#include "quiet_logging.h"

namespace po = boost::program_options;
using namespace handeye_ata;

namespace {

void printStats(const BagCollection& c) {
  const PairingStats& s = c.stats;
  std::printf("bag: %d messages read over %.1f s; %d robot poses, %d camera observations", c.messages_read,
              c.last_time - c.first_time, s.robot_poses, s.observations);
  if (s.right_observations > 0) std::printf(" (+%d right)", s.right_observations);
  std::printf("\n");
  std::printf("pairs: %d valid, %d taken, %d pauses skipped as too close to a sample, %d pauses refused\n",
              s.valid_pairs, s.taken, s.skipped_close, s.pauses_refused);
  std::printf("rejected:");
  for (const Rejection r : allRejections()) std::printf(" %s %d", toString(r).c_str(), s.rejected[static_cast<int>(r)]);
  int robot_rejected = 0;
  for (int v : s.robot_rejected) robot_rejected += v;
  std::printf("; robot poses rejected %d\n", robot_rejected);
  if (c.wrong_type > 0) {
    std::printf("warning: %d messages of the wrong type, the last: %s\n", c.wrong_type, c.wrong_type_problem.c_str());
  }
  for (const std::string& p : c.problems) std::printf("warning: %s\n", p.c_str());
  if (!c.stereo_source.empty()) std::printf("stereo extrinsic from %s\n", c.stereo_source.c_str());
  if (c.images > 0 || c.image_problems > 0) {
    std::printf("images: %d %s, %d with the target accepted, %d without, %d unusable%s%s\n", c.images,
                c.stereo_images ? "stereo pairs" : "images", c.detections_ok, c.detections_failed, c.image_problems,
                c.last_image_problem.empty() ? "" : "; last problem: ", c.last_image_problem.c_str());
  }
}

constexpr const char* kUsage =
    "handeye_from_bag: take the calibration samples from a bag file exactly as the handeye_calibrator node\n"
    "would if the bag were played to it in auto mode, and calibrate them. No ROS master needed.\n"
    "Usage: handeye_from_bag BAG [--params FILE]... [--set KEY=VALUE]... [options]\n\nOptions";

constexpr const char* kEpilogue =
    "The mode is always auto (a bag has no service calls). Topic names are matched as\n"
    "global names. Solver settings: the solver_config and solver keys of the parameters.\n"
    "Time offset: time_offset_s (a number, or auto) shifts the camera stamps; auto starts from the\n"
    "estimate in time_offset_file when one is named (else from 0; no other result file is read), and\n"
    "estimate_time_offset=true estimates it from the whole bag's streams, reports it in the result and,\n"
    "with auto, pairs the bag again at that estimate. The output says where the offset came from.\n"
    "With --images the target_detector node's code runs on the bag's images (and camera_info, or\n"
    "the camera files of --detector-params), with its stereo pairing, and its detections are\n"
    "paired as the node's ~detection messages would be (pose, covariance, corners, camera model).\n";

// The command line.
struct Arguments {
  std::string bag_path, samples_out, result_out, detector_params, target_file;
  std::vector<std::string> param_files, assignments;
  BagImages images;
  bool samples_only = false, verbose = false;
};

void addOptions(po::options_description* desc, Arguments* a) {
  // clang-format off
  desc->add_options()
    ("help,h", "print this help and exit")
    ("bag", po::value(&a->bag_path), "the bag file (also the first positional argument)")
    ("params,p", po::value(&a->param_files),
     "node parameter file (config/handeye_calibrator.yaml format); repeatable, later files win")
    ("set,s", po::value(&a->assignments), "one parameter, KEY=VALUE (e.g. robot_source=topic); applied after --params")
    ("samples-out", po::value(&a->samples_out), "write the samples here (default: BAG with .samples.yaml)")
    ("result-out", po::value(&a->result_out), "write the result here (default: BAG with .result.yaml)")
    ("samples-only", po::bool_switch(&a->samples_only), "take the samples, do not calibrate")
    ("images", po::value(&a->images.image_topic),
     "detect the target in this image topic (the left one for stereo) instead of reading target poses")
    ("right-images", po::value(&a->images.right_image_topic), "stereo: the right image topic")
    ("camera-info", po::value(&a->images.info_topic), "camera_info of --images (default: beside it, e.g. /cam/camera_info)")
    ("right-camera-info", po::value(&a->images.right_info_topic), "camera_info of --right-images (default: beside it)")
    ("detector-params", po::value(&a->detector_params),
     "target_detector parameter file (config/target_detector.yaml format: target_file, detection, stereo_check, ...)")
    ("target", po::value(&a->target_file), "target file (config/targets/*.yaml); overrides target_file of --detector-params")
    ("verbose", po::bool_switch(&a->verbose), "let the libraries (Ceres, glog) print their messages");
  // clang-format on
}

// The node's settings from --params and --set, in auto mode, the time offset resolved (its source printed) and the
// whole bag's streams kept when the offset is to be estimated.
NodeSettings readSettings(const Arguments& a) {
  NodeSettings settings;
  for (const auto& file : a.param_files) {
    settings = parseNodeSettings(readTextFile(file, kMaxSettingsFileBytes), file, settings);
  }
  for (const auto& s : a.assignments) settings = parseNodeSettings(keyValueToYaml(s), "--set " + s, settings);
  settings.pairing.mode = CaptureMode::Auto;
  const std::string auto_offset = resolveTimeOffset(&settings, false);
  if (!auto_offset.empty()) std::printf("%s\n", auto_offset.c_str());
  // The estimate reads the whole bag's streams.
  if (settings.estimate_time_offset) settings.pairing.record_streams_s = std::numeric_limits<double>::infinity();
  return settings;
}

// --images: the topics and the detector's settings into `input`. The usage error's exit code, or nullopt.
std::optional<int> readImageInput(Arguments* a, std::optional<BagImages>* input) {
  BagImages& images = a->images;
  if (!images.image_topic.empty() && a->detector_params.empty() && a->target_file.empty()) {
    return tools::usageError("handeye_from_bag", "--images needs the target: --detector-params FILE or --target FILE");
  }
  if (!images.image_topic.empty()) {
    YAML::Node params = a->detector_params.empty()
                            ? YAML::Node(YAML::NodeType::Map)
                            : loadYamlMapping(readTextFile(a->detector_params), a->detector_params);
    if (!a->target_file.empty()) params["target_file"] = a->target_file;
    images.detector = parseDetectorSettings(params, a->detector_params.empty() ? "--target" : a->detector_params);
    images.detector.stereo = !images.right_image_topic.empty();
    *input = images;
  } else if (!images.right_image_topic.empty() || !a->detector_params.empty() || !a->target_file.empty()) {
    return tools::usageError("handeye_from_bag", "--right-images, --detector-params and --target need --images");
  }
  return std::nullopt;
}

// estimate_time_offset: the offset from the whole bag's streams, printed and into `time_offset`; with time_offset_s
// auto, the bag paired again at the estimate (into `collection`).
void estimateBagTimeOffset(const std::string& bag_path, const std::optional<BagImages>& image_input,
                           NodeSettings* settings, BagCollection* collection,
                           std::optional<TimeOffsetReport>* time_offset) {
  try {
    const TimeOffsetEstimate e = estimateTimeOffset(collection->robot_stream, collection->camera_stream,
                                                    settings->setup, settings->solver, settings->time_offset);
    std::printf("time offset (camera stamp minus robot stamp): %s\n", describe(e).c_str());
    for (const auto& w : e.warnings) std::printf("warning: time offset: %s\n", w.c_str());
    (*time_offset)->estimate = e;
    if (settings->time_offset_auto) {
      settings->pairing.time_offset_s = e.offset_s;
      settings->pairing.record_streams_s = 0.0;
      *collection = collectFromBag(bag_path, *settings, image_input);
      std::printf("paired again at the estimated offset:\n");
      printStats(*collection);
      (*time_offset)->applied_s = e.offset_s;
    }
  } catch (const HandEyeError& e) {
    std::printf("warning: time offset not estimated: %s\n", e.what());
  }
}

// The calibration of the samples, with the time offset report, written to `result_out` and summed up.
void calibrateAndWrite(const BagCollection& collection, const NodeSettings& settings,
                       const std::optional<TimeOffsetReport>& time_offset, const std::string& result_out) {
  CalibrationResult result = calibrate(collection.samples, settings.solver);
  result.time_offset = time_offset;
  saveResultAndCameraInfo(result_out, &result);
  for (const auto* c : {&result.camera, &result.camera_right}) {
    if (*c) std::printf("refined camera model written to %s\n", (*c)->written_to.c_str());
  }
  const Eigen::Vector3d t = result.parent_T_camera.translation();
  const Eigen::Quaterniond q = canonicalQuaternion(result.parent_T_camera.linear());
  std::printf(
      "pose of %s in %s: translation [%.6f, %.6f, %.6f] m, rotation [qx, qy, qz, qw] [%.6f, %.6f, %.6f, %.6f]\n",
      result.child_frame.c_str(), result.parent_frame.c_str(), t.x(), t.y(), t.z(), q.x(), q.y(), q.z(), q.w());
  std::printf("%s + %s refinement, %d samples, residual RMS %.3f deg, %.3f mm; result written to %s\n",
              result.method.c_str(), toString(result.refine).c_str(), result.samples_used, result.rms_rotation_deg,
              result.rms_translation_mm, result_out.c_str());
  if (!result.symmetry.note.empty()) std::printf("symmetric target: %s\n", result.symmetry.note.c_str());
  for (const auto& w : result.diagnostics.warnings) std::printf("warning: %s\n", w.c_str());
}

}  // namespace

int run(int argc, char** argv) {
  Arguments a;
  po::options_description desc(kUsage);
  addOptions(&desc, &a);
  po::positional_options_description positional;
  positional.add("bag", 1);
  po::variables_map vm;
  if (const auto code =
          tools::parseCommandLine(argc, argv, "handeye_from_bag", desc, vm, &positional, nullptr, kEpilogue)) {
    return *code;
  }
  if (a.bag_path.empty()) return tools::usageError("handeye_from_bag", "a BAG file is required");
  const std::string stem = a.bag_path.size() > 4 && a.bag_path.substr(a.bag_path.size() - 4) == ".bag"
                               ? a.bag_path.substr(0, a.bag_path.size() - 4)
                               : a.bag_path;
  if (a.samples_out.empty()) a.samples_out = stem + ".samples.yaml";
  if (a.result_out.empty()) a.result_out = stem + ".result.yaml";

  tools::quietLibraryLogging(argv[0], a.verbose);
  NodeSettings settings = readSettings(a);
  std::optional<BagImages> image_input;
  if (const auto code = readImageInput(&a, &image_input)) return *code;

  BagCollection collection = collectFromBag(a.bag_path, settings, image_input);
  printStats(collection);
  std::optional<TimeOffsetReport> time_offset;
  if (settings.estimate_time_offset || settings.time_offset_auto || settings.pairing.time_offset_s != 0.0) {
    time_offset = TimeOffsetReport{settings.pairing.time_offset_s, std::nullopt};
  }
  if (settings.estimate_time_offset)
    estimateBagTimeOffset(a.bag_path, image_input, &settings, &collection, &time_offset);
  saveSamples(a.samples_out, collection.samples);
  std::printf("%zu samples written to %s\n", collection.samples.samples.size(), a.samples_out.c_str());
  if (a.samples_only) return 0;
  calibrateAndWrite(collection, settings, time_offset, a.result_out);
  return 0;
}

int main(int argc, char** argv) {
  return tools::runMain("handeye_from_bag", [&] { return run(argc, argv); });
}
