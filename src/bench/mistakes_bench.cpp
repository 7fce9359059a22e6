// "Mistakes" section of handeye_bench: the setup mistakes users make (pipeline/diagnosis.h), each made on seeded
// synthetic sessions of three scenarios with noise levels nobody wrote down (the unknown-noise section's draw), and
// what the package's defaults say about them: the cause named (with its factor or shift), or nothing. The correct set
// of every trial is the control: a cause named there is a false alarm. On the correct sets, the verdict against the
// accuracy limit (the errors-in-variables maximum likelihood with the true sigmas, started at the truth).
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <map>
#include <random>
#include <string>
#include <vector>

#include "handeye_ata/bench/harness.h"
#include "handeye_ata/core/rcm_chain.h"
#include "handeye_ata/core/se3.h"
#include "handeye_ata/core/text.h"

namespace handeye_ata {
namespace bench {

namespace {

enum class Poses { Random, Rcm, EyeOnBase };

struct MistakeScenario {
  std::string name, title;
  SyntheticOptions base;
  Poses poses = Poses::Random;  // the generator's random ones, or drawn per trial for an RCM arm / a fixed camera
};

// The simulator's ECM profile (config/simulation/ecm.yaml): the RCM at the base origin, yaw and pitch within
// +-10 deg, insertion 50-75 mm, roll about the shaft (the optical axis) within +-45 deg; the endoscope's stereo
// camera at the tip turned 90 deg about the shaft, a 5 mm baseline; the target 125 mm beyond the RCM, tilted 15 deg.
const Eigen::Isometry3d kEcmHandEye =
    makePose(Eigen::Quaterniond(0.6991, 0.0121, -0.0046, 0.7149).normalized(), Eigen::Vector3d(0.0025, -0.0015, 0.004));
const Eigen::Isometry3d kEcmLeftTRight = makePose(Eigen::Quaterniond(0.99996, 0.0017, -0.0087, 0.0003).normalized(),
                                                  Eigen::Vector3d(0.005, 0.0001, -0.0002));

Eigen::Isometry3d ecmTarget() {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = (Eigen::AngleAxisd(15.0 * kDegToRad, Eigen::Vector3d::UnitX()) *
                Eigen::AngleAxisd(20.0 * kDegToRad, Eigen::Vector3d::UnitZ()))
                   .toRotationMatrix();
  T.translation() = Eigen::Vector3d(0.0, 0.0, 0.125);
  return T;
}

std::vector<Eigen::Isometry3d> rcmPoses(int n, std::mt19937_64& rng) {
  RcmChain chain;
  std::uniform_real_distribution<double> u(-1.0, 1.0), insertion(0.05, 0.075);
  std::vector<Eigen::Isometry3d> out;
  for (int i = 0; i < n; ++i) {
    out.push_back(chain.forward(
        Vector4d(10.0 * kDegToRad * u(rng), 10.0 * kDegToRad * u(rng), insertion(rng), 45.0 * kDegToRad * u(rng))));
  }
  return out;
}

// A camera fixed 1.35 m from the robot base looking at the workspace (0.5, 0, 0.3) m, the board 5 cm off the
// effector, held in front of the camera: board poses about the workspace centre with N(0, 0.1 m) per axis and rotation
// vectors N(0, 25 deg) per axis about the camera's orientation (the board's z away from the camera, OpenCV's
// convention).
const Eigen::Vector3d kWorkspace(0.5, 0.0, 0.3);
const Eigen::Isometry3d kEffectorTTarget = makePose(Eigen::Vector3d(0.0, 0.0, 0.0), Eigen::Vector3d(0.0, 0.0, 0.05));

Eigen::Isometry3d fixedCamera() {
  const Eigen::Vector3d position(1.2, 0.0, 0.9);
  const Eigen::Vector3d z = (kWorkspace - position).normalized();
  const Eigen::Vector3d x = z.cross(Eigen::Vector3d::UnitZ()).normalized();
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear().col(0) = x;
  T.linear().col(1) = z.cross(x);
  T.linear().col(2) = z;
  T.translation() = position;
  return T;
}

std::vector<Eigen::Isometry3d> eyeOnBasePoses(int n, std::mt19937_64& rng) {
  std::normal_distribution<double> g(0.0, 1.0);
  const Eigen::Matrix3d R = fixedCamera().linear();
  std::vector<Eigen::Isometry3d> out;
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector3d w(g(rng), g(rng), g(rng)), p(g(rng), g(rng), g(rng));
    Eigen::Isometry3d base_T_target = Eigen::Isometry3d::Identity();
    base_T_target.linear() = R * expSO3(25.0 * kDegToRad * w);
    base_T_target.translation() = kWorkspace + 0.1 * p;
    out.push_back(base_T_target * kEffectorTTarget.inverse());
  }
  return out;
}

std::vector<MistakeScenario> scenarios() {
  std::vector<MistakeScenario> out;
  {
    MistakeScenario s{"wide", "KUKA-like wide motions, eye-in-hand, mono, 15 poses (25 deg / 0.1 m per axis)", {}};
    s.base.num_poses = 15;
    s.base.motion_rotation_deg = 25.0;
    s.base.motion_translation_m = 0.1;
    s.base.target_distance_m = 0.4;
    out.push_back(s);
  }
  {
    MistakeScenario s{
        "rcm",
        "RCM endoscope holder (the simulator's ECM), stereo, 15 poses: yaw and pitch +-10 deg, roll +-45 deg "
        "about the optical axis, target 50-75 mm away",
        {},
        Poses::Rcm};
    s.base.stereo = true;
    s.base.left_T_right = kEcmLeftTRight;
    s.base.parent_T_camera = kEcmHandEye;
    s.base.anchor_T_target = ecmTarget();
    out.push_back(s);
  }
  {
    MistakeScenario s{
        "eob",
        "eye-on-base, mono, 15 poses: a camera fixed 1.35 m from the base, the board on the effector held in "
        "front of it (25 deg / 0.1 m per axis)",
        {},
        Poses::EyeOnBase};
    s.base.setup = Setup::EyeOnBase;
    s.base.parent_T_camera = fixedCamera();
    s.base.anchor_T_target = kEffectorTTarget;
    out.push_back(s);
  }
  return out;
}

// ---- the mistakes ------------------------------------------------------------------------------------------------

struct Mistake {
  std::string name;   // as in the tables
  std::string cause;  // the cause the diagnosis should name ("" = none)
  bool stereo_only = false;
  bool acceptance = true;  // counted in the acceptance figures (false: shown for information)
};

const std::vector<Mistake>& mistakes() {
  static const std::vector<Mistake> m = {
      {"correct", ""},
      {"target size 25 % off", "target_scale"},
      {"target size 10 % off", "target_scale", false, false},
      {"camera translations in mm or cm", "translation_units"},
      {"robot poses inverted", "robot_pose_inverted"},
      {"setup swapped", "setup_swapped"},
      {"camera poses inverted", "camera_pose_inverted"},
      {"paired one sample off", "pairing_shift"},
      {"left and right swapped", "stereo_swapped", true},
  };
  return m;
}

// What the mistake should be named with.
struct Expected {
  std::optional<double> factor;
  std::optional<int> shift;
};

void scaleCamera(SampleSet* set, double f) {
  for (Sample& s : set->samples) {
    s.camera_T_target.translation() *= f;
    if (s.camera_right_T_target) s.camera_right_T_target->translation() *= f;
  }
}

// The samples as the user gives them with the mistake made, and what it should be named with.
SampleSet makeMistake(const std::string& name, const SampleSet& truth, std::mt19937_64& rng, Expected* e) {
  SampleSet set = truth;
  const bool coin = std::uniform_int_distribution<int>(0, 1)(rng) == 1;
  if (name == "target size 25 % off" || name == "target size 10 % off") {
    const double f = name == "target size 25 % off" ? (coin ? 1.25 : 0.8) : (coin ? 1.1 : 1.0 / 1.1);
    scaleCamera(&set, 1.0 / f);  // the factor the camera translations must be multiplied by is f
    e->factor = f;
  } else if (name == "camera translations in mm or cm") {
    const double f = coin ? 0.001 : 0.01;
    scaleCamera(&set, 1.0 / f);
    e->factor = f;
  } else if (name == "robot poses inverted") {
    for (Sample& s : set.samples) s.base_T_effector = s.base_T_effector.inverse();
  } else if (name == "setup swapped") {
    set.setup = set.setup == Setup::EyeInHand ? Setup::EyeOnBase : Setup::EyeInHand;
  } else if (name == "camera poses inverted") {
    for (Sample& s : set.samples) {
      s.camera_T_target = s.camera_T_target.inverse();
      if (s.camera_right_T_target) s.camera_right_T_target = s.camera_right_T_target->inverse();
    }
  } else if (name == "paired one sample off") {
    // Each camera pose with the next robot pose (or the previous one): its own robot pose is `shift` samples away.
    const int k = coin ? 1 : -1;
    set.samples.clear();
    const int n = static_cast<int>(truth.samples.size());
    for (int i = 0; i < n; ++i) {
      if (i + k < 0 || i + k >= n) continue;
      Sample s = truth.samples[static_cast<size_t>(i)];
      s.base_T_effector = truth.samples[static_cast<size_t>(i + k)].base_T_effector;
      set.samples.push_back(s);
    }
    e->shift = -k;
  } else if (name == "left and right swapped") {
    for (Sample& s : set.samples) std::swap(s.camera_T_target, *s.camera_right_T_target);
  }
  return set;
}

// Named: the expected cause (or, for readings the samples cannot tell apart, among those reported with it), with its
// factor within 3 % and its shift right; `first`: as the cause itself.
bool named(const Mistake& m, const Expected& e, const Diagnosis& d, bool first = false) {
  for (const DiagnosedCause& c : d.causes) {
    const bool among = std::find(c.same_as.begin(), c.same_as.end(), m.cause) != c.same_as.end();
    if (c.cause != m.cause && (first || !among)) continue;
    if (e.factor && !(c.factor && std::abs(*c.factor / *e.factor - 1.0) <= 0.03)) continue;
    if (e.shift && !(c.shift && *c.shift == *e.shift)) continue;
    return true;
  }
  return false;
}

const std::vector<std::string> kColumns = {"none",
                                           "target_scale",
                                           "translation_units",
                                           "robot_pose_inverted",
                                           "setup_swapped",
                                           "camera_pose_inverted",
                                           "pairing_shift",
                                           "stereo_swapped",
                                           "several",
                                           "refused",
                                           "failed"};

struct Tally {
  std::map<std::string, int> diagnosed;  // by column
  int trials = 0, named = 0, first = 0;
  std::vector<double> ms;
};

// The verdict on the correct sets: against the accuracy limit of the same data.
struct VerdictTally {
  int sets = 0, near_limit = 0, poor_near_limit = 0;
  std::map<std::string, int> kinds;  // good / fair / poor
  int goal_met = 0, poor_goal_met = 0;
};

std::string verdictKind(const std::string& v) { return v.substr(0, v.find(':')); }

SyntheticData generate(const MistakeScenario& sc, uint64_t seed, std::mt19937_64& draw, SyntheticOptions* o) {
  *o = sc.base;
  o->seed = seed;
  drawUnknownNoise(draw, o);
  if (sc.poses == Poses::Rcm) o->base_T_effector = rcmPoses(15, draw);
  if (sc.poses == Poses::EyeOnBase) o->base_T_effector = eyeOnBasePoses(15, draw);
  return generateSynthetic(*o);
}

// The errors of a correct set's result and of the accuracy limit on the same samples (deg, mm; NaN: no limit).
struct Errors {
  double rotation_deg = NAN, translation_mm = NAN, limit_rotation_deg = NAN, limit_translation_mm = NAN;
};

Errors tallyVerdict(const CalibrationResult& r, const SyntheticData& d, const SyntheticOptions& o, VerdictTally* v) {
  const NoiseSigmas truth = trueSigmas(o);
  const Outcome lim = run(limit(o.stereo), d.samples, truth, &d, CalibrationOptions());
  ++v->sets;
  const std::string kind = verdictKind(r.diagnostics.verdict);
  ++v->kinds[kind];
  const PoseError e = poseError(r.parent_T_camera, d.parent_T_camera);
  Errors out;
  out.rotation_deg = e.rotation_rad * kRadToDeg;
  out.translation_mm = e.translation * 1000.0;
  if (lim.ok) {
    const PoseError l = poseError(lim.parent_T_camera, d.parent_T_camera);
    out.limit_rotation_deg = l.rotation_rad * kRadToDeg;
    out.limit_translation_mm = l.translation * 1000.0;
    if (e.rotation_rad <= 2.0 * l.rotation_rad && e.translation <= 2.0 * l.translation) {
      ++v->near_limit;
      v->poor_near_limit += kind == "poor";
    }
  }
  const AccuracyGoal goal;
  if (e.rotation_rad * kRadToDeg <= 2.0 * goal.rotation_deg && e.translation * 1000.0 <= 2.0 * goal.translation_mm) {
    ++v->goal_met;
    v->poor_goal_met += kind == "poor";
  }
  return out;
}

void printScenario(FILE* md, const MistakeScenario& sc, std::map<std::string, Tally>& tallies, const VerdictTally& v) {
  std::fprintf(md, "### %s\n\n| mistake | trials | named | named first |", sc.title.c_str());
  for (const auto& c : kColumns) std::fprintf(md, " %s |", c.c_str());
  std::fprintf(md, " median ms |\n|---|---|---|---|");
  for (size_t k = 0; k < kColumns.size(); ++k) std::fprintf(md, "---|");
  std::fprintf(md, "---|\n");
  for (const Mistake& m : mistakes()) {
    Tally& t = tallies[m.name];
    if (t.trials == 0) continue;
    const auto percent = [&](int k) {
      return m.cause.empty() ? std::string("-") : formatFixed(100.0 * k / t.trials, 1);
    };
    std::fprintf(md, "| %s%s | %d | %s | %s |", m.name.c_str(), m.acceptance ? "" : " (information)", t.trials,
                 percent(t.named).c_str(), percent(t.first).c_str());
    for (const auto& c : kColumns) std::fprintf(md, " %d |", t.diagnosed[c]);
    std::fprintf(md, " %.1f |\n", median(t.ms));
  }
  if (v.sets == 0) {
    std::fprintf(md, "\n");
    return;
  }
  const auto kind = [&](const char* k) { return v.kinds.count(k) ? v.kinds.at(k) : 0; };
  std::fprintf(md,
               "\nVerdicts on the correct sets: %d good, %d fair, %d poor of %d. Within 2x the accuracy limit's error "
               "(rotation and translation): %d sets, %d called poor. Within 2x the default accuracy goal: %d sets, %d "
               "called poor.\n\n",
               kind("good"), kind("fair"), kind("poor"), v.sets, v.near_limit, v.poor_near_limit, v.goal_met,
               v.poor_goal_met);
}

// One calibration of a trial's samples with one mistake made.
struct Trial {
  std::string as = "failed";  // the column it counts in
  bool named = false, first = false;
  double ms = 0.0;
  Errors errors;  // the correct set's
  std::optional<CalibrationResult> result;
  std::string error;
};

Trial runTrial(const Mistake& m, const SampleSet& set, const Expected& e) {
  Trial t;
  const auto t0 = std::chrono::steady_clock::now();
  try {
    t.result = calibrate(set, CalibrationOptions());
    t.ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    const Diagnosis& d = t.result->diagnosis;
    t.as = d.causes.size() > 1 ? "several" : d.causes.size() == 1 ? d.causes[0].cause : "none";
    t.named = !m.cause.empty() && named(m, e, d);
    t.first = !m.cause.empty() && named(m, e, d, true);
  } catch (const std::exception& x) {
    t.error = x.what();
    // Refused as bad input, naming the mistake (translations beyond what a pose may have, in millimetres).
    if (m.cause == "translation_units" && t.error.find("millimetres") != std::string::npos) {
      t.as = "refused";
      t.named = t.first = true;
    }
  }
  return t;
}

void writeTrial(FILE* csv, const std::string& scenario, int trial, uint64_t seed, const Mistake& m,
                const SyntheticOptions& o, const Trial& t) {
  std::fprintf(csv, "%s,%d,%llu,%s,%s,%s,%d,%d,", scenario.c_str(), trial, static_cast<unsigned long long>(seed),
               m.name.c_str(), m.cause.c_str(), t.as.c_str(), t.named ? 1 : 0, t.first ? 1 : 0);
  const DiagnosedCause* c = t.result && !t.result->diagnosis.causes.empty() ? &t.result->diagnosis.causes[0] : nullptr;
  const Errors& e = t.errors;
  std::fprintf(csv, "%.4g,%.4g,%.4g,%.4g,", e.rotation_deg, e.translation_mm, e.limit_rotation_deg,
               e.limit_translation_mm);
  std::fprintf(csv, "%s,%s,%s,%.2f,%.4g,%.4g,%.4g,%.4g,%.3g,\"%s\",\"%s\"\n",
               c && c->factor ? formatSignificant(c->estimated_factor.value_or(*c->factor), 5).c_str() : "",
               c && c->factor_sigma ? formatSignificant(*c->factor_sigma, 3).c_str() : "",
               c && c->shift ? std::to_string(*c->shift).c_str() : "", t.ms, o.robot_noise_rotation_deg,
               1000 * o.robot_noise_translation_m, o.camera_noise_rotation_deg, 1000 * o.camera_noise_translation_m,
               t.result ? t.result->diagnosis.noise_units : NAN, t.result ? t.result->diagnosis.note.c_str() : "",
               t.result ? t.result->diagnostics.verdict.c_str() : t.error.c_str());
}

void count(const Trial& t, Tally* tally) {
  ++tally->trials;
  ++tally->diagnosed[t.as];
  tally->named += t.named;
  tally->first += t.first;
  if (t.result) tally->ms.push_back(t.ms);
}

}  // namespace

void runMistakesSection(const BenchArgs& args) {
  FILE* md = args.markdown;
  FILE* csv = openOutput(args, "mistakes_trials.csv");
  std::fprintf(
      csv,
      "scenario,trial,seed,mistake,expected,diagnosed,named,named_first,err_rot_deg,err_trans_mm,limit_rot_deg,"
      "limit_trans_mm,factor,factor_sigma,shift,ms,"
      "robot_rot_deg,robot_trans_mm,camera_rot_deg,camera_trans_mm,noise_units,note,verdict\n");
  const AccuracyGoal goal;
  std::fprintf(md, "## Setup mistakes\n\n");
  std::fprintf(md,
               "%d seeded trials per scenario; every trial draws its noise levels as the unknown-noise section does "
               "(%s) and makes each mistake on the same samples. `calibrate()` with the default CalibrationOptions. "
               "A mistake is named when the diagnosis reports its cause (robot poses inverted, the setup swapped and "
               "camera poses inverted explain the samples alike and are reported together, the most plausible "
               "first: `named first` counts the cause itself), a target size with its factor within 3 %% of the "
               "truth (25 %%: the camera translations 0.8 or 1.25 times what they should be; mm or cm: 1000 or 100 "
               "times), a pairing with its shift. The columns count the cause reported first; `refused`: "
               "calibrate() refused the samples as bad input, naming millimetres (translations beyond the 1000 m a "
               "pose may have); `failed`: refused otherwise. The accuracy goal is %.2f deg / %.1f mm (the "
               "default).\n\n",
               args.trials, unknownNoiseRanges().c_str(), goal.rotation_deg, goal.translation_mm);
  std::map<std::string, Tally> overall;
  int index = 0;
  for (const MistakeScenario& sc : scenarios()) {
    ++index;
    std::fprintf(stderr, "[mistakes] %s (%d trials)\n", sc.name.c_str(), args.trials);
    std::map<std::string, Tally> tallies;
    VerdictTally verdicts;
    std::mt19937_64 draw(31000 + index + 1000ull * args.seed_offset);
    for (int t = 0; t < args.trials; ++t) {
      SyntheticOptions o;
      const uint64_t seed = 7000000ull * index + t + 1 + 100000ull * args.seed_offset;
      const SyntheticData d = generate(sc, seed, draw, &o);
      for (const Mistake& m : mistakes()) {
        if (m.stereo_only && !sc.base.stereo) continue;
        Expected e;
        Trial trial = runTrial(m, makeMistake(m.name, d.samples, draw, &e), e);
        if (m.cause.empty() && trial.result) trial.errors = tallyVerdict(*trial.result, d, o, &verdicts);
        writeTrial(csv, sc.name, t, seed, m, o, trial);
        count(trial, &tallies[m.name]);
        count(trial, &overall[m.name]);
      }
      std::fflush(csv);
    }
    printScenario(md, sc, tallies, verdicts);
    std::fflush(md);
  }
  printScenario(md, MistakeScenario{"all", "Every scenario", {}}, overall, VerdictTally());
  std::fclose(csv);
}

}  // namespace bench
}  // namespace handeye_ata
