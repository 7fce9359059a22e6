// The samples and result file contracts: round trips, and malformed files rejected with the file name,
// the field and the reason.
#include <gtest/gtest.h>
#include <unistd.h>
#include <yaml-cpp/yaml.h>

#include <filesystem>
#include <fstream>

#include "handeye_ata/core/error.h"
#include "handeye_ata/core/projection.h"
#include "handeye_ata/core/yaml_util.h"
#include "handeye_ata/io/yaml_io.h"
#include "test_util.h"

using namespace handeye_ata;
namespace fs = std::filesystem;

namespace {

class TempDir {
 public:
  TempDir() {
    char tmpl[] = "/tmp/handeye_ata_test_XXXXXX";
    path_ = mkdtemp(tmpl);
  }
  ~TempDir() { fs::remove_all(path_); }
  std::string file(const std::string& name) const { return (fs::path(path_) / name).string(); }

 private:
  std::string path_;
};

std::string errorOfSamples(const std::string& text) {
  try {
    parseSamples(text, "bad.yaml");
  } catch (const HandEyeError& e) {
    return e.what();
  }
  return "";
}

const char* kHeader = "format: handeye_ata/samples-1\nsetup: eye_in_hand\n";
const char* kGoodSample =
    "  - stamp: 1.5\n"
    "    robot: {translation: [0.1, 0.2, 0.3], rotation: [0, 0, 0, 1]}\n"
    "    camera: {translation: [0, 0, 0.4], rotation: [1, 0, 0, 0]}\n";

}  // namespace

TEST(SamplesFile, RoundTripIsExact) {
  SyntheticOptions o;
  o.stereo = true;
  o.robot_noise_rotation_deg = 0.3;
  o.camera_noise_translation_m = 0.001;
  SyntheticData d = generateSynthetic(o);
  d.samples.frames.robot_base = "world";
  d.samples.frames.camera = "left_optical";
  TempDir dir;
  const std::string path = dir.file("samples.yaml");
  saveSamples(path, d.samples);
  const SampleSet back = loadSamples(path);
  EXPECT_EQ(back.setup, d.samples.setup);
  EXPECT_EQ(back.frames.robot_base, "world");
  EXPECT_EQ(back.frames.camera, "left_optical");
  ASSERT_TRUE(back.left_T_right.has_value());
  EXPECT_POSE_NEAR(*back.left_T_right, *d.samples.left_T_right, 1e-15, 1e-16);
  ASSERT_EQ(back.samples.size(), d.samples.samples.size());
  for (size_t i = 0; i < back.samples.size(); ++i) {
    EXPECT_EQ(back.samples[i].stamp, d.samples.samples[i].stamp);
    EXPECT_POSE_NEAR(back.samples[i].base_T_effector, d.samples.samples[i].base_T_effector, 1e-15, 1e-16);
    EXPECT_POSE_NEAR(back.samples[i].camera_T_target, d.samples.samples[i].camera_T_target, 1e-15, 1e-16);
    ASSERT_TRUE(back.samples[i].camera_right_T_target.has_value());
  }
}

TEST(SamplesFile, CameraModelTargetPointsAndCornersRoundTrip) {
  SyntheticOptions o;
  o.num_poses = 4;
  o.pixels = true;
  const SyntheticData d = generateSynthetic(o);
  TempDir dir;
  const std::string path = dir.file("pixels.yaml");
  saveSamples(path, d.samples);
  const SampleSet back = loadSamples(path);
  ASSERT_TRUE(back.camera_info.has_value());
  EXPECT_EQ(back.camera_info->width, d.samples.camera_info->width);
  EXPECT_EQ(back.camera_info->height, d.samples.camera_info->height);
  EXPECT_EQ(back.camera_info->distortion_model, "plumb_bob");
  EXPECT_TRUE(back.camera_info->K.isApprox(d.samples.camera_info->K, 1e-15));
  EXPECT_EQ(back.camera_info->D, d.samples.camera_info->D);
  ASSERT_EQ(back.target_points.size(), 48u);
  EXPECT_TRUE(back.target_points[7].isApprox(d.samples.target_points[7], 1e-15));
  ASSERT_EQ(back.samples[2].corners.size(), 48u);
  EXPECT_LT((back.samples[2].corners[5] - d.samples.samples[2].corners[5]).norm(), 1e-9);
  EXPECT_FALSE(back.camera_info_right.has_value());
  EXPECT_FALSE(back.samples[2].camera_covariance.has_value());
}

TEST(SamplesFile, RightCornersCameraInfoAndCovariancesRoundTrip) {
  SyntheticOptions o;
  o.num_poses = 4;
  o.pixels = true;
  o.stereo = true;
  SyntheticData d = generateSynthetic(o);
  d.samples.camera_info_right = d.samples.camera_info;
  d.samples.camera_info_right->K(0, 2) += 3.5;
  Matrix6d A = Matrix6d::Random();
  const Matrix6d C = A * A.transpose() * 1e-6 + 1e-9 * Matrix6d::Identity();
  for (auto& s : d.samples.samples) {
    s.corners_right = s.corners;
    s.corners_right[0].x() += 0.25;
    s.camera_covariance = C;
    s.camera_right_covariance = 2.0 * C;
  }
  TempDir dir;
  const std::string path = dir.file("stereo_pixels.yaml");
  saveSamples(path, d.samples);
  const SampleSet back = loadSamples(path);
  ASSERT_TRUE(back.camera_info_right.has_value());
  EXPECT_DOUBLE_EQ(back.camera_info_right->K(0, 2), d.samples.camera_info_right->K(0, 2));
  ASSERT_EQ(back.samples[1].corners_right.size(), d.samples.target_points.size());
  EXPECT_LT((back.samples[1].corners_right[0] - d.samples.samples[1].corners_right[0]).norm(), 1e-12);
  ASSERT_TRUE(back.samples[3].camera_covariance && back.samples[3].camera_right_covariance);
  EXPECT_TRUE(back.samples[3].camera_covariance->isApprox(C, 1e-14));
  EXPECT_TRUE(back.samples[3].camera_right_covariance->isApprox(2.0 * C, 1e-14));
}

TEST(SamplesFile, PixelExtensionErrorsNameTheField) {
  const std::string info = "camera_info: {K: [800, 0, 320, 0, 800, 240, 0, 0, 1], D: [0.1, 0.01, 0, 0, 0]}\n";
  const std::string points = "target_points: [[0, 0, 0], [0.02, 0, 0]]\n";
  const std::string sample =
      "  - robot: {translation: [0, 0, 0], rotation: [0, 0, 0, 1]}\n"
      "    camera: {translation: [0, 0, 1], rotation: [0, 0, 0, 1]}\n";
  EXPECT_NE(errorOfSamples(std::string(kHeader) + info + points + "samples:\n" + sample + "    corners: [[1, 2]]\n")
                .find("samples[0].corners: 1 corners for 2 target_points"),
            std::string::npos);
  EXPECT_NE(errorOfSamples(std::string(kHeader) + "camera_info: {K: [1, 2, 3]}\nsamples: []\n")
                .find("camera_info.K: expected a list of 9"),
            std::string::npos);
  EXPECT_NE(errorOfSamples(std::string(kHeader) +
                           "camera_info: {K: [800, 0, 320, 0, 800, 240, 0, 0, 1], D: [1, 2, 3]}\nsamples: []\n")
                .find("plumb_bob takes 4 or 5"),
            std::string::npos);
  EXPECT_NE(errorOfSamples(std::string(kHeader) + "target_points: [[0, 0]]\nsamples: []\n")
                .find("target_points[0]: expected a list of 3"),
            std::string::npos);
  const std::string right = "    camera_right: {translation: [0.004, 0, 1], rotation: [0, 0, 0, 1]}\n";
  EXPECT_NE(errorOfSamples(std::string(kHeader) + info + points + "samples:\n" + sample + right +
                           "    corners_right: [[1, 2], [3, 4], [5, 6]]\n")
                .find("samples[0].corners_right: 3 corners for 2 target_points"),
            std::string::npos);
  EXPECT_NE(errorOfSamples(std::string(kHeader) + info + points + "samples:\n" + sample +
                           "    corners_right: [[1, 2], [3, 4]]\n")
                .find("samples[0].corners_right: given without camera_right"),
            std::string::npos);
  EXPECT_NE(errorOfSamples(std::string(kHeader) + "camera_info_right: {K: [1, 2]}\nsamples: []\n")
                .find("camera_info_right.K: expected a list of 9"),
            std::string::npos);
  // A covariance must be 36 numbers forming a symmetric positive definite matrix.
  auto covariance = [](double d, double offdiagonal_01, double offdiagonal_10) {
    std::string text = "[";
    for (int r = 0; r < 6; ++r)
      for (int c = 0; c < 6; ++c) {
        const double v = r == c ? d : (r == 0 && c == 1) ? offdiagonal_01 : (r == 1 && c == 0) ? offdiagonal_10 : 0.0;
        text += std::to_string(v) + (r == 5 && c == 5 ? "]" : ", ");
      }
    return text;
  };
  const std::string good = "    camera_covariance: " + covariance(1e-6, 0.0, 0.0) + "\n";
  EXPECT_TRUE(parseSamples(std::string(kHeader) + "samples:\n" + sample + good, "c.yaml")
                  .samples[0]
                  .camera_covariance->isApprox(1e-6 * Matrix6d::Identity()));
  for (const std::string& bad : {covariance(1.0, 0.5, 0.0), covariance(1.0, 2.0, 2.0), covariance(-1.0, 0.0, 0.0)}) {
    EXPECT_NE(errorOfSamples(std::string(kHeader) + "samples:\n" + sample + "    camera_covariance: " + bad + "\n")
                  .find("samples[0].camera_covariance: not a symmetric positive definite 6x6 matrix"),
              std::string::npos)
        << bad;
  }
  EXPECT_NE(errorOfSamples(std::string(kHeader) + "samples:\n" + sample + "    camera_covariance: [1, 2, 3]\n")
                .find("samples[0].camera_covariance: expected a list of 36 numbers"),
            std::string::npos);
  // Files without the extension stay valid.
  const SampleSet plain = parseSamples(std::string(kHeader) + info + "samples:\n" + sample, "plain.yaml");
  EXPECT_TRUE(plain.camera_info.has_value());
  EXPECT_TRUE(plain.samples[0].corners.empty());
  EXPECT_FALSE(parseSamples(std::string(kHeader) + "samples:\n" + sample, "p.yaml").camera_info.has_value());
}

TEST(SamplesFile, PartialCornersAndPauseScatterRoundTrip) {
  SyntheticOptions o;
  o.num_poses = 3;
  o.pixels = true;
  o.stereo = true;
  SyntheticData d = generateSynthetic(o);
  Sample& s = d.samples.samples[1];
  s.corners = {s.corners[4], s.corners[0], s.corners[9]};
  s.corner_ids = {4, 0, 9};
  s.corners_right = {s.corners[1]};
  s.corner_ids_right = {0};
  s.observations = 12;
  Matrix6d scatter = Matrix6d::Zero();
  scatter(0, 0) = 4e-8;  // one observation direction only: singular, still a valid scatter
  s.camera_scatter = scatter;
  s.camera_right_scatter = 2.0 * scatter;
  TempDir dir;
  const std::string path = dir.file("partial.yaml");
  saveSamples(path, d.samples);
  const SampleSet back = loadSamples(path);
  const Sample& b = back.samples[1];
  EXPECT_EQ(b.corner_ids, (std::vector<int>{4, 0, 9}));
  EXPECT_EQ(b.corner_ids_right, (std::vector<int>{0}));
  ASSERT_EQ(b.corners.size(), 3u);
  EXPECT_LT((b.corners[2] - s.corners[2]).norm(), 1e-12);
  EXPECT_EQ(cornerTargetPoints(back, b)[0], back.target_points[4]);
  EXPECT_EQ(b.observations, 12);
  ASSERT_TRUE(b.camera_scatter && b.camera_right_scatter);
  EXPECT_TRUE(b.camera_scatter->isApprox(scatter));
  EXPECT_TRUE(b.camera_right_scatter->isApprox(2.0 * scatter));
  // The other samples keep one corner per target point, without ids, and no pause fields.
  EXPECT_TRUE(back.samples[0].corner_ids.empty());
  EXPECT_EQ(back.samples[0].corners.size(), back.target_points.size());
  EXPECT_EQ(back.samples[0].observations, 0);
  EXPECT_FALSE(back.samples[0].camera_scatter.has_value());
  EXPECT_EQ(samplesToYaml(back).find("corner_ids: [0"), std::string::npos);
}

TEST(SamplesFile, TheSymmetricMarkRoundTrips) {
  // A symmetric target's sample carries the turn to its other reading (target_T_turned); the others carry none.
  SyntheticOptions o;
  o.num_poses = 3;
  SyntheticData d = generateSynthetic(o);
  Eigen::Isometry3d turn = Eigen::Isometry3d::Identity();
  turn.linear() = Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  turn.translation() = Eigen::Vector3d(0.14, 0.1, 0.0);
  d.samples.samples[1].target_T_turned = turn;
  TempDir dir;
  const std::string path = dir.file("symmetric.yaml");
  saveSamples(path, d.samples);
  const SampleSet back = loadSamples(path);
  ASSERT_TRUE(back.samples[1].target_T_turned.has_value());
  EXPECT_LT(((*back.samples[1].target_T_turned).matrix() - turn.matrix()).norm(), 1e-12);
  EXPECT_FALSE(back.samples[0].target_T_turned.has_value());
  EXPECT_FALSE(back.samples[2].target_T_turned.has_value());
  EXPECT_NE(errorOfSamples(std::string(kHeader) + "samples:\n" + kGoodSample + "    symmetric: {translation: [0, 0]}\n")
                .find("samples[0].symmetric"),
            std::string::npos);
}

TEST(SamplesFile, ASymmetricMarkMustBeAHalfTurnTheTargetIsSymmetricBy) {
  // The turn between a symmetric target's two readings is a half turn (180 deg about an axis, nothing along it: turned
  // twice, the original reading), and with the target points in the file it maps every one onto a target point.
  // Anything else is refused as FILE: samples[i].symmetric: reason.
  const auto sample = [](const std::string& turn) {
    return std::string("samples:\n") + kGoodSample + kGoodSample + "    symmetric: " + turn + "\n";
  };
  const std::string about_z = "rotation: [0, 0, 1, 0]}";
  const std::string quarter = "{translation: [0, 0, 0], rotation: [0, 0, 0.7071067811865476, 0.7071067811865476]}";
  // The file, the field, the reason.
  const std::string quarter_error = errorOfSamples(kHeader + sample(quarter));
  EXPECT_EQ(quarter_error.rfind("bad.yaml: samples[1].symmetric: a rotation by 90.000 deg, not a half turn (180 deg "
                                "about an axis)",
                                0),
            0u)
      << quarter_error;
  EXPECT_NE(errorOfSamples(kHeader + sample("{translation: [0, 0, 0], rotation: [0, 0, 0, 1]}"))
                .find("samples[1].symmetric: a rotation by 0.000 deg, not a half turn"),
            std::string::npos);
  // A screw: the half turn about z with 10 mm along z.
  EXPECT_NE(errorOfSamples(kHeader + sample("{translation: [0.02, 0.01, 0.01], " + about_z))
                .find("samples[1].symmetric: the half turn also moves 10.000 mm along its axis"),
            std::string::npos);
  EXPECT_NE(errorOfSamples(kHeader + sample("{translation: [0, .nan, 0], " + about_z)).find("samples[1].symmetric"),
            std::string::npos);
  // Without target points any half turn is taken (about any axis, through any point across it).
  EXPECT_EQ(errorOfSamples(kHeader + sample("{translation: [0.02, 0.01, 0], " + about_z)), "");
  EXPECT_EQ(errorOfSamples(kHeader + sample("{translation: [0, 0.3, 0.1], rotation: [1, 0, 0, 0]}")), "");
  // A 2 x 2 grid (20 x 10 mm) is symmetric by the half turn about its centre's normal, not about another point...
  const std::string grid = "target_points: [[0, 0, 0], [0.02, 0, 0], [0, 0.01, 0], [0.02, 0.01, 0]]\n";
  EXPECT_EQ(errorOfSamples(kHeader + grid + sample("{translation: [0.02, 0.01, 0], " + about_z)), "");
  EXPECT_NE(errorOfSamples(kHeader + grid + sample("{translation: [0.02, 0.02, 0], " + about_z))
                .find("bad.yaml: samples[1].symmetric: target_points[0] turned is 10.000 mm from every target point, "
                      "so the target is not symmetric by this turn"),
            std::string::npos);
  // ...and three points in an L are symmetric by no half turn.
  const std::string corner = "target_points: [[0, 0, 0], [0.02, 0, 0], [0, 0.02, 0]]\n";
  EXPECT_NE(errorOfSamples(kHeader + corner + sample("{translation: [0.02, 0.02, 0], " + about_z))
                .find("samples[1].symmetric: target_points[0] turned is 20.000 mm"),
            std::string::npos);
}

TEST(SamplesFile, PartialCornerAndScatterErrorsNameTheField) {
  const std::string points = "target_points: [[0, 0, 0], [0.02, 0, 0], [0, 0.02, 0]]\n";
  const std::string sample =
      "  - robot: {translation: [0, 0, 0], rotation: [0, 0, 0, 1]}\n"
      "    camera: {translation: [0, 0, 1], rotation: [0, 0, 0, 1]}\n";
  const auto error = [&](const std::string& fields) {
    return errorOfSamples(std::string(kHeader) + points + "samples:\n" + sample + fields);
  };
  EXPECT_NE(error("    corners: [[1, 2], [3, 4]]\n    corner_ids: [0]\n")
                .find("samples[0].corner_ids: 1 corner_ids for 2 corners"),
            std::string::npos);
  EXPECT_NE(error("    corners: [[1, 2]]\n    corner_ids: [3]\n")
                .find("samples[0].corner_ids: corner_ids[0]: 3 is not a target point (3 target_points)"),
            std::string::npos);
  EXPECT_NE(error("    corners: [[1, 2], [3, 4]]\n    corner_ids: [1, 1]\n").find("corner_ids[1]: 1 appears twice"),
            std::string::npos);
  EXPECT_NE(error("    corners: [[1, 2]]\n    corner_ids: [0.5]\n")
                .find("samples[0].corner_ids[0]: expected a non-negative integer"),
            std::string::npos);
  EXPECT_NE(error("    corner_ids: [0]\n").find("samples[0].corner_ids: given without corners"), std::string::npos);
  EXPECT_NE(error("    observations: -2\n").find("samples[0].observations: expected a non-negative integer"),
            std::string::npos);
  std::string negative = "[";
  for (int k = 0; k < 36; ++k) negative += std::string(k == 0 ? "-1" : "0") + (k == 35 ? "]" : ", ");
  EXPECT_NE(error("    camera_scatter: " + negative + "\n")
                .find("samples[0].camera_scatter: not a symmetric positive semi-definite 6x6 matrix"),
            std::string::npos);
  EXPECT_NE(error("    camera_right_scatter: " + negative + "\n")
                .find("samples[0].camera_right_scatter: given without camera_right"),
            std::string::npos);
  // Two of three target points seen, by index.
  EXPECT_EQ(parseSamples(std::string(kHeader) + points + "samples:\n" + sample +
                             "    corners: [[1, 2], [3, 4]]\n    corner_ids: [2, 0]\n",
                         "p.yaml")
                .samples[0]
                .corner_ids,
            (std::vector<int>{2, 0}));
}

TEST(SamplesFile, QuaternionOrderIsXYZW) {
  const SampleSet s = parseSamples(std::string(kHeader) + "samples:\n" + kGoodSample, "x.yaml");
  ASSERT_EQ(s.samples.size(), 1u);
  EXPECT_NEAR(s.samples[0].stamp, 1.5, 0);
  // [1, 0, 0, 0] in [qx, qy, qz, qw] is 180 deg about x.
  EXPECT_NEAR(rotationAngle(s.samples[0].camera_T_target.linear()), M_PI, 1e-12);
  EXPECT_NEAR(s.samples[0].camera_T_target.linear()(1, 1), -1.0, 1e-12);
  EXPECT_TRUE(s.samples[0].base_T_effector.linear().isIdentity(1e-15));
}

TEST(SamplesFile, MalformedFilesNameTheFieldAndReason) {
  struct Case {
    std::string text, expect;
  };
  const std::vector<Case> cases = {
      {"format: handeye_ata/samples-2\nsetup: eye_in_hand\nsamples: []\n", "format: is 'handeye_ata/samples-2'"},
      {"setup: eye_in_hand\nsamples: []\n", "format: missing"},
      {"format: handeye_ata/samples-1\nsetup: eye_to_sky\nsamples: []\n", "setup: unknown setup 'eye_to_sky'"},
      {std::string(kHeader), "samples: missing"},
      {std::string(kHeader) + "samples: 3\n", "samples: expected a list"},
      {std::string(kHeader) + "samples:\n  - stamp: 1\n    camera: {translation: [0, 0, 1], rotation: [0, 0, 0, 1]}\n",
       "samples[0].robot: missing"},
      {std::string(kHeader) + "samples:\n" + kGoodSample +
           "  - robot: {translation: [0, 0], rotation: [0, 0, 0, 1]}\n"
           "    camera: {translation: [0, 0, 1], rotation: [0, 0, 0, 1]}\n",
       "samples[1].robot.translation: expected a list of 3 numbers"},
      {std::string(kHeader) + "samples:\n  - robot: {translation: [0, 0, 0], rotation: [0, 0, 0, 1.2]}\n"
                              "    camera: {translation: [0, 0, 1], rotation: [0, 0, 0, 1]}\n",
       "samples[0].robot.rotation: quaternion [qx, qy, qz, qw] has norm 1.2"},
      {std::string(kHeader) + "samples:\n  - robot: {translation: [0, zero, 0], rotation: [0, 0, 0, 1]}\n"
                              "    camera: {translation: [0, 0, 1], rotation: [0, 0, 0, 1]}\n",
       "samples[0].robot.translation[1]: expected a number"},
      {std::string(kHeader) + "samples:\n  - robot: {translation: [0, .nan, 0], rotation: [0, 0, 0, 1]}\n"
                              "    camera: {translation: [0, 0, 1], rotation: [0, 0, 0, 1]}\n",
       "samples[0].robot.translation[1]: not a finite number"},
      {std::string(kHeader) + "stereo: {translation: [0.005, 0, 0]}\nsamples: []\n", "stereo.rotation: missing"},
      {"format: [unclosed\n", "bad.yaml: invalid YAML"},
      {"- just\n- a list\n", "bad.yaml: not a YAML mapping"},
  };
  for (const auto& c : cases) {
    const std::string e = errorOfSamples(c.text);
    EXPECT_NE(e.find("bad.yaml"), std::string::npos) << e;
    EXPECT_NE(e.find(c.expect), std::string::npos) << "got: " << e << "\nexpected: " << c.expect;
  }
}

TEST(SamplesFile, SlightlyDenormalisedQuaternionsAreAccepted) {
  const std::string text = std::string(kHeader) +
                           "samples:\n  - robot: {translation: [0, 0, 0], rotation: [0, 0, 0, 1.0004]}\n"
                           "    camera: {translation: [0, 0, 1], rotation: [0, 0, 0, 0.9996]}\n";
  const SampleSet s = parseSamples(text, "ok.yaml");
  EXPECT_TRUE(isRotation(s.samples[0].base_T_effector.linear(), 1e-12));
}

TEST(SamplesFile, MissingFileIsAnError) {
  try {
    loadSamples("/nonexistent/dir/samples.yaml");
    FAIL();
  } catch (const HandEyeError& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/dir/samples.yaml: cannot open"), std::string::npos);
  }
}

TEST(ResultFile, RoundTrip) {
  const SyntheticData d = generateSynthetic(SyntheticOptions());
  CalibrationOptions o;
  o.refine = Refinement::Motion;
  const CalibrationResult r = calibrate(d.samples, o);
  TempDir dir;
  const std::string path = dir.file("sub/dir/result.yaml");  // directories are created
  saveResult(path, r);
  const ResultFile back = loadResult(path);
  EXPECT_EQ(back.setup, r.setup);
  EXPECT_EQ(back.parent_frame, r.parent_frame);
  EXPECT_EQ(back.child_frame, r.child_frame);
  EXPECT_EQ(back.method, "ata");
  EXPECT_EQ(back.refine, "motion");
  EXPECT_FALSE(back.stereo);
  EXPECT_EQ(back.samples_used, r.samples_used);
  EXPECT_NEAR(back.rms_translation_mm, r.rms_translation_mm, 1e-9);
  EXPECT_POSE_NEAR(back.parent_T_child, r.parent_T_camera, 1e-11, 1e-11);
}

TEST(ResultFile, StereoConsensusAndValidationFieldsRoundTrip) {
  SyntheticOptions so;
  so.num_poses = 12;
  so.stereo = true;
  so.robot_noise_rotation_deg = so.camera_noise_rotation_deg = 0.1;
  so.robot_noise_translation_m = so.camera_noise_translation_m = 0.0003;
  so.corrupted = 2;
  so.pixels = true;
  const SyntheticData d = generateSynthetic(so);
  const CalibrationResult r = calibrate(d.samples, CalibrationOptions());
  ASSERT_TRUE(r.stereo);
  ASSERT_EQ(r.rejected.size(), 2u);
  TempDir dir;
  const std::string path = dir.file("stereo_result.yaml");
  saveResult(path, r);
  const ResultFile back = loadResult(path);
  EXPECT_TRUE(back.stereo);
  EXPECT_EQ(back.child_frame_right, d.samples.frames.camera_right);
  ASSERT_TRUE(back.parent_T_child_right.has_value());
  EXPECT_POSE_NEAR(*back.parent_T_child_right, *r.parent_T_camera_right, 1e-11, 1e-11);
  ASSERT_TRUE(back.left_T_right.has_value());
  EXPECT_POSE_NEAR(*back.left_T_right, *r.left_T_right, 1e-11, 1e-11);
  EXPECT_EQ(back.samples_total, 12);
  EXPECT_EQ(back.samples_used, 10);
  EXPECT_EQ(back.rejected, d.corrupted);
  EXPECT_EQ(back.verdict, r.diagnostics.verdict);
  EXPECT_FALSE(back.verdict.empty());
  EXPECT_EQ(back.warnings, r.diagnostics.warnings);
  ASSERT_TRUE(back.validation_median_translation_mm.has_value());
  EXPECT_NEAR(*back.validation_median_translation_mm, r.validation->median_translation_mm, 1e-9);
  ASSERT_TRUE(back.validation_median_pixels.has_value());
  EXPECT_TRUE(back.sigma_translation_mm.has_value());
}

TEST(ResultFile, TheRefinementChecksAreWrittenWithWhatWasKept) {
  const SyntheticData d = generateSynthetic(SyntheticOptions());
  CalibrationResult r = calibrate(d.samples, CalibrationOptions());
  ASSERT_TRUE(r.validation.has_value());
  PredictionCheck c;
  c.name = "reprojection";
  c.alternative_name = "pose";
  c.validation = c.alternative = *r.validation;
  c.score = 1.25;
  c.difference_sigmas = 3.5;
  c.kept = false;
  c.reason = "used the pose refinement: a test";
  r.refinement_check = c;
  TempDir dir;
  const std::string path = dir.file("checked.yaml");
  saveResult(path, r);
  const YAML::Node file = YAML::LoadFile(path);
  const YAML::Node block = file["refinement_check"];
  ASSERT_TRUE(block.IsMap());
  EXPECT_EQ(block["kept"].as<std::string>(), "pose");
  EXPECT_DOUBLE_EQ(block["score"].as<double>(), 1.25);
  EXPECT_DOUBLE_EQ(block["difference_sigmas"].as<double>(), 3.5);
  EXPECT_EQ(block["reason"].as<std::string>(), c.reason);
  EXPECT_NEAR(block["pose"]["translation_mm"].as<double>(), r.validation->median_translation_mm, 1e-9);
  // The default pose refinement was checked against its start, in the same layout.
  const YAML::Node start = file["start_check"];
  ASSERT_TRUE(start.IsMap());
  EXPECT_EQ(start["kept"].as<std::string>(), r.start_check->kept ? "refined" : "closed_form");
  EXPECT_TRUE(start["refined"]["rotation_deg"].IsScalar());
  EXPECT_TRUE(start["closed_form"]["rotation_deg"].IsScalar());
  r.refinement_check.reset();
  saveResult(path, r);
  EXPECT_FALSE(YAML::LoadFile(path)["refinement_check"].IsDefined());
}

TEST(ResultFile, TheNoiseBlockHasThePnpSigmasAndTheMergedGroups) {
  const SyntheticData d = generateSynthetic(SyntheticOptions());
  CalibrationResult r = calibrate(d.samples, CalibrationOptions());
  r.sigmas.camera_rotation_normal_deg = 0.03;
  r.sigmas.camera_translation_axial_m = 0.002;
  r.noise.mode = SigmaMode::Auto;
  GroupEstimate& normal = r.noise.groups[static_cast<size_t>(NoiseGroup::CameraRotationNormal)];
  normal.present = true;
  normal.sigma = 0.03;
  normal.merged_into = NoiseGroup::CameraRotation;
  normal.note = "merged into camera_rotation: a test";
  r.noise.groups[static_cast<size_t>(NoiseGroup::CameraRotation)].present = true;
  TempDir dir;
  const std::string path = dir.file("noise.yaml");
  saveResult(path, r);
  const YAML::Node file = YAML::LoadFile(path);
  EXPECT_DOUBLE_EQ(file["sigmas"]["camera_rotation_normal_deg"].as<double>(), 0.03);
  EXPECT_DOUBLE_EQ(file["sigmas"]["camera_translation_axial_m"].as<double>(), 0.002);
  const YAML::Node group = file["noise"]["groups"]["camera_rotation_normal"];
  ASSERT_TRUE(group.IsMap());
  EXPECT_EQ(group["merged_into"].as<std::string>(), "camera_rotation");
  EXPECT_EQ(group["note"].as<std::string>(), normal.note);
  EXPECT_FALSE(file["noise"]["groups"]["camera_rotation"]["merged_into"].IsDefined());
}

// Sigmas used as they are still say how they came to be (a split of inseparable noise chosen by cross-validation, a
// revisit widening): the notes are written without an estimate's groups; with neither, there is no noise block.
TEST(ResultFile, FixedSigmasKeepTheirNotes) {
  const SyntheticData d = generateSynthetic(SyntheticOptions());
  CalibrationResult r = calibrate(d.samples, CalibrationOptions());
  r.noise.mode = SigmaMode::Fixed;
  r.noise.notes = {"robot_rotation / camera_rotation: split chosen by a test"};
  TempDir dir;
  const std::string path = dir.file("fixed.yaml");
  saveResult(path, r);
  YAML::Node file = YAML::LoadFile(path);
  EXPECT_EQ(file["sigmas"]["mode"].as<std::string>(), "fixed");
  ASSERT_TRUE(file["noise"]["notes"].IsSequence());
  ASSERT_EQ(file["noise"]["notes"].size(), 1u);
  EXPECT_EQ(file["noise"]["notes"][0].as<std::string>(), r.noise.notes[0]);
  EXPECT_FALSE(file["noise"]["groups"].IsDefined());
  EXPECT_POSE_NEAR(loadResult(path).parent_T_child, r.parent_T_camera, 1e-11, 1e-11);  // the file still reads
  r.noise.notes.clear();
  saveResult(path, r);
  file = YAML::LoadFile(path);
  EXPECT_FALSE(file["noise"].IsDefined());
}

TEST(ResultFile, TimeOffsetBlockRoundTrips) {
  const SyntheticData d = generateSynthetic(SyntheticOptions());
  CalibrationResult r = calibrate(d.samples, CalibrationOptions());
  TempDir dir;
  const std::string plain = dir.file("plain.yaml");
  saveResult(plain, r);
  const ResultFile none = loadResult(plain);  // no block: nothing read
  EXPECT_FALSE(none.time_offset_applied_s.has_value());
  EXPECT_FALSE(none.time_offset_s.has_value());

  TimeOffsetEstimate e;
  e.offset_s = 0.05231;
  e.sigma_s = 0.00027;
  e.method = "correlation + pose refinement profile";
  e.correlation.offset_s = 0.0519;
  e.correlation.peak = 0.97;
  e.refine_samples = 300;
  e.reduced_chi2 = 1.1;
  e.warnings = {"a warning"};
  r.time_offset = TimeOffsetReport{0.04, e};
  const std::string path = dir.file("offset.yaml");
  saveResult(path, r);
  const ResultFile back = loadResult(path);
  ASSERT_TRUE(back.time_offset_applied_s.has_value());
  EXPECT_NEAR(*back.time_offset_applied_s, 0.04, 1e-12);
  ASSERT_TRUE(back.time_offset_s.has_value());
  EXPECT_NEAR(*back.time_offset_s, 0.05231, 1e-12);
  ASSERT_TRUE(back.time_offset_sigma_s.has_value());
  EXPECT_NEAR(*back.time_offset_sigma_s, 0.00027, 1e-12);
  const YAML::Node block = YAML::LoadFile(path)["time_offset"];
  EXPECT_EQ(block["estimate"]["method"].as<std::string>(), e.method);
  EXPECT_EQ(block["estimate"]["refinement"]["samples"].as<int>(), 300);
  EXPECT_NEAR(block["estimate"]["correlation"]["offset_ms"].as<double>(), 51.9, 1e-9);
  EXPECT_EQ(block["estimate"]["warnings"][0].as<std::string>(), "a warning");

  // The correlation alone: no sigma, no refinement entry.
  e.sigma_s.reset();
  r.time_offset = TimeOffsetReport{0.0, e};
  saveResult(path, r);
  EXPECT_FALSE(loadResult(path).time_offset_sigma_s.has_value());
  EXPECT_FALSE(YAML::LoadFile(path)["time_offset"]["estimate"]["refinement"]);
  // A malformed block names the field.
  const std::string text = readTextFile(plain) + "time_offset:\n  estimate: {offset_ms: soon}\n";
  try {
    parseResult(text, "r.yaml");
    ADD_FAILURE() << "no error";
  } catch (const HandEyeError& err) {
    EXPECT_NE(std::string(err.what()).find("time_offset.estimate.offset_ms"), std::string::npos) << err.what();
  }
}

TEST(ResultFile, ASetupMistakeIsWrittenAsTheDiagnosisListAndReadBack) {
  SyntheticOptions so;
  so.num_poses = 12;
  so.motion_rotation_deg = 25.0;
  so.motion_translation_m = 0.1;
  so.robot_noise_rotation_deg = so.camera_noise_rotation_deg = 0.1;
  so.robot_noise_translation_m = so.camera_noise_translation_m = 0.0005;
  SyntheticData d = generateSynthetic(so);
  TempDir dir;
  const std::string plain = dir.file("plain.yaml");
  const CalibrationResult right = calibrate(d.samples, CalibrationOptions());
  saveResult(plain, right);
  EXPECT_FALSE(YAML::LoadFile(plain)["diagnosis"].IsDefined());  // no mistake, no list
  EXPECT_TRUE(loadResult(plain).diagnosis.empty());

  for (Sample& s : d.samples.samples) s.camera_T_target.translation() *= 1.25;  // a target 25 % too large
  const CalibrationResult r = calibrate(d.samples, CalibrationOptions());
  ASSERT_TRUE(r.contradicted());
  const std::string path = dir.file("contradicted.yaml");
  saveResult(path, r);
  const ResultFile back = loadResult(path);
  ASSERT_EQ(back.diagnosis.size(), 1u);
  EXPECT_EQ(back.diagnosis[0], "target_scale");
  const YAML::Node entry = YAML::LoadFile(path)["diagnosis"][0];
  EXPECT_EQ(entry["cause"].as<std::string>(), "target_scale");
  EXPECT_NEAR(entry["factor"].as<double>(), 0.8, 0.024);
  EXPECT_GT(entry["factor_sigma"].as<double>(), 0.0);
  EXPECT_FALSE(entry["summary"].as<std::string>().empty());
  ASSERT_TRUE(entry["fix"].IsSequence());
  EXPECT_NE(entry["fix"][0].as<std::string>().find("square_size"), std::string::npos);
  const YAML::Node evidence = entry["evidence"];
  EXPECT_GT(evidence["given"]["validation_translation_mm"].as<double>(),
            evidence["reread"]["validation_translation_mm"].as<double>());
  EXPECT_LT(evidence["difference_sigmas"].as<double>(), 0.0);
  EXPECT_EQ(evidence["given"]["samples"].as<int>(), 12);
  EXPECT_TRUE(entry["transform_if_fixed"]["translation"].IsSequence());
  // A malformed list names the field.
  try {
    parseResult(readTextFile(plain) + "diagnosis: [{summary: no cause}]\n", "r.yaml");
    ADD_FAILURE() << "no error";
  } catch (const HandEyeError& e) {
    EXPECT_NE(std::string(e.what()).find("diagnosis[0].cause: missing"), std::string::npos) << e.what();
  }
}

TEST(ResultFile, MalformedFilesAreRejected) {
  auto err = [](const std::string& text) {
    try {
      parseResult(text, "r.yaml");
    } catch (const HandEyeError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_NE(err("format: handeye_ata/samples-1\n").find("r.yaml: format: is"), std::string::npos);
  EXPECT_NE(err("format: handeye_ata/result-1\nsetup: eye_in_hand\nparent_frame: a\nchild_frame: b\n")
                .find("r.yaml: transform: missing"),
            std::string::npos);
  EXPECT_NE(err("format: handeye_ata/result-1\nsetup: eye_in_hand\nchild_frame: b\n").find("parent_frame: missing"),
            std::string::npos);
}

TEST(AtomicWrite, ReplacesTheFileAndLeavesNoTemporary) {
  TempDir dir;
  const std::string path = dir.file("f.yaml");
  writeFileAtomically(path, "first\n");
  writeFileAtomically(path, "second\n");
  std::ifstream in(path);
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line, "second");
  int files = 0;
  for (const auto& e : fs::directory_iterator(fs::path(path).parent_path())) {
    (void)e;
    ++files;
  }
  EXPECT_EQ(files, 1);
}

TEST(AtomicWrite, UnwritableDirectoryIsAnError) {
  EXPECT_THROW(writeFileAtomically("/proc/handeye_ata_cannot_write_here.yaml", "x"), HandEyeError);
}

TEST(ResultFile, ARefinedCameraModelIsWrittenWithHowFarItMoved) {
  const SyntheticData d = generateSynthetic(SyntheticOptions());
  CalibrationResult r = calibrate(d.samples, CalibrationOptions());
  CameraModel given;
  given.width = 640;
  given.height = 480;
  given.K << 800, 0, 320, 0, 800, 240, 0, 0, 1;
  CameraModel refined = given;
  refined.K(0, 0) = refined.K(1, 1) = 824.0;
  refined.D = {-0.1, 0.05, 0.0, 0.0, 0.0};
  r.camera = describeRefinedCamera(given, refined, std::nullopt);
  r.camera->written_to = "result_camera_info.yaml";
  TempDir dir;
  const std::string path = dir.file("refined.yaml");
  saveResult(path, r);
  const YAML::Node block = YAML::LoadFile(path)["camera_model"];
  ASSERT_TRUE(block.IsMap());
  EXPECT_DOUBLE_EQ(block["refined"]["K"][0].as<double>(), 824.0);
  EXPECT_DOUBLE_EQ(block["given"]["K"][0].as<double>(), 800.0);
  EXPECT_DOUBLE_EQ(block["refined"]["D"][0].as<double>(), -0.1);
  EXPECT_NEAR(block["max_corner_shift_px"].as<double>(), r.camera->max_corner_shift_px, 1e-9);
  const std::array<double, 4> shifts = cornerShifts(given, refined);
  EXPECT_DOUBLE_EQ(r.camera->max_corner_shift_px, *std::max_element(shifts.begin(), shifts.end()));
  EXPECT_GT(r.camera->max_corner_shift_px, 1.0);
  EXPECT_EQ(block["corner_shifts_px"].size(), 4u);
  EXPECT_EQ(block["camera_info_file"].as<std::string>(), "result_camera_info.yaml");
  EXPECT_FALSE(YAML::LoadFile(path)["camera_model_right"].IsDefined());
  // Written with the result: the camera_info file beside it, its path in the result.
  r.camera->written_to.clear();
  const std::string beside = dir.file("run.yaml");
  saveResultAndCameraInfo(beside, &r);
  EXPECT_EQ(r.camera->written_to, dir.file("run_camera_info.yaml"));
  EXPECT_EQ(YAML::LoadFile(beside)["camera_model"]["camera_info_file"].as<std::string>(), r.camera->written_to);
  EXPECT_DOUBLE_EQ(YAML::LoadFile(r.camera->written_to)["camera_matrix"]["data"][0].as<double>(), 824.0);
  // The camera_info text is camera_calibration's layout.
  const YAML::Node info = YAML::Load(cameraInfoYaml(refined, "cam"));
  EXPECT_EQ(info["image_width"].as<int>(), 640);
  EXPECT_EQ(info["camera_name"].as<std::string>(), "cam");
  EXPECT_EQ(info["distortion_model"].as<std::string>(), "plumb_bob");
  EXPECT_EQ(info["distortion_coefficients"]["cols"].as<int>(), 5);
  EXPECT_DOUBLE_EQ(info["camera_matrix"]["data"][0].as<double>(), 824.0);
  EXPECT_DOUBLE_EQ(info["projection_matrix"]["data"][2].as<double>(), 320.0);
}
