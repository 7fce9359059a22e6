// Uses one public header of each layer a user would call (core, solvers, pipeline, io, detection) and runs
// a calibration on synthetic data: it must compile, link and print a sub-millimetre answer.
#include <cstdio>

#include "handeye_ata/core/synthetic.h"
#include "handeye_ata/detection/camera_model.h"
#include "handeye_ata/detection/detector.h"
#include "handeye_ata/io/yaml_io.h"
#include "handeye_ata/pipeline/calibration.h"
#include "handeye_ata/solvers/refine.h"

int main() {
  handeye_ata::SyntheticOptions o;
  o.num_poses = 8;
  o.motion_rotation_deg = 30.0;
  o.motion_translation_m = 0.2;
  const handeye_ata::SyntheticData d = handeye_ata::generateSynthetic(o);
  const handeye_ata::CalibrationResult r = handeye_ata::calibrate(d.samples, handeye_ata::CalibrationOptions());
  const double error_mm = (r.parent_T_camera.translation() - d.parent_T_camera.translation()).norm() * 1000.0;
  const handeye_ata::PinholeCamera camera = handeye_ata::makePinholeCamera(640, 480, 600, 600, 320, 240);
  std::printf("downstream_check: %s, error %.2e mm, camera %dx%d, %zu bytes of samples YAML\n", r.method.c_str(),
              error_mm, camera.width, camera.height, handeye_ata::samplesToYaml(d.samples).size());
  return error_mm < 1e-3 ? 0 : 1;
}
