// The offline tools as a user runs them: handeye_calibrate on a hand-written samples file, the method
// table, --help, and one-line errors with a non-zero exit code.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <algorithm>
#include <array>
#include <cstdio>
#include <filesystem>
#include <string>

#include "../common/run_command.h"
#include "../common/test_paths.h"
#include "../common/wobble.h"
#include "handeye_ata/core/synthetic.h"
#include "handeye_ata/core/yaml_util.h"
#include "handeye_ata/io/yaml_io.h"
#include "test_util.h"

using namespace handeye_ata;
using handeye_ata::test::CommandRun;

namespace {

CommandRun run(const std::string& command) { return test::runCommand(command, true); }

const std::string kCalibrate = handeye_ata::test::toolPath("handeye_calibrate");
const std::string kSynth = handeye_ata::test::toolPath("handeye_synth");
const std::string kTimeOffset = handeye_ata::test::toolPath("handeye_time_offset");
const std::string kData = handeye_ata::test::packageDir() + "/test/data";

std::string tempPath(const std::string& name) {
  return (std::filesystem::temp_directory_path() / ("handeye_ata_tools_" + std::to_string(getpid()) + "_" + name))
      .string();
}

}  // namespace

TEST(HandeyeCalibrate, HandWrittenFileGivesTheRightTransform) {
  const std::string out = tempPath("result.yaml");
  for (const std::string method : {"ata", "idq", "tsai", "park", "daniilidis"}) {
    for (const std::string refine : {"none", "motion", "pose"}) {
      const CommandRun r = run(kCalibrate + " --samples " + kData + "/handwritten_eye_in_hand.yaml --method " + method +
                               " --refine " + refine + " --output " + out);
      ASSERT_EQ(r.code, 0) << r.out;
      const ResultFile res = loadResult(out);
      EXPECT_EQ(res.parent_frame, "tool");
      EXPECT_EQ(res.child_frame, "camera_optical");
      EXPECT_EQ(res.method, method);
      // The file's numbers are rounded to 1e-9, so the answer is exact to about that.
      const Eigen::Isometry3d truth =
          makePose(Eigen::Quaterniond(std::sqrt(0.5), 0, 0, std::sqrt(0.5)), Eigen::Vector3d(0.05, -0.02, 0.1));
      EXPECT_POSE_NEAR(res.parent_T_child, truth, 1e-7, 1e-7) << method << " " << refine;
    }
  }
  std::filesystem::remove(out);
}

TEST(HandeyeCalibrate, MethodAllPrintsOneRowPerMethod) {
  const CommandRun r =
      run(kCalibrate + " --samples " + kData + "/handwritten_eye_in_hand.yaml --method all --refine none");
  ASSERT_EQ(r.code, 0) << r.out;
  for (const auto& m : solverNames()) EXPECT_NE(r.out.find("\n" + m + " "), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("rms_rot_deg"), std::string::npos);
  EXPECT_NE(r.out.find("time_ms"), std::string::npos);
}

TEST(HandeyeCalibrate, GroundTruthAddsErrorColumns) {
  const std::string samples = tempPath("s.yaml"), truth = tempPath("t.yaml");
  CommandRun r = run(kSynth + " --out " + samples + " --truth " + truth + " --poses 8 --robot-noise-deg 0.1 --seed 5");
  ASSERT_EQ(r.code, 0) << r.out;
  r = run(kCalibrate + " --samples " + samples + " --method all --refine all --ground-truth " + truth);
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_NE(r.out.find("err_rot_deg"), std::string::npos) << r.out;
  EXPECT_EQ(r.out.find("failed"), std::string::npos) << r.out;
  std::filesystem::remove(samples);
  std::filesystem::remove(truth);
}

TEST(HandeyeCalibrate, BadInputGivesOneLineAndNonZeroExit) {
  const std::string bad = tempPath("bad.yaml");
  writeFileAtomically(bad,
                      "format: handeye_ata/samples-1\nsetup: eye_in_hand\nsamples:\n"
                      "  - robot: {translation: [0, 0, 0], rotation: [0, 0, 0, 3]}\n"
                      "    camera: {translation: [0, 0, 1], rotation: [0, 0, 0, 1]}\n");
  CommandRun r = run(kCalibrate + " --samples " + bad);
  EXPECT_EQ(r.code, 1);
  EXPECT_EQ(std::count(r.out.begin(), r.out.end(), '\n'), 1) << r.out;
  EXPECT_NE(r.out.find("samples[0].robot.rotation"), std::string::npos) << r.out;

  r = run(kCalibrate + " --samples " + kData + "/handwritten_eye_in_hand.yaml --method magic");
  EXPECT_EQ(r.code, 2);  // a flag's value: a usage error
  EXPECT_NE(r.out.find("--method: unknown method 'magic'"), std::string::npos) << r.out;

  r = run(kCalibrate + " --samples /nonexistent.yaml");
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.out.find("cannot open"), std::string::npos) << r.out;

  r = run(kCalibrate + " --bogus-flag");
  EXPECT_EQ(r.code, 2);
  r = run(kCalibrate);
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.out.find("--samples"), std::string::npos);
  std::filesystem::remove(bad);
}

TEST(HandeyeCalibrate, StereoOutliersAndValidationAreReported) {
  const std::string samples = tempPath("stereo.yaml"), truth = tempPath("stereo_truth.yaml"), out = tempPath("sr.yaml");
  CommandRun r = run(kSynth + " --out " + samples + " --truth " + truth +
                     " --poses 12 --stereo --robot-noise-deg 0.1 --camera-noise-mm 0.3 --corrupt 2 --pixels --seed 8");
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_NE(r.out.find("samples with a wrong robot pose:"), std::string::npos) << r.out;
  r = run(kCalibrate + " --samples " + samples + " --ground-truth " + truth + " --output " + out);
  ASSERT_EQ(r.code, 0) << r.out;
  for (const char* part : {"stereo (Algorithm 2)", "pose of the right camera camera_right in effector",
                           "rejected sample", "validation (Eq. 30, leave-one-out", " px",
                           "verdict: ", "1-sigma right camera", "stereo extrinsic (samples file, refined)"}) {
    EXPECT_NE(r.out.find(part), std::string::npos) << part << "\n" << r.out;
  }
  const ResultFile res = loadResult(out);
  EXPECT_EQ(res.rejected.size(), 2u);
  ASSERT_TRUE(res.parent_T_child_right.has_value());
  const ResultFile t = loadResult(truth);
  ASSERT_TRUE(t.parent_T_child_right.has_value());
  EXPECT_POSE_NEAR(*res.parent_T_child_right, *t.parent_T_child_right, 0.02, 0.01);

  // --stereo off, without the consensus step and the validation.
  r = run(kCalibrate + " --samples " + samples + " --stereo off --reject-outliers false --validate false");
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_NE(r.out.find(", mono"), std::string::npos) << r.out;
  EXPECT_EQ(r.out.find("rejected sample"), std::string::npos) << r.out;
  EXPECT_EQ(r.out.find("validation (Eq. 30"), std::string::npos) << r.out;

  // --stereo on with a mono file names the missing right camera.
  r = run(kCalibrate + " --samples " + kData + "/handwritten_eye_in_hand.yaml --stereo on");
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.out.find("sample 0 has no right-camera pose"), std::string::npos) << r.out;
  r = run(kCalibrate + " --samples " + samples + " --robust-loss tukey");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.out.find("--robust-loss: unknown robust loss 'tukey'"), std::string::npos) << r.out;
  for (const auto& f : {samples, truth, out}) std::filesystem::remove(f);
}

TEST(HandeyeCalibrate, ASetupMistakeIsPrintedWithItsFixExitsThreeAndMarksTheFile) {
  SyntheticOptions so;
  so.num_poses = 12;
  so.motion_rotation_deg = 25.0;
  so.motion_translation_m = 0.1;
  so.target_distance_m = 0.4;
  so.robot_noise_rotation_deg = so.camera_noise_rotation_deg = 0.1;
  so.robot_noise_translation_m = so.camera_noise_translation_m = 0.0005;
  SampleSet set = generateSynthetic(so).samples;
  const std::string right = tempPath("right.yaml"), wrong = tempPath("inverted.yaml"), out = tempPath("out.yaml");
  saveSamples(right, set);
  CommandRun r = test::runCommand(kCalibrate + " --samples " + right + " --output " + out, false);
  ASSERT_EQ(r.code, 0) << r.out << r.err;
  EXPECT_EQ(r.out.find("DIAGNOSIS"), std::string::npos) << r.out;
  EXPECT_TRUE(loadResult(out).diagnosis.empty());

  for (Sample& s : set.samples) s.base_T_effector = s.base_T_effector.inverse();  // effector_T_base given
  saveSamples(wrong, set);
  r = test::runCommand(kCalibrate + " --samples " + wrong + " --output " + out, false);
  EXPECT_EQ(r.code, 3) << r.out << r.err;
  EXPECT_NE(r.out.find("DIAGNOSIS: "), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("setup_swapped"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("  fix: "), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("verdict: wrong setup: "), std::string::npos) << r.out;
  // One line on stderr, naming the mistake and the marked file.
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_NE(r.err.find("handeye_calibrate: the samples contradict the setup: "), std::string::npos) << r.err;
  EXPECT_NE(r.err.find(out + " is marked so"), std::string::npos) << r.err;
  // The file is still written, with the diagnosis.
  const ResultFile res = loadResult(out);
  ASSERT_FALSE(res.diagnosis.empty());
  EXPECT_TRUE(res.diagnosis[0] == "robot_pose_inverted" || res.diagnosis[0] == "setup_swapped") << res.diagnosis[0];
  // The method table exits 3 too; --diagnose false calibrates as before, exit 0.
  r = test::runCommand(kCalibrate + " --samples " + wrong + " --method all --refine none", false);
  EXPECT_EQ(r.code, 3) << r.out << r.err;
  r = test::runCommand(kCalibrate + " --samples " + wrong + " --diagnose false", false);
  EXPECT_EQ(r.code, 0) << r.out << r.err;
  EXPECT_EQ(r.out.find("DIAGNOSIS"), std::string::npos) << r.out;
  for (const auto& f : {right, wrong, out}) std::filesystem::remove(f);
}

TEST(Tools, HelpDescribesEveryOption) {
  CommandRun r = run(kCalibrate + " --help");
  EXPECT_EQ(r.code, 0);
  for (const char* flag : {"--samples", "--method", "--refine", "--pairs", "--output", "--ground-truth", "--stereo",
                           "--robust-loss", "--robust-scale", "--reject-outliers", "--outlier-threshold", "--validate",
                           "--sigma-stereo-rotation-deg", "--sigma-stereo-translation-m"}) {
    EXPECT_NE(r.out.find(flag), std::string::npos) << flag;
  }
  r = run(kSynth + " --help");
  EXPECT_EQ(r.code, 0);
  EXPECT_NE(r.out.find("--seed"), std::string::npos);
  EXPECT_NE(r.out.find("--corrupt"), std::string::npos);
  EXPECT_NE(r.out.find("--pixels"), std::string::npos);
}

TEST(HandeyeCalibrate, ConfigFileIsReadAndFlagsOverrideIt) {
  const std::string config = tempPath("config.yaml"), out = tempPath("r.yaml");
  writeFileAtomically(config, "method: park\nrefine: none\n");
  CommandRun r =
      run(kCalibrate + " --samples " + kData + "/handwritten_eye_in_hand.yaml --config " + config + " --output " + out);
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_EQ(loadResult(out).method, "park");
  EXPECT_EQ(loadResult(out).refine, "none");
  r = run(kCalibrate + " --samples " + kData + "/handwritten_eye_in_hand.yaml --config " + config +
          " --method idq --output " + out);
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_EQ(loadResult(out).method, "idq");
  writeFileAtomically(config, "methd: park\n");
  r = run(kCalibrate + " --samples " + kData + "/handwritten_eye_in_hand.yaml --config " + config);
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.out.find("methd: unknown key"), std::string::npos) << r.out;
  std::filesystem::remove(config);
  std::filesystem::remove(out);
}

TEST(HandeyeCalibrate, WhatAnAdversarialRunFoundGivesOneLineAndNoResult) {
  const std::string samples = kData + "/handwritten_eye_in_hand.yaml", out = tempPath("hostile_result.yaml");
  const std::string config = tempPath("hostile_config.yaml"), dup = tempPath("dup.yaml"), far = tempPath("far.yaml");
  const auto oneLine = [](const CommandRun& r) { return std::count(r.out.begin(), r.out.end(), '\n') == 1; };
  // A numeric flag out of range or not finite: exit 2, the flag named, nothing written.
  for (const std::string flags : {"--ata-max-iterations -5", "--min-rotation-deg nan", "--outlier-threshold .nan",
                                  "--ata-tolerance inf", "--robust-scale -1", "--max-rotation-deg 0.5"}) {
    const CommandRun r = run(kCalibrate + " --samples " + samples + " --output " + out + " " + flags);
    EXPECT_EQ(r.code, 2) << flags << ": " << r.out;
    EXPECT_TRUE(oneLine(r)) << r.out;
    EXPECT_NE(r.out.find(flags.substr(0, flags.find(' '))), std::string::npos) << r.out;
    EXPECT_FALSE(std::filesystem::exists(out)) << flags;
  }
  // A settings file with a key that is not text (yaml-cpp's conversion used to abort the tool).
  writeFileAtomically(config, "? [a]\n: 1\n");
  CommandRun r = run(kCalibrate + " --samples " + samples + " --config " + config);
  EXPECT_EQ(r.code, 1) << r.out;
  EXPECT_EQ(r.out, "handeye_calibrate: error: " + config + ": line 1: a key must be plain text, not a list\n");
  // A key given twice: refused, not the first one taken.
  std::string text = readTextFile(samples);
  text.replace(text.find("setup: eye_in_hand"), 18, "setup: eye_on_base\nsetup: eye_in_hand");
  writeFileAtomically(dup, text);
  r = run(kCalibrate + " --samples " + dup);
  EXPECT_EQ(r.code, 1) << r.out;
  EXPECT_NE(r.out.find(dup + ": line 7: duplicate key 'setup' (first on line 6"), std::string::npos) << r.out;
  // A translation of 1.8e308: refused at load, with the bound.
  text = readTextFile(samples);
  const size_t at = text.find("translation: [", text.find("samples:")) + 14;
  text.replace(at, text.find(',', at) - at, "1.7e308");
  writeFileAtomically(far, text);
  r = run(kCalibrate + " --samples " + far + " --method daniilidis --refine none --output " + out);
  EXPECT_EQ(r.code, 1) << r.out;
  EXPECT_TRUE(oneLine(r)) << r.out;
  EXPECT_NE(r.out.find("is beyond the 1000 m a pose may have"), std::string::npos) << r.out;
  EXPECT_FALSE(std::filesystem::exists(out));
  // Not a regular file: refused at once.
  r = run(kCalibrate + " --samples /dev/zero");
  EXPECT_EQ(r.out, "handeye_calibrate: error: /dev/zero: not a regular file (a character device)\n");
  for (const auto& f : {config, dup, far}) std::filesystem::remove(f);
}

TEST(HandeyeCalibrate, MethodAllFailsWhenEveryRowFailsAndWritesTheFirstThatSucceeds) {
  const std::string out = tempPath("all_result.yaml");
  // No motion set spreads its axes by 90 deg: every row fails.
  CommandRun r = run(kCalibrate + " --samples " + kData + "/handwritten_eye_in_hand.yaml --method all --refine none " +
                     "--min-axis-spread-deg 90 --output " + out);
  EXPECT_EQ(r.code, 1) << r.out;
  EXPECT_NE(r.out.find("handeye_calibrate: error: " + kData + "/handwritten_eye_in_hand.yaml: every row failed"),
            std::string::npos)
      << r.out;
  EXPECT_FALSE(std::filesystem::exists(out));
  r = run(kCalibrate + " --samples " + kData + "/handwritten_eye_in_hand.yaml --method all --output " + out);
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_EQ(loadResult(out).method, solverNames()[0]);
  std::filesystem::remove(out);
}

TEST(HandeyeSynth, NoiseAndSpreadsMustBeFiniteAndInRange) {
  const std::string out = tempPath("synth_hostile.yaml");
  for (const std::string flags : {"--robot-noise-deg inf", "--camera-noise-mm nan", "--poses 2", "--corrupt 50",
                                  "--motion-rotation-deg -1", "--setup sideways"}) {
    const CommandRun r = run(kSynth + " --out " + out + " " + flags);
    EXPECT_EQ(r.code, 2) << flags << ": " << r.out;
    EXPECT_EQ(std::count(r.out.begin(), r.out.end(), '\n'), 1) << r.out;
    EXPECT_NE(r.out.find(flags.substr(0, flags.find(' '))), std::string::npos) << r.out;
    EXPECT_FALSE(std::filesystem::exists(out)) << flags;
  }
}

namespace {

// A pose stream as handeye_time_offset reads it (t, x, y, z, qx, qy, qz, qw), optionally each pose inverted.
void writeCsv(const std::string& path, const PoseStream& stream, bool invert) {
  std::string text = "# t, x, y, z, qx, qy, qz, qw\n";
  char line[256];
  for (const StampedTransform& p : stream) {
    const Eigen::Isometry3d T = invert ? p.pose.inverse() : p.pose;
    const Eigen::Quaterniond q(T.linear());
    const Eigen::Vector3d t = T.translation();
    std::snprintf(line, sizeof(line), "%.6f,%.9f,%.9f,%.9f,%.12f,%.12f,%.12f,%.12f\n", p.stamp, t.x(), t.y(), t.z(),
                  q.x(), q.y(), q.z(), q.w());
    text += line;
  }
  writeFileAtomically(path, text);
}

}  // namespace

TEST(HandeyeTimeOffset, EstimatesTheOffsetOfTwoCsvStreamsAndWritesTheResult) {
  const auto r = test::record(test::Wobble(), Setup::EyeInHand, 0.042, 100.0, 20.0, 200.0, 30.0, 0.05, 0.15, 9);
  const std::string robot = tempPath("robot.csv"), camera = tempPath("camera.csv"), out = tempPath("offset.yaml");
  writeCsv(robot, r.robot, false);
  writeCsv(camera, r.camera, true);  // the camera in the target frame, as the ETH files hold it
  CommandRun run_ = run(kTimeOffset + " --robot-csv " + robot + " --camera-csv " + camera + " --output " + out);
  ASSERT_EQ(run_.code, 0) << run_.out;
  EXPECT_NE(run_.out.find("time offset (camera stamp minus robot stamp): "), std::string::npos) << run_.out;
  EXPECT_NE(run_.out.find("consistency"), std::string::npos);
  const ResultFile res = loadResult(out);
  ASSERT_TRUE(res.time_offset_s.has_value());
  EXPECT_NEAR(*res.time_offset_s, 0.042, 0.001);
  ASSERT_TRUE(res.time_offset_applied_s.has_value());
  EXPECT_DOUBLE_EQ(*res.time_offset_applied_s, *res.time_offset_s);
  EXPECT_POSE_NEAR(res.parent_T_child, r.parent_T_camera, 0.05 * M_PI / 180.0, 0.0005);

  // A bad line, a missing option and --help are answered plainly.
  writeFileAtomically(camera, readTextFile(camera) + "99.0, 0, 0, 0, 0, 0, 0, 1\n");
  run_ = run(kTimeOffset + " --robot-csv " + robot + " --camera-csv " + camera);
  EXPECT_EQ(run_.code, 1);
  EXPECT_NE(run_.out.find(camera + ":" + std::to_string(r.camera.size() + 2) + ": stamp 99.000000 is not after"),
            std::string::npos)
      << run_.out;
  run_ = run(kTimeOffset + " --robot-csv " + robot);
  EXPECT_EQ(run_.code, 2);
  EXPECT_NE(run_.out.find("--robot-csv and --camera-csv are required"), std::string::npos) << run_.out;
  run_ = run(kTimeOffset + " --help");
  EXPECT_EQ(run_.code, 0);
  for (const char* flag :
       {"--robot-csv", "--camera-csv", "--camera-pose", "--max-offset", "--no-refine", "--output", "--profile-out"}) {
    EXPECT_NE(run_.out.find(flag), std::string::npos) << flag;
  }
  for (const auto& f : {robot, camera, out}) std::filesystem::remove(f);
}

// handeye_bench_guided on a mono profile (camera.right_file ""), with the camera noise given on the command line:
// every strategy runs and the summary says the camera is mono; a negative noise is refused.
TEST(HandeyeBenchGuided, RunsAMonoProfile) {
  const std::string package = handeye_ata::test::packageDir();
  std::string profile = readTextFile(package + "/config/simulation/ecm.yaml");
  const std::string right = "right_file: config/simulation/endoscope_right.yaml";
  ASSERT_NE(profile.find(right), std::string::npos);
  profile.replace(profile.find(right), right.size(), "right_file: \"\"");
  for (const std::string relative : {"config/simulation/endoscope_left.yaml", "config/targets/"}) {
    const size_t at = profile.find(relative);
    ASSERT_NE(at, std::string::npos) << relative;
    profile.replace(at, relative.size(), package + "/" + relative);
  }
  const std::string dir = tempPath("guided_mono");
  std::filesystem::create_directories(dir);
  writeFileAtomically(dir + "/mono.yaml", profile);
  const std::string tool = handeye_ata::test::toolPath("handeye_bench_guided");
  const std::string common = tool + " --profile " + dir + "/mono.yaml --out-dir " + dir +
                             " --seeds 2 --max-poses 6 --workspace-poses 60 --camera-noise-translation-mm 0.37 "
                             "--pose-error-translation-mm 0.3";
  CommandRun r = run(common + " --camera-noise-rotation-deg 0.15");
  ASSERT_EQ(r.code, 0) << r.out;
  const std::string summary = readTextFile(dir + "/guided_summary.md");
  EXPECT_NE(summary.find("(mono camera)"), std::string::npos) << summary;
  EXPECT_NE(summary.find("the view check of the camera included"), std::string::npos);
  for (const char* strategy : {"| guided |", "| random |", "| easy_handeye |"})
    EXPECT_NE(summary.find(strategy), std::string::npos) << strategy;
  r = run(common + " --camera-noise-rotation-deg -1");
  EXPECT_EQ(r.code, 1) << r.out;
  EXPECT_NE(r.out.find("--camera-noise-rotation-deg"), std::string::npos) << r.out;
  std::filesystem::remove_all(dir);
}
