// Every solver against OpenCV's cv::calibrateHandEye on the same well-conditioned noisy data (robot rotations
// of 15 deg per axis about varied axes, all pairs of poses, both setups; on wider rotations Debian's OpenCV 4.6
// TSAI and DANIILIDIS return wrong answers, tens of degrees off). Where OpenCV implements the same
// method (Tsai-Lenz, Park-Martin, Daniilidis) the two answers must coincide far inside the noise; IDQ and
// ATA, which OpenCV does not have, must be as accurate as OpenCV's Park-Martin and Andreff on the same data.
#include <gtest/gtest.h>

#include <algorithm>
#include <map>

#include "handeye_ata/bench/opencv_handeye.h"
#include "handeye_ata/pipeline/calibration.h"
#include "test_util.h"

using namespace handeye_ata;

namespace {

SyntheticData wellConditioned(handeye_ata::Setup setup, uint64_t seed) {
  SyntheticOptions o;
  o.setup = setup;
  o.num_poses = 12;
  o.motion_rotation_deg = 15.0;
  o.motion_translation_m = 0.1;
  o.robot_noise_rotation_deg = 0.05;
  o.robot_noise_translation_m = 0.0002;
  o.camera_noise_rotation_deg = 0.05;
  o.camera_noise_translation_m = 0.0002;
  o.seed = seed;
  return generateSynthetic(o);
}

// The method alone on all pairs of poses, as OpenCV forms its motions.
Eigen::Isometry3d ours(const SampleSet& set, const std::string& method) {
  CalibrationOptions o;
  o.method = method;
  o.refine = Refinement::None;
  o.stereo = StereoMode::Off;
  o.motions.pairing = Pairing::All;
  o.outliers.reject = false;
  o.validation.enabled = false;
  return calibrate(set, o).parent_T_camera;
}

Eigen::Isometry3d opencv(const SampleSet& set, const std::string& method) {
  const bench::OpencvResult r = bench::opencvHandEye(set, method);
  EXPECT_TRUE(r.parent_T_camera.has_value()) << method << ": " << r.error;
  return r.parent_T_camera.value_or(Eigen::Isometry3d::Identity());
}

double medianOf(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

}  // namespace

TEST(SolversAgainstOpenCv, SameMethodSameAnswer) {
  // The rotation step is the same method: identical answers (measured to 3e-13 deg). The translation is the
  // least squares of Eq. 6 in both, but over different equations: this package solves for camera_T_parent,
  // (R_A - I) t = R_X t_B - t_A over the camera motions, OpenCV for parent_T_camera over the robot motions.
  // They agree without noise; with it they differ by a fraction of the noise's own effect (measured at most
  // 0.21 of OpenCV's error against the truth).
  const std::map<std::string, std::string> twins = {
      {"tsai", "opencv_tsai"}, {"park", "opencv_park"}, {"daniilidis", "opencv_daniilidis"}};
  for (handeye_ata::Setup setup : {handeye_ata::Setup::EyeInHand, handeye_ata::Setup::EyeOnBase}) {
    for (const auto& [method, cv_method] : twins) {
      double worst_deg = 0.0, worst_mm = 0.0, error_deg = 0.0, error_mm = 0.0;
      for (uint64_t seed = 1; seed <= 5; ++seed) {
        const SyntheticData d = wellConditioned(setup, seed);
        const Eigen::Isometry3d a = ours(d.samples, method), b = opencv(d.samples, cv_method);
        worst_deg = std::max(worst_deg, test::rotationDistance(a, b) * kRadToDeg);
        worst_mm = std::max(worst_mm, test::translationDistance(a, b) * 1000.0);
        error_deg = std::max(error_deg, test::rotationDistance(b, d.parent_T_camera) * kRadToDeg);
        error_mm = std::max(error_mm, test::translationDistance(b, d.parent_T_camera) * 1000.0);
      }
      std::printf("%s %s vs %s: largest difference %.2e deg, %.2e mm (OpenCV's error up to %.3f deg, %.3f mm)\n",
                  toString(setup).c_str(), method.c_str(), cv_method.c_str(), worst_deg, worst_mm, error_deg, error_mm);
      EXPECT_LT(worst_deg, 1e-9) << toString(setup) << " " << method;
      EXPECT_LT(worst_mm, 0.3 * error_mm) << toString(setup) << " " << method;
      EXPECT_GT(error_deg, 1e-2) << "the data must be noisy for the comparison to mean anything";
    }
  }
}

TEST(SolversAgainstOpenCv, AtaAndIdqAsAccurateAsOpenCv) {
  // Median error against the truth over 15 seeds: within 1.3x of the better of OpenCV's Park-Martin and
  // Andreff, in rotation and translation.
  for (handeye_ata::Setup setup : {handeye_ata::Setup::EyeInHand, handeye_ata::Setup::EyeOnBase}) {
    std::map<std::string, std::vector<double>> rot, trans;
    for (uint64_t seed = 10; seed < 25; ++seed) {
      const SyntheticData d = wellConditioned(setup, seed);
      const std::map<std::string, Eigen::Isometry3d> results = {
          {"ata", ours(d.samples, "ata")},
          {"idq", ours(d.samples, "idq")},
          {"opencv_park", opencv(d.samples, "opencv_park")},
          {"opencv_andreff", opencv(d.samples, "opencv_andreff")}};
      for (const auto& [name, T] : results) {
        rot[name].push_back(test::rotationDistance(T, d.parent_T_camera) * kRadToDeg);
        trans[name].push_back(test::translationDistance(T, d.parent_T_camera) * 1000.0);
      }
    }
    const double cv_rot = std::min(medianOf(rot["opencv_park"]), medianOf(rot["opencv_andreff"]));
    const double cv_trans = std::min(medianOf(trans["opencv_park"]), medianOf(trans["opencv_andreff"]));
    for (const std::string method : {"ata", "idq"}) {
      std::printf("%s %s: median %.4f deg, %.4f mm; best OpenCV %.4f deg, %.4f mm\n", toString(setup).c_str(),
                  method.c_str(), medianOf(rot[method]), medianOf(trans[method]), cv_rot, cv_trans);
      EXPECT_LT(medianOf(rot[method]), 1.3 * cv_rot) << toString(setup) << " " << method;
      EXPECT_LT(medianOf(trans[method]), 1.3 * cv_trans) << toString(setup) << " " << method;
    }
  }
}
