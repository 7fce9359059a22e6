#include "handeye_ata/bench/guided_bench.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <fstream>
#include <iostream>
#include <limits>
#include <map>
#include <random>
#include <sstream>

#include "handeye_ata/core/error.h"
#include "handeye_ata/core/se3.h"
#include "handeye_ata/core/text.h"
#include "handeye_ata/core/workspace.h"

namespace handeye_ata {

namespace {

const double kInf = std::numeric_limits<double>::infinity();

struct Row {
  int poses = 0;     // visited
  int samples = 0;   // with the target in view
  int distinct = 0;  // of them, at distinct poses
  bool calibrated = false;
  Eigen::Vector3d predicted_rotation_deg = Eigen::Vector3d::Constant(kInf);
  Eigen::Vector3d predicted_translation_mm = Eigen::Vector3d::Constant(kInf);
  Eigen::Vector3d error_rotation_deg = Eigen::Vector3d::Constant(kInf);
  Eigen::Vector3d error_translation_mm = Eigen::Vector3d::Constant(kInf);
};

// The k-th pose's noise stream, the same for every strategy of a seed.
std::mt19937_64 noiseStream(int seed, int k) { return std::mt19937_64(1000003ULL * seed + 7919ULL * k + 17); }

Eigen::Vector3d normal3(std::mt19937_64& rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  return Eigen::Vector3d(n(rng), n(rng), n(rng));
}

Eigen::Isometry3d withNoise(const Eigen::Isometry3d& T, double sigma_rotation_rad, double sigma_translation_m,
                            std::mt19937_64& rng) {
  return T * makePose(Eigen::Vector3d(sigma_rotation_rad * normal3(rng)),
                      Eigen::Vector3d(sigma_translation_m * normal3(rng)));
}

class Session {
 public:
  Session(const GuidedScene& scene, const GuidedBenchOptions& options, int seed)
      : scene_(scene), options_(options), seed_(seed) {
    set_.setup = Setup::EyeInHand;
    if (scene.right) set_.left_T_right = scene.left_T_right;  // the stereo calibration's (exact here)
  }

  bool visible(const Vector4d& q) const {
    const Eigen::Isometry3d left =
        scene_.parent_T_camera.inverse() * scene_.chain.forward(q).inverse() * scene_.base_T_target;
    ViewLimits view = options_.next.view;
    return targetInView(scene_.left, left, scene_.target, view) &&
           (!scene_.right || targetInView(*scene_.right, scene_.left_T_right.inverse() * left, scene_.target, view));
  }

  // Visits the pose: a sample when the target is in view, then a calibration from the third sample on. `key` >= 0
  // names a workspace pose: with options.systematic, every visit of it draws the same errors.
  Row visit(const Vector4d& q, int key = -1) {
    ++poses_;
    std::mt19937_64 rng =
        options_.systematic && key >= 0 ? noiseStream(seed_, 1000000 + key) : noiseStream(seed_, poses_);
    std::normal_distribution<double> n(0.0, 1.0);
    Vector4d reported = q;
    for (int k = 0; k < 4; ++k) reported(k) += scene_.joint_error(k) * n(rng);
    const Eigen::Isometry3d base_T_effector = scene_.chain.forward(q);
    const double sr = scene_.camera_noise_rotation_deg * kDegToRad, st = scene_.camera_noise_translation_m;
    const Eigen::Isometry3d left_true =
        scene_.parent_T_camera.inverse() * base_T_effector.inverse() * scene_.base_T_target;
    const Eigen::Isometry3d left = withNoise(left_true, sr, st, rng);
    const Eigen::Isometry3d right = withNoise(scene_.left_T_right.inverse() * left_true, sr, st, rng);
    if (visible(q)) {
      Sample s;
      s.stamp = poses_;
      s.base_T_effector = scene_.chain.forward(reported);
      if (scene_.pose_error_rotation_rad > 0.0 || scene_.pose_error_translation_m > 0.0) {
        s.base_T_effector =
            withNoise(s.base_T_effector, scene_.pose_error_rotation_rad, scene_.pose_error_translation_m, rng);
      }
      s.camera_T_target = left;
      if (scene_.right) s.camera_right_T_target = right;  // drawn either way: mono and stereo share the stream
      set_.samples.push_back(s);
      // A pose is the same when its true joints are (a workspace pose, or a pattern pose clipped to the same place).
      if (std::none_of(sampled_.begin(), sampled_.end(), [&](const Vector4d& p) { return (p - q).norm() < 1e-12; }))
        ++distinct_;
      sampled_.push_back(q);
    }
    Row row;
    row.poses = poses_;
    row.samples = static_cast<int>(set_.samples.size());
    row.distinct = distinct_;
    result_.reset();
    if (set_.samples.size() >= 3) {
      try {
        result_ = calibrate(set_, options_.calibration);
      } catch (const HandEyeError&) {
      }
    }
    if (result_ && result_->uncertainty) {
      row.calibrated = true;
      row.predicted_rotation_deg = result_->uncertainty->sigma_rotation_deg;
      row.predicted_translation_mm = result_->uncertainty->sigma_translation_mm;
      row.error_rotation_deg =
          logSO3(result_->parent_T_camera.linear() * scene_.parent_T_camera.linear().transpose()) / kDegToRad;
      row.error_translation_mm =
          (result_->parent_T_camera.translation() - scene_.parent_T_camera.translation()) * 1000.0;
    }
    return row;
  }

  const SampleSet& set() const { return set_; }
  const std::optional<CalibrationResult>& result() const { return result_; }

 private:
  const GuidedScene& scene_;
  const GuidedBenchOptions& options_;
  int seed_;
  int poses_ = 0;
  int distinct_ = 0;               // samples at a pose not sampled before
  std::vector<Vector4d> sampled_;  // the true joints of the samples
  SampleSet set_;
  std::optional<CalibrationResult> result_;
};

Vector4d toJoints(const std::vector<double>& v) { return Vector4d(v[0], v[1], v[2], v[3]); }

// The seed's fixed workspace: workspace_poses RCM poses with the target in view of both cameras (the truth decides),
// the same for every strategy; empty without one.
std::vector<Candidate> seedWorkspace(const GuidedScene& scene, const GuidedBenchOptions& o, int seed) {
  std::vector<Candidate> out;
  if (o.workspace_poses <= 0) return out;
  Session view_check(scene, o, seed);
  std::mt19937_64 rng(seed * 7331ULL + 11);
  for (int round = 0; round < 1000 && static_cast<int>(out.size()) < o.workspace_poses; ++round) {
    for (const Candidate& c : sampleRcmCandidates(scene.chain, scene.limits, std::nullopt, o.workspace_poses, rng)) {
      if (static_cast<int>(out.size()) < o.workspace_poses && view_check.visible(toJoints(c.joints))) out.push_back(c);
    }
  }
  if (static_cast<int>(out.size()) < o.workspace_poses) throw HandEyeError("workspace: too few poses in view");
  return out;
}

// The start pose's key: a workspace pose of its own (visited first by every strategy).
int startKey(const GuidedBenchOptions& o) { return o.workspace_poses > 0 ? o.workspace_poses : -1; }

std::vector<Row> runGuided(const GuidedScene& scene, const GuidedBenchOptions& o, int seed,
                           std::vector<double>* suggest_ms) {
  Session session(scene, o, seed);
  std::vector<Row> rows = {session.visit(scene.start, startKey(o))};
  std::mt19937_64 rng(seed * 31ULL + 5);
  const std::vector<Candidate> workspace = seedWorkspace(scene, o, seed);
  ViewModel view{scene.left, scene.right, scene.target};
  std::vector<Eigen::Isometry3d> avoid;  // poses that gave no sample (the node's ~take_sample failures)
  while (static_cast<int>(rows.size()) < o.max_poses) {
    Vector4d next = scene.start;
    int key = startKey(o);
    if (!session.set().samples.empty()) {
      const auto t0 = std::chrono::steady_clock::now();
      const DesignState state = session.result()
                                    ? designStateFromResult(session.set(), *session.result())
                                    : designStateFromGuess(session.set(), scene.prior_guess,
                                                           o.calibration.refinement.sigmas, scene.right.has_value());
      const InformationModel model(state, o.next);
      const std::vector<Candidate> candidates =
          workspace.empty() ? sampleRcmCandidates(scene.chain, scene.limits, std::nullopt, o.candidates, rng)
                            : workspace;
      int index = 0;
      try {
        index = suggestNextPose(model, candidates, view, avoid).index;
      } catch (const HandEyeError&) {
      }
      next = toJoints(candidates[static_cast<size_t>(index)].joints);
      key = workspace.empty() ? -1 : index;
      suggest_ms->push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
    }
    const int before = rows.back().samples;
    rows.push_back(session.visit(next, key));
    if (rows.back().samples == before) avoid.push_back(scene.chain.forward(next));
  }
  return rows;
}

std::vector<Row> runRandom(const GuidedScene& scene, const GuidedBenchOptions& o, int seed) {
  Session session(scene, o, seed);
  std::vector<Row> rows = {session.visit(scene.start, startKey(o))};
  std::mt19937_64 rng(seed * 131ULL + 3);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const std::vector<Candidate> workspace = seedWorkspace(scene, o, seed);
  while (!workspace.empty() && static_cast<int>(rows.size()) < o.max_poses) {
    std::uniform_int_distribution<size_t> pick(0, workspace.size() - 1);
    const size_t index = pick(rng);
    rows.push_back(session.visit(toJoints(workspace[index].joints), static_cast<int>(index)));
  }
  while (static_cast<int>(rows.size()) < o.max_poses) {
    Vector4d q;
    for (int attempt = 0; attempt < 10000; ++attempt) {
      for (int k = 0; k < 4; ++k)
        q(k) = scene.limits.lower(k) + u(rng) * (scene.limits.upper(k) - scene.limits.lower(k));
      if (session.visible(q)) break;
    }
    rows.push_back(session.visit(q));
  }
  return rows;
}

// easy_handeye's pattern around the start (see the header), in joints.
std::vector<Vector4d> easyHandeyePattern(const GuidedScene& scene, const GuidedBenchOptions& o) {
  const double a = o.easy_handeye_angle_deg * kDegToRad, t = o.easy_handeye_translation_m;
  const Vector4d s = scene.start;
  std::vector<Vector4d> out;
  // Each pose clipped to the joint limits, then moved back towards the start until the target is in view, as a
  // person adapting the pattern to the camera would (easy_handeye checks no view).
  Session view_check(scene, o, 0);
  auto add = [&](int joint, double delta) {
    Vector4d q = s;
    q(joint) += delta;
    q = scene.limits.clamp(q);
    for (int shrink = 0; shrink < 10 && !view_check.visible(q); ++shrink) q = s + 0.7 * (q - s);
    out.push_back(q);
  };
  for (double f : {1.0, 0.5}) {
    // Rotations about the tip's x (a pivot: yaw), y (pitch), z (roll), each + then -.
    for (int joint : {0, 1, 3}) {
      add(joint, f * a);
      add(joint, -f * a);
    }
  }
  const double insertion = s(2);
  add(1, std::atan2(t / 2, insertion));  // x + t/2: the pivot that moves the tip as far
  add(1, -std::atan2(t / 2, insertion));
  add(0, -std::atan2(t, insertion));  // y + t (yaw about x moves the tip along -y)
  add(0, std::atan2(t, insertion));
  add(2, t / 3);  // z + t/3: the insertion
  return out;
}

std::vector<Row> runEasyHandeye(const GuidedScene& scene, const GuidedBenchOptions& o, int seed) {
  Session session(scene, o, seed);
  std::vector<Row> rows = {session.visit(scene.start, startKey(o))};
  for (const Vector4d& q : easyHandeyePattern(scene, o)) rows.push_back(session.visit(q));
  return rows;
}

double medianOf(std::vector<double> v) {
  if (v.empty()) return kInf;
  std::sort(v.begin(), v.end());
  const size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

struct Curve {  // per pose count: median predicted and RMS observed, largest axis
  std::vector<double> predicted_rotation, predicted_translation, observed_rotation, observed_translation;
  std::vector<double> calibrated;  // fraction of seeds with a calibration
  std::vector<double> distinct;    // mean distinct poses sampled
  // RMS over the calibrated seeds of error / claimed 1-sigma per axis (rotation x y z, translation x y z): 1 when the
  // claimed 1-sigma is honest.
  std::vector<Eigen::Matrix<double, 6, 1>> coverage;
};

Curve summarise(const std::vector<std::vector<Row>>& runs) {
  Curve c;
  size_t n = 0;
  for (const auto& r : runs) n = std::max(n, r.size());
  for (size_t k = 0; k < n; ++k) {
    std::vector<double> pr, pt;
    Eigen::Vector3d sr = Eigen::Vector3d::Zero(), st = Eigen::Vector3d::Zero();
    Eigen::Matrix<double, 6, 1> z2 = Eigen::Matrix<double, 6, 1>::Zero();
    int calibrated = 0, count = 0;
    double distinct = 0.0;
    bool all = true;
    for (const auto& r : runs) {
      if (k >= r.size()) continue;
      ++count;
      distinct += r[k].distinct;
      pr.push_back(r[k].predicted_rotation_deg.maxCoeff());
      pt.push_back(r[k].predicted_translation_mm.maxCoeff());
      if (!r[k].calibrated) {
        all = false;
        continue;
      }
      ++calibrated;
      sr += r[k].error_rotation_deg.cwiseAbs2();
      st += r[k].error_translation_mm.cwiseAbs2();
      z2.head<3>() += r[k].error_rotation_deg.cwiseQuotient(r[k].predicted_rotation_deg).cwiseAbs2();
      z2.tail<3>() += r[k].error_translation_mm.cwiseQuotient(r[k].predicted_translation_mm).cwiseAbs2();
    }
    c.distinct.push_back(count ? distinct / count : 0.0);
    c.coverage.push_back(calibrated ? Eigen::Matrix<double, 6, 1>((z2 / calibrated).cwiseSqrt())
                                    : Eigen::Matrix<double, 6, 1>::Constant(kInf));
    c.predicted_rotation.push_back(medianOf(pr));
    c.predicted_translation.push_back(medianOf(pt));
    // The observed 1-sigma needs every seed calibrated (a seed without a calibration has no error to count).
    c.observed_rotation.push_back(all && calibrated ? std::sqrt((sr / calibrated).maxCoeff()) : kInf);
    c.observed_translation.push_back(all && calibrated ? std::sqrt((st / calibrated).maxCoeff()) : kInf);
    c.calibrated.push_back(count ? static_cast<double>(calibrated) / count : 0.0);
  }
  return c;
}

// The first pose count (1-based) whose value is at most `level`; 0 = never.
int posesTo(const std::vector<double>& curve, double level) {
  for (size_t k = 0; k < curve.size(); ++k) {
    if (curve[k] <= level) return static_cast<int>(k) + 1;
  }
  return 0;
}

std::string count(int n) { return n ? std::to_string(n) : "never"; }

std::string fewer(int guided, int other) {
  if (!guided || !other) return "-";
  return formatFixed(100.0 * (1.0 - static_cast<double>(guided) / other), 0) + " %";
}

const std::vector<std::string> kStrategies = {"guided", "random", "easy_handeye"};

using Runs = std::map<std::string, std::vector<std::vector<Row>>>;  // strategy -> per seed, per pose

// guided_trials.csv, opened and with its header.
std::ofstream openTrialsCsv(const std::string& out_dir) {
  std::ofstream csv(out_dir + "/guided_trials.csv");
  if (!csv) throw HandEyeError(out_dir + "/guided_trials.csv: cannot write");
  csv << "strategy,seed,poses,samples,calibrated,predicted_rot_deg_x,predicted_rot_deg_y,predicted_rot_deg_z,"
         "predicted_trans_mm_x,predicted_trans_mm_y,predicted_trans_mm_z,error_rot_deg_x,error_rot_deg_y,"
         "error_rot_deg_z,error_trans_mm_x,error_trans_mm_y,error_trans_mm_z\n";
  return csv;
}

// One trial's rows of guided_trials.csv (nan for what was not computed).
void writeTrialRows(std::ostream& csv, const std::string& name, int seed, const std::vector<Row>& rows) {
  for (const Row& r : rows) {
    csv << name << "," << seed << "," << r.poses << "," << r.samples << "," << r.calibrated;
    for (const auto* v :
         {&r.predicted_rotation_deg, &r.predicted_translation_mm, &r.error_rotation_deg, &r.error_translation_mm}) {
      for (int k = 0; k < 3; ++k) csv << "," << (std::isfinite((*v)(k)) ? formatFixed((*v)(k), 6) : "nan");
    }
    csv << "\n";
  }
}

// Every seed's trial of the three strategies, each written to the CSV as the seed finishes.
Runs runAllSeeds(const GuidedScene& scene, const GuidedBenchOptions& o, std::ostream& csv,
                 std::vector<double>* suggest_ms) {
  Runs runs;
  for (int seed = o.first_seed; seed < o.first_seed + o.seeds; ++seed) {
    runs["guided"].push_back(runGuided(scene, o, seed, suggest_ms));
    runs["random"].push_back(runRandom(scene, o, seed));
    runs["easy_handeye"].push_back(runEasyHandeye(scene, o, seed));
    for (const auto& name : kStrategies) writeTrialRows(csv, name, seed, runs[name].back());
    std::cerr << "seed " << seed - o.first_seed + 1 << "/" << o.seeds << " done\r" << std::flush;
  }
  std::cerr << "\n";
  return runs;
}

// "0.123 deg, 0.456 mm", or "-" when either is not known.
std::string figure(double r, double t) {
  return std::isfinite(r) && std::isfinite(t) ? formatFixed(r, 3) + " deg, " + formatFixed(t, 3) + " mm" : "-";
}

// The 1-sigma per pose count from the third pose on, predicted and observed, one column pair per strategy.
void writeCurveTable(std::ostream& md, const std::map<std::string, Curve>& curves) {
  md << "| poses | guided predicted | guided observed | random predicted | random observed | easy_handeye predicted | "
        "easy_handeye observed |\n|---|---|---|---|---|---|---|\n";
  const size_t n = curves.at("guided").predicted_rotation.size();
  for (size_t k = 2; k < n; ++k) {
    md << "| " << k + 1;
    for (const auto& name : kStrategies) {
      const Curve& c = curves.at(name);
      if (k < c.predicted_rotation.size()) {
        md << " | " << figure(c.predicted_rotation[k], c.predicted_translation[k]) << " | "
           << figure(c.observed_rotation[k], c.observed_translation[k]);
      } else {
        md << " | - | -";
      }
    }
    md << " |\n";
  }
}

struct Level {
  std::string name;
  int at;  // random's pose count whose 1-sigma is the level; 0: the goal
};

// The levels random reaches at 10, 12, 15 and 20 poses (those it has), and the goal.
std::vector<Level> levelsToReach(const Curve& random) {
  std::vector<Level> levels;
  for (int at : {10, 12, 15, 20}) {
    if (at <= static_cast<int>(random.predicted_rotation.size())) {
      levels.push_back({"random's at " + std::to_string(at) + " poses", at});
    }
  }
  levels.push_back({"goal", 0});
  return levels;
}

// Poses each strategy needs to reach each level, predicted and observed, rotation and translation.
void writeLevelsTable(std::ostream& md, const std::map<std::string, Curve>& curves, const GuidedBenchOptions& o) {
  md << "\nPoses needed to reach a 1-sigma level (largest axis), and how many fewer the guided poses need:\n\n"
     << "| level | kind | guided | random | easy_handeye | fewer than random | fewer than easy_handeye |\n"
     << "|---|---|---|---|---|---|---|\n";
  // A level of the predicted rows is random's predicted 1-sigma at that many poses, one of the observed rows its
  // observed 1-sigma.
  for (const Level& l : levelsToReach(curves.at("random"))) {
    for (const bool observed : {false, true}) {
      for (const bool rotation : {true, false}) {
        auto curve = [&](const std::string& name) -> const std::vector<double>& {
          const Curve& c = curves.at(name);
          return observed ? (rotation ? c.observed_rotation : c.observed_translation)
                          : (rotation ? c.predicted_rotation : c.predicted_translation);
        };
        const double v = l.at == 0 ? (rotation ? o.next.goal_rotation_deg : o.next.goal_translation_mm)
                                   : curve("random")[static_cast<size_t>(l.at) - 1];
        if (!std::isfinite(v)) continue;
        const int g = posesTo(curve("guided"), v), r = posesTo(curve("random"), v),
                  e = posesTo(curve("easy_handeye"), v);
        md << "| " << l.name << ": " << formatFixed(v, 3) << (rotation ? " deg" : " mm") << " | "
           << (observed ? "observed" : "predicted") << " | " << count(g) << " | " << count(r) << " | " << count(e)
           << " | " << fewer(g, r) << " | " << fewer(g, e) << " |\n";
      }
    }
  }
}

// Distinct poses and coverage (RMS of error / claimed 1-sigma per axis) at 12 poses and at the last pose count.
void writeCoverageTable(std::ostream& md, const std::map<std::string, Curve>& curves) {
  md << "\nDistinct poses sampled (mean over seeds) and coverage, the RMS over seeds of error / claimed 1-sigma per "
        "axis (1 = honest; above 1 the claimed 1-sigma is optimistic):\n\n"
     << "| strategy | poses | distinct poses | rotation x | y | z | translation x | y | z |\n"
     << "|---|---|---|---|---|---|---|---|---|\n";
  for (const auto& name : kStrategies) {
    const Curve& c = curves.at(name);
    std::vector<size_t> at;
    if (c.coverage.size() > 12) at.push_back(11);
    if (!c.coverage.empty()) at.push_back(c.coverage.size() - 1);
    for (const size_t k : at) {
      md << "| " << name << " | " << k + 1 << " | " << formatFixed(c.distinct[k], 1);
      for (int a = 0; a < 6; ++a) {
        md << " | " << (std::isfinite(c.coverage[k](a)) ? formatFixed(c.coverage[k](a), 2) : "-");
      }
      md << " |\n";
    }
  }
}

// guided_summary.md: the setting, the curves, the poses to each level and the suggestion time.
std::string summaryMarkdown(const std::map<std::string, Curve>& curves, const GuidedBenchOptions& o,
                            const std::vector<double>& suggest_ms, bool stereo) {
  std::ostringstream md;
  md << "Simulated ECM (" << (stereo ? "stereo" : "mono") << " camera), " << o.seeds << " seeds (" << o.first_seed
     << " to " << o.first_seed + o.seeds - 1 << "), "
     << (o.workspace_poses > 0 ? "a fixed workspace of " + std::to_string(o.workspace_poses) +
                                     " poses per seed (guided scores them all, random picks among them), "
                               : std::to_string(o.candidates) + " candidates per suggestion, ")
     << (o.systematic ? "each visit of a pose repeating its first visit's errors"
                      : "errors drawn afresh at every visit")
     << ", criterion " << toString(o.next.criterion) << ", revisit_correlation "
     << formatFixed(o.next.revisit_correlation, 2)
     << ". Largest axis: predicted = median over seeds of the calibration's 1-sigma; "
     << "observed = RMS error against the truth over seeds.\n\n";
  writeCurveTable(md, curves);
  writeLevelsTable(md, curves, o);
  writeCoverageTable(md, curves);
  md << "\nSuggestion time (" << (o.workspace_poses > 0 ? o.workspace_poses : o.candidates)
     << " candidates, the view check of " << (stereo ? "both cameras" : "the camera") << " included): median "
     << formatFixed(medianOf(suggest_ms), 1) << " ms over " << suggest_ms.size() << " suggestions.\n";
  return md.str();
}

}  // namespace

void runGuidedBench(const GuidedScene& scene, const GuidedBenchOptions& o, const std::string& out_dir) {
  std::ofstream csv = openTrialsCsv(out_dir);
  std::vector<double> suggest_ms;
  const Runs runs = runAllSeeds(scene, o, csv, &suggest_ms);
  std::map<std::string, Curve> curves;
  for (const auto& name : kStrategies) curves[name] = summarise(runs.at(name));
  const std::string md = summaryMarkdown(curves, o, suggest_ms, scene.right.has_value());
  std::ofstream(out_dir + "/guided_summary.md") << md;
  std::cout << md;
}

}  // namespace handeye_ata
