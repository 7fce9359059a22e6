// handeye_time_offset: the time offset between a camera's stamps and a robot's from two pose streams in CSV files,
// refined with the calibration, and what compensating it does to the consistency. No ROS master needed.
#include <boost/program_options.hpp>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <string>

#include "command_line.h"
#include "handeye_ata/core/error.h"
#include "handeye_ata/core/se3.h"
#include "handeye_ata/core/yaml_util.h"
#include "handeye_ata/io/options_io.h"
#include "handeye_ata/io/pose_csv.h"
#include "handeye_ata/io/yaml_io.h"
#include "handeye_ata/pipeline/time_offset.h"

namespace po = boost::program_options;
using namespace handeye_ata;

namespace {

void printStream(const char* name, const PoseStream& s) {
  std::printf("%s: %zu poses over %.2f s\n", name, s.size(), s.back().stamp - s.front().stamp);
}

void writeProfile(const std::string& path, const TimeOffsetEstimate& e) {
  std::string text = "kind,offset_ms,value\n";
  char line[96];
  for (const auto& [d, v] : e.correlation.curve) {
    std::snprintf(line, sizeof(line), "correlation,%.6f,%.9g\n", d * 1000.0, v);
    text += line;
  }
  for (const auto& [d, v] : e.profile) {
    std::snprintf(line, sizeof(line), "refined_cost,%.6f,%.9g\n", d * 1000.0, v);
    text += line;
  }
  writeFileAtomically(path, text);
}

// The command line's settings.
struct Args {
  std::string robot_csv, camera_csv, camera_pose = "camera_in_target", setup_text = "eye_in_hand", config_path, output,
                                     profile_out;
  TimeOffsetOptions o;
  bool no_refine = false;
  int calibration_samples = 200;
  double pair_gap_s = 0.05;
};

po::options_description describeOptions(Args* a) {
  po::options_description desc(
      "handeye_time_offset: estimate the constant offset between a camera's stamps and a robot's (camera stamp\n"
      "minus robot stamp of the same instant) from two pose streams recorded while the robot moves, and show what\n"
      "compensating it does to the calibration's consistency. No ROS master needed; for a bag, use\n"
      "handeye_from_bag BAG --set estimate_time_offset=true.\n"
      "Usage: handeye_time_offset --robot-csv FILE --camera-csv FILE [options]\n\nOptions");
  TimeOffsetOptions& o = a->o;
  // clang-format off
  desc.add_options()
    ("help,h", "print this help and exit")
    ("robot-csv", po::value(&a->robot_csv), "robot poses, lines t, x, y, z, qx, qy, qz, qw (s, m, Hamilton "
     "quaternion): the effector in the robot base")
    ("camera-csv", po::value(&a->camera_csv), "camera poses, the same layout")
    ("camera-pose", po::value(&a->camera_pose)->default_value(a->camera_pose),
     "what --camera-csv holds: camera_in_target (the camera's pose in the target frame, as the ETH files) or "
     "target_in_camera")
    ("setup", po::value(&a->setup_text)->default_value(a->setup_text), "eye_in_hand | eye_on_base")
    ("config,c", po::value(&a->config_path), "solver settings file (config/calibration.yaml): the method, sigmas and "
     "consensus of the refinement and of the calibrations")
    ("max-offset", po::value(&o.max_offset_s)->default_value(o.max_offset_s), "s; offsets searched within +- this")
    ("resolution", po::value(&o.resolution_s)->default_value(o.resolution_s), "s; grid of the angular speeds")
    ("speed-window", po::value(&o.speed_window_s)->default_value(o.speed_window_s),
     "s; angular speed over this window (smooths the camera's noise)")
    ("max-gap", po::value(&o.max_gap_s)->default_value(o.max_gap_s),
     "s; a stream is interpolated only between poses at most this far apart")
    ("min-speed", po::value(&o.min_speed_deg_s)->default_value(o.min_speed_deg_s),
     "deg/s; the robot counts as moving above this angular speed")
    ("min-moving", po::value(&o.min_moving_s)->default_value(o.min_moving_s),
     "s; how long it must move while the camera sees the target")
    ("no-refine", po::bool_switch(&a->no_refine), "the correlation alone (no pose refinement, no uncertainty)")
    ("refine-window", po::value(&o.refine_window_s)->default_value(o.refine_window_s),
     "s; the refinement searches the correlation's offset +- this (moving on while the minimum is at an edge)")
    ("refine-step", po::value(&o.refine_step_s)->default_value(o.refine_step_s), "s; its grid")
    ("refine-samples", po::value(&o.refine_max_samples)->default_value(o.refine_max_samples),
     "camera poses the refinement uses, evenly spread")
    ("calibration-samples", po::value(&a->calibration_samples)->default_value(a->calibration_samples),
     "pairs (evenly spread) each before/after calibration uses; the spread is measured over every pair")
    ("pair-gap", po::value(&a->pair_gap_s)->default_value(a->pair_gap_s),
     "s; those pairs interpolate between robot poses at most this far apart")
    ("output,o", po::value(&a->output), "write the calibration at the estimated offset here, with its time_offset "
     "block (the node's time_offset_s: auto reads it)")
    ("profile-out", po::value(&a->profile_out), "write the correlation curve and the refinement's profile here (CSV)");
  // clang-format on
  return desc;
}

void printEstimate(const TimeOffsetEstimate& e) {
  const SpeedCorrelation& c = e.correlation;
  std::printf(
      "correlation: offset %.2f ms, peak %.3f (overlap %.1f s, robot moving %.1f s, largest angular speed "
      "%.1f deg/s)\n",
      c.offset_s * 1000.0, c.peak, c.overlap_s, c.moving_s, c.max_speed_deg_s);
  if (e.sigma_s) {
    std::printf(
        "refined: offset %.2f ms +- %.2f ms (1-sigma; %d camera poses, reduced chi-square %.2f, residual "
        "correlation time %.2f)\n",
        e.offset_s * 1000.0, *e.sigma_s * 1000.0, e.refine_samples, e.reduced_chi2, e.correlation_time);
  }
  for (const auto& w : e.warnings) std::printf("warning: %s\n", w.c_str());
  std::printf("time offset (camera stamp minus robot stamp): %s\n", describe(e).c_str());
}

// The consistency before (offset 0) and after (the estimate) compensating; returns the calibration at the estimate.
OffsetCalibration printConsistency(const PoseStream& robot, const PoseStream& camera, Setup setup,
                                   const CalibrationOptions& options, const Args& a, double offset_s) {
  std::printf(
      "consistency: the target pose each pair implies, RMS about their mean (%s + %s refinement, at most "
      "%d pairs calibrate)\n",
      options.method.c_str(), toString(options.refine).c_str(), a.calibration_samples);
  std::printf("  offset ms   pairs   rotation deg   translation mm\n");
  OffsetCalibration at_estimate;
  for (const double d : {0.0, offset_s}) {
    const OffsetCalibration r =
        calibrateAtOffset(robot, camera, setup, d, options, a.pair_gap_s, a.calibration_samples);
    std::printf("  %9.2f   %5d   %12.4f   %14.3f\n", d * 1000.0, r.pairs, r.spread.rotation_deg,
                r.spread.translation_mm);
    at_estimate = r;
  }
  return at_estimate;
}

int run(const Args& a) {
  const Setup setup = parseSetup(a.setup_text);
  const CalibrationOptions options =
      a.config_path.empty() ? CalibrationOptions() : loadCalibrationOptions(a.config_path);
  const PoseStream robot = loadPoseCsv(a.robot_csv);
  const PoseStream camera = loadPoseCsv(a.camera_csv, a.camera_pose == "camera_in_target");
  printStream("robot stream", robot);
  printStream("camera stream", camera);

  const TimeOffsetEstimate e = estimateTimeOffset(robot, camera, setup, options, a.o);
  printEstimate(e);
  if (!a.profile_out.empty()) writeProfile(a.profile_out, e);
  const OffsetCalibration at_estimate = printConsistency(robot, camera, setup, options, a, e.offset_s);
  if (!a.output.empty()) {
    CalibrationResult result = at_estimate.result;
    result.time_offset = TimeOffsetReport{e.offset_s, e};
    saveResult(a.output, result);
    std::printf("result at %.2f ms written to %s\n", e.offset_s * 1000.0, a.output.c_str());
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  Args a;
  po::options_description desc = describeOptions(&a);
  po::variables_map vm;
  const std::string epilogue =
      "The offset d: the image taken when the robot's clock read t carries the stamp t + d; the pairing uses the\n"
      "robot pose at camera stamp - d. Step 1 correlates the angular speeds of both streams; step 2 searches the\n"
      "errors-in-variables pose refinement's cost around that peak and gives the 1-sigma from its curvature.\n"
      "Consistency: the target pose each pair implies (B_i X C_i for eye_in_hand), RMS about their mean.\n"
      "Exit status: 0 on success, 1 on bad input (files, too few poses, no moving segment, streams that do not\n"
      "overlap), 2 on a usage error.\n";
  if (const auto code =
          tools::parseCommandLine(argc, argv, "handeye_time_offset", desc, vm, nullptr, nullptr, epilogue)) {
    return *code;
  }
  if (a.robot_csv.empty() || a.camera_csv.empty()) {
    return tools::usageError("handeye_time_offset", "--robot-csv and --camera-csv are required");
  }
  if (a.camera_pose != "camera_in_target" && a.camera_pose != "target_in_camera") {
    return tools::usageError("handeye_time_offset", "--camera-pose: expected camera_in_target or target_in_camera");
  }
  if (a.calibration_samples < 3) return tools::usageError("handeye_time_offset", "--calibration-samples: at least 3");
  a.o.refine = !a.no_refine;
  try {
    return run(a);
  } catch (const HandEyeError& err) {
    std::cerr << "handeye_time_offset: " << err.what() << "\n";
    return 1;
  }
}
