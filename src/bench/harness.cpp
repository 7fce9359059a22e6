#include "handeye_ata/bench/harness.h"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>

#include "handeye_ata/bench/opencv_handeye.h"
#include "handeye_ata/core/error.h"
#include "handeye_ata/core/se3.h"

namespace handeye_ata {
namespace bench {

Config ours(const std::string& method, bool stereo, Refinement refine, Sigmas sigmas) {
  Config c;
  const char* suffix = sigmas == Sigmas::Auto            ? " (auto sigmas)"
                       : sigmas == Sigmas::DefaultsFixed ? " (default sigmas fixed)"
                                                         : "";
  c.name = method + (stereo ? " stereo " : " mono ") + toString(refine) + suffix;
  c.family = Family::Ours;
  c.method = method;
  c.stereo = stereo;
  c.refine = refine;
  c.sigmas = sigmas;
  return c;
}

Config oursIsotropicCamera(const std::string& method, bool stereo) {
  Config c = ours(method, stereo, Refinement::Pose, Sigmas::Auto);
  c.name = method + (stereo ? " stereo " : " mono ") + "pose (auto sigmas, isotropic camera)";
  c.camera_model = CameraNoiseModel::Isotropic;
  return c;
}

Config opencv(const std::string& method) {
  Config c;
  c.name = method;
  c.family = Family::Opencv;
  c.method = method;
  return c;
}

Config limit(bool stereo) {
  Config c;
  c.name = stereo ? "limit stereo" : "limit mono";
  c.family = Family::Limit;
  c.stereo = stereo;
  c.refine = Refinement::Pose;
  return c;
}

NoiseSigmas trueSigmas(const SyntheticOptions& o) {
  const double normal = o.camera_noise_normal_deg.value_or(o.camera_noise_rotation_deg);
  const double axial = o.camera_noise_axial_m.value_or(o.camera_noise_translation_m);
  const double r_max =
      std::max({o.robot_noise_rotation_deg, o.camera_noise_rotation_deg, normal, o.stereo_noise_rotation_deg});
  const double t_max =
      std::max({o.robot_noise_translation_m, o.camera_noise_translation_m, axial, o.stereo_noise_translation_m});
  const double r_floor = r_max > 0 ? 0.01 * r_max : 1e-3, t_floor = t_max > 0 ? 0.01 * t_max : 1e-6;
  NoiseSigmas s;
  s.robot_rotation_deg = std::max(o.robot_noise_rotation_deg, r_floor);
  s.robot_translation_m = std::max(o.robot_noise_translation_m, t_floor);
  s.camera_rotation_deg = std::max(o.camera_noise_rotation_deg, r_floor);
  s.camera_translation_m = std::max(o.camera_noise_translation_m, t_floor);
  s.camera_rotation_normal_deg = std::max(normal, r_floor);
  s.camera_translation_axial_m = std::max(axial, t_floor);
  s.stereo_rotation_deg = std::max(o.stereo_noise_rotation_deg, r_floor);
  s.stereo_translation_m = std::max(o.stereo_noise_translation_m, t_floor);
  return s;
}

namespace {

// The ranges of the unknown-noise draw (log-uniform, per trial and per kind), degrees and metres.
const LogRange kRobotRotation{0.02, 0.5}, kRobotTranslation{0.00005, 0.002};
const LogRange kCameraRotation{0.05, 0.5}, kCameraTranslation{0.0001, 0.003};
const LogRange kStereoRotation{0.01, 0.1}, kStereoTranslation{0.00002, 0.0002};

}  // namespace

void drawUnknownNoise(std::mt19937_64& rng, SyntheticOptions* o) {
  o->robot_noise_rotation_deg = kRobotRotation.draw(rng);
  o->robot_noise_translation_m = kRobotTranslation.draw(rng);
  o->camera_noise_rotation_deg = kCameraRotation.draw(rng);
  o->camera_noise_translation_m = kCameraTranslation.draw(rng);
  if (o->stereo) {
    o->stereo_noise_rotation_deg = kStereoRotation.draw(rng);
    o->stereo_noise_translation_m = kStereoTranslation.draw(rng);
  }
}

std::string unknownNoiseRanges() {
  char b[512];
  std::snprintf(b, sizeof(b),
                "robot rotation %.2f-%.1f deg, robot translation %.2f-%.0f mm, camera rotation %.2f-%.1f deg, camera "
                "translation %.1f-%.0f mm (left and right camera alike), stereo extrinsic %.2f-%.1f deg and %.2f-%.1f "
                "mm",
                kRobotRotation.lo, kRobotRotation.hi, 1000 * kRobotTranslation.lo, 1000 * kRobotTranslation.hi,
                kCameraRotation.lo, kCameraRotation.hi, 1000 * kCameraTranslation.lo, 1000 * kCameraTranslation.hi,
                kStereoRotation.lo, kStereoRotation.hi, 1000 * kStereoTranslation.lo, 1000 * kStereoTranslation.hi);
  return b;
}

SampleSet subset(const SampleSet& set, const std::vector<int>& indices) {
  SampleSet out = set;
  out.samples.clear();
  for (int i : indices) out.samples.push_back(set.samples[static_cast<size_t>(i)]);
  return out;
}

Outcome run(const Config& config, const SampleSet& set, const NoiseSigmas& sigmas, const SyntheticData* truth,
            const CalibrationOptions& base) {
  Outcome out;
  const auto t0 = std::chrono::steady_clock::now();
  try {
    switch (config.family) {
      case Family::Ours: {
        CalibrationOptions o = base;
        o.method = config.method;
        o.refine = config.refine;
        o.stereo = config.stereo ? StereoMode::On : StereoMode::Off;
        switch (config.sigmas) {
          case Sigmas::Given:
            o.refinement.sigmas = sigmas;
            o.refinement.noise.mode = SigmaMode::Fixed;
            break;
          case Sigmas::Auto:
            o.refinement.sigmas = NoiseSigmas();
            o.refinement.noise.mode = SigmaMode::Auto;
            o.refinement.noise.camera_model = config.camera_model;
            break;
          case Sigmas::DefaultsFixed:
            o.refinement.sigmas = NoiseSigmas();
            o.refinement.noise.mode = SigmaMode::Fixed;
            break;
        }
        const CalibrationResult r = calibrate(set, o);
        out.parent_T_camera = r.parent_T_camera;
        out.anchor_T_target = r.anchor_T_target;
        out.rejected = static_cast<int>(r.rejected.size());
        if (r.uncertainty) out.covariance = r.uncertainty->covariance;
        out.sigmas = r.sigmas;
        out.noise = r.noise;
        out.kept_closed_form = r.start_check && !r.start_check->kept;
        out.diagnosis = describeDiagnosis(r.diagnosis);
        out.diagnosis_note = r.diagnosis.note;
        out.ok = true;
        break;
      }
      case Family::Opencv: {
        const OpencvResult r = opencvHandEye(set, config.method);
        if (r.parent_T_camera) {
          out.parent_T_camera = *r.parent_T_camera;
          PoseData d;
          d.setup = set.setup;
          for (const auto& s : set.samples) {
            d.base_T_effector.push_back(s.base_T_effector);
            d.camera_T_target.push_back(s.camera_T_target);
          }
          out.anchor_T_target = estimateAnchorTTarget(d, out.parent_T_camera);
          out.ok = true;
        } else {
          out.error = r.error;
        }
        break;
      }
      case Family::Limit: {
        if (!truth) throw HandEyeError("the limit needs the ground truth");
        PoseData d;
        d.setup = set.setup;
        for (size_t i = 0; i < set.samples.size(); ++i) {
          d.base_T_effector.push_back(set.samples[i].base_T_effector);
          d.camera_T_target.push_back(set.samples[i].camera_T_target);
          d.start_base_T_effector.push_back(truth->truth[i].base_T_effector);
          if (config.stereo) d.camera_right_T_target.push_back(*set.samples[i].camera_right_T_target);
        }
        if (config.stereo) {
          d.left_T_right = set.left_T_right;
          d.start_left_T_right = truth->left_T_right;
        }
        RefineOptions ro;
        ro.sigmas = sigmas;
        ro.noise.mode = SigmaMode::Fixed;
        ro.compute_covariance = false;
        const RefineOutput r = refinePose(d, truth->parent_T_camera, truth->anchor_T_target, ro);
        out.parent_T_camera = r.parent_T_camera;
        out.anchor_T_target = r.anchor_T_target;
        out.ok = true;
        break;
      }
    }
  } catch (const HandEyeError& e) {
    out.ok = false;
    out.error = e.what();
  }
  out.ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  if (out.ok && !isFinite(out.parent_T_camera)) {
    out.ok = false;
    out.error = "non-finite result";
  }
  return out;
}

double LogRange::draw(std::mt19937_64& rng) const {
  return std::exp(std::uniform_real_distribution<double>(std::log(lo), std::log(hi))(rng));
}

void Coverage::add(const Eigen::Isometry3d& estimate, const Eigen::Isometry3d& truth, const Matrix6d& covariance) {
  Vector6d d;
  d << logSO3(estimate.linear() * truth.linear().transpose()), estimate.translation() - truth.translation();
  for (int k = 0; k < 6; ++k) sum[static_cast<size_t>(k)] += d(k) * d(k) / covariance(k, k);
  ++count;
}

double Coverage::axis(int k) const { return count ? std::sqrt(sum[static_cast<size_t>(k)] / count) : NAN; }
double Coverage::rotation() const { return count ? std::sqrt((sum[0] + sum[1] + sum[2]) / (3.0 * count)) : NAN; }
double Coverage::translation() const { return count ? std::sqrt((sum[3] + sum[4] + sum[5]) / (3.0 * count)) : NAN; }

void printMedianTable(FILE* md, const std::string& caption, const std::vector<std::string>& columns,
                      const std::vector<Config>& configs, std::map<std::string, std::vector<MedianCell>>& rows,
                      int decimals) {
  std::fprintf(md, "%s\n\n| configuration |", caption.c_str());
  for (const auto& c : columns) std::fprintf(md, " %s |", c.c_str());
  std::fprintf(md, "\n|---|");
  for (size_t k = 0; k < columns.size(); ++k) std::fprintf(md, "---|");
  std::fprintf(md, "\n");
  for (const Config& c : configs) {
    std::fprintf(md, "| %s |", c.name.c_str());
    for (const MedianCell& cell : rows[c.name]) {
      std::fprintf(md, " %.*f", decimals, cell.median);
      if (cell.failures) std::fprintf(md, " (%d)", cell.failures);
      std::fprintf(md, " |");
    }
    std::fprintf(md, "\n");
  }
  std::fprintf(md, "\n");
}

FILE* openOutput(const BenchArgs& args, const std::string& name) {
  std::filesystem::create_directories(args.out_dir);
  const std::string path = args.out_dir + "/" + name;
  FILE* f = std::fopen(path.c_str(), "w");
  if (!f) throw HandEyeError(path + ": cannot write");
  return f;
}

}  // namespace bench
}  // namespace handeye_ata
