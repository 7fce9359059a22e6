// The "samples" section of handeye_bench: the held-out reprojection error (Eq. 30 in pixels, leave-one-out) of the
// default calibration and of every OpenCV method on the same samples files, e.g. those detect_target --poses and
// handeye_from_bag --images write from images (corners, camera model), so that the comparison is on the very same
// detections.
#include <cmath>
#include <cstdio>
#include <numeric>

#include "handeye_ata/bench/harness.h"
#include "handeye_ata/bench/opencv_handeye.h"
#include "handeye_ata/core/error.h"
#include "handeye_ata/core/text.h"
#include "handeye_ata/io/yaml_io.h"
#include "handeye_ata/pipeline/validation.h"

namespace handeye_ata {
namespace bench {

namespace {

struct Row {
  std::string name;
  std::function<TrainedModel(const SampleSet&)> fit;
};

std::vector<Row> rows(const SampleSet& set) {
  std::vector<Row> out;
  // The defaults, with the cross-validation the never-worse and reprojection checks use, and what `change` sets.
  const auto configured = [](const std::function<void(CalibrationOptions*)>& change) {
    return [change](const SampleSet& s) {
      CalibrationOptions o;
      change(&o);
      const CalibrationResult r = calibrate(s, o);
      return TrainedModel{r.parent_T_camera, r.anchor_T_target,
                          r.camera ? std::optional<CameraModel>(r.camera->refined) : std::nullopt};
    };
  };
  const CalibrationOptions d;
  out.push_back({"default (" + d.method + " + " + toString(d.refine) + ")", configured([](CalibrationOptions*) {})});
  out.push_back({"default, refine_camera_model off",
                 configured([](CalibrationOptions* o) { o->refine_camera_model = CameraModelMode::Off; })});
  out.push_back({"default, refine_camera_model on",
                 configured([](CalibrationOptions* o) { o->refine_camera_model = CameraModelMode::On; })});
  out.push_back({d.method + " + pose", configured([](CalibrationOptions* o) { o->refine = Refinement::Pose; })});
  const bool stereo = !set.samples.empty() && set.samples[0].camera_right_T_target.has_value();
  if (stereo) {
    out.push_back(
        {"default, left camera only", configured([](CalibrationOptions* o) { o->stereo = StereoMode::Off; })});
  }
  for (const std::string& m : opencvMethodNames()) {
    out.push_back({m, [m](const SampleSet& s) {
                     const Outcome o = run(opencv(m), s, NoiseSigmas(), nullptr, CalibrationOptions());
                     if (!o.ok) throw HandEyeError(o.error);
                     return TrainedModel{o.parent_T_camera, o.anchor_T_target, std::nullopt};
                   }});
  }
  return out;
}

}  // namespace

void runSamplesSection(const BenchArgs& args) {
  FILE* md = args.markdown;
  std::fprintf(md, "## Held-out reprojection error on samples files\n\n");
  if (args.samples_files.empty()) {
    std::fprintf(md, "Skipped: no `--samples` file given.\n\n");
    return;
  }
  std::fprintf(md,
               "Eq. 30 with leave-one-out (10-fold above 20 samples): each sample's camera pose predicted from its "
               "robot pose by the calibration of the others, its target points projected with the samples file's "
               "camera model and compared with its detected corners (RMS px per sample; median, mean and largest "
               "over the samples), and the pose error (deg, mm). Every configuration sees the same samples; the "
               "OpenCV methods use the left camera. The default calibration of a fold runs as a user's does, "
               "with its own cross-validation of the fold's samples (for the never-worse and reprojection "
               "checks). Last column: the default's held-out error minus this row's, sample by sample, averaged, in "
               "standard errors of that mean (pixels, else rotation and translation over this row's medians); "
               "above 2 the default predicts worse beyond the chance of the samples, below -2 better.\n\n");
  FILE* csv = openOutput(args, "samples_heldout.csv");
  std::fprintf(csv,
               "file,config,folds,failed_folds,px_median,px_mean,px_max,deg_median,mm_median,default_minus_this_se\n");
  for (const std::string& path : args.samples_files) {
    const SampleSet set = loadSamples(path);
    std::fprintf(md, "### %s\n\n%zu samples, %s, %s; %s.\n\n", path.c_str(), set.samples.size(),
                 toString(set.setup).c_str(), set.samples[0].camera_right_T_target ? "stereo" : "mono",
                 set.camera_info && !set.target_points.empty() ? "pixels against the detected corners"
                                                               : "no camera model: no pixels");
    std::fprintf(md,
                 "| configuration | px median | px mean | px max | deg median | mm median | failed folds | default "
                 "minus this, SE |\n");
    std::fprintf(md, "|---|---|---|---|---|---|---|---|\n");
    std::optional<Validation> reference;  // the default's, first row
    std::vector<int> all(set.samples.size());
    std::iota(all.begin(), all.end(), 0);
    for (const Row& row : rows(set)) {
      std::fprintf(stderr, "[samples] %s: %s\n", path.c_str(), row.name.c_str());
      const Validation v = crossValidate(
          set, all, [&](const std::vector<int>& train) { return row.fit(subset(set, train)); }, ValidationOptions());
      const auto px = [](const std::optional<double>& x) { return x ? *x : NAN; };
      // The paper's test of a difference (its ANOVA), sample by sample: the default's held-out error minus this
      // row's, averaged, in standard errors of that mean (positive: the default predicts worse).
      const double paired = reference ? predictionDifference(*reference, v) : NAN;
      if (!reference) reference = v;
      std::fprintf(md, "| %s | %.3f | %.3f | %.3f | %.3f | %.3f | %d of %d | %s |\n", row.name.c_str(),
                   px(v.median_pixels), px(v.mean_pixels), px(v.max_pixels), v.median_rotation_deg,
                   v.median_translation_mm, v.failed_folds, v.folds,
                   std::isnan(paired) ? "" : formatFixed(paired, 2).c_str());
      std::fprintf(csv, "%s,%s,%d,%d,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g\n", path.c_str(), row.name.c_str(), v.folds,
                   v.failed_folds, px(v.median_pixels), px(v.mean_pixels), px(v.max_pixels), v.median_rotation_deg,
                   v.median_translation_mm, paired);
    }
    std::fprintf(md, "\n");
  }
  std::fclose(csv);
}

}  // namespace bench
}  // namespace handeye_ata
