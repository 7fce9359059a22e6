// Two sections of handeye_bench on the noise model, every configuration on the very same seeded data sets:
//   known_noise: 0.2 deg / 0.4 mm on the robot, both cameras and the stereo extrinsic, told to nobody: the defaults
//                (the sigmas estimated from the data) against the same calibration given the true sigmas, and the
//                accuracy limit; what the estimate of the sigmas costs where the data determine them.
//   pnp_noise:   camera noise as a PnP pose has it (position sigma (s, s, 4s) on the camera's axes, orientation
//                sigma (r, r, r/3) about the target's axes), levels drawn log-uniform per trial and told to nobody,
//                with and without samples given a wrong robot pose: the defaults against the limit with the true
//                sigmas of every axis, OpenCV's methods, and the coverage of the claimed uncertainty per axis.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <map>
#include <random>
#include <string>
#include <vector>

#include "handeye_ata/bench/harness.h"
#include "handeye_ata/bench/opencv_handeye.h"
#include "handeye_ata/core/se3.h"

namespace handeye_ata {
namespace bench {

namespace {

SyntheticOptions wideMotions(int poses, bool stereo) {
  SyntheticOptions o;
  o.num_poses = poses;
  o.motion_rotation_deg = 25.0;
  o.motion_translation_m = 0.1;
  o.target_distance_m = 0.4;
  o.stereo = stereo;
  return o;
}

// An endoscope on a remote-centre arm: pivoting about the port, the target 8 cm ahead.
SyntheticOptions remoteCentre(int poses, bool stereo) {
  SyntheticOptions o;
  o.num_poses = poses;
  o.remote_centre = true;
  o.rcm_insertion_m = 0.1;
  o.motion_rotation_deg = 12.0;
  o.motion_translation_m = 0.015;
  o.target_distance_m = 0.08;
  o.parent_T_camera = makePose(Eigen::Vector3d(0.0, 0.0, 0.3), Eigen::Vector3d(0.0, 0.002, 0.01));
  o.stereo = stereo;
  o.left_T_right = Eigen::Isometry3d(Eigen::Translation3d(0.0045, 0.0, 0.0));
  return o;
}

SyntheticOptions eyeOnBase(int poses) {
  SyntheticOptions o = wideMotions(poses, false);
  o.setup = Setup::EyeOnBase;
  o.target_distance_m = 0.5;
  return o;
}

// One configuration's errors, trial by trial (NaN where it gave no answer), so that they pair with the limit's.
struct Column {
  std::vector<double> rot, trans;
  int failures = 0;
};

std::vector<double> finite(const std::vector<double>& v) {
  std::vector<double> out;
  for (double x : v)
    if (std::isfinite(x)) out.push_back(x);
  return out;
}

// What a scenario's trials gave: per configuration the errors; for the defaults (the first configuration) the
// coverage of their claimed uncertainty, and per noise group the ratios of the estimated to the true sigma.
struct ScenarioResult {
  std::map<std::string, Column> columns;
  Coverage coverage;
  std::map<NoiseGroup, std::vector<double>> sigma_ratio;
  int kept_closed_form = 0;
};

// The samples that are not corrupted, and their truth: what the limit, knowing which samples are wrong, works on.
SyntheticData cleanPart(const SyntheticData& d) {
  if (d.corrupted.empty()) return d;
  SyntheticData clean = d;
  clean.samples.samples.clear();
  clean.truth.clear();
  for (size_t i = 0; i < d.truth.size(); ++i) {
    if (std::find(d.corrupted.begin(), d.corrupted.end(), static_cast<int>(i)) != d.corrupted.end()) continue;
    clean.samples.samples.push_back(d.samples.samples[i]);
    clean.truth.push_back(d.truth[i]);
  }
  clean.corrupted.clear();
  return clean;
}

const NoiseGroup kReportedGroups[] = {NoiseGroup::RobotRotation,     NoiseGroup::RobotTranslation,
                                      NoiseGroup::CameraRotation,    NoiseGroup::CameraRotationNormal,
                                      NoiseGroup::CameraTranslation, NoiseGroup::CameraTranslationAxial,
                                      NoiseGroup::StereoRotation,    NoiseGroup::StereoTranslation};

// Runs every configuration on `trials` data sets drawn by `draw` (trial index -> options); the first
// configuration is the defaults. One CSV row per trial and configuration.
ScenarioResult runScenario(const Scenario& sc, int trials, const std::vector<Config>& configs,
                           const std::function<SyntheticOptions(int)>& draw, FILE* csv) {
  ScenarioResult res;
  for (int t = 0; t < trials; ++t) {
    const SyntheticOptions o = draw(t);
    const SyntheticData d = generateSynthetic(o);
    const SyntheticData clean = cleanPart(d);
    const NoiseSigmas truth = trueSigmas(o);
    for (size_t k = 0; k < configs.size(); ++k) {
      const Config& c = configs[k];
      const bool limit = c.family == Family::Limit;
      const Outcome out = run(c, limit ? clean.samples : d.samples, truth, limit ? &clean : &d, CalibrationOptions());
      Column& col = res.columns[c.name];
      if (!out.ok) {
        ++col.failures;
        col.rot.push_back(NAN);
        col.trans.push_back(NAN);
        std::fprintf(csv, "%s,%d,%llu,%s,0,,\n", sc.name.c_str(), t, static_cast<unsigned long long>(o.seed),
                     c.name.c_str());
        continue;
      }
      const PoseError e = poseError(out.parent_T_camera, d.parent_T_camera);
      col.rot.push_back(e.rotation_rad * kRadToDeg);
      col.trans.push_back(e.translation * 1000.0);
      std::fprintf(csv, "%s,%d,%llu,%s,1,%.6g,%.6g\n", sc.name.c_str(), t, static_cast<unsigned long long>(o.seed),
                   c.name.c_str(), e.rotation_rad * kRadToDeg, e.translation * 1000.0);
      if (k != 0) continue;
      if (out.covariance) res.coverage.add(out.parent_T_camera, d.parent_T_camera, *out.covariance);
      res.kept_closed_form += out.kept_closed_form;
      for (NoiseGroup g : kReportedGroups) {
        if (out.noise[g].present) res.sigma_ratio[g].push_back(sigmaOf(out.sigmas, g) / sigmaOf(truth, g));
      }
    }
    std::fflush(csv);
  }
  return res;
}

// The ratio of the medians over trials (the tables' ratio to the limit).
std::string fmt2(double v) {
  char b[32];
  std::snprintf(b, sizeof(b), "%.2f", v);
  return b;
}

double ratioTo(const Column& c, const Column& limit, bool rotation) {
  return rotation ? median(finite(c.rot)) / median(finite(limit.rot))
                  : median(finite(c.trans)) / median(finite(limit.trans));
}

// The median over trials of the trial's own ratio to the limit on the same data: the same cost with far less of the
// spread of the errors from one data set to the next (two medians of 20 trials move by some 10 % on their own).
double pairedRatio(const Column& c, const Column& limit, bool rotation) {
  const std::vector<double>& a = rotation ? c.rot : c.trans;
  const std::vector<double>& b = rotation ? limit.rot : limit.trans;
  std::vector<double> r;
  for (size_t k = 0; k < a.size() && k < b.size(); ++k) r.push_back(a[k] / b[k]);
  return median(finite(r));
}

void printErrorTable(FILE* md, const std::vector<Config>& configs, ScenarioResult& res, const std::string& limit) {
  std::fprintf(md,
               "| configuration | rot median (deg) | trans median (mm) | rot / limit | trans / limit | paired rot / "
               "limit | paired trans / limit | failures |\n|---|---|---|---|---|---|---|---|\n");
  const Column& lc = res.columns[limit];
  for (const Config& c : configs) {
    const Column& col = res.columns[c.name];
    std::fprintf(md, "| %s | %.3f | %.3f | %.2f | %.2f | %.2f | %.2f | %d |\n", c.name.c_str(), median(finite(col.rot)),
                 median(finite(col.trans)), ratioTo(col, lc, true), ratioTo(col, lc, false), pairedRatio(col, lc, true),
                 pairedRatio(col, lc, false), col.failures);
  }
  std::fprintf(md,
               "\n(ratios: of the medians over trials; paired: the median over trials of each trial's error over the "
               "limit's on the same data)\n\n");
}

void printSigmaRatios(FILE* md, ScenarioResult& res) {
  std::fprintf(md, "Estimated / true sigma, median over trials (10th-90th percentile):");
  for (NoiseGroup g : kReportedGroups) {
    std::vector<double>& v = res.sigma_ratio[g];
    if (v.empty()) continue;
    std::sort(v.begin(), v.end());
    const auto at = [&](double q) { return v[static_cast<size_t>(q * (v.size() - 1) + 0.5)]; };
    std::fprintf(md, " %s %.2f (%.2f-%.2f);", toString(g).c_str(), median(v), at(0.1), at(0.9));
  }
  std::fprintf(md, "\n\n");
}

void printCoverage(FILE* md, const ScenarioResult& res) {
  const Coverage& c = res.coverage;
  std::fprintf(md,
               "Coverage of the defaults' claimed 1-sigma (RMS of error / sigma per parent-frame axis, %d trials): "
               "rotation x %.2f, y %.2f, z %.2f; translation x %.2f, y %.2f, z %.2f. The closed form was kept "
               "(never worse than the start) in %d trials.\n\n",
               c.count, c.axis(0), c.axis(1), c.axis(2), c.axis(3), c.axis(4), c.axis(5), res.kept_closed_form);
}

// One line of a section's summary: the defaults (first configuration) against the limit, and their coverage.
std::string summaryRow(const std::string& label, const std::vector<Config>& configs, ScenarioResult& res,
                       const std::string& limit) {
  const Column& lc = res.columns[limit];
  const Column& def = res.columns[configs[0].name];
  double best_r = INFINITY, best_t = INFINITY;
  for (const Config& c : configs) {
    if (c.family != Family::Opencv) continue;
    best_r = std::min(best_r, ratioTo(res.columns[c.name], lc, true));
    best_t = std::min(best_t, ratioTo(res.columns[c.name], lc, false));
  }
  double lo = INFINITY, hi = 0.0;
  for (int k = 0; k < 6; ++k) lo = std::min(lo, res.coverage.axis(k)), hi = std::max(hi, res.coverage.axis(k));
  char row[320];
  std::snprintf(row, sizeof(row), "| %s | %.2f | %.2f | %.2f | %.2f | %s | %.2f-%.2f |", label.c_str(),
                ratioTo(def, lc, true), ratioTo(def, lc, false), pairedRatio(def, lc, true),
                pairedRatio(def, lc, false),
                std::isfinite(best_r) ? (fmt2(best_r) + " / " + fmt2(best_t)).c_str() : "-", lo, hi);
  return row;
}

void printSummary(FILE* md, const std::string& first_column, const std::vector<std::string>& rows) {
  std::fprintf(md,
               "Summary, the defaults against the limit (medians over trials):\n\n| %s | rot / limit | trans / limit | "
               "paired rot / limit | paired trans / limit | best OpenCV rot / limit, trans / limit | coverage per axis "
               "(min-max) |\n|---|---|---|---|---|---|---|\n",
               first_column.c_str());
  for (const auto& row : rows) std::fprintf(md, "%s\n", row.c_str());
  std::fprintf(md, "\n");
}

}  // namespace

void runKnownNoiseSection(const BenchArgs& args) {
  FILE* md = args.markdown;
  FILE* csv = openOutput(args, "known_noise_trials.csv");
  std::fprintf(csv, "scenario,trial,seed,config,ok,rot_deg,trans_mm\n");
  std::fprintf(md, "## Known noise: what estimating the sigmas costs\n\n");
  std::fprintf(md,
               "%d seeded trials per scenario, 0.2 deg / 0.4 mm (Eq. 26) on the robot poses, the left and right "
               "camera poses and the stereo extrinsic. `(auto sigmas)` is `calibrate()` with the default "
               "CalibrationOptions (the sigmas estimated from the data); the row without it is the same calibration "
               "given the true sigmas as they are; the limit is the errors-in-variables maximum likelihood with the "
               "true sigmas started at the truth.\n\n",
               args.trials);
  const std::vector<Scenario> scenarios = {
      {"wide_stereo", "KUKA-like wide motions, eye-in-hand, stereo (5 mm baseline), 10 poses (25 deg / 0.1 m)",
       wideMotions(10, true)},
      {"rcm_stereo", "endoscope pivoting about a remote centre, stereo (4.5 mm baseline), 10 poses (12 deg / 15 mm)",
       remoteCentre(10, true)}};
  const std::vector<Config> configs = {ours("ata", true, Refinement::Pose, Sigmas::Auto),
                                       ours("ata", true, Refinement::Pose), ours("ata", true, Refinement::None),
                                       limit(true)};
  std::vector<std::string> summary;
  int index = 0;
  for (const Scenario& sc : scenarios) {
    ++index;
    std::fprintf(stderr, "[known noise] %s (%d trials x %zu configurations)\n", sc.name.c_str(), args.trials,
                 configs.size());
    ScenarioResult res = runScenario(
        sc, args.trials, configs,
        [&](int t) {
          SyntheticOptions o = sc.base;
          o.seed = 7000000ull * index + t + 1;
          o.robot_noise_rotation_deg = o.camera_noise_rotation_deg = o.stereo_noise_rotation_deg = 0.2;
          o.robot_noise_translation_m = o.camera_noise_translation_m = o.stereo_noise_translation_m = 0.0004;
          return o;
        },
        csv);
    std::fprintf(md, "### %s\n\n", sc.title.c_str());
    printErrorTable(md, configs, res, "limit stereo");
    printCoverage(md, res);
    printSigmaRatios(md, res);
    summary.push_back(summaryRow(sc.name, configs, res, "limit stereo"));
    std::fflush(md);
  }
  printSummary(md, "scenario", summary);
  std::fclose(csv);
}

void runPnpNoiseSection(const BenchArgs& args) {
  // The ranges of the draw (log-uniform, per trial): the camera's sigma across its optical axis (4 times that
  // along it) and about the target's in-plane axes (a third of it about its normal), the robot's.
  const LogRange camera_lateral{0.00005, 0.0003}, camera_tilt{0.05, 0.4};
  const LogRange robot_rotation{0.02, 0.3}, robot_translation{0.00005, 0.001};
  constexpr int kPoses = 15, kCorrupted = 2;
  FILE* md = args.markdown;
  FILE* csv = openOutput(args, "pnp_noise_trials.csv");
  std::fprintf(csv, "scenario,trial,seed,config,ok,rot_deg,trans_mm\n");
  std::fprintf(md, "## Camera noise as PnP has it\n\n");
  std::fprintf(
      md,
      "%d seeded trials per scenario and column, %d poses, mono. The camera noise of each pose is drawn in PnP's "
      "terms: position sigma (s, s, 4 s) on the camera's axes (4 times along the optical axis), orientation sigma "
      "(r, r, r / 3) about the target's axes (a third about its normal); per trial, log-uniform and told to nobody, "
      "s %.2f-%.1f mm, r %.2f-%.1f deg, robot %.2f-%.1f deg and %.2f-%.0f mm. With outliers, %d of the %d samples "
      "get a wrong robot pose (another draw of the motions). `(auto sigmas)` is `calibrate()` with the default "
      "CalibrationOptions; `(auto sigmas, isotropic camera)` the same with one camera sigma per kind (rotation, "
      "translation; the model before the PnP groups); the row without either is the same calibration given the true "
      "sigmas of every axis; the "
      "limit is the errors-in-variables maximum likelihood with the true sigmas of every axis, started at the "
      "truth, on the samples that are not wrong; OpenCV's methods use every sample.\n\n",
      args.trials, kPoses, 1000 * camera_lateral.lo, 1000 * camera_lateral.hi, camera_tilt.lo, camera_tilt.hi,
      robot_rotation.lo, robot_rotation.hi, 1000 * robot_translation.lo, 1000 * robot_translation.hi, kCorrupted,
      kPoses);
  const std::vector<Scenario> scenarios = {
      {"wide", "KUKA-like wide motions, eye-in-hand (25 deg / 0.1 m)", wideMotions(kPoses, false)},
      {"rcm", "endoscope pivoting about a remote centre, eye-in-hand (12 deg / 15 mm)", remoteCentre(kPoses, false)},
      {"eob", "eye-on-base (25 deg / 0.1 m)", eyeOnBase(kPoses)}};
  std::vector<Config> configs = {ours("ata", false, Refinement::Pose, Sigmas::Auto), oursIsotropicCamera("ata", false),
                                 ours("ata", false, Refinement::Pose), ours("ata", false, Refinement::None)};
  for (const auto& m : opencvMethodNames()) configs.push_back(opencv(m));
  configs.push_back(limit(false));
  std::vector<std::string> summary;
  int index = 0;
  for (const Scenario& sc : scenarios) {
    ++index;
    for (const int corrupted : {0, kCorrupted}) {
      std::fprintf(stderr, "[pnp noise] %s, %d wrong (%d trials x %zu configurations)\n", sc.name.c_str(), corrupted,
                   args.trials, configs.size());
      // The same noise with and without the wrong samples (they are drawn after it).
      std::mt19937_64 levels(9100 + index + 1000ull * args.seed_offset);
      ScenarioResult res = runScenario(
          sc, args.trials, configs,
          [&](int t) {
            SyntheticOptions o = sc.base;
            o.seed = 8000000ull * index + t + 1 + 100000ull * args.seed_offset;
            o.corrupted = corrupted;
            o.camera_noise_translation_m = camera_lateral.draw(levels);
            o.camera_noise_axial_m = 4.0 * o.camera_noise_translation_m;
            o.camera_noise_rotation_deg = camera_tilt.draw(levels);
            o.camera_noise_normal_deg = o.camera_noise_rotation_deg / 3.0;
            o.robot_noise_rotation_deg = robot_rotation.draw(levels);
            o.robot_noise_translation_m = robot_translation.draw(levels);
            return o;
          },
          csv);
      std::fprintf(md, "### %s, %s\n\n", sc.title.c_str(),
                   corrupted ? (std::to_string(corrupted) + " wrong samples").c_str() : "no wrong samples");
      printErrorTable(md, configs, res, "limit mono");
      printCoverage(md, res);
      printSigmaRatios(md, res);
      std::fflush(md);
      summary.push_back(summaryRow(sc.name + ", " + std::to_string(corrupted) + " wrong", configs, res, "limit mono"));
    }
  }
  printSummary(md, "scenario, wrong samples", summary);
  std::fclose(csv);
}

}  // namespace bench
}  // namespace handeye_ata
