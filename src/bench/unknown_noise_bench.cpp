// "Unknown noise" section of handeye_bench: noise levels drawn over a decade and told to nobody, the package's
// defaults only (sigmas auto, the Eq. 30 checks on), against the accuracy limit with the true sigmas and
// OpenCV's methods on the very same seeded data; whether the claimed 1-sigma matches the observed error; and
// the estimated sigmas against the true ones.
#include <cmath>
#include <cstdio>
#include <map>
#include <random>
#include <string>
#include <vector>

#include "handeye_ata/bench/harness.h"
#include "handeye_ata/bench/opencv_handeye.h"
#include "handeye_ata/bench/stats.h"
#include "handeye_ata/core/se3.h"

namespace handeye_ata {
namespace bench {

namespace {

std::vector<Scenario> scenarios() {
  std::vector<Scenario> out;
  {
    Scenario s{"wide", "KUKA-like wide motions, eye-in-hand, mono, 10 poses (25 deg / 0.1 m per axis)", {}};
    s.base.num_poses = 10;
    s.base.motion_rotation_deg = 25.0;
    s.base.motion_translation_m = 0.1;
    s.base.target_distance_m = 0.4;
    out.push_back(s);
  }
  {
    Scenario s{"ecm",
               "da Vinci ECM-like: small motions near the camera, stereo (4.5 mm baseline), 10 poses (8 deg / 10 mm)",
               {}};
    s.base.num_poses = 10;
    s.base.motion_rotation_deg = 8.0;
    s.base.motion_translation_m = 0.01;
    s.base.target_distance_m = 0.08;
    s.base.stereo = true;
    s.base.left_T_right = Eigen::Isometry3d(Eigen::Translation3d(0.0045, 0.0, 0.0));
    s.base.parent_T_camera = makePose(Eigen::Vector3d(0.0, 0.0, 0.3), Eigen::Vector3d(0.0, 0.002, 0.01));
    out.push_back(s);
  }
  {
    Scenario s{"eob", "eye-on-base, mono, 10 poses (25 deg / 0.1 m per axis)", {}};
    s.base.setup = Setup::EyeOnBase;
    s.base.num_poses = 10;
    s.base.motion_rotation_deg = 25.0;
    s.base.motion_translation_m = 0.1;
    s.base.target_distance_m = 0.5;
    out.push_back(s);
  }
  return out;
}

std::vector<Config> configsOf(bool stereo) {
  std::vector<Config> c = {ours("ata", stereo, Refinement::Pose, Sigmas::Auto), ours("ata", stereo, Refinement::None),
                           ours("ata", stereo, Refinement::Pose, Sigmas::DefaultsFixed)};
  for (const auto& m : opencvMethodNames()) c.push_back(opencv(m));
  c.push_back(limit(stereo));
  return c;
}

struct Column {
  std::vector<double> rot, trans;
  int failures = 0;
};

std::string sigmaCell(double truth, double estimate, const GroupEstimate& g, double scale) {
  char b[96];
  std::snprintf(b, sizeof(b), "%.3g / %.3g%s", truth * scale, estimate * scale,
                g.determined ? "" : (g.note.find("separable") != std::string::npos ? " (ns)" : " (nd)"));
  return b;
}

// What a scenario's trials give: per configuration its errors, and for the defaults their coverage, how often they
// kept the closed form, and the sigma table's rows.
struct ScenarioResult {
  std::map<std::string, Column> cols;
  Coverage coverage;
  int kept_closed_form = 0;
  std::vector<std::string> sigma_rows;
};

void writeCsvHeader(FILE* csv) {
  std::fprintf(
      csv,
      "scenario,trial,seed,config,ok,rot_deg,trans_mm,true_robot_rot_deg,true_robot_trans_mm,true_camera_rot_deg,"
      "true_camera_trans_mm,est_robot_rot_deg,est_robot_trans_mm,est_camera_rot_deg,est_camera_trans_mm,"
      "kept_closed_form\n");
}

void printUnknownNoiseIntro(FILE* md, int trials) {
  std::fprintf(md, "## Unknown noise (the package's defaults only)\n\n");
  std::fprintf(
      md,
      "%d seeded trials per scenario. Each trial draws its noise levels log-uniform and independently: %s; nobody "
      "tells the tool. `ata ... pose (auto sigmas)` is `calibrate()` with the default CalibrationOptions (sigmas auto, "
      "consensus, Eq. 30 cross-validation with never-worse-than-the-start); `(default sigmas fixed)` the "
      "built-in sigmas as they are (the default before sigmas auto); the limit is the errors-in-variables "
      "maximum likelihood with the true sigmas started at the truth; OpenCV's methods run on the left camera. "
      "Errors of parent_T_camera, medians (rotation deg / translation mm), ratios to the limit. Coverage: RMS "
      "over trials and axes of (error / claimed 1-sigma) per parent-frame axis, from the result's "
      "uncertainty (1 = the claimed sigma is right).\n\n",
      trials, unknownNoiseRanges().c_str());
}

// A row of the sigma table: the trial's true sigmas against those the defaults estimated.
std::string sigmaRow(const Scenario& sc, const SyntheticOptions& o, const Outcome& out) {
  const NoiseEstimate& n = out.noise;
  return "| " + sc.name + " | " + std::to_string(o.seed) + " | " +
         sigmaCell(o.robot_noise_rotation_deg, out.sigmas.robot_rotation_deg, n[NoiseGroup::RobotRotation], 1) + " | " +
         sigmaCell(o.robot_noise_translation_m, out.sigmas.robot_translation_m, n[NoiseGroup::RobotTranslation], 1000) +
         " | " +
         sigmaCell(o.camera_noise_rotation_deg, out.sigmas.camera_rotation_deg, n[NoiseGroup::CameraRotation], 1) +
         " | " +
         sigmaCell(o.camera_noise_translation_m, out.sigmas.camera_translation_m, n[NoiseGroup::CameraTranslation],
                   1000) +
         " |";
}

// One configuration's run on trial t: its CSV row, its errors in its column, and for the defaults their estimated
// sigmas, coverage and closed-form count (and the sigma table's row in the first five trials).
void recordRun(const Scenario& sc, int t, const SyntheticOptions& o, const SyntheticData& d, const Config& c,
               const Outcome& out, ScenarioResult* res, FILE* csv) {
  Column& col = res->cols[c.name];
  if (!out.ok) {
    ++col.failures;
    std::fprintf(csv, "%s,%d,%llu,%s,0,,,,,,,,,,,\n", sc.name.c_str(), t, static_cast<unsigned long long>(o.seed),
                 c.name.c_str());
    return;
  }
  const PoseError e = poseError(out.parent_T_camera, d.parent_T_camera);
  col.rot.push_back(e.rotation_rad * kRadToDeg);
  col.trans.push_back(e.translation * 1000.0);
  const bool is_auto = c.family == Family::Ours && c.sigmas == Sigmas::Auto;
  std::fprintf(csv, "%s,%d,%llu,%s,1,%.6g,%.6g,%.4g,%.4g,%.4g,%.4g,", sc.name.c_str(), t,
               static_cast<unsigned long long>(o.seed), c.name.c_str(), e.rotation_rad * kRadToDeg,
               e.translation * 1000.0, o.robot_noise_rotation_deg, 1000 * o.robot_noise_translation_m,
               o.camera_noise_rotation_deg, 1000 * o.camera_noise_translation_m);
  if (!is_auto) {
    std::fprintf(csv, ",,,,\n");
    return;
  }
  std::fprintf(csv, "%.4g,%.4g,%.4g,%.4g,%d\n", out.sigmas.robot_rotation_deg, 1000 * out.sigmas.robot_translation_m,
               out.sigmas.camera_rotation_deg, 1000 * out.sigmas.camera_translation_m, out.kept_closed_form ? 1 : 0);
  if (out.covariance) res->coverage.add(out.parent_T_camera, d.parent_T_camera, *out.covariance);
  res->kept_closed_form += out.kept_closed_form;
  if (t < 5) res->sigma_rows.push_back(sigmaRow(sc, o, out));
}

// The scenario's seeded trials, each with its own noise levels drawn, every configuration on each trial's data.
ScenarioResult runTrials(const Scenario& sc, int scenario_index, const std::vector<Config>& configs,
                         const BenchArgs& args, FILE* csv) {
  ScenarioResult res;
  std::mt19937_64 draw(9000 + scenario_index + 1000ull * args.seed_offset);
  for (int t = 0; t < args.trials; ++t) {
    SyntheticOptions o = sc.base;
    o.seed = 5000000ull * scenario_index + t + 1 + 100000ull * args.seed_offset;
    drawUnknownNoise(draw, &o);
    const SyntheticData d = generateSynthetic(o);
    const NoiseSigmas truth = trueSigmas(o);
    for (const Config& c : configs) {
      const Outcome out = run(c, d.samples, truth, &d, CalibrationOptions());
      recordRun(sc, t, o, d, c, out, &res, csv);
    }
    std::fflush(csv);
  }
  return res;
}

// The scenario's tables: errors per configuration against the limit, the defaults against the limit and the best
// OpenCV method with their coverage, and the estimated sigmas against the true ones.
void printScenario(FILE* md, const Scenario& sc, const std::vector<Config>& configs, ScenarioResult& res) {
  std::map<std::string, Column>& cols = res.cols;
  const std::string lim = sc.base.stereo ? "limit stereo" : "limit mono";
  const double lr = median(cols[lim].rot), lt = median(cols[lim].trans);
  double best_r = INFINITY, best_t = INFINITY;
  std::string best_r_name, best_t_name;
  for (const Config& c : configs) {
    if (c.family != Family::Opencv) continue;
    const double r = median(cols[c.name].rot), tr = median(cols[c.name].trans);
    if (r < best_r) best_r = r, best_r_name = c.name;
    if (tr < best_t) best_t = tr, best_t_name = c.name;
  }
  std::fprintf(md, "### %s\n\n", sc.title.c_str());
  std::fprintf(md,
               "| configuration | rot median | trans median | rot / limit | trans / limit | failures "
               "|\n|---|---|---|---|---|---|\n");
  for (const Config& c : configs) {
    const Column& col = cols[c.name];
    const double r = median(col.rot), tr = median(col.trans);
    std::fprintf(md, "| %s | %.3f | %.3f | %.2f | %.2f | %d |\n", c.name.c_str(), r, tr, r / lr, tr / lt, col.failures);
  }
  const Column& a = cols[configs[0].name];
  std::fprintf(md,
               "\nDefaults (%s): %.2fx / %.2fx the limit (rotation / translation); against the best OpenCV method "
               "(%s %.3f deg, %s %.3f mm) %.2fx / %.2fx. Coverage (observed / claimed): rotation %.2f, translation "
               "%.2f over %d trials with an uncertainty. The closed form was kept (never worse than the start) in "
               "%d of %d trials.\n\n",
               configs[0].name.c_str(), median(a.rot) / lr, median(a.trans) / lt, best_r_name.c_str(), best_r,
               best_t_name.c_str(), best_t, median(a.rot) / best_r, median(a.trans) / best_t, res.coverage.rotation(),
               res.coverage.translation(), res.coverage.count, res.kept_closed_form, static_cast<int>(a.rot.size()));
  std::fprintf(md,
               "Estimated against true sigmas, first five trials (true / estimated; (ns): reported not separable from "
               "its robot/camera counterpart, only their combination is determined; (nd): reported not determined):\n\n"
               "| scenario | seed | robot rot (deg) | robot trans (mm) | camera rot (deg) | camera trans (mm) |\n"
               "|---|---|---|---|---|---|\n");
  for (const auto& row : res.sigma_rows) std::fprintf(md, "%s\n", row.c_str());
  std::fprintf(md, "\n");
}

}  // namespace

void runUnknownNoiseSection(const BenchArgs& args) {
  FILE* md = args.markdown;
  FILE* csv = openOutput(args, "unknown_noise_trials.csv");
  writeCsvHeader(csv);
  printUnknownNoiseIntro(md, args.trials);
  int scenario_index = 0;
  for (const Scenario& sc : scenarios()) {
    ++scenario_index;
    const std::vector<Config> configs = configsOf(sc.base.stereo);
    std::fprintf(stderr, "[unknown noise] %s (%d trials x %zu configurations)\n", sc.name.c_str(), args.trials,
                 configs.size());
    ScenarioResult res = runTrials(sc, scenario_index, configs, args, csv);
    printScenario(md, sc, configs, res);
    std::fflush(md);
  }
  std::fclose(csv);
}

}  // namespace bench
}  // namespace handeye_ata
