// Real-data section of handeye_bench: every method on the real data sets in the --datasets directory (skipped with a
// message when absent), compared with their reference results, then the paper's protocol on real data
// (random subsets of N samples calibrate, the unused samples validate by Eq. 30; Fig. 7).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <map>
#include <numeric>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include "handeye_ata/bench/datasets.h"
#include "handeye_ata/bench/harness.h"
#include "handeye_ata/bench/opencv_handeye.h"
#include "handeye_ata/bench/stats.h"
#include "handeye_ata/core/error.h"
#include "handeye_ata/core/se3.h"
#include "handeye_ata/pipeline/validation.h"

namespace handeye_ata {
namespace bench {

namespace {

std::vector<Config> fullConfigs() {
  std::vector<Config> c;
  for (const auto& m : solverNames())
    for (Refinement r : {Refinement::None, Refinement::Motion, Refinement::Pose}) c.push_back(ours(m, false, r));
  for (const auto& m : opencvMethodNames()) c.push_back(opencv(m));
  return c;
}

std::vector<Config> subsetConfigs() {
  std::vector<Config> c;
  for (const auto& m : solverNames())
    for (Refinement r : {Refinement::None, Refinement::Pose}) c.push_back(ours(m, false, r));
  for (const auto& m : opencvMethodNames()) c.push_back(opencv(m));
  return c;
}

// Distance of each sample's implied target pose from their mean (the "target-in-base spread").
void spread(const SampleSet& set, const Eigen::Isometry3d& H, double* rms_deg, double* rms_mm, double* median_mm) {
  std::vector<int> all(set.samples.size());
  std::iota(all.begin(), all.end(), 0);
  const auto r = sampleResiduals(set, all, H);
  double sr = 0, st = 0;
  std::vector<double> t;
  for (const auto& x : r) {
    sr += x.rotation_deg * x.rotation_deg;
    st += x.translation_mm * x.translation_mm;
    t.push_back(x.translation_mm);
  }
  *rms_deg = std::sqrt(sr / r.size());
  *rms_mm = std::sqrt(st / r.size());
  *median_mm = median(t);
}

struct Case {
  Dataset data;
  CalibrationOptions options;  // base options for Ours on this data set
  // Sigmas that describe this data set, where the default ones do not (the calibration warns about it):
  // an extra `pose` row shows what setting them does.
  std::optional<NoiseSigmas> data_sigmas;
  std::string data_sigmas_note;
};

std::vector<Case> loadCases(const BenchArgs& args, FILE* md) {
  std::vector<Case> cases;
  auto tryLoad = [&](const std::string& folder, const std::function<Dataset(const std::string&)>& load) {
    const std::string dir = args.datasets_dir + "/" + folder;
    if (!std::filesystem::is_directory(dir)) {
      std::fprintf(md, "- `%s`: not found under %s, skipped.\n", folder.c_str(), args.datasets_dir.c_str());
      std::fprintf(stderr, "[real] %s not found, skipped\n", dir.c_str());
      return;
    }
    try {
      Case c{load(dir), CalibrationOptions(), std::nullopt, ""};
      c.options.validation.enabled = false;
      if (folder == "moveit_samples") {
        // Its residuals are 0.1 deg and 4.6 mm RMS: far more translation than rotation noise for the defaults.
        c.data_sigmas = NoiseSigmas{0.05, 0.002, 0.05, 0.003, 0.05, 0.0002};
        c.data_sigmas_note = "robot 0.05 deg / 2 mm; camera 0.05 deg / 3 mm";
      }
      cases.push_back(c);
      std::fprintf(md, "- `%s`: %s (%zu samples). Reference: %s.\n", folder.c_str(), c.data.description.c_str(),
                   c.data.samples.samples.size(), c.data.reference_note.c_str());
    } catch (const std::exception& e) {
      std::fprintf(md, "- `%s`: could not be read (%s), skipped.\n", folder.c_str(), e.what());
    }
  };
  tryLoad("tabb_ds1", loadTabbDs1);
  tryLoad("moveit_samples", loadMoveitSamples);
  tryLoad("camodocal_example", loadCamodocal);
  tryLoad("eth_robot_arm", [](const std::string& d) { return loadEthRobotArm(d, 10); });
  std::fprintf(md, "\n");
  return cases;
}

TrainedModel fitConfig(const Config& c, const SampleSet& set, const CalibrationOptions& options) {
  const Outcome out = run(c, set, options.refinement.sigmas, nullptr, options);
  if (!out.ok) throw HandEyeError(out.error);
  return {out.parent_T_camera, out.anchor_T_target};
}

}  // namespace

void runRealSection(const BenchArgs& args) {
  FILE* md = args.markdown;
  std::fprintf(md, "## Real data\n\n");
  if (args.datasets_dir.empty()) {
    std::fprintf(md, "Skipped: no `--datasets` directory given (docs/benchmarks.md lists the public data sets).\n\n");
    std::fprintf(stderr, "[real] skipped: no --datasets directory (docs/benchmarks.md lists the public data sets)\n");
    return;
  }
  std::fprintf(md,
               "Data sets from `%s` (never copied into the repository). Our methods run with the package's "
               "default settings and sigmas (`config/calibration.yaml`), mono (the data sets have one camera). "
               "Residual = distance of each sample's implied target pose from their mean (the target-in-base "
               "spread for eye-in-hand); validation = Eq. 30 prediction error of held-out camera poses "
               "(leave-one-out up to 20 samples, 10-fold above), medians over samples; pixels project the "
               "target's points with the data set's intrinsics (Tabb only; against the measured pose, no "
               "corners come with the data).\n\n",
               args.datasets_dir.c_str());
  const std::vector<Case> cases = loadCases(args, md);
  if (cases.empty()) {
    std::fprintf(md, "No data set found: real-data section skipped.\n\n");
    return;
  }
  FILE* full = openOutput(args, "real_full.csv");
  std::fprintf(full,
               "dataset,config,ok,rms_rot_deg,rms_trans_mm,val_rot_deg,val_trans_mm,val_px,rejected,ms,metric1,metric2\n");
  FILE* sub = openOutput(args, "real_subsets.csv");
  std::fprintf(sub, "dataset,N,draw,config,ok,rot_deg,trans_mm,px\n");
  FILE* subsum = openOutput(args, "real_subsets_summary.csv");
  std::fprintf(subsum,
               "dataset,N,config,count,failures,rot_mean,rot_median,rot_std,rot_mean_grubbs,rot_std_grubbs,trans_mean,"
               "trans_median,trans_std,trans_mean_grubbs,trans_std_grubbs\n");

  for (const Case& rc : cases) {
    const Dataset& d = rc.data;
    const SampleSet& set = d.samples;
    std::fprintf(stderr, "[real] %s: every method on all %zu samples\n", d.name.c_str(), set.samples.size());
    std::fprintf(md, "### %s\n\n", d.name.c_str());
    std::string m1, m2;
    if (d.name == "tabb_ds1") {
      const TabbConsistency ref = tabbConsistency(set, *d.reference_parent_T_camera, *d.reference_anchor_T_target);
      std::fprintf(md, "Reference (transformations.txt) recomputed here: %.6f deg, %.3f mm^2 (file: 0.387775, 342.789).\n\n",
                   ref.rotation_deg, ref.translation_mm2);
      m1 = "consistency rot (deg)";
      m2 = "consistency trans (mm^2)";
    } else if (d.name == "moveit_samples") {
      m1 = "vs reference (mm)";
      m2 = "vs reference (deg)";
    } else if (d.name == "camodocal_example") {
      m1 = "marker on ee vs reference (mm)";
      m2 = "(deg)";
    } else {
      m1 = "median spread (mm)";
      m2 = "";
    }
    std::fprintf(md, "| configuration | residual RMS deg | residual RMS mm | validation deg | validation mm |%s rejected | ms | %s | %s |\n",
                 set.camera_info ? " validation px |" : "", m1.c_str(), m2.c_str());
    std::fprintf(md, "|---|---|---|---|---|%s---|---|---|---|\n", set.camera_info ? "---|" : "");
    std::vector<int> all(set.samples.size());
    std::iota(all.begin(), all.end(), 0);
    std::vector<Config> table = fullConfigs();
    if (rc.data_sigmas) {
      Config c = ours("ata", false, Refinement::Pose);
      c.name += " (sigmas " + rc.data_sigmas_note + ")";
      table.push_back(c);
    }
    for (const Config& c : table) {
      const NoiseSigmas sig = c.name.find("(sigmas") != std::string::npos ? *rc.data_sigmas : rc.options.refinement.sigmas;
      CalibrationOptions copt = rc.options;
      copt.refinement.sigmas = sig;
      const Outcome out = run(c, set, sig, nullptr, copt);
      if (!out.ok) {
        std::fprintf(md, "| %s | failed: %s |\n", c.name.c_str(), out.error.c_str());
        std::fprintf(full, "%s,%s,0,,,,,,,%.3f,,\n", d.name.c_str(), c.name.c_str(), out.ms);
        continue;
      }
      double rms_deg, rms_mm, med_mm;
      spread(set, out.parent_T_camera, &rms_deg, &rms_mm, &med_mm);
      ValidationOptions vo;
      const Validation v = crossValidate(
          set, all, [&](const std::vector<int>& train) { return fitConfig(c, subset(set, train), copt); }, vo);
      double a = 0, b = 0;
      if (d.name == "tabb_ds1") {
        const TabbConsistency t = tabbConsistency(set, out.parent_T_camera, out.anchor_T_target);
        a = t.rotation_deg;
        b = t.translation_mm2;
      } else if (d.name == "moveit_samples") {
        const PoseError e = poseError(out.parent_T_camera, *d.reference_parent_T_camera);
        a = e.translation * 1000.0;
        b = e.rotation_rad * kRadToDeg;
      } else if (d.name == "camodocal_example") {
        const PoseError e = poseError(out.anchor_T_target, *d.reference_anchor_T_target);
        a = e.translation * 1000.0;
        b = e.rotation_rad * kRadToDeg;
      } else {
        a = med_mm;
      }
      std::fprintf(md, "| %s | %.3f | %.2f | %.3f | %.2f |", c.name.c_str(), rms_deg, rms_mm, v.median_rotation_deg,
                   v.median_translation_mm);
      if (set.camera_info) std::fprintf(md, " %.2f |", v.median_pixels.value_or(NAN));
      std::fprintf(md, " %d | %.1f | %.4g | %s |\n", out.rejected, out.ms, a, m2.empty() ? "" : std::to_string(b).c_str());
      std::fprintf(full, "%s,%s,1,%.6g,%.6g,%.6g,%.6g,%.6g,%d,%.4g,%.6g,%.6g\n", d.name.c_str(), c.name.c_str(), rms_deg,
                   rms_mm, v.median_rotation_deg, v.median_translation_mm, v.median_pixels.value_or(NAN), out.rejected,
                   out.ms, a, b);
      std::fflush(full);
    }
    std::fprintf(md, "\n");

    // The paper's protocol: random subsets of N samples calibrate, the unused ones validate (Eq. 30).
    std::fprintf(stderr, "[real] %s: random subsets, N = 3..13, %d draws\n", d.name.c_str(), args.subset_draws);
    std::vector<Config> configs = subsetConfigs();
    if (rc.data_sigmas) {
      Config c = ours("ata", false, Refinement::Pose);
      c.name += " (sigmas " + rc.data_sigmas_note + ")";
      configs.push_back(c);
    }
    std::map<std::string, std::vector<Summary>> rot_table, trans_table;
    std::vector<int> sizes;
    for (int N = 3; N <= 13; ++N) {
      if (args.fast && N % 3 != 0) continue;
      if (N >= static_cast<int>(set.samples.size())) break;
      sizes.push_back(N);
      std::map<std::string, std::vector<double>> r, t;
      std::map<std::string, int> failed;
      std::mt19937_64 rng(7000 + N);
      for (int draw = 0; draw < args.subset_draws; ++draw) {
        std::vector<int> order = all;
        std::shuffle(order.begin(), order.end(), rng);
        std::vector<int> train(order.begin(), order.begin() + N), test(order.begin() + N, order.end());
        std::sort(train.begin(), train.end());
        const SampleSet train_set = subset(set, train);
        for (const Config& c : configs) {
          CalibrationOptions copt = rc.options;
          if (c.name.find("(sigmas") != std::string::npos) copt.refinement.sigmas = *rc.data_sigmas;
          const Outcome out = run(c, train_set, copt.refinement.sigmas, nullptr, copt);
          if (!out.ok) {
            ++failed[c.name];
            std::fprintf(sub, "%s,%d,%d,%s,0,,,\n", d.name.c_str(), N, draw, c.name.c_str());
            continue;
          }
          const TrainedModel model{out.parent_T_camera, out.anchor_T_target};
          double sr = 0, st = 0, sp = 0;
          int np = 0;
          for (int j : test) {
            const SamplePrediction p = predictionError(set, j, model);
            sr += p.rotation_deg;
            st += p.translation_mm;
            if (p.pixels) {
              sp += *p.pixels;
              ++np;
            }
          }
          const double mr = sr / test.size(), mt = st / test.size();
          r[c.name].push_back(mr);
          t[c.name].push_back(mt);
          std::fprintf(sub, "%s,%d,%d,%s,1,%.6g,%.6g,%s\n", d.name.c_str(), N, draw, c.name.c_str(), mr, mt,
                       np ? std::to_string(sp / np).c_str() : "");
        }
      }
      for (const Config& c : configs) {
        const Summary sr = summarise(r[c.name], failed[c.name]), st = summarise(t[c.name], failed[c.name]);
        rot_table[c.name].push_back(sr);
        trans_table[c.name].push_back(st);
        std::fprintf(subsum, "%s,%d,%s,%d,%d,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g\n", d.name.c_str(), N,
                     c.name.c_str(), sr.count, sr.failures, sr.mean, sr.median, sr.std, sr.mean_grubbs, sr.std_grubbs,
                     st.mean, st.median, st.std, st.mean_grubbs, st.std_grubbs);
      }
      std::fflush(sub);
    }
    std::vector<std::string> columns;
    for (int N : sizes) columns.push_back("N=" + std::to_string(N));
    for (int which = 0; which < 2; ++which) {
      std::map<std::string, std::vector<MedianCell>> rows;
      for (const Config& c : configs)
        for (const Summary& s : (which == 0 ? rot_table : trans_table)[c.name]) rows[c.name].push_back({s.median, s.failures});
      printMedianTable(md,
                       "Random subsets of N samples (" + std::to_string(args.subset_draws) + " draws each), " +
                           (which == 0 ? "rotation error (deg)" : "translation error (mm)") +
                           " of the unused samples' predicted camera poses (Eq. 30): median over draws of the mean "
                           "over unused samples (failures in brackets)",
                       columns, configs, rows, which == 0 ? 3 : 2);
    }
    std::fprintf(md, "Plot: `fig7_%s.png`.\n\n", d.name.c_str());
    std::fflush(md);
  }
  std::fclose(full);
  std::fclose(sub);
  std::fclose(subsum);
}

}  // namespace bench
}  // namespace handeye_ata
