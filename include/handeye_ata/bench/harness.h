// The benchmark's building blocks (make bench; docs/benchmarks.md): the configurations compared side by
// side on the very same data (this package's methods, OpenCV's, and the accuracy limit), and the
// sections of handeye_bench. Benchmarks are measurements, never tests.
#pragma once

#include <Eigen/Geometry>
#include <array>
#include <cstdio>
#include <map>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include "handeye_ata/core/synthetic.h"
#include "handeye_ata/pipeline/calibration.h"

namespace handeye_ata {
namespace bench {

enum class Family { Ours, Opencv, Limit };

/// Where our refinement's sigmas come from: the sigmas given to run() as they are (the data's true ones on
/// synthetic data), the default pipeline's estimate from the data (`sigmas: auto`, the package's default),
/// or the package's built-in default sigmas as they are (`fix_sigmas: true`, the default before `auto`).
enum class Sigmas { Given, Auto, DefaultsFixed };

struct Config {
  std::string name;  // as in the tables: "ata stereo pose", "opencv_park", "limit stereo", ...
  Family family = Family::Ours;
  std::string method;  // solver name (ours) or OpenCV method name
  bool stereo = false;
  Refinement refine = Refinement::None;
  Sigmas sigmas = Sigmas::Given;
  // Ours with Sigmas::Auto: how plain camera poses' noise is estimated (the default, or one sigma per kind as
  // before the PnP groups).
  CameraNoiseModel camera_model = CameraNoiseModel::Pnp;
};

/// Named "ata stereo pose", "ata stereo pose (auto sigmas)", "ata stereo pose (default sigmas fixed)".
Config ours(const std::string& method, bool stereo, Refinement refine, Sigmas sigmas = Sigmas::Given);
/// The defaults with the camera's noise estimated as one sigma per kind: "... (auto sigmas, isotropic camera)".
Config oursIsotropicCamera(const std::string& method, bool stereo);
Config opencv(const std::string& method);
Config limit(bool stereo);

struct Outcome {
  bool ok = false;
  std::string error;
  Eigen::Isometry3d parent_T_camera = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d anchor_T_target = Eigen::Isometry3d::Identity();
  int rejected = 0;
  double ms = 0.0;  // wall time of the solve
  // Ours: what the calibration claims (unset for the others).
  std::optional<Matrix6d> covariance;
  NoiseSigmas sigmas;
  NoiseEstimate noise;
  bool kept_closed_form = false;
  std::string diagnosis;       // the setup mistakes named (describeDiagnosis), "" when none
  std::string diagnosis_note;  // what the diagnosis did (Diagnosis::note)
};

/// Runs one configuration on `set`. `sigmas` are the refinement's sigmas for Ours with Sigmas::Given and the
/// limit's; `truth` is needed by the limit (it starts at the ground truth).
/// `options` is the base CalibrationOptions for Ours (method, stereo and refine are overridden).
Outcome run(const Config& config, const SampleSet& set, const NoiseSigmas& sigmas, const SyntheticData* truth,
            const CalibrationOptions& options);

/// The true noise sigmas of a synthetic set, with zero ones raised to 1 % of the largest of their kind so
/// that the refinements stay defined on (nearly) noise-free data.
NoiseSigmas trueSigmas(const SyntheticOptions& o);

/// The unknown-noise section's draw: every noise level of `o` log-uniform and independent (robot and camera rotation
/// and translation, and the stereo extrinsic's when o->stereo), in the ranges unknownNoiseRanges() describes.
void drawUnknownNoise(std::mt19937_64& rng, SyntheticOptions* o);
std::string unknownNoiseRanges();  // "robot rotation 0.02-0.5 deg, ..."

/// The samples listed, as a set of their own (same setup, frames, extrinsic, camera model).
SampleSet subset(const SampleSet& set, const std::vector<int>& indices);

/// A synthetic scenario of a section: its name in the tables and files, its title, the data's options.
struct Scenario {
  std::string name, title;
  SyntheticOptions base;
};

/// A noise level nobody tells the tool: drawn log-uniform in [lo, hi] per trial.
struct LogRange {
  double lo = 0.0, hi = 0.0;
  double draw(std::mt19937_64& rng) const;
};

/// Observed error against the claimed 1-sigma, axis by axis on the parent frame: per axis the RMS over trials of
/// error / sigma (1 = the claimed sigma is right).
struct Coverage {
  std::array<double, 6> sum{};
  int count = 0;
  void add(const Eigen::Isometry3d& estimate, const Eigen::Isometry3d& truth, const Matrix6d& covariance);
  double axis(int k) const;  // 0-2 rotation about x, y, z; 3-5 translation along x, y, z
  double rotation() const;   // over the three rotation axes
  double translation() const;
};

/// Arguments shared by the sections.
struct BenchArgs {
  std::string out_dir = "docs/benchmarks";
  std::string datasets_dir;  // empty: the real-data section is skipped, saying how to get the data
  int trials = 100;
  int speed_repeats = 50;
  int subset_draws = 100;
  bool fast = false;
  int seed_offset = 0;  // mistakes, unknown_noise, pnp_noise: every seed shifted by this (seeds nobody tuned on)
  std::vector<std::string> samples_files;  // the samples section's inputs
  FILE* markdown = nullptr;                // summary.md, written section by section
};

void runSyntheticSection(const BenchArgs& args);     // Fig. 5, Fig. 6 a-e and the target scenario
void runUnknownNoiseSection(const BenchArgs& args);  // noise levels nobody wrote down, defaults only
void runKnownNoiseSection(const BenchArgs& args);    // the defaults' estimated sigmas against the true ones given
void runPnpNoiseSection(const BenchArgs& args);      // camera noise as a PnP pose has it, levels nobody wrote down
void runSpeedSection(const BenchArgs& args);
void runRealSection(const BenchArgs& args);
void runSamplesSection(const BenchArgs& args);     // held-out reprojection error on --samples files
void runTimeOffsetSection(const BenchArgs& args);  // the ETH streams' time offset, consistency before and after
void runMistakesSection(const BenchArgs& args);    // setup mistakes: named or refused (pipeline/diagnosis.h)

/// A Markdown table of medians: one row per configuration, one column per swept value, the count of
/// failed runs in brackets. `rows[name][k]` is the median and failures at column k.
struct MedianCell {
  double median = 0.0;
  int failures = 0;
};
void printMedianTable(FILE* md, const std::string& caption, const std::vector<std::string>& columns,
                      const std::vector<Config>& configs, std::map<std::string, std::vector<MedianCell>>& rows,
                      int decimals);

/// CSV helpers: a file under out_dir, opened for writing (throws HandEyeError when it cannot be).
FILE* openOutput(const BenchArgs& args, const std::string& name);

}  // namespace bench
}  // namespace handeye_ata
