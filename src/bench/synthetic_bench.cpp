// Monte Carlo section of handeye_bench: the paper's synthetic experiments (Fig. 5, Fig. 6 a-e) and the
// issue's target scenario, every configuration on the very same seeded data sets.
#include <cmath>
#include <cstdio>
#include <map>
#include <string>
#include <vector>

#include "handeye_ata/bench/harness.h"
#include "handeye_ata/bench/opencv_handeye.h"
#include "handeye_ata/bench/stats.h"
#include "handeye_ata/core/se3.h"

namespace handeye_ata {
namespace bench {

namespace {

struct Point {
  std::string experiment, x_label;
  double x = 0.0;
  SyntheticOptions options;
  const std::vector<Config>* configs = nullptr;
};

struct Experiment {
  std::string name, title, x_label;
  std::vector<Point> points;
  const std::vector<Config>* configs = nullptr;
};

SyntheticOptions paperBase() {
  SyntheticOptions o;
  o.num_poses = 7;  // six input motions (the paper's consecutive motions), all pairs here
  o.motion_rotation_deg = 10.0;
  o.motion_translation_m = 0.01;
  o.stereo = true;
  return o;
}

void setNoise(SyntheticOptions* o, double deg, double mm, bool robot, bool camera, bool extrinsic) {
  o->robot_noise_rotation_deg = robot ? deg : 0.0;
  o->robot_noise_translation_m = robot ? mm / 1000.0 : 0.0;
  o->camera_noise_rotation_deg = camera ? deg : 0.0;
  o->camera_noise_translation_m = camera ? mm / 1000.0 : 0.0;
  o->stereo_noise_rotation_deg = extrinsic ? deg : 0.0;
  o->stereo_noise_translation_m = extrinsic ? mm / 1000.0 : 0.0;
}

std::vector<Config> fig5Configs() {
  std::vector<Config> c;
  for (const auto& m : solverNames())
    for (bool stereo : {false, true}) c.push_back(ours(m, stereo, Refinement::None));
  c.push_back(ours("ata", false, Refinement::Pose));
  c.push_back(ours("ata", true, Refinement::Pose));
  for (const auto& m : opencvMethodNames()) c.push_back(opencv(m));
  c.push_back(limit(false));
  c.push_back(limit(true));
  return c;
}

std::vector<Config> fig6Configs() {
  std::vector<Config> c;
  for (const auto& m : solverNames()) c.push_back(ours(m, true, Refinement::None));
  c.push_back(ours("ata", true, Refinement::Motion));
  c.push_back(ours("ata", true, Refinement::Pose));
  c.push_back(ours("park", true, Refinement::Pose));
  c.push_back(ours("ata", false, Refinement::None));
  c.push_back(ours("ata", false, Refinement::Pose));
  for (const auto& m : opencvMethodNames()) c.push_back(opencv(m));
  c.push_back(limit(false));
  c.push_back(limit(true));
  return c;
}

std::vector<Config> targetConfigs() {
  std::vector<Config> c;
  for (const auto& m : solverNames())
    for (bool stereo : {false, true})
      for (Refinement r : {Refinement::None, Refinement::Motion, Refinement::Pose}) c.push_back(ours(m, stereo, r));
  c.push_back(ours("ata", true, Refinement::Pose, Sigmas::Auto));
  c.push_back(ours("ata", true, Refinement::Pose, Sigmas::DefaultsFixed));
  for (const auto& m : opencvMethodNames()) c.push_back(opencv(m));
  c.push_back(limit(false));
  c.push_back(limit(true));
  return c;
}

std::vector<Experiment> experiments(bool fast) {
  static const std::vector<Config> c5 = fig5Configs(), c6 = fig6Configs(), ct = targetConfigs();
  std::vector<Experiment> out;
  std::vector<int> levels = fast ? std::vector<int>{0, 2, 5, 10} : std::vector<int>{0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10};
  auto noiseSweep = [&](const std::string& name, const std::string& title, bool robot, bool camera, bool extrinsic,
                        const std::vector<Config>* configs) {
    Experiment e{name, title, "noise (deg and mm)", {}, configs};
    for (int k : levels) {
      SyntheticOptions o = paperBase();
      setNoise(&o, 0.2 * k, 0.2 * k, robot, camera, extrinsic);
      e.points.push_back({name, e.x_label, 0.2 * k, o, configs});
    }
    return e;
  };
  out.push_back(noiseSweep("fig5", "Fig. 5: mono vs stereo, noise on robot and camera (7 poses, 10 deg / 10 mm)", true,
                           true, false, &c5));
  {
    Experiment e{"fig6a",
                 "Fig. 6a: motion range (7 poses, 1 deg / 0.5 mm on robot and camera)",
                 "motion range (deg and mm)",
                 {},
                 &c6};
    for (int k = 1; k <= 10; ++k) {
      if (fast && k % 3 != 1) continue;
      SyntheticOptions o = paperBase();
      o.motion_rotation_deg = 3.0 * k;
      o.motion_translation_m = 0.003 * k;
      setNoise(&o, 1.0, 0.5, true, true, false);
      e.points.push_back({e.name, e.x_label, 3.0 * k, o, &c6});
    }
    out.push_back(e);
  }
  {
    Experiment e{"fig6b",
                 "Fig. 6b: number of motions (poses - 1; 10 deg / 10 mm, 1 deg / 0.5 mm on robot and camera)",
                 "motions",
                 {},
                 &c6};
    for (int m = 3; m <= 12; ++m) {
      if (fast && m % 3 != 0) continue;
      SyntheticOptions o = paperBase();
      o.num_poses = m + 1;
      setNoise(&o, 1.0, 0.5, true, true, false);
      e.points.push_back({e.name, e.x_label, static_cast<double>(m), o, &c6});
    }
    out.push_back(e);
  }
  out.push_back(noiseSweep("fig6c", "Fig. 6c: noise on the robot only (7 poses)", true, false, false, &c6));
  out.push_back(noiseSweep("fig6d", "Fig. 6d: noise on robot and camera (7 poses)", true, true, false, &c6));
  out.push_back(
      noiseSweep("fig6e", "Fig. 6e: noise on robot, camera and stereo extrinsic (7 poses)", true, true, true, &c6));
  {
    Experiment e{"target",
                 "Target scenario: 0.2 deg / 0.4 mm on robot, camera and stereo extrinsic, 10 poses, 10 deg / 10 mm",
                 "noise (deg and mm)",
                 {},
                 &ct};
    SyntheticOptions o = paperBase();
    o.num_poses = 10;
    setNoise(&o, 0.2, 0.4, true, true, true);
    e.points.push_back({e.name, "noise", 0.2, o, &ct});
    out.push_back(e);
  }
  return out;
}

struct Cell {
  std::vector<double> rot, trans, ms;
  int failures = 0;
};

std::string fmt(double v, int p) {
  char b[64];
  std::snprintf(b, sizeof(b), "%.*f", p, v);
  return b;
}

using Cells = std::map<std::string, Cell>;                   // configuration -> its trials at one point
using Tables = std::map<std::string, std::vector<Summary>>;  // configuration -> its summary per point

struct ExperimentResult {
  std::vector<Cells> cells;  // per point
  Tables rot, trans;
};

void writeCsvHeaders(FILE* trials, FILE* summary) {
  std::fprintf(trials, "experiment,x,trial,seed,config,ok,rot_deg,trans_mm,ms\n");
  std::fprintf(summary,
               "experiment,x_label,x,config,count,failures,rot_mean,rot_median,rot_std,rot_mean_grubbs,rot_std_grubbs,"
               "trans_mean,trans_median,trans_std,trans_mean_grubbs,trans_std_grubbs,rot_ratio_to_limit,"
               "trans_ratio_to_limit,ms_median\n");
}

void printSyntheticIntro(FILE* md, int trials) {
  std::fprintf(md, "## Synthetic experiments (Eqs. 25-29)\n\n");
  std::fprintf(
      md,
      "%d seeded trials per point; every configuration runs on the same data sets. Errors of "
      "parent_T_camera against the ground truth: rotation (Eqs. 28-29) in degrees, translation (Eq. 27) in "
      "millimetres; medians in the tables. `mono` uses the left camera only, `stereo` the four motion sets "
      "of Algorithm 2; `none`/`motion`/`pose` are the refinements; our refinements get the true noise "
      "sigmas except the `(auto sigmas)` row (the package's default: the sigmas estimated from the data) and the "
      "`(default sigmas fixed)` row (the built-in sigmas as they are); OpenCV's methods are mono (left camera, all "
      "pairs); "
      "the limit is the errors-in-variables maximum likelihood started at the ground truth with the true "
      "sigmas. Ratios are to the limit with the same cameras (mono limit for mono and OpenCV rows).\n\n",
      trials);
}

// The seeded trials of one point, every configuration on each trial's data; one trials CSV row per run.
Cells runPointTrials(const Experiment& e, int experiment_index, size_t p, const BenchArgs& args,
                     const CalibrationOptions& base, FILE* trials) {
  Cells cells;
  const Point& point = e.points[p];
  const NoiseSigmas sigmas = trueSigmas(point.options);
  for (int t = 0; t < args.trials; ++t) {
    SyntheticOptions o = point.options;
    o.seed = 1000000ull * experiment_index + 1000ull * p + t + 1;
    const SyntheticData d = generateSynthetic(o);
    for (const Config& c : *point.configs) {
      const Outcome out = run(c, d.samples, sigmas, &d, base);
      Cell& cell = cells[c.name];
      if (out.ok) {
        const PoseError err = poseError(out.parent_T_camera, d.parent_T_camera);
        cell.rot.push_back(err.rotation_rad * kRadToDeg);
        cell.trans.push_back(err.translation * 1000.0);
        cell.ms.push_back(out.ms);
        std::fprintf(trials, "%s,%g,%d,%llu,%s,1,%.6g,%.6g,%.4g\n", e.name.c_str(), point.x, t,
                     static_cast<unsigned long long>(o.seed), c.name.c_str(), err.rotation_rad * kRadToDeg,
                     err.translation * 1000.0, out.ms);
      } else {
        ++cell.failures;
        std::fprintf(trials, "%s,%g,%d,%llu,%s,0,,,%.4g\n", e.name.c_str(), point.x, t,
                     static_cast<unsigned long long>(o.seed), c.name.c_str(), out.ms);
      }
    }
  }
  return cells;
}

// One point's summary per configuration (with its ratios to the limit of the same cameras): into the tables and
// the summary CSV.
void summarisePoint(const Experiment& e, const Point& point, Cells& cells, ExperimentResult* res, FILE* summary) {
  for (const Config& c : *point.configs) {
    const Cell& cell = cells[c.name];
    const Summary r = summarise(cell.rot, cell.failures), tr = summarise(cell.trans, cell.failures);
    res->rot[c.name].push_back(r);
    res->trans[c.name].push_back(tr);
    const std::string lim = c.stereo ? "limit stereo" : "limit mono";
    const Cell& lc = cells[lim];
    const double lr = median(lc.rot), lt = median(lc.trans);
    const double rr = lr > 1e-9 ? r.median / lr : NAN, rt = lt > 1e-9 ? tr.median / lt : NAN;
    std::fprintf(summary, "%s,%s,%g,%s,%d,%d,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%.4g,%.4g,%.4g\n",
                 e.name.c_str(), e.x_label.c_str(), point.x, c.name.c_str(), r.count, r.failures, r.mean, r.median,
                 r.std, r.mean_grubbs, r.std_grubbs, tr.mean, tr.median, tr.std, tr.mean_grubbs, tr.std_grubbs, rr, rt,
                 median(cell.ms));
  }
}

// Every point of an experiment: its trials, then its summary.
ExperimentResult runExperiment(const Experiment& e, int experiment_index, const BenchArgs& args,
                               const CalibrationOptions& base, FILE* trials, FILE* summary) {
  std::fprintf(stderr, "[synthetic] %s (%zu points x %d trials x %zu configurations)\n", e.name.c_str(),
               e.points.size(), args.trials, e.configs->size());
  ExperimentResult res;
  res.cells.resize(e.points.size());
  for (size_t p = 0; p < e.points.size(); ++p) {
    res.cells[p] = runPointTrials(e, experiment_index, p, args, base, trials);
    summarisePoint(e, e.points[p], res.cells[p], &res, summary);
    std::fflush(trials);
  }
  return res;
}

// The target scenario's one point: a row of medians, means, spreads and ratios per configuration.
void printTargetTable(FILE* md, const Experiment& e, ExperimentResult& res) {
  std::fprintf(md,
               "| configuration | rot median | rot mean | rot std | trans median | trans mean | trans std | "
               "rot / limit | trans / limit | failures | median ms |\n|---|---|---|---|---|---|---|---|---|---|---|\n");
  const auto& cell_map = res.cells[0];
  for (const Config& c : *e.configs) {
    const Summary& r = res.rot[c.name][0];
    const Summary& tr = res.trans[c.name][0];
    const auto& lc = cell_map.at(c.stereo ? "limit stereo" : "limit mono");
    std::fprintf(md, "| %s | %.3f | %.3f | %.3f | %.2f | %.2f | %.2f | %.2f | %.2f | %d | %.2f |\n", c.name.c_str(),
                 r.median, r.mean, r.std, tr.median, tr.mean, tr.std, r.median / median(lc.rot),
                 tr.median / median(lc.trans), r.failures, median(cell_map.at(c.name).ms));
  }
  std::fprintf(md, "\n(rotation in deg, translation in mm)\n\n");
}

// A sweep's two tables of medians (rotation, translation), one column per swept value.
void printSweepTables(FILE* md, const Experiment& e, ExperimentResult& res) {
  std::vector<std::string> columns;
  for (const Point& p : e.points) columns.push_back(fmt(p.x, p.x == std::floor(p.x) ? 0 : 1));
  for (int which = 0; which < 2; ++which) {
    std::map<std::string, std::vector<MedianCell>> rows;
    for (const Config& c : *e.configs)
      for (const Summary& s : (which == 0 ? res.rot : res.trans)[c.name])
        rows[c.name].push_back({s.median, s.failures});
    printMedianTable(md,
                     which == 0 ? "Rotation error (deg), median over trials (failures in brackets)"
                                : "Translation error (mm), median over trials (failures in brackets)",
                     columns, *e.configs, rows, which == 0 ? 3 : 2);
  }
  std::fprintf(md, "x axis: %s. Plot: `%s.png`.\n\n", e.x_label.c_str(), e.name.c_str());
  std::fflush(md);
}

}  // namespace

void runSyntheticSection(const BenchArgs& args) {
  FILE* trials = openOutput(args, "synthetic_trials.csv");
  FILE* summary = openOutput(args, "synthetic_summary.csv");
  writeCsvHeaders(trials, summary);
  FILE* md = args.markdown;
  printSyntheticIntro(md, args.trials);
  CalibrationOptions base;
  base.validation.enabled = false;
  int experiment_index = 0;
  for (const Experiment& e : experiments(args.fast)) {
    ++experiment_index;
    ExperimentResult res = runExperiment(e, experiment_index, args, base, trials, summary);
    std::fprintf(md, "### %s\n\n", e.title.c_str());
    if (e.name == "target") {
      printTargetTable(md, e, res);
    } else {
      printSweepTables(md, e, res);
    }
  }
  std::fclose(trials);
  std::fclose(summary);
}

}  // namespace bench
}  // namespace handeye_ata
