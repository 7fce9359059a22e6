#include "handeye_ata/pipeline/symmetry.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <optional>
#include <random>

#include "handeye_ata/core/error.h"
#include "handeye_ata/core/se3.h"
#include "handeye_ata/core/text.h"
#include "handeye_ata/solvers/park.h"

namespace handeye_ata {

namespace {

constexpr int kMaxSeedTriples = 400;  // 3-sample seeds tried (all of them when there are fewer)
constexpr int kRecheckRounds = 3;

// The samples as the hand-eye equations see them, and the reading chosen for each (0: as read, 1: turned).
struct Readings {
  Setup setup;
  std::vector<Eigen::Isometry3d> P;                 // anchor_T_parent
  std::vector<Eigen::Isometry3d> C;                 // camera_T_target as read
  std::vector<std::optional<Eigen::Isometry3d>> M;  // target_T_turned (marked samples)
  std::vector<int> reading;
  const NoiseSigmas& sigmas;
  const OutlierOptions& options;
  const MotionOptions& motion_options;
  int n() const { return static_cast<int>(P.size()); }
  bool marked(int i) const { return M[static_cast<size_t>(i)].has_value(); }
  Eigen::Isometry3d camera(int i, int r) const {
    return r ? C[static_cast<size_t>(i)] * *M[static_cast<size_t>(i)] : C[static_cast<size_t>(i)];
  }
};

// parent_T_camera and the target pose they imply, from some samples in given readings.
struct Model {
  Eigen::Isometry3d H;  // parent_T_camera
  Eigen::Isometry3d T;  // anchor_T_target
};

std::optional<Model> fitModel(const Readings& rd, const std::vector<int>& use, const std::vector<int>& reading) {
  std::vector<Eigen::Isometry3d> p, c;
  for (int i : use) {
    p.push_back(rd.P[static_cast<size_t>(i)]);
    c.push_back(rd.camera(i, reading[static_cast<size_t>(i)]));
  }
  MotionOptions mo = rd.motion_options;
  mo.pairing = Pairing::All;
  const MotionSet motions = buildMotions(p, c, mo);
  if (motions.motions.size() < 2) return std::nullopt;
  Model m;
  try {
    const Eigen::Isometry3d X = solvePark(motions.motions, SolverOptions()).camera_T_parent;
    if (!isFinite(X)) return std::nullopt;
    m.H = X.inverse();
  } catch (const HandEyeError&) {
    return std::nullopt;  // parallel rotation axes
  }
  std::vector<Eigen::Isometry3d> implied;
  for (size_t k = 0; k < p.size(); ++k) implied.push_back(p[k] * m.H * c[k]);
  m.T = implied.size() > 3 ? robustMeanPose(implied) : meanPose(implied);
  return m;
}

double units(const Readings& rd, const Model& m, int i, int r) {
  return impliedTargetUnits(rd.setup, rd.sigmas, rd.P[static_cast<size_t>(i)], m.H, rd.camera(i, r), m.T).larger();
}

// The 3-sample seeds to try: every triple when there are few, else drawn with a fixed seed; with some unmarked
// samples, only triples holding one (they fix the target frame, so no two readings of a seed are the same
// model turned).
std::vector<std::array<int, 3>> seedTriples(const Readings& rd, const std::vector<int>& unmarked) {
  const int n = rd.n();
  std::vector<std::array<int, 3>> out;
  const long long possible = static_cast<long long>(n) * (n - 1) * (n - 2) / 6;
  const auto holdsUnmarked = [&](const std::array<int, 3>& s) {
    return unmarked.empty() || !rd.marked(s[0]) || !rd.marked(s[1]) || !rd.marked(s[2]);
  };
  if (possible <= kMaxSeedTriples) {
    for (int a = 0; a < n; ++a)
      for (int b = a + 1; b < n; ++b)
        for (int c = b + 1; c < n; ++c)
          if (holdsUnmarked({a, b, c})) out.push_back({a, b, c});
    return out;
  }
  std::mt19937_64 rng(1);
  std::uniform_int_distribution<int> pick(0, n - 1);
  std::uniform_int_distribution<int> pick_unmarked(0, std::max(0, static_cast<int>(unmarked.size()) - 1));
  while (static_cast<int>(out.size()) < kMaxSeedTriples) {
    std::array<int, 3> s{unmarked.empty() ? pick(rng) : unmarked[static_cast<size_t>(pick_unmarked(rng))], pick(rng),
                         pick(rng)};
    if (s[0] == s[1] || s[1] == s[2] || s[0] == s[2]) continue;
    std::sort(s.begin(), s.end());
    out.push_back(s);
  }
  return out;
}

struct SeedScore {
  double best = std::numeric_limits<double>::infinity();
  double second = std::numeric_limits<double>::infinity();
  std::vector<int> reading;  // the best combination's, over all samples
};

// Every reading of a triple (the first sample's fixed when nothing fixes the frame): the largest distance of the
// three implied targets from their mean, for the best and the second-best combination.
SeedScore scoreTriple(const Readings& rd, const std::array<int, 3>& s, bool frame_free) {
  std::vector<int> free_members;
  for (int i : s)
    if (rd.marked(i)) free_members.push_back(i);
  if (frame_free && !free_members.empty()) free_members.erase(free_members.begin());
  SeedScore score;
  std::vector<int> reading = rd.reading;
  const std::vector<int> use(s.begin(), s.end());
  for (int combo = 0; combo < (1 << free_members.size()); ++combo) {
    for (size_t k = 0; k < free_members.size(); ++k) reading[static_cast<size_t>(free_members[k])] = (combo >> k) & 1;
    const std::optional<Model> m = fitModel(rd, use, reading);
    double worst = std::numeric_limits<double>::infinity();
    if (m) {
      worst = 0.0;
      for (int i : s) worst = std::max(worst, units(rd, *m, i, reading[static_cast<size_t>(i)]));
    }
    if (worst < score.best) {
      score.second = score.best;
      score.best = worst;
      score.reading = reading;
    } else if (worst < score.second) {
      score.second = worst;
    }
  }
  return score;
}

std::string indexList(const std::vector<int>& v) {
  std::string s;
  for (int i : v) s += (s.empty() ? "" : ", ") + std::to_string(i);
  return s;
}

std::vector<int> markedSamples(const Readings& rd) {
  std::vector<int> v;
  for (int i = 0; i < rd.n(); ++i)
    if (rd.marked(i)) v.push_back(i);
  return v;
}

// Step 1: the samples the growth starts from, their readings set in rd.reading.
std::vector<int> seed(Readings* rd) {
  std::vector<int> unmarked;
  for (int i = 0; i < rd->n(); ++i)
    if (!rd->marked(i)) unmarked.push_back(i);
  if (unmarked.size() >= 3 && fitModel(*rd, unmarked, rd->reading)) return unmarked;
  const double k = rd->options.threshold;
  SeedScore chosen;
  std::array<int, 3> chosen_triple{-1, -1, -1};
  for (const auto& s : seedTriples(*rd, unmarked)) {
    SeedScore score = scoreTriple(*rd, s, unmarked.empty());
    const bool decisive = std::isfinite(score.best) && score.second > k * std::max(score.best, 1.0);
    if (decisive && score.best < chosen.best) {
      chosen = std::move(score);
      chosen_triple = s;
    }
  }
  if (chosen_triple[0] < 0) {
    throw HandEyeError(
        "symmetric target: the motions cannot decide the readings of samples " + indexList(markedSamples(*rd)) +
        ": no 3 samples agree through the hand-eye equations in one reading only (record more poses, with rotations "
        "of the camera about different axes, or use a chessboard with cols + rows odd, which has one reading)");
  }
  rd->reading = chosen.reading;
  return {chosen_triple.begin(), chosen_triple.end()};
}

double medianUnits(const Readings& rd, const Model& m, const std::vector<int>& use) {
  std::vector<double> d;
  for (int i : use) d.push_back(units(rd, m, i, rd.reading[static_cast<size_t>(i)]));
  return median(d);
}

// A sample not yet taken: the reading that fits the model better, how far it is, and how clearly the model tells
// it from the other reading.
struct Candidate {
  int index = -1, reading = 0;
  double distance = 0.0, clarity = -1.0;
};

Candidate assess(const Readings& rd, const Model& m, int i) {
  Candidate c;
  c.index = i;
  c.distance = units(rd, m, i, 0);
  if (!rd.marked(i)) {
    c.clarity = std::numeric_limits<double>::infinity();
    return c;
  }
  const double turned = units(rd, m, i, 1);
  c.reading = turned < c.distance ? 1 : 0;
  c.clarity = std::max(turned, c.distance) / std::max(std::min(turned, c.distance), 1.0);
  c.distance = std::min(turned, c.distance);
  return c;
}

// Step 2: adds the other samples one at a time, the most clearly told first; those that fit in neither reading are
// left out of the model. Returns the samples taken.
std::vector<int> grow(Readings* rd, std::vector<int> taken) {
  std::vector<bool> in(static_cast<size_t>(rd->n()), false);
  for (int i : taken) in[static_cast<size_t>(i)] = true;
  std::optional<Model> model = fitModel(*rd, taken, rd->reading);
  size_t fitted_size = taken.size();
  while (model) {
    const double limit = rd->options.threshold * std::max(medianUnits(*rd, *model, taken), 1.0);
    Candidate best;
    for (int i = 0; i < rd->n(); ++i) {
      if (in[static_cast<size_t>(i)]) continue;
      const Candidate c = assess(*rd, *model, i);
      if (c.distance <= limit && c.clarity > best.clarity) best = c;
    }
    if (best.index < 0) {
      if (fitted_size == taken.size()) break;  // the rest fit in neither reading
      model = fitModel(*rd, taken, rd->reading);
      fitted_size = taken.size();
      continue;
    }
    rd->reading[static_cast<size_t>(best.index)] = best.reading;
    in[static_cast<size_t>(best.index)] = true;
    taken.push_back(best.index);
    if (taken.size() >= fitted_size + std::max<size_t>(1, fitted_size / 4)) {
      if (std::optional<Model> refit = fitModel(*rd, taken, rd->reading)) {
        model = refit;
        fitted_size = taken.size();
      }
    }
  }
  // The samples left out keep the reading nearer to the model (the consensus step judges them).
  if (model) {
    for (int i = 0; i < rd->n(); ++i)
      if (!in[static_cast<size_t>(i)] && rd->marked(i))
        rd->reading[static_cast<size_t>(i)] = assess(*rd, *model, i).reading;
  }
  return taken;
}

// Step 0: each stereo sample's right reading agrees with its left one through the rig.
std::vector<int> alignRightReadings(SampleSet* set) {
  std::vector<int> stereo;
  for (size_t i = 0; i < set->samples.size(); ++i)
    if (set->samples[i].camera_right_T_target) stereo.push_back(static_cast<int>(i));
  const auto extrinsic = [&](int i, int r) {
    const Sample& s = set->samples[static_cast<size_t>(i)];
    const Eigen::Isometry3d right = r ? *s.camera_right_T_target * *s.target_T_turned : *s.camera_right_T_target;
    return Eigen::Isometry3d(s.camera_T_target * right.inverse());
  };
  const auto distance = [&](int i, const Eigen::Isometry3d& E) {
    double d = poseError(extrinsic(i, 0), E).rotation_rad;
    if (set->samples[static_cast<size_t>(i)].target_T_turned)
      d = std::min(d, poseError(extrinsic(i, 1), E).rotation_rad);
    return d;
  };
  Eigen::Isometry3d left_T_right = Eigen::Isometry3d::Identity();
  if (set->left_T_right) {
    left_T_right = *set->left_T_right;
  } else {
    // The per-sample extrinsic (either reading) most samples come close to.
    double best = std::numeric_limits<double>::infinity();
    for (int j : stereo) {
      for (int r = 0; r < (set->samples[static_cast<size_t>(j)].target_T_turned ? 2 : 1); ++r) {
        const Eigen::Isometry3d E = extrinsic(j, r);
        std::vector<double> d;
        for (int i : stereo) d.push_back(distance(i, E));
        const double score = median(d);
        if (score < best) {
          best = score;
          left_T_right = E;
        }
      }
    }
  }
  std::vector<int> turned;
  for (int i : stereo) {
    Sample& s = set->samples[static_cast<size_t>(i)];
    if (!s.target_T_turned) continue;
    if (poseError(extrinsic(i, 1), left_T_right).rotation_rad < poseError(extrinsic(i, 0), left_T_right).rotation_rad) {
      turnReading(*set, i, true, &s);
      turned.push_back(i);
    }
  }
  return turned;
}

// Step 3 and the verdict: every marked sample keeps the reading nearer to the model of all the samples taken; the
// samples whose two readings both fit are named.
void recheck(Readings* rd, const std::vector<int>& taken, SymmetryResolution* out) {
  std::optional<Model> model;
  for (int round = 0; round < kRecheckRounds; ++round) {
    model = fitModel(*rd, taken, rd->reading);
    if (!model) break;
    bool changed = false;
    for (int i : markedSamples(*rd)) {
      const Candidate c = assess(*rd, *model, i);
      changed |= c.reading != rd->reading[static_cast<size_t>(i)];
      rd->reading[static_cast<size_t>(i)] = c.reading;
    }
    if (!changed) break;
  }
  if (!model) throw HandEyeError("symmetric target: the samples' motions are degenerate, so no reading can be chosen");
  const double limit = rd->options.threshold * std::max(medianUnits(*rd, *model, taken), 1.0);
  std::vector<int> undecided;
  out->margin_units = std::numeric_limits<double>::infinity();
  for (int i : markedSamples(*rd)) {
    const double d0 = units(*rd, *model, i, 0), d1 = units(*rd, *model, i, 1);
    if (std::max(d0, d1) <= limit) undecided.push_back(i);
    if (std::min(d0, d1) > limit) out->fits_neither.push_back(i);
    out->margin_units = std::min(out->margin_units, std::abs(d1 - d0));
  }
  if (!undecided.empty()) {
    throw HandEyeError("symmetric target: the motions cannot decide the reading of samples " + indexList(undecided) +
                       ": both readings (the target turned by 180 deg) agree with the other samples within " +
                       formatFixed(limit, 1) +
                       " noise units; record poses with larger rotations between them, or use a chessboard with "
                       "cols + rows odd");
  }
}

}  // namespace

SymmetryResolution resolveSymmetricReadings(SampleSet* set, const NoiseSigmas& sigmas, const OutlierOptions& options,
                                            const MotionOptions& motion_options) {
  SymmetryResolution out;
  for (const Sample& s : set->samples) out.marked += s.target_T_turned ? 1 : 0;
  if (out.marked == 0) return out;
  out.turned_right = alignRightReadings(set);
  Readings rd{set->setup, {}, {}, {}, {}, sigmas, options, motion_options};
  for (const Sample& s : set->samples) {
    rd.P.push_back(anchorTParent(set->setup, s.base_T_effector));
    rd.C.push_back(s.camera_T_target);
    rd.M.push_back(s.target_T_turned);
  }
  rd.reading.assign(set->samples.size(), 0);
  const std::vector<int> taken = grow(&rd, seed(&rd));
  recheck(&rd, taken, &out);
  // With every sample marked, the target frame is arbitrary: the one most of them were read in.
  const int turned = static_cast<int>(std::count(rd.reading.begin(), rd.reading.end(), 1));
  if (out.marked == rd.n() && 2 * turned > rd.n()) {
    for (int& r : rd.reading) r = 1 - r;
  }
  for (int i = 0; i < rd.n(); ++i) {
    if (!rd.reading[static_cast<size_t>(i)]) continue;
    Sample& s = set->samples[static_cast<size_t>(i)];
    turnReading(*set, i, false, &s);
    if (s.camera_right_T_target) turnReading(*set, i, true, &s);
    out.turned.push_back(i);
  }
  out.note = std::to_string(out.marked) + " of " + std::to_string(rd.n()) +
             " samples show a symmetric target; the motions read " + std::to_string(out.turned.size()) +
             " of them turned by 180 deg" + (out.turned.empty() ? "" : " (samples " + indexList(out.turned) + ")");
  if (!out.fits_neither.empty()) {
    out.note += "; samples " + indexList(out.fits_neither) + " agree with the others in neither reading";
  }
  return out;
}

}  // namespace handeye_ata
