// Time offset section of handeye_bench: the camera-robot time offset of the ETH streams (pipeline/time_offset.h)
// and the consistency before and after compensating it, every method side by side with OpenCV's
// calibrateHandEye on the very same pairs.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "handeye_ata/bench/datasets.h"
#include "handeye_ata/bench/harness.h"
#include "handeye_ata/bench/opencv_handeye.h"
#include "handeye_ata/core/pairing.h"
#include "handeye_ata/pipeline/time_offset.h"

namespace handeye_ata {
namespace bench {

namespace {

constexpr int kStride = 10;         // the pairs that calibrate: every 10th (as the real-data section)
constexpr double kPairGapS = 0.05;  // largest spacing of the hand poses a pair is interpolated between

}  // namespace

namespace {

// Every kStride-th pair of `s`: the pairs that calibrate.
SampleSet everyStride(const SampleSet& s) {
  SampleSet c = s;
  c.samples.clear();
  for (size_t i = 0; i < s.samples.size(); i += kStride) c.samples.push_back(s.samples[i]);
  return c;
}

// Every method's consistency at offset 0 and at the estimate.
void consistencyTable(FILE* md, FILE* csv, const EthStreams& streams, const TimeOffsetEstimate& e,
                      const CalibrationOptions& options) {
  std::vector<Config> configs;
  for (const auto& m : solverNames())
    for (Refinement r : {Refinement::None, Refinement::Pose}) configs.push_back(ours(m, false, r));
  for (const auto& m : opencvMethodNames()) configs.push_back(opencv(m));
  const std::vector<double> offsets = {0.0, e.offset_s};
  std::vector<SampleSet> all, calibrating;
  for (double d : offsets) {
    all.push_back(pairedSet(streams.hand, streams.camera, Setup::EyeInHand, d, kPairGapS));
    calibrating.push_back(everyStride(all.back()));
  }
  std::fprintf(md,
               "Consistency: the target pose each pair implies (B_i X C_i, hand poses interpolated at the camera "
               "stamps minus the offset), RMS about their mean over all %zu pairs; every %dth pair (%zu) calibrates. "
               "Same pairs for every method.\n\n",
               all[1].samples.size(), kStride, calibrating[1].samples.size());
  std::fprintf(md, "| configuration | at 0 ms: deg | mm | at %.2f ms: deg | mm |\n|---|---|---|---|---|\n",
               e.offset_s * 1000.0);
  for (const Config& c : configs) {
    std::fprintf(md, "| %s |", c.name.c_str());
    for (size_t k = 0; k < offsets.size(); ++k) {
      const Outcome out = run(c, calibrating[k], options.refinement.sigmas, nullptr, options);
      if (!out.ok) {
        std::fprintf(md, " failed | |");
        std::fprintf(csv, "%s,%.6f,%zu,%zu,0,,\n", c.name.c_str(), offsets[k] * 1000.0, all[k].samples.size(),
                     calibrating[k].samples.size());
        continue;
      }
      const TargetSpread s = targetSpread(all[k], out.parent_T_camera);
      std::fprintf(md, " %.4f | %.3f |", s.rotation_deg, s.translation_mm);
      std::fprintf(csv, "%s,%.6f,%zu,%zu,1,%.6g,%.6g\n", c.name.c_str(), offsets[k] * 1000.0, all[k].samples.size(),
                   calibrating[k].samples.size(), s.rotation_deg, s.translation_mm);
    }
    std::fprintf(md, "\n");
  }
  std::fprintf(md, "\n");
}

// An independent check of the estimate: the consistency itself against the offset (its minimum should be near),
// every 10 ms from -20 to 60 ms and every 1 ms around both steps' answers.
void offsetScan(FILE* md, FILE* csv, const EthStreams& streams, const TimeOffsetEstimate& e,
                const CalibrationOptions& options) {
  std::vector<double> scan;
  for (double ms = -20.0; ms <= 60.0 + 1e-9; ms += 10.0) scan.push_back(ms / 1000.0);
  const double lo = std::floor(std::min(e.offset_s, e.correlation.offset_s) * 1000.0) - 4.0;
  const double hi = std::ceil(std::max(e.offset_s, e.correlation.offset_s) * 1000.0) + 4.0;
  for (double ms = lo; ms <= hi + 1e-9; ms += 1.0)
    if (std::fmod(ms, 10.0) != 0.0) scan.push_back(ms / 1000.0);
  scan.push_back(e.offset_s);
  std::sort(scan.begin(), scan.end());
  std::fprintf(md,
               "Consistency against the offset (translation spread, mm, over all pairs; every %dth pair "
               "calibrates; the estimate in bold):\n\n| configuration |",
               kStride);
  for (double d : scan) std::fprintf(md, d == e.offset_s ? " **%.1f** |" : " %.1f |", d * 1000.0);
  std::fprintf(md, "\n|---|");
  for (size_t k = 0; k < scan.size(); ++k) std::fprintf(md, "---|");
  std::fprintf(md, "\n");
  for (const Config& config : {ours("ata", false, Refinement::None), opencv("opencv_park")}) {
    std::fprintf(md, "| %s |", config.name.c_str());
    for (double d : scan) {
      const SampleSet s = pairedSet(streams.hand, streams.camera, Setup::EyeInHand, d, kPairGapS);
      const SampleSet c = everyStride(s);
      const Outcome out = run(config, c, options.refinement.sigmas, nullptr, options);
      if (!out.ok) {
        std::fprintf(md, " failed |");
        continue;
      }
      const TargetSpread spread = targetSpread(s, out.parent_T_camera);
      std::fprintf(md, " %.3f |", spread.translation_mm);
      std::fprintf(csv, "scan %s,%.6f,%zu,%zu,1,%.6g,%.6g\n", config.name.c_str(), d * 1000.0, s.samples.size(),
                   c.samples.size(), spread.rotation_deg, spread.translation_mm);
    }
    std::fprintf(md, "\n");
  }
  std::fprintf(md, "\n");
}

}  // namespace

void runTimeOffsetSection(const BenchArgs& args) {
  FILE* md = args.markdown;
  std::fprintf(md, "## Time offset between camera and robot (real data)\n\n");
  const std::string dir = args.datasets_dir + "/eth_robot_arm";
  if (args.datasets_dir.empty() || !std::filesystem::is_directory(dir)) {
    std::fprintf(md, "Skipped: no `eth_robot_arm` under the `--datasets` directory (docs/benchmarks.md).\n\n");
    std::fprintf(stderr, "[time_offset] skipped: no eth_robot_arm data set\n");
    return;
  }
  std::fprintf(stderr, "[time_offset] eth_robot_arm: estimating the offset\n");
  const EthStreams streams = loadEthStreams(dir);
  const CalibrationOptions options;  // the package's defaults (config/calibration.yaml)
  const TimeOffsetEstimate e = estimateTimeOffset(streams.hand, streams.camera, Setup::EyeInHand, options);
  std::fprintf(md,
               "ETH `eth_robot_arm` streams: %zu hand poses, %zu camera poses (unsynchronised). Offset = camera stamp "
               "minus hand stamp of the same instant, by `estimateTimeOffset` with its defaults (correlation of the "
               "angular speeds, then the pose refinement's profile with the package's default noise model): **%.2f ms "
               "+- %.2f ms** "
               "(correlation %.2f ms, peak %.3f over %.1f s, the robot moving %.1f s; %d camera poses refined, reduced "
               "chi-square %.2f, residual correlation time %.2f).%s\n\n",
               streams.hand.size(), streams.camera.size(), e.offset_s * 1000.0, e.sigma_s.value_or(NAN) * 1000.0,
               e.correlation.offset_s * 1000.0, e.correlation.peak, e.correlation.overlap_s, e.correlation.moving_s,
               e.refine_samples, e.reduced_chi2, e.correlation_time,
               e.warnings.empty() ? "" : (" Warnings: " + e.warnings.front()).c_str());

  FILE* csv = openOutput(args, "time_offset_eth.csv");
  std::fprintf(csv, "config,offset_ms,pairs,calibrating,ok,spread_rot_deg,spread_trans_mm\n");
  consistencyTable(md, csv, streams, e, options);
  offsetScan(md, csv, streams, e, options);
  std::fclose(csv);
  std::fflush(md);
}

}  // namespace bench
}  // namespace handeye_ata
