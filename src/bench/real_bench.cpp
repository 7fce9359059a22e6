// Real-data section of handeye_bench: every method on the real data sets in the --datasets directory (skipped with a
// message when absent), compared with their reference results, then the paper's protocol on real data
// (random subsets of N samples calibrate, the unused samples validate by Eq. 30; Fig. 7).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <limits>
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
#include "handeye_ata/core/text.h"
#include "handeye_ata/pipeline/validation.h"

namespace handeye_ata {
namespace bench {

namespace {

// Every method with every refinement, the pose refinement with the default noise model (sigmas auto); the same
// with one camera sigma per kind (no PnP groups) and the built-in sigmas as they are for comparison; OpenCV's
// methods.
std::vector<Config> fullConfigs() {
  std::vector<Config> c;
  for (const auto& m : solverNames()) {
    c.push_back(ours(m, false, Refinement::None));
    c.push_back(ours(m, false, Refinement::Motion));
    c.push_back(ours(m, false, Refinement::Pose, Sigmas::Auto));
  }
  c.push_back(oursIsotropicCamera("ata", false));
  c.push_back(ours("ata", false, Refinement::Pose, Sigmas::DefaultsFixed));
  for (const auto& m : opencvMethodNames()) c.push_back(opencv(m));
  return c;
}

std::vector<Config> subsetConfigs() {
  std::vector<Config> c;
  for (const auto& m : solverNames()) {
    c.push_back(ours(m, false, Refinement::None));
    c.push_back(ours(m, false, Refinement::Pose, Sigmas::Auto));
  }
  c.push_back(oursIsotropicCamera("ata", false));
  for (const auto& m : opencvMethodNames()) c.push_back(opencv(m));
  return c;
}

// A configuration's name as a CSV field: quoted where it has a comma ("... (auto sigmas, isotropic camera)").
std::string csvField(const std::string& name) {
  return name.find(',') == std::string::npos ? name : "\"" + name + "\"";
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
      Case c{load(dir), CalibrationOptions(), std::nullopt, ""};  // the defaults
      if (folder == "moveit_samples") {
        // Its residuals are 0.1 deg and 4.6 mm RMS: far more translation than rotation noise for the defaults.
        c.data_sigmas = NoiseSigmas{0.05, 0.002, 0.05, 0.003, 0.05, 0.0002}.isotropicCamera();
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

TrainedModel fitConfig(const Config& c, const SampleSet& set, const NoiseSigmas& sigmas,
                       const CalibrationOptions& options) {
  const Outcome out = run(c, set, sigmas, nullptr, options);
  if (!out.ok) throw HandEyeError(out.error);
  return {out.parent_T_camera, out.anchor_T_target, std::nullopt};
}

// The data set's own comparison columns: Tabb's consistency, MoveIt's and camodocal's reference, ETH's spread.
struct Metrics {
  std::string name1, name2;
};

Metrics metricsOf(const Dataset& d, FILE* md) {
  if (d.name == "tabb_ds1") {
    const TabbConsistency ref = tabbConsistency(d.samples, *d.reference_parent_T_camera, *d.reference_anchor_T_target);
    std::fprintf(md,
                 "Reference (transformations.txt) recomputed here: %.6f deg, %.3f mm^2 (file: 0.387775, 342.789).\n\n",
                 ref.rotation_deg, ref.translation_mm2);
    return {"consistency rot (deg)", "consistency trans (mm^2)"};
  }
  if (d.name == "moveit_samples") return {"vs reference (mm)", "vs reference (deg)"};
  if (d.name == "camodocal_example") return {"marker on ee vs reference (mm)", "(deg)"};
  return {"median spread (mm)", ""};
}

void metricValues(const Dataset& d, const Outcome& out, double median_mm, double* a, double* b) {
  *a = *b = 0.0;
  if (d.name == "tabb_ds1") {
    const TabbConsistency t = tabbConsistency(d.samples, out.parent_T_camera, out.anchor_T_target);
    *a = t.rotation_deg;
    *b = t.translation_mm2;
  } else if (d.name == "moveit_samples") {
    const PoseError e = poseError(out.parent_T_camera, *d.reference_parent_T_camera);
    *a = e.translation * 1000.0;
    *b = e.rotation_rad * kRadToDeg;
  } else if (d.name == "camodocal_example") {
    const PoseError e = poseError(out.anchor_T_target, *d.reference_anchor_T_target);
    *a = e.translation * 1000.0;
    *b = e.rotation_rad * kRadToDeg;
  } else {
    *a = median_mm;
  }
}

// The configurations of a table with the sigmas each runs with (the data set's own sigmas for its extra row).
std::vector<std::pair<Config, NoiseSigmas>> withSigmas(const Case& rc, const std::vector<Config>& configs) {
  std::vector<std::pair<Config, NoiseSigmas>> table;
  for (const Config& c : configs) table.push_back({c, NoiseSigmas()});
  if (rc.data_sigmas) {
    Config c = ours("ata", false, Refinement::Pose);
    c.name += " (sigmas " + rc.data_sigmas_note + ")";
    table.push_back({c, *rc.data_sigmas});
  }
  return table;
}

// The paper's test of a difference (its ANOVA), sample by sample: mean over the samples both predicted of a's
// held-out error minus b's, in standard errors of that mean (positive: a predicts worse); rotation, translation.
std::pair<double, double> pairedDifference(const Validation& a, const Validation& b) {
  std::vector<double> dr, dt;
  for (const SamplePrediction& p : a.predictions) {
    for (const SamplePrediction& q : b.predictions) {
      if (p.index != q.index) continue;
      dr.push_back(p.rotation_deg - q.rotation_deg);
      dt.push_back(p.translation_mm - q.translation_mm);
    }
  }
  if (dr.size() < 2) return {std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::quiet_NaN()};
  return {meanInStandardErrors(dr), meanInStandardErrors(dt)};
}

// Every configuration on every sample of the data set: the target-in-base spread, the Eq. 30 validation,
// the data set's own metrics; the default configuration's noise estimate for the next table.
NoiseEstimate runFullTable(const Case& rc, FILE* md, FILE* full) {
  const Dataset& d = rc.data;
  const SampleSet& set = d.samples;
  const Metrics m = metricsOf(d, md);
  std::fprintf(md,
               "| configuration | residual RMS deg | residual RMS mm | validation deg | validation mm |%s rejected | "
               "ms | %s | %s | default minus this, SE (deg, mm) |\n",
               set.camera_info ? " validation px |" : "", m.name1.c_str(), m.name2.c_str());
  std::fprintf(md, "|---|---|---|---|---|%s---|---|---|---|---|\n", set.camera_info ? "---|" : "");
  std::vector<int> all(set.samples.size());
  std::iota(all.begin(), all.end(), 0);
  const std::string default_name = ours("ata", false, Refinement::Pose, Sigmas::Auto).name;
  // A fold's calibration runs as a user runs it, its own cross-validation included: the never-worse, reprojection
  // and camera noise model checks choose its estimate by their held-out errors, so the held-out error of the
  // defaults is that of the procedure, choices and all (a fold without them would judge a model the calibration on
  // every sample may not use).
  const CalibrationOptions& fold = rc.options;
  NoiseEstimate noise;
  std::vector<std::string> diagnosed;  // the setup mistakes any of our configurations named
  std::string default_diagnosis;
  auto validate = [&](const Config& c, const NoiseSigmas& sig) {
    return crossValidate(
        set, all, [&](const std::vector<int>& train) { return fitConfig(c, subset(set, train), sig, fold); },
        ValidationOptions());
  };
  const std::optional<Validation> reference =  // the default configuration's
      validate(ours("ata", false, Refinement::Pose, Sigmas::Auto), NoiseSigmas());
  for (const auto& [c, sig] : withSigmas(rc, fullConfigs())) {
    const Outcome out = run(c, set, sig, nullptr, rc.options);
    if (!out.ok) {
      std::fprintf(md, "| %s | failed: %s |\n", c.name.c_str(), out.error.c_str());
      std::fprintf(full, "%s,%s,0,,,,,,,%.3f,,\n", d.name.c_str(), csvField(c.name).c_str(), out.ms);
      continue;
    }
    if (c.name == default_name) {
      noise = out.noise;
      default_diagnosis = out.diagnosis.empty() ? "none (" + out.diagnosis_note + ")" : out.diagnosis;
    }
    if (!out.diagnosis.empty()) diagnosed.push_back(c.name + ": " + out.diagnosis);
    double rms_deg, rms_mm, med_mm;
    spread(set, out.parent_T_camera, &rms_deg, &rms_mm, &med_mm);
    const Validation v = c.name == default_name && reference ? *reference : validate(c, sig);
    double a = 0, b = 0;
    metricValues(d, out, med_mm, &a, &b);
    std::fprintf(md, "| %s | %.3f | %.2f | %.3f | %.2f |", c.name.c_str(), rms_deg, rms_mm, v.median_rotation_deg,
                 v.median_translation_mm);
    if (set.camera_info) std::fprintf(md, " %.2f |", v.median_pixels.value_or(NAN));
    std::string paired;
    if (reference && c.name != default_name) {
      const auto [r, t] = pairedDifference(*reference, v);
      paired = formatFixed(r, 2) + ", " + formatFixed(t, 2);
    }
    std::fprintf(md, " %d | %.1f | %.4g | %s | %s |\n", out.rejected, out.ms, a,
                 m.name2.empty() ? "" : std::to_string(b).c_str(), paired.c_str());
    std::fprintf(full, "%s,%s,1,%.6g,%.6g,%.6g,%.6g,%.6g,%d,%.4g,%.6g,%.6g\n", d.name.c_str(), csvField(c.name).c_str(),
                 rms_deg, rms_mm, v.median_rotation_deg, v.median_translation_mm, v.median_pixels.value_or(NAN),
                 out.rejected, out.ms, a, b);
    std::fflush(full);
  }
  std::fprintf(md, "\nSetup diagnosis (README, \"When the result is wrong\") of the default configuration: %s.",
               default_diagnosis.c_str());
  std::fprintf(md, " Configurations that named a setup mistake: %s.\n\n",
               diagnosed.empty() ? "none" : [&] {
                 std::string all;
                 for (const auto& x : diagnosed) all += (all.empty() ? "" : "; ") + x;
                 return all;
               }().c_str());
  return noise;
}

// The noise model the default configuration estimated on the whole data set.
void printNoiseModel(const NoiseEstimate& noise, FILE* md) {
  std::fprintf(md, "Noise estimated by the default configuration (sigmas auto, %d iterations%s):\n\n", noise.iterations,
               noise.converged ? "" : ", not converged");
  std::fprintf(md, "| group | sigma | relative 1-sigma | redundancy | note |\n|---|---|---|---|---|\n");
  for (int g = 0; g < kNoiseGroups; ++g) {
    const NoiseGroup group = static_cast<NoiseGroup>(g);
    const GroupEstimate& e = noise[group];
    if (!e.present) continue;
    const bool length = unitOf(group) == "m";
    char uncertainty[32];
    std::snprintf(uncertainty, sizeof(uncertainty), std::isfinite(e.relative_uncertainty) ? "%.2f" : "inf",
                  e.relative_uncertainty);
    std::fprintf(md, "| %s | %.4g %s | %s | %.1f | %s |\n", toString(group).c_str(), length ? 1000 * e.sigma : e.sigma,
                 length ? "mm" : unitOf(group).c_str(), uncertainty, e.redundancy, e.note.c_str());
  }
  for (const auto& n : noise.notes) std::fprintf(md, "\n- %s", n.c_str());
  std::fprintf(md, "\n\n");
}

// One random subset's calibration by every configuration, predicting the unused samples.
void runDraw(const Case& rc, const std::vector<std::pair<Config, NoiseSigmas>>& configs,
             const CalibrationOptions& options, int N, int draw, const std::vector<int>& train,
             const std::vector<int>& test, FILE* sub, std::map<std::string, std::vector<double>>* r,
             std::map<std::string, std::vector<double>>* t, std::map<std::string, int>* failed,
             std::map<std::string, int>* diagnosed) {
  const Dataset& d = rc.data;
  const SampleSet train_set = subset(d.samples, train);
  for (const auto& [c, sig] : configs) {
    const Outcome out = run(c, train_set, sig, nullptr, options);
    if (!out.ok) {
      ++(*failed)[c.name];
      std::fprintf(sub, "%s,%d,%d,%s,0,,,\n", d.name.c_str(), N, draw, csvField(c.name).c_str());
      continue;
    }
    if (!out.diagnosis.empty()) ++(*diagnosed)[c.name];
    const TrainedModel model{out.parent_T_camera, out.anchor_T_target, std::nullopt};
    double sr = 0, st = 0, sp = 0;
    int np = 0;
    for (int j : test) {
      const SamplePrediction p = predictionError(d.samples, j, model);
      sr += p.rotation_deg;
      st += p.translation_mm;
      if (p.pixels) {
        sp += *p.pixels;
        ++np;
      }
    }
    const double mr = sr / test.size(), mt = st / test.size();
    (*r)[c.name].push_back(mr);
    (*t)[c.name].push_back(mt);
    std::fprintf(sub, "%s,%d,%d,%s,1,%.6g,%.6g,%s\n", d.name.c_str(), N, draw, csvField(c.name).c_str(), mr, mt,
                 np ? std::to_string(sp / np).c_str() : "");
  }
}

// The paper's protocol: random subsets of N samples calibrate, the unused ones validate (Eq. 30).
void runSubsets(const Case& rc, const BenchArgs& args, FILE* md, FILE* sub, FILE* subsum) {
  const Dataset& d = rc.data;
  std::fprintf(stderr, "[real] %s: random subsets, N = 3..13, %d draws\n", d.name.c_str(), args.subset_draws);
  const std::vector<std::pair<Config, NoiseSigmas>> configs = withSigmas(rc, subsetConfigs());
  CalibrationOptions options = rc.options;
  options.validation.enabled = false;  // the unused samples are the validation here
  std::vector<int> all(d.samples.samples.size());
  std::iota(all.begin(), all.end(), 0);
  std::map<std::string, std::vector<Summary>> rot_table, trans_table;
  std::map<std::string, int> diagnosed;  // subsets on which a configuration named a setup mistake
  int subsets = 0;
  std::vector<int> sizes;
  for (int N = 3; N <= 13; ++N) {
    if (args.fast && N % 3 != 0) continue;
    if (N >= static_cast<int>(all.size())) break;
    sizes.push_back(N);
    std::map<std::string, std::vector<double>> r, t;
    std::map<std::string, int> failed;
    std::mt19937_64 rng(7000 + N);
    for (int draw = 0; draw < args.subset_draws; ++draw) {
      std::vector<int> order = all;
      std::shuffle(order.begin(), order.end(), rng);
      std::vector<int> train(order.begin(), order.begin() + N), test(order.begin() + N, order.end());
      std::sort(train.begin(), train.end());
      runDraw(rc, configs, options, N, draw, train, test, sub, &r, &t, &failed, &diagnosed);
      ++subsets;
    }
    for (const auto& entry : configs) {
      const std::string& name = entry.first.name;
      const Summary sr = summarise(r[name], failed[name]), st = summarise(t[name], failed[name]);
      rot_table[name].push_back(sr);
      trans_table[name].push_back(st);
      std::fprintf(subsum, "%s,%d,%s,%d,%d,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g\n", d.name.c_str(), N,
                   csvField(name).c_str(), sr.count, sr.failures, sr.mean, sr.median, sr.std, sr.mean_grubbs,
                   sr.std_grubbs, st.mean, st.median, st.std, st.mean_grubbs, st.std_grubbs);
    }
    std::fflush(sub);
  }
  std::vector<std::string> columns;
  for (int N : sizes) columns.push_back("N=" + std::to_string(N));
  std::vector<Config> names;
  for (const auto& entry : configs) names.push_back(entry.first);
  for (int which = 0; which < 2; ++which) {
    std::map<std::string, std::vector<MedianCell>> rows;
    for (const Config& c : names)
      for (const Summary& s : (which == 0 ? rot_table : trans_table)[c.name])
        rows[c.name].push_back({s.median, s.failures});
    printMedianTable(md,
                     "Random subsets of N samples (" + std::to_string(args.subset_draws) + " draws each), " +
                         (which == 0 ? "rotation error (deg)" : "translation error (mm)") +
                         " of the unused samples' predicted camera poses (Eq. 30): median over draws of the mean "
                         "over unused samples (failures in brackets)",
                     columns, names, rows, which == 0 ? 3 : 2);
  }
  std::string flagged;
  for (const auto& [name, count] : diagnosed)
    flagged += (flagged.empty() ? "" : ", ") + name + " " + std::to_string(count);
  std::fprintf(md, "Setup diagnosis on these %d random subsets: %s.\n\n", subsets,
               flagged.empty() ? "no configuration named a mistake on any" : ("named on some, by " + flagged).c_str());
  std::fprintf(md, "Plot: `fig7_%s.png`.\n\n", d.name.c_str());
}

void writeIntro(const BenchArgs& args, FILE* md) {
  std::fprintf(
      md,
      "Data sets from `%s` (never copied into the repository). Our methods run with the package's "
      "default settings (`config/calibration.yaml`: sigmas auto, the Eq. 30 cross-validation and the "
      "never-worse check on), mono (the data sets have one camera); `(default sigmas fixed)` is the pose "
      "refinement with the built-in sigmas as they are (the default before sigmas auto). "
      "Residual = distance of each sample's implied target pose from their mean, over every sample (the "
      "target-in-base spread for eye-in-hand); validation = Eq. 30 prediction error of held-out camera poses "
      "(leave-one-out up to 20 samples, 10-fold above; each fold calibrated as a user runs it, its own held-out "
      "checks included), medians over samples; `(auto sigmas, isotropic camera)` is the default with one "
      "camera sigma per kind (no PnP groups); pixels project the "
      "target's points with the data set's intrinsics (Tabb only; against the measured pose, no "
      "corners come with the data); the last column is the default's held-out error minus that row's, "
      "sample by sample, averaged, in standard errors of that mean (rotation, translation): above 2 the "
      "default predicts worse beyond the chance of the samples, below -2 better. The random subsets run "
      "without the cross-validation inside the "
      "calibration: their unused samples are the validation.\n\n",
      args.datasets_dir.c_str());
}

FILE* openCsv(const BenchArgs& args, const char* name, const char* header) {
  FILE* f = openOutput(args, name);
  std::fprintf(f, "%s\n", header);
  return f;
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
  writeIntro(args, md);
  const std::vector<Case> cases = loadCases(args, md);
  if (cases.empty()) {
    std::fprintf(md, "No data set found: real-data section skipped.\n\n");
    return;
  }
  FILE* full =
      openCsv(args, "real_full.csv",
              "dataset,config,ok,rms_rot_deg,rms_trans_mm,val_rot_deg,val_trans_mm,val_px,rejected,ms,metric1,metric2");
  FILE* sub = openCsv(args, "real_subsets.csv", "dataset,N,draw,config,ok,rot_deg,trans_mm,px");
  FILE* subsum = openCsv(args, "real_subsets_summary.csv",
                         "dataset,N,config,count,failures,rot_mean,rot_median,rot_std,rot_mean_grubbs,rot_std_grubbs,"
                         "trans_mean,trans_median,trans_std,trans_mean_grubbs,trans_std_grubbs");
  for (const Case& rc : cases) {
    std::fprintf(stderr, "[real] %s: every method on all %zu samples\n", rc.data.name.c_str(),
                 rc.data.samples.samples.size());
    std::fprintf(md, "### %s\n\n", rc.data.name.c_str());
    printNoiseModel(runFullTable(rc, md, full), md);
    runSubsets(rc, args, md, sub, subsum);
    std::fflush(md);
  }
  std::fclose(full);
  std::fclose(sub);
  std::fclose(subsum);
}

}  // namespace bench
}  // namespace handeye_ata
