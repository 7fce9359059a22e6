#include "handeye_ata/io/yaml_io.h"

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <ctime>
#include <filesystem>
#include <sstream>

#include "handeye_ata/core/error.h"
#include "handeye_ata/core/projection.h"
#include "handeye_ata/core/se3.h"
#include "handeye_ata/core/yaml_util.h"

namespace handeye_ata {

namespace {

constexpr int kMaxImageSide = 100000;  // pixels; a camera_info larger than this is not a camera

void checkFormat(const YAML::Node& root, const char* expected) {
  const std::string format = yamlText(yamlRequired(root, "format", ""), "format");
  if (format != expected) failField("format", "is '" + format + "', expected '" + expected + "'");
}

Setup readSetup(const YAML::Node& root) {
  const std::string text = yamlText(yamlRequired(root, "setup", ""), "setup");
  try {
    return parseSetup(text);
  } catch (const HandEyeError& e) {
    failField("setup", e.what());
  }
}

std::string isoTimeNow() {
  char buf[32];
  const std::time_t now = std::time(nullptr);
  std::strftime(buf, sizeof(buf), "%Y-%m-%dT%H:%M:%SZ", std::gmtime(&now));
  return buf;
}

CameraModel parseCameraInfo(const YAML::Node& node, const std::string& field) {
  if (!node.IsMap()) failField(field, "expected a mapping {width, height, distortion_model, K, D}");
  CameraModel m;
  if (node["width"]) m.width = yamlCount(node["width"], field + ".width", kMaxImageSide);
  if (node["height"]) m.height = yamlCount(node["height"], field + ".height", kMaxImageSide);
  if (node["distortion_model"]) m.distortion_model = yamlText(node["distortion_model"], field + ".distortion_model");
  const Eigen::Matrix<double, 9, 1> K = yamlVector<9>(yamlRequired(node, "K", field), field + ".K");
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) m.K(r, c) = K(3 * r + c);
  if (const YAML::Node D = node["D"]) {
    if (!D.IsSequence()) failField(field + ".D", "expected a list of numbers");
    for (size_t k = 0; k < D.size(); ++k) m.D.push_back(yamlDouble(D[k], field + ".D[" + std::to_string(k) + "]"));
  }
  try {
    checkCameraModel(m, field);
  } catch (const HandEyeError& e) {
    failField(field, e.what());
  }
  return m;
}

void emitCameraInfo(YAML::Emitter& out, const CameraModel& m) {
  out << YAML::BeginMap;
  out << YAML::Key << "width" << YAML::Value << m.width;
  out << YAML::Key << "height" << YAML::Value << m.height;
  out << YAML::Key << "distortion_model" << YAML::Value << m.distortion_model;
  Eigen::Matrix<double, 9, 1> K;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) K(3 * r + c) = m.K(r, c);
  out << YAML::Key << "K" << YAML::Value;
  yamlEmitVector(out, K.data(), 9);
  out << YAML::Key << "D" << YAML::Value;
  yamlEmitVector(out, m.D.data(), static_cast<int>(m.D.size()));
  out << YAML::EndMap;
}

}  // namespace

namespace {

std::vector<Eigen::Vector2d> parseCorners(const YAML::Node& node, const std::string& field) {
  if (!node.IsSequence()) failField(field, "expected a list of [u, v]");
  std::vector<Eigen::Vector2d> corners;
  for (size_t k = 0; k < node.size(); ++k) {
    corners.push_back(yamlVector<2>(node[k], field + "[" + std::to_string(k) + "]"));
  }
  return corners;
}

std::vector<int> parseIndices(const YAML::Node& node, const std::string& field) {
  if (!node.IsSequence()) failField(field, "expected a list of target point indices");
  std::vector<int> ids;
  for (size_t k = 0; k < node.size(); ++k) {
    const std::string where = field + "[" + std::to_string(k) + "]";
    const double v = yamlDouble(node[k], where);
    if (v != std::floor(v) || v < 0.0 || v > 1e9) failField(where, "expected a non-negative integer");
    ids.push_back(static_cast<int>(v));
  }
  return ids;
}

// The corners of one camera of a sample and their target point indices, checked against the set's target points.
void parseSampleCorners(const YAML::Node& s, const std::string& field, const SampleSet& set, bool right,
                        Sample* sample) {
  const std::string corners_key = right ? "corners_right" : "corners";
  const std::string ids_key = right ? "corner_ids_right" : "corner_ids";
  const YAML::Node corners = s[corners_key];
  const YAML::Node ids = s[ids_key];
  if (!corners && !ids) return;
  if (right && !sample->camera_right_T_target)
    failField(field + "." + (corners ? corners_key : ids_key), "given without camera_right");
  if (!corners) failField(field + "." + ids_key, "given without " + corners_key);
  (right ? sample->corners_right : sample->corners) = parseCorners(corners, field + "." + corners_key);
  if (ids) (right ? sample->corner_ids_right : sample->corner_ids) = parseIndices(ids, field + "." + ids_key);
  const std::string problem = cornersProblem(set, *sample, right);
  if (!problem.empty()) failField(field + "." + (ids ? ids_key : corners_key), problem);
}

// 36 numbers, row-major, symmetric positive definite.
Matrix6d parseCovariance(const YAML::Node& node, const std::string& field) {
  const Eigen::Matrix<double, 36, 1> v = yamlVector<36>(node, field);
  const Matrix6d C = Eigen::Map<const Eigen::Matrix<double, 6, 6, Eigen::RowMajor>>(v.data());
  if (!isCovariance(C)) failField(field, "not a symmetric positive definite 6x6 matrix (36 numbers, row-major)");
  return C;
}

Matrix6d parseScatter(const YAML::Node& node, const std::string& field) {
  const Eigen::Matrix<double, 36, 1> v = yamlVector<36>(node, field);
  const Matrix6d C = Eigen::Map<const Eigen::Matrix<double, 6, 6, Eigen::RowMajor>>(v.data());
  if (!isPositiveSemidefinite(C)) {
    failField(field, "not a symmetric positive semi-definite 6x6 matrix (36 numbers, row-major)");
  }
  return C;
}

void emitIndices(YAML::Emitter& out, const char* key, const std::vector<int>& ids) {
  if (ids.empty()) return;
  out << YAML::Key << key << YAML::Value << YAML::Flow << YAML::BeginSeq;
  for (const int id : ids) out << id;
  out << YAML::EndSeq;
}

void emitCorners(YAML::Emitter& out, const char* key, const std::vector<Eigen::Vector2d>& corners) {
  if (corners.empty()) return;
  out << YAML::Key << key << YAML::Value << YAML::Flow << YAML::BeginSeq;
  for (const auto& c : corners) yamlEmitVector(out, c.data(), 2);
  out << YAML::EndSeq;
}

void emitCovariance(YAML::Emitter& out, const char* key, const std::optional<Matrix6d>& C) {
  if (!C) return;
  const Eigen::Matrix<double, 6, 6, Eigen::RowMajor> R = *C;
  out << YAML::Key << key << YAML::Value;
  yamlEmitVector(out, R.data(), 36);
}

}  // namespace

// ---- samples ---------------------------------------------------------------------------------------

namespace {

// The `frames` mapping: the frame names it gives (normalised); the others keep their defaults.
void parseFrames(const YAML::Node& frames, Frames* out) {
  if (!frames.IsMap()) failField("frames", "expected a mapping");
  auto read = [&](const char* key, std::string* value) {
    if (frames[key]) *value = normalizedFrame(yamlText(frames[key], std::string("frames.") + key));
  };
  read("robot_base", &out->robot_base);
  read("robot_effector", &out->robot_effector);
  read("camera", &out->camera);
  read("camera_right", &out->camera_right);
  read("target", &out->target);
}

// What a samples file holds beside its samples: setup, frames, stereo extrinsic, camera models, target points.
SampleSet parseSessionHeader(const YAML::Node& root) {
  SampleSet set;
  set.setup = readSetup(root);
  if (const YAML::Node frames = root["frames"]) parseFrames(frames, &set.frames);
  if (const YAML::Node stereo = root["stereo"]) {
    if (!stereo.IsNull()) set.left_T_right = parsePose(stereo, "stereo");
  }
  if (const YAML::Node info = root["camera_info"]) {
    if (!info.IsNull()) set.camera_info = parseCameraInfo(info, "camera_info");
  }
  if (const YAML::Node info = root["camera_info_right"]) {
    if (!info.IsNull()) set.camera_info_right = parseCameraInfo(info, "camera_info_right");
  }
  if (const YAML::Node points = root["target_points"]) {
    if (!points.IsSequence()) failField("target_points", "expected a list of [x, y, z]");
    for (size_t k = 0; k < points.size(); ++k) {
      set.target_points.push_back(yamlVector<3>(points[k], "target_points[" + std::to_string(k) + "]"));
    }
  }
  return set;
}

// A sample's covariances, its pause's observation count and its cameras' scatter, when given.
void parseSampleSpread(const YAML::Node& s, const std::string& field, Sample* sample) {
  if (const YAML::Node c = s["camera_covariance"]) {
    sample->camera_covariance = parseCovariance(c, field + ".camera_covariance");
  }
  if (const YAML::Node c = s["camera_right_covariance"]) {
    if (!sample->camera_right_T_target) failField(field + ".camera_right_covariance", "given without camera_right");
    sample->camera_right_covariance = parseCovariance(c, field + ".camera_right_covariance");
  }
  if (const YAML::Node n = s["observations"]) {
    const double v = yamlDouble(n, field + ".observations");
    if (v != std::floor(v) || v < 0.0 || v > 1e9) failField(field + ".observations", "expected a non-negative integer");
    sample->observations = static_cast<int>(v);
  }
  if (const YAML::Node c = s["camera_scatter"]) sample->camera_scatter = parseScatter(c, field + ".camera_scatter");
  if (const YAML::Node c = s["camera_right_scatter"]) {
    if (!sample->camera_right_T_target) failField(field + ".camera_right_scatter", "given without camera_right");
    sample->camera_right_scatter = parseScatter(c, field + ".camera_right_scatter");
  }
}

// One entry of `samples` (`field` names it): stamp, poses, corners (checked against the set's target points) and
// their spread.
Sample parseSample(const YAML::Node& s, const std::string& field, const SampleSet& set) {
  if (!s.IsMap()) failField(field, "expected a mapping");
  Sample sample;
  if (s["stamp"]) sample.stamp = yamlDouble(s["stamp"], field + ".stamp");
  sample.base_T_effector = parsePose(yamlRequired(s, "robot", field), field + ".robot");
  sample.camera_T_target = parsePose(yamlRequired(s, "camera", field), field + ".camera");
  if (s["camera_right"] && !s["camera_right"].IsNull()) {
    sample.camera_right_T_target = parsePose(s["camera_right"], field + ".camera_right");
  }
  parseSampleCorners(s, field, set, false, &sample);
  parseSampleCorners(s, field, set, true, &sample);
  parseSampleSpread(s, field, &sample);
  if (const YAML::Node turn = s["symmetric"]) {
    if (!turn.IsNull()) {
      sample.target_T_turned = parsePose(turn, field + ".symmetric");
      const std::string problem = symmetricTurnProblem(set, *sample.target_T_turned);
      if (!problem.empty()) failField(field + ".symmetric", problem);
    }
  }
  return sample;
}

}  // namespace

SampleSet parseSamples(const std::string& yaml_text, const std::string& source) {
  const YAML::Node root = loadYamlMapping(yaml_text, source);
  try {
    checkFormat(root, kSamplesFormat);
    SampleSet set = parseSessionHeader(root);
    const YAML::Node samples = yamlRequired(root, "samples", "");
    if (!samples.IsSequence()) failField("samples", "expected a list");
    for (size_t i = 0; i < samples.size(); ++i) {
      set.samples.push_back(parseSample(samples[i], "samples[" + std::to_string(i) + "]", set));
    }
    return set;
  } catch (const YamlFieldError& e) {
    throw HandEyeError(source + ": " + e.what());
  } catch (const YAML::Exception& e) {
    throw HandEyeError(source + ": unexpected structure (" + e.what() + ")");
  }
}

SampleSet loadSamples(const std::string& path) { return parseSamples(readTextFile(path, kMaxDataFileBytes), path); }

std::string samplesToYaml(const SampleSet& set) {
  YAML::Emitter out;
  out.SetDoublePrecision(17);
  out << YAML::BeginMap;
  out << YAML::Key << "format" << YAML::Value << kSamplesFormat;
  out << YAML::Key << "setup" << YAML::Value << toString(set.setup);
  out << YAML::Key << "frames" << YAML::Value << YAML::Flow << YAML::BeginMap;
  out << YAML::Key << "robot_base" << YAML::Value << set.frames.robot_base;
  out << YAML::Key << "robot_effector" << YAML::Value << set.frames.robot_effector;
  out << YAML::Key << "camera" << YAML::Value << set.frames.camera;
  out << YAML::Key << "camera_right" << YAML::Value << set.frames.camera_right;
  out << YAML::Key << "target" << YAML::Value << set.frames.target;
  out << YAML::EndMap;
  if (set.left_T_right) {
    out << YAML::Key << "stereo" << YAML::Value;
    emitPose(out, *set.left_T_right);
  }
  if (set.camera_info) {
    out << YAML::Key << "camera_info" << YAML::Value;
    emitCameraInfo(out, *set.camera_info);
  }
  if (set.camera_info_right) {
    out << YAML::Key << "camera_info_right" << YAML::Value;
    emitCameraInfo(out, *set.camera_info_right);
  }
  if (!set.target_points.empty()) {
    out << YAML::Key << "target_points" << YAML::Value << YAML::BeginSeq;
    for (const auto& p : set.target_points) yamlEmitVector(out, p.data(), 3);
    out << YAML::EndSeq;
  }
  out << YAML::Key << "samples" << YAML::Value << YAML::BeginSeq;
  for (const auto& s : set.samples) {
    out << YAML::BeginMap;
    out << YAML::Key << "stamp" << YAML::Value << s.stamp;
    out << YAML::Key << "robot" << YAML::Value;
    emitPose(out, s.base_T_effector);
    out << YAML::Key << "camera" << YAML::Value;
    emitPose(out, s.camera_T_target);
    if (s.camera_right_T_target) {
      out << YAML::Key << "camera_right" << YAML::Value;
      emitPose(out, *s.camera_right_T_target);
    }
    emitCorners(out, "corners", s.corners);
    emitIndices(out, "corner_ids", s.corner_ids);
    emitCorners(out, "corners_right", s.corners_right);
    emitIndices(out, "corner_ids_right", s.corner_ids_right);
    emitCovariance(out, "camera_covariance", s.camera_covariance);
    emitCovariance(out, "camera_right_covariance", s.camera_right_covariance);
    if (s.observations > 0) out << YAML::Key << "observations" << YAML::Value << s.observations;
    emitCovariance(out, "camera_scatter", s.camera_scatter);
    emitCovariance(out, "camera_right_scatter", s.camera_right_scatter);
    if (s.target_T_turned) {
      out << YAML::Key << "symmetric" << YAML::Value;
      emitPose(out, *s.target_T_turned);
    }
    out << YAML::EndMap;
  }
  out << YAML::EndSeq << YAML::EndMap;
  return std::string(out.c_str()) + "\n";
}

void saveSamples(const std::string& path, const SampleSet& set) { writeFileAtomically(path, samplesToYaml(set)); }

// ---- results ---------------------------------------------------------------------------------------

namespace {

void emitUncertainty(YAML::Emitter& out, const Uncertainty& u) {
  out << YAML::BeginMap;
  out << YAML::Key << "sigma_rotation_deg" << YAML::Value;
  yamlEmitVector(out, u.sigma_rotation_deg.data(), 3);
  out << YAML::Key << "sigma_translation_mm" << YAML::Value;
  yamlEmitVector(out, u.sigma_translation_mm.data(), 3);
  out << YAML::Key << "reduced_chi2" << YAML::Value << u.reduced_chi2;
  out << YAML::Key << "covariance" << YAML::Value;
  yamlEmitVector(out, u.covariance.data(), 36);
  out << YAML::Comment("6x6 row-major, [rotation vector (rad); translation (m)] on parent_frame axes");
  out << YAML::EndMap;
}

// The sigmas the refinement used and what their estimate says about each group.
void emitNoise(YAML::Emitter& out, const CalibrationResult& r) {
  const NoiseEstimate& n = r.noise;
  auto present = [&](NoiseGroup g) { return n.mode == SigmaMode::Fixed || n[g].present; };
  out << YAML::Key << "sigmas" << YAML::Value << YAML::Flow << YAML::BeginMap;
  out << YAML::Key << "mode" << YAML::Value << toString(n.mode);
  out << YAML::Key << "robot_rotation_deg" << YAML::Value << r.sigmas.robot_rotation_deg;
  out << YAML::Key << "robot_translation_m" << YAML::Value << r.sigmas.robot_translation_m;
  out << YAML::Key << "camera_rotation_deg" << YAML::Value << r.sigmas.camera_rotation_deg;
  out << YAML::Key << "camera_translation_m" << YAML::Value << r.sigmas.camera_translation_m;
  out << YAML::Key << "camera_rotation_normal_deg" << YAML::Value << r.sigmas.camera_rotation_normal_deg;
  out << YAML::Key << "camera_translation_axial_m" << YAML::Value << r.sigmas.camera_translation_axial_m;
  if (r.stereo) {
    out << YAML::Key << "stereo_rotation_deg" << YAML::Value << r.sigmas.stereo_rotation_deg;
    out << YAML::Key << "stereo_translation_m" << YAML::Value << r.sigmas.stereo_translation_m;
  }
  if (n[NoiseGroup::CameraCovariance].present) {
    out << YAML::Key << "camera_covariance_scale" << YAML::Value << r.sigmas.camera_covariance_scale;
  }
  if (r.refine == Refinement::Reprojection) out << YAML::Key << "pixel_px" << YAML::Value << r.sigmas.pixel_px;
  out << YAML::EndMap;
  if (n.mode == SigmaMode::Fixed) {
    // Sigmas used as they are (given so, or fixed by a choice the notes tell): no estimate, but what was decided.
    if (n.notes.empty()) return;
    out << YAML::Key << "noise" << YAML::Value << YAML::BeginMap;
    out << YAML::Comment("the sigmas were used as they are; how they came to be");
    out << YAML::Key << "notes" << YAML::Value << YAML::BeginSeq;
    for (const auto& note : n.notes) out << note;
    out << YAML::EndSeq << YAML::EndMap;
    return;
  }
  out << YAML::Key << "noise" << YAML::Value << YAML::BeginMap;
  out << YAML::Comment("the sigmas estimated from the residuals (variance components), group by group");
  out << YAML::Key << "iterations" << YAML::Value << n.iterations;
  out << YAML::Key << "converged" << YAML::Value << n.converged;
  out << YAML::Key << "groups" << YAML::Value << YAML::BeginMap;
  for (int g = 0; g < kNoiseGroups; ++g) {
    const NoiseGroup group = static_cast<NoiseGroup>(g);
    const GroupEstimate& e = n[group];
    if (!present(group) || !e.present) continue;
    out << YAML::Key << toString(group) << YAML::Value << YAML::Flow << YAML::BeginMap;
    out << YAML::Key << "sigma" << YAML::Value << e.sigma;
    out << YAML::Key << "unit" << YAML::Value << unitOf(group);
    out << YAML::Key << "prior" << YAML::Value << e.prior;
    if (e.merged_into) out << YAML::Key << "merged_into" << YAML::Value << toString(*e.merged_into);
    // null when the data do not determine the sigma (no finite uncertainty): a result holds no infinite figure.
    out << YAML::Key << "relative_uncertainty" << YAML::Value;
    if (std::isfinite(e.relative_uncertainty)) {
      out << e.relative_uncertainty;
    } else {
      out << YAML::Null;
    }
    out << YAML::Key << "determined" << YAML::Value << e.determined;
    out << YAML::Key << "residuals" << YAML::Value << e.residuals;
    out << YAML::Key << "redundancy" << YAML::Value << e.redundancy;
    if (!e.note.empty()) out << YAML::Key << "note" << YAML::Value << e.note;
    out << YAML::EndMap;
  }
  out << YAML::EndMap;
  out << YAML::Key << "inseparable" << YAML::Value << YAML::BeginSeq;
  for (const auto& p : n.inseparable) {
    out << YAML::Flow << YAML::BeginMap;
    out << YAML::Key << "groups" << YAML::Value << YAML::Flow << YAML::BeginSeq << toString(p.a) << toString(p.b)
        << YAML::EndSeq;
    out << YAML::Key << "correlation" << YAML::Value << p.correlation;
    out << YAML::EndMap;
  }
  out << YAML::EndSeq;
  out << YAML::Key << "notes" << YAML::Value << YAML::BeginSeq;
  for (const auto& note : n.notes) out << note;
  out << YAML::EndSeq << YAML::EndMap;
}

void emitMedians(YAML::Emitter& out, const char* key, const Validation& v) {
  out << YAML::Key << key << YAML::Value << YAML::Flow << YAML::BeginMap;
  out << YAML::Key << "rotation_deg" << YAML::Value << v.median_rotation_deg;
  out << YAML::Key << "translation_mm" << YAML::Value << v.median_translation_mm;
  if (v.median_pixels) out << YAML::Key << "pixels" << YAML::Value << *v.median_pixels;
  out << YAML::EndMap;
}

void emitCheck(YAML::Emitter& out, const char* key, const char* comment, const PredictionCheck& c) {
  out << YAML::Key << key << YAML::Value << YAML::BeginMap;
  out << YAML::Comment(comment);
  out << YAML::Key << "kept" << YAML::Value << (c.kept ? c.name : c.alternative_name);
  out << YAML::Key << "score" << YAML::Value << c.score;
  out << YAML::Key << "difference_sigmas" << YAML::Value << c.difference_sigmas;
  out << YAML::Key << "reason" << YAML::Value << c.reason;
  emitMedians(out, c.name.c_str(), c.validation);
  emitMedians(out, c.alternative_name.c_str(), c.alternative);
  out << YAML::EndMap;
}

void emitResiduals(YAML::Emitter& out, const std::vector<SampleResidual>& residuals) {
  out << YAML::BeginSeq;
  for (const auto& s : residuals) {
    out << YAML::Flow << YAML::BeginMap;
    out << YAML::Key << "index" << YAML::Value << s.index;
    out << YAML::Key << "rotation_deg" << YAML::Value << s.rotation_deg;
    out << YAML::Key << "translation_mm" << YAML::Value << s.translation_mm;
    out << YAML::EndMap;
  }
  out << YAML::EndSeq;
}

void emitStats(YAML::Emitter& out, const char* key, double mean, double median, double max) {
  out << YAML::Key << key << YAML::Value << YAML::Flow << YAML::BeginMap;
  out << YAML::Key << "mean" << YAML::Value << mean;
  out << YAML::Key << "median" << YAML::Value << median;
  out << YAML::Key << "max" << YAML::Value << max;
  out << YAML::EndMap;
}

void emitTimeOffset(YAML::Emitter& out, const TimeOffsetReport& report) {
  out << YAML::Key << "time_offset" << YAML::Value << YAML::BeginMap;
  out << YAML::Comment("camera stamp minus robot stamp of the same instant");
  out << YAML::Key << "applied_ms" << YAML::Value << report.applied_s * 1000.0;
  out << YAML::Comment("the samples were paired with the robot pose at camera stamp - this");
  if (report.estimate) {
    const TimeOffsetEstimate& e = *report.estimate;
    out << YAML::Key << "estimate" << YAML::Value << YAML::BeginMap;
    out << YAML::Key << "offset_ms" << YAML::Value << e.offset_s * 1000.0;
    if (e.sigma_s) out << YAML::Key << "sigma_ms" << YAML::Value << *e.sigma_s * 1000.0;
    out << YAML::Key << "method" << YAML::Value << e.method;
    out << YAML::Key << "correlation" << YAML::Value << YAML::Flow << YAML::BeginMap;
    out << YAML::Key << "offset_ms" << YAML::Value << e.correlation.offset_s * 1000.0;
    out << YAML::Key << "peak" << YAML::Value << e.correlation.peak;
    out << YAML::Key << "overlap_s" << YAML::Value << e.correlation.overlap_s;
    out << YAML::Key << "moving_s" << YAML::Value << e.correlation.moving_s;
    out << YAML::Key << "max_speed_deg_s" << YAML::Value << e.correlation.max_speed_deg_s;
    out << YAML::Key << "robot_poses" << YAML::Value << e.correlation.robot_poses;
    out << YAML::Key << "camera_poses" << YAML::Value << e.correlation.camera_poses;
    out << YAML::EndMap;
    if (e.sigma_s) {
      out << YAML::Key << "refinement" << YAML::Value << YAML::Flow << YAML::BeginMap;
      out << YAML::Key << "samples" << YAML::Value << e.refine_samples;
      out << YAML::Key << "reduced_chi2" << YAML::Value << e.reduced_chi2;
      out << YAML::Key << "correlation_time" << YAML::Value << e.correlation_time;
      out << YAML::EndMap;
    }
    out << YAML::Key << "warnings" << YAML::Value << YAML::BeginSeq;
    for (const auto& w : e.warnings) out << w;
    out << YAML::EndSeq << YAML::EndMap;
  }
  out << YAML::EndMap;
}

void emitFigures(YAML::Emitter& out, const char* key, const std::vector<Figure>& figures) {
  out << YAML::Key << key << YAML::Value << YAML::Flow << YAML::BeginMap;
  for (const Figure& f : figures) out << YAML::Key << f.first << YAML::Value << f.second;
  out << YAML::EndMap;
}

// The setup mistakes the samples show (pipeline/diagnosis.h): the result above them is the reading as given.
void emitDiagnosis(YAML::Emitter& out, const Diagnosis& d) {
  out << YAML::Key << "diagnosis" << YAML::Value << YAML::BeginSeq;
  for (const DiagnosedCause& c : d.causes) {
    out << YAML::BeginMap;
    out << YAML::Key << "cause" << YAML::Value << c.cause;
    if (!c.same_as.empty()) {
      out << YAML::Key << "same_as" << YAML::Value << YAML::Flow << YAML::BeginSeq;
      for (const auto& a : c.same_as) out << a;
      out << YAML::EndSeq;
    }
    out << YAML::Key << "summary" << YAML::Value << c.summary;
    if (c.factor) out << YAML::Key << "factor" << YAML::Value << *c.factor;
    if (c.factor_sigma) out << YAML::Key << "factor_sigma" << YAML::Value << *c.factor_sigma;
    if (c.estimated_factor) out << YAML::Key << "estimated_factor" << YAML::Value << *c.estimated_factor;
    if (c.shift) out << YAML::Key << "shift" << YAML::Value << *c.shift;
    if (c.time_offset_s) out << YAML::Key << "time_offset_ms" << YAML::Value << *c.time_offset_s * 1000.0;
    if (!c.samples.empty()) {
      out << YAML::Key << "samples" << YAML::Value << YAML::Flow << YAML::BeginSeq;
      for (int i : c.samples) out << i;
      out << YAML::EndSeq;
    }
    out << YAML::Key << "evidence" << YAML::Value << YAML::BeginMap;
    emitFigures(out, "given", c.given);
    emitFigures(out, "reread", c.reread);
    out << YAML::Key << "difference_sigmas" << YAML::Value << c.difference_sigmas;
    out << YAML::EndMap;
    out << YAML::Key << "fix" << YAML::Value << YAML::BeginSeq;
    for (const auto& f : c.fix) out << f;
    out << YAML::EndSeq;
    if (c.parent_T_camera) {
      out << YAML::Key << "transform_if_fixed" << YAML::Value;
      emitPose(out, *c.parent_T_camera);
    }
    out << YAML::EndMap;
  }
  out << YAML::EndSeq;
}

// A stereo result's right camera: its frame and transform.
void emitRightCamera(YAML::Emitter& out, const CalibrationResult& r) {
  out << YAML::Key << "child_frame_right" << YAML::Value << r.child_frame_right;
  out << YAML::Key << "transform_right" << YAML::Value;
  emitPose(out, *r.parent_T_camera_right);
  out << YAML::Comment("pose of child_frame_right in parent_frame = transform * stereo_extrinsic.pose");
}

// The stereo extrinsic used, where it came from, and its check against the samples.
void emitStereoExtrinsic(YAML::Emitter& out, const CalibrationResult& r) {
  out << YAML::Key << "stereo_extrinsic" << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "source" << YAML::Value << r.stereo_extrinsic_source;
  out << YAML::Key << "pose" << YAML::Value;
  emitPose(out, *r.left_T_right);
  out << YAML::Comment("left_T_right: pose of the right camera in the left camera frame, as used");
  if (r.stereo_check) {
    const StereoCheck& c = *r.stereo_check;
    out << YAML::Key << "check" << YAML::Value << YAML::Flow << YAML::BeginMap;
    out << YAML::Key << "consistent" << YAML::Value << c.consistent;
    out << YAML::Key << "rotation_deg" << YAML::Value << c.rotation_deg;
    out << YAML::Key << "translation_mm" << YAML::Value << c.translation_mm;
    out << YAML::Key << "expected_rotation_deg" << YAML::Value << c.expected_rotation_deg;
    out << YAML::Key << "expected_translation_mm" << YAML::Value << c.expected_translation_mm;
    out << YAML::Key << "threshold" << YAML::Value << c.threshold;
    out << YAML::EndMap;
  }
  out << YAML::EndMap;
}

// The samples and motions used, the residuals' RMS (per camera) and the iterations.
void emitFit(YAML::Emitter& out, const CalibrationResult& r) {
  out << YAML::Key << "samples_used" << YAML::Value << r.samples_used;
  out << YAML::Key << "samples_total" << YAML::Value << r.samples_total;
  out << YAML::Key << "motions" << YAML::Value << YAML::Flow << YAML::BeginMap;
  out << YAML::Key << "used" << YAML::Value << r.motions.used;
  out << YAML::Key << "left_out_small_rotation" << YAML::Value << r.motions.left_out_small_rotation;
  out << YAML::Key << "left_out_near_180" << YAML::Value << r.motions.left_out_near_180;
  out << YAML::EndMap;
  if (!r.subsampled.empty()) {
    out << YAML::Key << "subsampled" << YAML::Value << YAML::BeginSeq;
    for (const auto& line : r.subsampled) out << line;
    out << YAML::EndSeq;
  }
  out << YAML::Key << "residual_rms" << YAML::Value << YAML::Flow << YAML::BeginMap;
  out << YAML::Key << "rotation_deg" << YAML::Value << r.rms_rotation_deg;
  out << YAML::Key << "translation_mm" << YAML::Value << r.rms_translation_mm;
  out << YAML::EndMap;
  if (r.stereo) {
    out << YAML::Key << "residual_rms_right" << YAML::Value << YAML::Flow << YAML::BeginMap;
    out << YAML::Key << "rotation_deg" << YAML::Value << r.rms_right_rotation_deg;
    out << YAML::Key << "translation_mm" << YAML::Value << r.rms_right_translation_mm;
    out << YAML::EndMap;
  }
  out << YAML::Key << "iterations" << YAML::Value << YAML::Flow << YAML::BeginMap;
  out << YAML::Key << "solver" << YAML::Value << r.solver_iterations;
  out << YAML::Key << "refine" << YAML::Value << r.refine_iterations;
  out << YAML::EndMap;
}

// Eq. 30's cross-validation: its scheme, the statistics of the held-out errors and each prediction.
void emitValidation(YAML::Emitter& out, const Validation& v) {
  out << YAML::Key << "validation" << YAML::Value << YAML::BeginMap;
  out << YAML::Comment("Eq. 30: held-out camera poses predicted from the robot poses");
  out << YAML::Key << "scheme" << YAML::Value << v.scheme;
  out << YAML::Key << "folds" << YAML::Value << v.folds;
  out << YAML::Key << "failed_folds" << YAML::Value << v.failed_folds;
  emitStats(out, "rotation_deg", v.mean_rotation_deg, v.median_rotation_deg, v.max_rotation_deg);
  emitStats(out, "translation_mm", v.mean_translation_mm, v.median_translation_mm, v.max_translation_mm);
  if (v.mean_pixels) emitStats(out, "pixels", *v.mean_pixels, *v.median_pixels, *v.max_pixels);
  out << YAML::Key << "samples" << YAML::Value << YAML::BeginSeq;
  for (const auto& p : v.predictions) {
    out << YAML::Flow << YAML::BeginMap;
    out << YAML::Key << "index" << YAML::Value << p.index;
    out << YAML::Key << "rotation_deg" << YAML::Value << p.rotation_deg;
    out << YAML::Key << "translation_mm" << YAML::Value << p.translation_mm;
    if (p.pixels) out << YAML::Key << "pixels" << YAML::Value << *p.pixels;
    out << YAML::EndMap;
  }
  out << YAML::EndSeq << YAML::EndMap;
}

// The checks between two results by Eq. 30, those that were made.
void emitPredictionChecks(YAML::Emitter& out, const CalibrationResult& r) {
  if (r.start_check) {
    emitCheck(out, "start_check", "the refined result against the closed-form one it started from, by Eq. 30 (medians)",
              *r.start_check);
  }
  if (r.refinement_check) {
    emitCheck(out, "refinement_check",
              "refine auto: the reprojection refinement against the pose refinement, by Eq. 30 (medians)",
              *r.refinement_check);
  }
  if (r.camera_model_check) {
    emitCheck(out, "camera_model_check",
              "refine_camera_model auto: the camera file's model against one refined with the hand-eye transform, by "
              "Eq. 30 in pixels (medians)",
              *r.camera_model_check);
  }
  if (r.camera_noise_check) {
    emitCheck(out, "camera_noise_check",
              "the camera noise in PnP's terms against one sigma per kind, by Eq. 30 (medians)", *r.camera_noise_check);
  }
}

// The motions' diagnostics with the verdict and warnings, the robust loss, and what the consensus step left out.
void emitDiagnosticsAndConsensus(YAML::Emitter& out, const CalibrationResult& r) {
  out << YAML::Key << "diagnostics" << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "verdict" << YAML::Value << r.diagnostics.verdict;
  out << YAML::Key << "axis_spread_deg" << YAML::Value << r.diagnostics.axis_spread_deg;
  out << YAML::Key << "max_rotation_deg" << YAML::Value << r.diagnostics.max_rotation_deg;
  out << YAML::Key << "median_rotation_deg" << YAML::Value << r.diagnostics.median_rotation_deg;
  out << YAML::Key << "max_translation_mm" << YAML::Value << r.diagnostics.max_translation_mm;
  out << YAML::Key << "warnings" << YAML::Value << YAML::BeginSeq;
  for (const auto& w : r.diagnostics.warnings) out << w;
  out << YAML::EndSeq << YAML::EndMap;
  out << YAML::Key << "robust_loss" << YAML::Value << YAML::Flow << YAML::BeginMap;
  out << YAML::Key << "loss" << YAML::Value << toString(r.robust_loss);
  out << YAML::Key << "scale" << YAML::Value << r.robust_scale;
  out << YAML::EndMap;
  out << YAML::Key << "consensus" << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "note" << YAML::Value << r.consensus_note;
  out << YAML::Key << "rejected" << YAML::Value << YAML::BeginSeq;
  for (const auto& s : r.rejected) {
    out << YAML::Flow << YAML::BeginMap;
    out << YAML::Key << "index" << YAML::Value << s.index;
    out << YAML::Key << "rotation_deg" << YAML::Value << s.rotation_deg;
    out << YAML::Key << "translation_mm" << YAML::Value << s.translation_mm;
    out << YAML::EndMap;
  }
  out << YAML::EndSeq << YAML::EndMap;
  const SymmetryResolution& sym = r.symmetry;
  if (sym.marked > 0) {
    const auto list = [&](const char* key, const std::vector<int>& v) {
      out << YAML::Key << key << YAML::Value << YAML::Flow << YAML::BeginSeq;
      for (int i : v) out << i;
      out << YAML::EndSeq;
    };
    out << YAML::Key << "symmetric" << YAML::Value << YAML::BeginMap;
    out << YAML::Key << "note" << YAML::Value << sym.note;
    out << YAML::Key << "samples" << YAML::Value << sym.marked;
    list("turned", sym.turned);
    list("turned_right", sym.turned_right);
    list("fits_neither", sym.fits_neither);
    out << YAML::Key << "margin_units" << YAML::Value << sym.margin_units;
    out << YAML::EndMap;
  }
}

// A camera model refined with the hand-eye transform: the model, the file's, the 1-sigma of its numbers, how far it
// moves the image's corners, and the camera_info file it was written to.
void emitRefinedCamera(YAML::Emitter& out, const char* key, const RefinedCamera& c) {
  out << YAML::Key << key << YAML::Value << YAML::BeginMap;
  out << YAML::Comment("estimated with the hand-eye transform (refine_camera_model); K row-major, D plumb_bob");
  out << YAML::Key << "refined" << YAML::Value;
  emitCameraInfo(out, c.refined);
  out << YAML::Key << "given" << YAML::Value;
  emitCameraInfo(out, c.given);
  if (c.sigma) {
    out << YAML::Key << "sigma" << YAML::Value << YAML::Flow << YAML::BeginMap;
    const char* names[6] = {"fx", "fy", "cx", "cy", "k1", "k2"};
    for (int k = 0; k < 6; ++k) out << YAML::Key << names[k] << YAML::Value << (*c.sigma)(k);
    out << YAML::EndMap;
  }
  out << YAML::Key << "corner_shifts_px" << YAML::Value;
  yamlEmitVector(out, c.corner_shifts_px.data(), 4);
  out << YAML::Comment(
      "image corners (0,0), (w-1,0), (w-1,h-1), (0,h-1): the refined model's pixel of the ray the "
      "file's model sees there");
  out << YAML::Key << "max_corner_shift_px" << YAML::Value << c.max_corner_shift_px;
  if (!c.written_to.empty()) out << YAML::Key << "camera_info_file" << YAML::Value << c.written_to;
  out << YAML::EndMap;
}

// The target pose the result implies, and every sample's residual (per camera).
void emitTargetAndResiduals(YAML::Emitter& out, const CalibrationResult& r) {
  out << YAML::Key << "target" << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "frame" << YAML::Value << r.anchor_frame;
  out << YAML::Key << "pose" << YAML::Value;
  emitPose(out, r.anchor_T_target);
  out << YAML::EndMap;
  out << YAML::Key << "residuals" << YAML::Value;
  emitResiduals(out, r.residuals);
  if (r.stereo) {
    out << YAML::Key << "residuals_right" << YAML::Value;
    emitResiduals(out, r.residuals_right);
  }
}

}  // namespace

std::string resultToYaml(const CalibrationResult& r) {
  YAML::Emitter out;
  out.SetDoublePrecision(12);
  out << YAML::BeginMap;
  out << YAML::Key << "format" << YAML::Value << kResultFormat;
  out << YAML::Key << "setup" << YAML::Value << toString(r.setup);
  out << YAML::Key << "parent_frame" << YAML::Value << r.parent_frame;
  out << YAML::Key << "child_frame" << YAML::Value << r.child_frame;
  out << YAML::Key << "transform" << YAML::Value;
  emitPose(out, r.parent_T_camera);
  out << YAML::Comment("pose of child_frame in parent_frame; rotation [qx, qy, qz, qw]");
  if (r.contradicted()) {
    emitDiagnosis(out, r.diagnosis);
    out << YAML::Comment(
        "the samples contradict the setup: do not use this transform (fix the mistake, calibrate again)");
  }
  if (r.parent_T_camera_right) emitRightCamera(out, r);
  out << YAML::Key << "method" << YAML::Value << r.method;
  out << YAML::Key << "refine" << YAML::Value << toString(r.refine);
  out << YAML::Key << "stereo" << YAML::Value << r.stereo;
  if (r.left_T_right) emitStereoExtrinsic(out, r);
  emitFit(out, r);
  if (r.camera) emitRefinedCamera(out, "camera_model", *r.camera);
  if (r.camera_right) emitRefinedCamera(out, "camera_model_right", *r.camera_right);
  if (r.refine == Refinement::Pose || r.refine == Refinement::Reprojection) emitNoise(out, r);
  if (r.uncertainty) {
    out << YAML::Key << "uncertainty" << YAML::Value;
    emitUncertainty(out, *r.uncertainty);
  }
  if (r.uncertainty_right) {
    out << YAML::Key << "uncertainty_right" << YAML::Value;
    emitUncertainty(out, *r.uncertainty_right);
  }
  if (r.validation) emitValidation(out, *r.validation);
  emitPredictionChecks(out, r);
  emitDiagnosticsAndConsensus(out, r);
  emitTargetAndResiduals(out, r);
  if (r.time_offset) emitTimeOffset(out, *r.time_offset);
  out << YAML::Key << "created" << YAML::Value << isoTimeNow();
  out << YAML::EndMap;
  return std::string(out.c_str()) + "\n";
}

void saveResult(const std::string& path, const CalibrationResult& result) {
  writeFileAtomically(path, resultToYaml(result));
}

std::string cameraInfoYaml(const CameraModel& model, const std::string& camera_name) {
  checkCameraModel(model, "camera model");
  CameraCalibrationFields c;
  c.camera_name = camera_name;
  c.image_width = model.width;
  c.image_height = model.height;
  c.K = model.K;
  // plumb_bob with its five coefficients, the form camera_calibration writes (a model without distortion: zeros).
  c.D = model.distortion_model == "plumb_bob" ? model.D : std::vector<double>();
  c.D.resize(5, 0.0);
  c.P = Eigen::Matrix<double, 3, 4>::Zero();
  c.P->leftCols<3>() = model.K;
  return cameraCalibrationYaml(c);
}

void saveCameraInfo(const std::string& path, const CameraModel& model, const std::string& camera_name) {
  writeFileAtomically(path, cameraInfoYaml(model, camera_name));
}

void saveResultAndCameraInfo(const std::string& path, CalibrationResult* result) {
  std::filesystem::path base(path);
  if (base.extension() == ".yaml" || base.extension() == ".yml") base.replace_extension();
  const std::string stem = base.string();
  if (result->camera) {
    result->camera->written_to = stem + "_camera_info.yaml";
    saveCameraInfo(result->camera->written_to, result->camera->refined, result->child_frame);
  }
  if (result->camera_right) {
    result->camera_right->written_to = stem + "_camera_info_right.yaml";
    saveCameraInfo(result->camera_right->written_to, result->camera_right->refined, result->child_frame_right);
  }
  saveResult(path, *result);
}

namespace {

// root[key] when present (it must then be a mapping); an undefined node otherwise.
YAML::Node optionalMap(const YAML::Node& root, const char* key) {
  const YAML::Node n = root[key];
  if (n && !n.IsMap()) failField(key, "expected a mapping");
  return n;
}

// The setup, the frames and the transform between them.
void parseTransform(const YAML::Node& root, ResultFile* r) {
  r->setup = readSetup(root);
  r->parent_frame = yamlText(yamlRequired(root, "parent_frame", ""), "parent_frame");
  r->child_frame = yamlText(yamlRequired(root, "child_frame", ""), "child_frame");
  if (r->parent_frame.empty()) failField("parent_frame", "empty");
  if (r->child_frame.empty()) failField("child_frame", "empty");
  r->parent_T_child = parsePose(yamlRequired(root, "transform", ""), "transform");
}

// How the result was computed and how well it fits: method, refinement, stereo, samples, residual RMS.
void parseFit(const YAML::Node& root, ResultFile* r) {
  if (root["method"]) r->method = yamlText(root["method"], "method");
  if (root["refine"]) r->refine = yamlText(root["refine"], "refine");
  if (root["stereo"]) {
    try {
      r->stereo = root["stereo"].as<bool>();
    } catch (const YAML::Exception&) {
      failField("stereo", "expected true or false");
    }
  }
  if (root["samples_used"]) r->samples_used = yamlCount(root["samples_used"], "samples_used");
  if (const YAML::Node rms = optionalMap(root, "residual_rms")) {
    if (rms["rotation_deg"]) r->rms_rotation_deg = yamlDouble(rms["rotation_deg"], "residual_rms.rotation_deg");
    if (rms["translation_mm"]) {
      r->rms_translation_mm = yamlDouble(rms["translation_mm"], "residual_rms.translation_mm");
    }
  }
  if (root["samples_total"]) r->samples_total = yamlCount(root["samples_total"], "samples_total");
}

// A stereo result's right camera transform and frame, and the stereo extrinsic used.
void parseRightCamera(const YAML::Node& root, ResultFile* r) {
  if (root["transform_right"]) {
    r->parent_T_child_right = parsePose(root["transform_right"], "transform_right");
    r->child_frame_right = yamlText(yamlRequired(root, "child_frame_right", ""), "child_frame_right");
  }
  if (const YAML::Node e = optionalMap(root, "stereo_extrinsic")) {
    r->left_T_right = parsePose(yamlRequired(e, "pose", "stereo_extrinsic"), "stereo_extrinsic.pose");
  }
}

// The causes of the `diagnosis` list, the verdict and warnings of `diagnostics`, and the samples the consensus
// step rejected.
void parseFindings(const YAML::Node& root, ResultFile* r) {
  if (const YAML::Node d = root["diagnosis"]) {
    if (!d.IsSequence()) failField("diagnosis", "expected a list");
    for (size_t k = 0; k < d.size(); ++k) {
      const std::string where = "diagnosis[" + std::to_string(k) + "]";
      if (!d[k].IsMap()) failField(where, "expected a mapping {cause, summary, ...}");
      r->diagnosis.push_back(yamlText(yamlRequired(d[k], "cause", where), where + ".cause"));
    }
  }
  if (const YAML::Node d = optionalMap(root, "diagnostics")) {
    if (d["verdict"]) r->verdict = yamlText(d["verdict"], "diagnostics.verdict");
    if (const YAML::Node w = d["warnings"]) {
      if (!w.IsSequence()) failField("diagnostics.warnings", "expected a list");
      for (size_t k = 0; k < w.size(); ++k) r->warnings.push_back(yamlText(w[k], "diagnostics.warnings"));
    }
  }
  if (const YAML::Node c = optionalMap(root, "consensus")) {
    if (const YAML::Node rej = c["rejected"]) {
      if (!rej.IsSequence()) failField("consensus.rejected", "expected a list");
      for (size_t k = 0; k < rej.size(); ++k) {
        r->rejected.push_back(
            yamlCount(yamlRequired(rej[k], "index", "consensus.rejected"), "consensus.rejected.index"));
      }
    }
  }
}

// The medians of Eq. 30's cross-validation, those given.
void parseValidationMedians(const YAML::Node& root, ResultFile* r) {
  const YAML::Node v = optionalMap(root, "validation");
  if (!v) return;
  auto med = [&](const char* key) -> std::optional<double> {
    if (!v[key]) return std::nullopt;
    if (!v[key].IsMap()) failField(std::string("validation.") + key, "expected {mean, median, max}");
    if (!v[key]["median"]) return std::nullopt;
    return yamlDouble(v[key]["median"], std::string("validation.") + key + ".median");
  };
  r->validation_median_rotation_deg = med("rotation_deg");
  r->validation_median_translation_mm = med("translation_mm");
  r->validation_median_pixels = med("pixels");
}

// The target pose the result implies, the time offset applied and estimated, and the transform's 1-sigma.
void parseTargetOffsetUncertainty(const YAML::Node& root, ResultFile* r) {
  if (const YAML::Node target = root["target"]) {
    if (!target.IsMap()) failField("target", "expected {frame, pose}");
    r->anchor_frame = yamlText(yamlRequired(target, "frame", "target"), "target.frame");
    r->anchor_T_target = parsePose(yamlRequired(target, "pose", "target"), "target.pose");
  }
  if (const YAML::Node o = optionalMap(root, "time_offset")) {
    if (o["applied_ms"]) r->time_offset_applied_s = yamlDouble(o["applied_ms"], "time_offset.applied_ms") / 1000.0;
    if (const YAML::Node e = o["estimate"]) {
      r->time_offset_s =
          yamlDouble(yamlRequired(e, "offset_ms", "time_offset.estimate"), "time_offset.estimate.offset_ms") / 1000.0;
      if (e["sigma_ms"]) r->time_offset_sigma_s = yamlDouble(e["sigma_ms"], "time_offset.estimate.sigma_ms") / 1000.0;
    }
  }
  if (const YAML::Node u = optionalMap(root, "uncertainty")) {
    if (u["sigma_rotation_deg"])
      r->sigma_rotation_deg = yamlVector<3>(u["sigma_rotation_deg"], "uncertainty.sigma_rotation_deg");
    if (u["sigma_translation_mm"]) {
      r->sigma_translation_mm = yamlVector<3>(u["sigma_translation_mm"], "uncertainty.sigma_translation_mm");
    }
  }
}

}  // namespace

ResultFile parseResult(const std::string& yaml_text, const std::string& source) {
  const YAML::Node root = loadYamlMapping(yaml_text, source);
  try {
    checkFormat(root, kResultFormat);
    ResultFile r;
    parseTransform(root, &r);
    parseFit(root, &r);
    parseRightCamera(root, &r);
    parseFindings(root, &r);
    parseValidationMedians(root, &r);
    parseTargetOffsetUncertainty(root, &r);
    return r;
  } catch (const YamlFieldError& e) {
    throw HandEyeError(source + ": " + e.what());
  } catch (const YAML::Exception& e) {
    throw HandEyeError(source + ": unexpected structure (" + e.what() + ")");
  }
}

ResultFile loadResult(const std::string& path) { return parseResult(readTextFile(path, kMaxDataFileBytes), path); }

}  // namespace handeye_ata
