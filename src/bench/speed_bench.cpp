// Speed section of handeye_bench: median wall time of one solve per configuration on the same seeded
// stereo data sets, next to OpenCV's methods (mono, all pairs), and how the cost grows with the poses.
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <string>
#include <vector>

#include "handeye_ata/bench/harness.h"
#include "handeye_ata/bench/opencv_handeye.h"
#include "handeye_ata/core/se3.h"

namespace handeye_ata {
namespace bench {

namespace {

SyntheticOptions speedData(int poses, uint64_t seed) {
  SyntheticOptions o;
  o.num_poses = poses;
  o.motion_rotation_deg = 10.0;
  o.motion_translation_m = 0.01;
  o.robot_noise_rotation_deg = o.camera_noise_rotation_deg = o.stereo_noise_rotation_deg = 0.2;
  o.robot_noise_translation_m = o.camera_noise_translation_m = o.stereo_noise_translation_m = 0.0004;
  o.stereo = true;
  o.seed = seed;
  return o;
}

std::string load() {
  double l[3] = {0, 0, 0};
  if (getloadavg(l, 3) < 3) return "unknown";
  char b[64];
  std::snprintf(b, sizeof(b), "%.2f, %.2f, %.2f", l[0], l[1], l[2]);
  return b;
}

// A named variant of the default calibration (validation off) for the cost breakdown.
struct Variant {
  std::string name;
  CalibrationOptions options;
};

// The image-level refinement on 40 stereo samples of a 9 x 6 chessboard (54 corners per image), the target in
// view of both cameras, 0.3 px corner noise.
SyntheticOptions reprojectionData(uint64_t seed) {
  SyntheticOptions o;
  o.num_poses = 40;
  o.motion_rotation_deg = 3.0;
  o.motion_translation_m = 0.01;
  o.parent_T_camera = makePose(Eigen::Vector3d(0.3, -0.2, 0.1), Eigen::Vector3d(0.03, -0.02, 0.05));
  o.target_distance_m = 0.5;
  o.target_cols = 9;
  o.target_rows = 6;
  o.pixels = true;
  o.pixel_noise_px = 0.3;
  o.robot_noise_rotation_deg = 0.05;
  o.robot_noise_translation_m = 0.0002;
  o.camera_noise_rotation_deg = o.stereo_noise_rotation_deg = 0.05;
  o.camera_noise_translation_m = o.stereo_noise_translation_m = 0.0003;
  o.stereo = true;
  o.seed = seed;
  return o;
}

void runReprojectionSpeed(const BenchArgs& args, FILE* csv) {
  FILE* md = args.markdown;
  const std::vector<Config> configs = {ours("ata", true, Refinement::Reprojection, Sigmas::Auto),
                                       ours("ata", true, Refinement::Pose, Sigmas::Auto), opencv("opencv_park")};
  CalibrationOptions base;
  base.validation.enabled = false;
  std::map<std::string, std::vector<double>> ms;
  int in_view = 0;
  for (int k = 0; k < args.speed_repeats; ++k) {
    const SyntheticOptions o = reprojectionData(2500 + k);
    const SyntheticData d = generateSynthetic(o);
    in_view += d.samples.camera_info->width > 0;
    for (const Config& c : configs) {
      const Outcome out = run(c, d.samples, trueSigmas(o), &d, base);
      if (out.ok) ms[c.name].push_back(out.ms);
    }
  }
  std::fprintf(md,
               "The `reprojection` refinement (sigmas auto, pixel noise estimated) on 40 stereo samples of a 9 x 6 "
               "chessboard, 54 corners per image, both images (4320 corner residuals; %d of %d repeats had every "
               "corner inside the 640 x 480 images), median ms:\n\n| configuration | 40 stereo samples |\n|---|---|\n",
               in_view, args.speed_repeats);
  for (const Config& c : configs) {
    std::fprintf(md, "| %s | %.3f |\n", c.name.c_str(), median(ms[c.name]));
    std::fprintf(csv, "40,reprojection: %s,%zu,%.4f,,\n", c.name.c_str(), ms[c.name].size(), median(ms[c.name]));
  }
  std::fprintf(md, "\nRatio reprojection / opencv_park: %.2f.\n\n",
               median(ms[configs[0].name]) / median(ms["opencv_park"]));
}

// The configurations of the main table: the default first, then every solver with every refinement (stereo, the
// true sigmas), ATA mono, and OpenCV's methods.
std::vector<Config> speedConfigs() {
  std::vector<Config> configs = {ours("ata", true, Refinement::Pose, Sigmas::Auto)};
  for (const auto& m : solverNames())
    for (Refinement r : {Refinement::None, Refinement::Motion, Refinement::Pose}) configs.push_back(ours(m, true, r));
  configs.push_back(ours("ata", false, Refinement::None));
  configs.push_back(ours("ata", false, Refinement::Pose, Sigmas::Auto));
  configs.push_back(ours("ata", false, Refinement::Pose));
  for (const auto& m : opencvMethodNames()) configs.push_back(opencv(m));
  return configs;
}

void printSpeedIntro(FILE* md, int repeats) {
  std::fprintf(md, "## Speed\n\n");
  std::fprintf(
      md,
      "Median wall time of one solve (ms), %d repeats per cell, each repeat on new seeded stereo data "
      "(paper protocol, 0.2 deg / 0.4 mm noise); within a repeat every configuration runs on the same "
      "data, in turn. Ours: `calibrate()` end to end with the defaults (consensus step, covariance, setup diagnosis) "
      "but without the cross-validation; `(auto sigmas)` estimates the sigmas (the default), the other "
      "rows use the true ones as they are; `stereo` = Algorithm 2 with all pairs (4 motions per pair). "
      "OpenCV: `cv::calibrateHandEye` on the left camera (mono), all pairs. Single thread.\n\n",
      repeats);
}

using Medians = std::map<int, std::map<std::string, double>>;  // poses -> configuration -> median ms

// Times every configuration at each pose count (the CSV gets the median, 10th and 90th percentile); returns the
// medians.
Medians timeConfigs(const BenchArgs& args, const std::vector<Config>& configs, const std::vector<int>& poses,
                    const CalibrationOptions& base, FILE* csv) {
  Medians med;
  for (int n : poses) {
    std::fprintf(stderr, "[speed] %d poses\n", n);
    std::map<std::string, std::vector<double>> ms;
    for (int k = 0; k < args.speed_repeats; ++k) {
      const SyntheticOptions o = speedData(n, 500 + k);
      const SyntheticData d = generateSynthetic(o);
      const NoiseSigmas s = trueSigmas(o);
      for (const Config& c : configs) {
        const Outcome out = run(c, d.samples, s, &d, base);
        if (out.ok) ms[c.name].push_back(out.ms);
      }
    }
    for (const Config& c : configs) {
      auto v = ms[c.name];
      if (v.empty()) continue;
      std::sort(v.begin(), v.end());
      med[n][c.name] = v[v.size() / 2];
      std::fprintf(csv, "%d,%s,%zu,%.4f,%.4f,%.4f\n", n, c.name.c_str(), v.size(), v[v.size() / 2], v[v.size() / 10],
                   v[(9 * v.size()) / 10]);
    }
  }
  return med;
}

// The main table and the ratios of ours to opencv_park.
void printSpeedTable(FILE* md, const std::vector<Config>& configs, const std::vector<int>& poses, Medians& med) {
  std::fprintf(md, "| configuration | 10 poses | 40 poses | 100 poses |\n|---|---|---|---|\n");
  for (const Config& c : configs) {
    std::fprintf(md, "| %s |", c.name.c_str());
    for (int n : poses) std::fprintf(md, " %.3f |", med[n][c.name]);
    std::fprintf(md, "\n");
  }
  for (const char* name : {"ata stereo pose (auto sigmas)", "ata stereo pose"}) {
    std::fprintf(md, "\nRatio %s / opencv_park (mono, all pairs):", name);
    for (int n : poses) std::fprintf(md, " %d poses %.2f;", n, med[n][name] / med[n]["opencv_park"]);
  }
  std::fprintf(md, "\n\n");
}

// The default calibration (stereo on, validation off) and its variants with one part switched off or on.
std::vector<Variant> breakdownVariants(const CalibrationOptions& base) {
  std::vector<Variant> variants;
  CalibrationOptions o = base;
  o.stereo = StereoMode::On;
  variants.push_back({"ata stereo pose, sigmas auto (default pipeline)", o});
  CalibrationOptions n = o;
  n.diagnosis.enabled = false;
  variants.push_back({"  without the setup diagnosis", n});
  CalibrationOptions f = o;
  f.refinement.noise.mode = SigmaMode::Fixed;
  variants.push_back({"  with the sigmas fixed (true ones)", f});
  CalibrationOptions a = o;
  a.outliers.reject = false;
  variants.push_back({"  without the consensus step", a});
  CalibrationOptions b = a;
  b.refinement.compute_covariance = false;
  variants.push_back({"  without consensus and covariance", b});
  CalibrationOptions c = b;
  c.refine = Refinement::None;
  variants.push_back({"  ATA alone: no refinement nor consensus nor covariance", c});
  CalibrationOptions v = o;
  v.validation.enabled = true;
  variants.push_back({"  with the Eq. 30 cross-validation (10-fold at 40 poses)", v});
  CalibrationOptions vn = v;
  vn.diagnosis.enabled = false;
  variants.push_back({"  with the cross-validation, without the setup diagnosis", vn});
  return variants;
}

// Where the time of the default configuration goes, at 40 stereo poses.
void runCostBreakdown(const BenchArgs& args, const CalibrationOptions& base, FILE* csv) {
  FILE* md = args.markdown;
  std::vector<Variant> variants = breakdownVariants(base);
  std::map<std::string, std::vector<double>> ms;
  for (int k = 0; k < args.speed_repeats; ++k) {
    const SyntheticOptions so = speedData(40, 900 + k);
    const SyntheticData d = generateSynthetic(so);
    for (auto& var : variants) {
      var.options.refinement.sigmas =
          var.options.refinement.noise.mode == SigmaMode::Fixed ? trueSigmas(so) : NoiseSigmas();
      const auto t0 = std::chrono::steady_clock::now();
      calibrate(d.samples, var.options);
      ms[var.name].push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
    }
  }
  std::fprintf(md, "Cost breakdown at 40 stereo poses (median ms):\n\n| variant | median ms |\n|---|---|\n");
  for (const auto& var : variants) {
    std::fprintf(md, "| %s | %.3f |\n", var.name.c_str(), median(ms[var.name]));
    std::fprintf(csv, "40,breakdown: %s,%zu,%.4f,,\n", var.name.c_str(), ms[var.name].size(), median(ms[var.name]));
  }
  std::fprintf(md, "\n");
}

// Growth of the cost with the number of poses.
void runGrowth(const BenchArgs& args, const CalibrationOptions& base, FILE* csv) {
  FILE* md = args.markdown;
  const std::vector<int> grid = {5, 10, 20, 40, 70, 100, 150};
  const std::vector<Config> grow = {ours("ata", true, Refinement::Pose, Sigmas::Auto),
                                    ours("ata", true, Refinement::None), opencv("opencv_park"), opencv("opencv_tsai")};
  std::fprintf(md,
               "Growth of the cost with the number of poses (median ms; stereo data, OpenCV on the left camera):\n\n"
               "| poses | motions (stereo) |");
  for (const auto& c : grow) std::fprintf(md, " %s |", c.name.c_str());
  std::fprintf(md, "\n|---|---|");
  for (size_t k = 0; k < grow.size(); ++k) std::fprintf(md, "---|");
  std::fprintf(md, "\n");
  const int repeats = std::max(5, args.speed_repeats / 3);
  for (int n : grid) {
    std::map<std::string, std::vector<double>> ms;
    for (int k = 0; k < repeats; ++k) {
      const SyntheticOptions o = speedData(n, 1500 + k);
      const SyntheticData d = generateSynthetic(o);
      for (const Config& c : grow) {
        const Outcome out = run(c, d.samples, trueSigmas(o), &d, base);
        if (out.ok) ms[c.name].push_back(out.ms);
      }
    }
    std::fprintf(md, "| %d | %d |", n, 2 * n * (n - 1));
    for (const auto& c : grow) {
      std::fprintf(md, " %.3f |", median(ms[c.name]));
      std::fprintf(csv, "%d,growth: %s,%zu,%.4f,,\n", n, c.name.c_str(), ms[c.name].size(), median(ms[c.name]));
    }
    std::fprintf(md, "\n");
  }
}

}  // namespace

void runSpeedSection(const BenchArgs& args) {
  FILE* csv = openOutput(args, "speed.csv");
  std::fprintf(csv, "poses,config,repeats,median_ms,p10_ms,p90_ms\n");
  FILE* md = args.markdown;
  const std::string load_before = load();
  std::fprintf(stderr, "[speed] load average before: %s\n", load_before.c_str());

  const std::vector<Config> configs = speedConfigs();
  CalibrationOptions base;
  base.validation.enabled = false;  // the solve; validation is a separate cost below
  const std::vector<int> poses = {10, 40, 100};
  printSpeedIntro(md, args.speed_repeats);
  Medians med = timeConfigs(args, configs, poses, base, csv);
  printSpeedTable(md, configs, poses, med);
  runReprojectionSpeed(args, csv);
  runCostBreakdown(args, base, csv);
  runGrowth(args, base, csv);
  const std::string load_after = load();
  std::fprintf(md, "\nLoad average (1, 5, 15 min) before the speed runs: %s; after: %s (2 cores).\n\n",
               load_before.c_str(), load_after.c_str());
  std::fclose(csv);
}

}  // namespace bench
}  // namespace handeye_ata
