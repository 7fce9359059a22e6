// Node settings (src/io/node_settings.cpp): the shipped config files parse, every key reaches its field,
// typos and bad values are errors naming the key, and the solver settings come from config/calibration.yaml.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "../common/test_paths.h"
#include "handeye_ata/core/error.h"
#include "handeye_ata/core/synthetic.h"
#include "handeye_ata/core/workspace.h"
#include "handeye_ata/core/yaml_util.h"
#include "handeye_ata/io/node_settings.h"
#include "handeye_ata/io/yaml_io.h"
#include "handeye_ata/pipeline/calibration.h"

using namespace handeye_ata;

namespace {
std::string readConfig(const std::string& name) {
  std::ifstream in(handeye_ata::test::packageDir() + "/config/" + name);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}
}  // namespace

TEST(NodeSettings, ShippedTemplateHoldsTheDefaults) {
  const std::string text = readConfig("handeye_calibrator.yaml");
  ASSERT_FALSE(text.empty());
  const NodeSettings parsed = parseNodeSettings(text, "handeye_calibrator.yaml");
  const NodeSettings defaults;
  EXPECT_EQ(parsed.setup, defaults.setup);
  EXPECT_EQ(parsed.frames.robot_base, defaults.frames.robot_base);
  EXPECT_EQ(parsed.frames.robot_effector, defaults.frames.robot_effector);
  EXPECT_EQ(parsed.frames.camera, defaults.frames.camera);
  EXPECT_EQ(parsed.frames.camera_right, defaults.frames.camera_right);
  EXPECT_EQ(parsed.frames.target, defaults.frames.target);
  EXPECT_EQ(parsed.robot_source, defaults.robot_source);
  EXPECT_EQ(parsed.robot_pose_topic, defaults.robot_pose_topic);
  EXPECT_EQ(parsed.target_source, defaults.target_source);
  EXPECT_EQ(parsed.target_pose_topic, defaults.target_pose_topic);
  EXPECT_EQ(parsed.target_pose_right_topic, defaults.target_pose_right_topic);
  EXPECT_EQ(parsed.camera_info_topic, defaults.camera_info_topic);
  EXPECT_EQ(parsed.camera_right_info_topic, defaults.camera_right_info_topic);
  EXPECT_EQ(parsed.check_robot_pose_frame, defaults.check_robot_pose_frame);
  EXPECT_EQ(parsed.transform_target_poses, defaults.transform_target_poses);
  EXPECT_EQ(parsed.stereo_baseline_m, defaults.stereo_baseline_m);
  const PairingOptions &a = parsed.pairing, &b = defaults.pairing;
  EXPECT_EQ(a.mode, b.mode);
  EXPECT_EQ(a.history_s, b.history_s);
  EXPECT_EQ(a.max_gap_s, b.max_gap_s);
  EXPECT_EQ(a.max_age_s, b.max_age_s);
  EXPECT_EQ(a.max_wait_s, b.max_wait_s);
  EXPECT_EQ(a.still_window_s, b.still_window_s);
  EXPECT_EQ(a.still_rotation_deg, b.still_rotation_deg);
  EXPECT_EQ(a.still_translation_mm, b.still_translation_mm);
  EXPECT_EQ(a.stereo_tolerance_s, b.stereo_tolerance_s);
  EXPECT_EQ(a.quaternion_tolerance, b.quaternion_tolerance);
  EXPECT_EQ(a.auto_min_rotation_deg, b.auto_min_rotation_deg);
  EXPECT_EQ(a.auto_min_translation_mm, b.auto_min_translation_mm);
  EXPECT_EQ(a.stereo_check_rotation_deg, b.stereo_check_rotation_deg);
  EXPECT_EQ(a.stereo_check_translation_mm, b.stereo_check_translation_mm);
  EXPECT_EQ(a.pause_max_observations, b.pause_max_observations);
  EXPECT_EQ(a.pause_window_s, b.pause_window_s);
  EXPECT_EQ(a.pause_min_observations, b.pause_min_observations);
  EXPECT_EQ(a.pause_max_rotation_deg, b.pause_max_rotation_deg);
  EXPECT_EQ(a.pause_max_translation_mm, b.pause_max_translation_mm);
  EXPECT_EQ(parsed.resume, defaults.resume);
  EXPECT_EQ(parsed.publish_tf, defaults.publish_tf);
  EXPECT_EQ(parsed.status_rate_hz, defaults.status_rate_hz);
  EXPECT_EQ(parsed.take_timeout_s, defaults.take_timeout_s);
  EXPECT_EQ(parsed.compute_service, defaults.compute_service);
  EXPECT_EQ(parsed.compute_service, "/compute_handeye");
  EXPECT_NE(parsed.samples_file.find("/handeye_ata/samples.yaml"), std::string::npos);
  EXPECT_NE(parsed.result_file.find("/handeye_ata/result.yaml"), std::string::npos);
  EXPECT_FALSE(parsed.stereo());
  // The dVRK file is a valid overlay too.
  const NodeSettings dvrk = parseNodeSettings(readConfig("dvrk_ecm.yaml"), "dvrk_ecm.yaml", parsed);
  EXPECT_EQ(dvrk.robot_source, PoseSource::Topic);
}

TEST(NodeSettings, PauseAndStereoCheckKeys) {
  const NodeSettings s = parseNodeSettings(
      "pause_max_observations: 12\npause_window_s: 2.5\npause_min_observations: 3\npause_max_rotation_deg: 0.2\n"
      "pause_max_translation_mm: 1.5\nstereo_check_rotation_deg: 0\nstereo_check_translation_mm: 3\n",
      "p");
  EXPECT_EQ(s.pairing.pause_max_observations, 12);
  EXPECT_EQ(s.pairing.pause_window_s, 2.5);
  EXPECT_EQ(s.pairing.pause_min_observations, 3);
  EXPECT_EQ(s.pairing.pauseOptions().max_rotation_deg, 0.2);
  EXPECT_EQ(s.pairing.pauseOptions().max_translation_mm, 1.5);
  EXPECT_EQ(s.pairing.stereo_check_rotation_deg, 0.0);
  EXPECT_EQ(s.pairing.stereo_check_translation_mm, 3.0);
  const auto error = [](const std::string& yaml) {
    try {
      parseNodeSettings(yaml, "p");
    } catch (const HandEyeError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_NE(error("pause_max_observations: 0").find("p: pause_max_observations: must be positive"), std::string::npos)
      << error("pause_max_observations: 0");
  EXPECT_NE(error("pause_max_observations: 2.5").find("expected a whole number"), std::string::npos);
  EXPECT_NE(error("pause_min_observations: 5\npause_max_observations: 4").find("more than pause_max_observations (4)"),
            std::string::npos);
  EXPECT_NE(error("pause_max_rotation_deg: 0").find("pause_max_rotation_deg"), std::string::npos);
}

TEST(NodeSettings, KeysReachTheirFieldsAndSolverSettingsComeFromTheSolverFile) {
  const std::string yaml =
      "setup: eye_on_base\nrobot_base_frame: psm_base\nrobot_effector_frame: psm_tip\ncamera_frame: left\n"
      "camera_right_frame: right\ntarget_frame: board\nrobot_source: topic\nrobot_pose_topic: /PSM1/measured_cp\n"
      "target_source: topic\ntarget_pose_topic: left/pose\ntarget_pose_right_topic: right/pose\n"
      "camera_right_info_topic: right/camera_info\nstereo_baseline_m: 0.0042\nmode: auto\nmax_gap_s: 0.02\n"
      "still_window_s: 0.3\nauto_min_rotation_deg: 7\nsamples_file: /tmp/s.yaml\nresume: true\n"
      "solver_config: " +
      handeye_ata::test::packageDir() +
      "/config/calibration.yaml\n"
      "solver: {method: park, refine: motion, sigmas: {robot_rotation_deg: 0.05}}\n";
  const NodeSettings s = parseNodeSettings(yaml, "test");
  EXPECT_EQ(s.setup, handeye_ata::Setup::EyeOnBase);
  EXPECT_EQ(s.frames.robot_base, "psm_base");
  EXPECT_EQ(s.frames.camera_right, "right");
  EXPECT_EQ(s.robot_source, PoseSource::Topic);
  EXPECT_EQ(s.robot_pose_topic, "/PSM1/measured_cp");
  EXPECT_TRUE(s.stereo());
  EXPECT_TRUE(s.pairing.stereo);
  EXPECT_EQ(s.stereo_baseline_m, 0.0042);
  EXPECT_EQ(s.pairing.mode, CaptureMode::Auto);
  EXPECT_EQ(s.pairing.max_gap_s, 0.02);
  EXPECT_EQ(s.pairing.still_window_s, 0.3);
  EXPECT_EQ(s.pairing.auto_min_rotation_deg, 7.0);
  EXPECT_EQ(s.samples_file, "/tmp/s.yaml");
  EXPECT_TRUE(s.resume);
  EXPECT_EQ(s.solver.method, "park");
  EXPECT_EQ(s.solver.refine, Refinement::Motion);
  EXPECT_EQ(s.solver.refinement.sigmas.robot_rotation_deg, 0.05);
  EXPECT_EQ(s.solver.refinement.sigmas.camera_rotation_deg, 0.1);  // from the file

  // Command-line style overrides on top.
  const NodeSettings t = parseNodeSettings(keyValueToYaml("mode=manual"), "--set", s);
  EXPECT_EQ(t.pairing.mode, CaptureMode::Manual);
  EXPECT_EQ(t.frames.robot_base, "psm_base");
  EXPECT_EQ(parseNodeSettings(keyValueToYaml("camera_right_info_topic="), "--set", s).camera_right_info_topic, "");
  EXPECT_EQ(parseNodeSettings(keyValueToYaml("compute_service=~compute_handeye"), "--set", s).compute_service,
            "~compute_handeye");
}

TEST(NodeSettings, TyposAndBadValuesNameTheKey) {
  auto error = [](const std::string& yaml) {
    try {
      parseNodeSettings(yaml, "params.yaml");
    } catch (const HandEyeError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(error("robot_base_fram: base").find("params.yaml: robot_base_fram: unknown parameter"), std::string::npos);
  EXPECT_NE(error("setup: eye_on_hand").find("setup:"), std::string::npos);
  EXPECT_NE(error("mode: sometimes").find("mode: unknown mode 'sometimes'"), std::string::npos);
  EXPECT_NE(error("max_gap_s: -1").find("max_gap_s: must be positive"), std::string::npos);
  EXPECT_NE(error("max_gap_s: fast").find("max_gap_s: expected a number"), std::string::npos);
  EXPECT_NE(error("robot_source: joints").find("robot_source: unknown source 'joints'"), std::string::npos);
  EXPECT_NE(error("resume: maybe").find("resume: expected true or false"), std::string::npos);
  EXPECT_NE(error("compute_service: ''").find("compute_service: empty"), std::string::npos);
  EXPECT_NE(error("compute_service: '~'").find("compute_service: empty"), std::string::npos);
  EXPECT_NE(error("target_pose_right_topic: right/pose").find("camera_right_frame: required"), std::string::npos);
  EXPECT_NE(error("solver: {methd: ata}").find("methd: unknown key"), std::string::npos);
  EXPECT_NE(error("solver_config: /nonexistent/calibration.yaml").find("cannot open"), std::string::npos);
  EXPECT_NE(error("[1, 2]").find("expected a mapping"), std::string::npos);
  EXPECT_THROW(keyValueToYaml("novalue"), HandEyeError);
}

TEST(NodeSettings, FramesLoseALeadingSlashAndTheFrameKeysAreRead) {
  // gscam's frame ids and tf1-era names come with a leading '/', which tf2 refuses in lookups.
  const NodeSettings s = parseNodeSettings(
      "robot_base_frame: /Cart\nrobot_effector_frame: //ECM\ncamera_frame: /decklink_frame\ncamera_right_frame: right\n"
      "target_frame: /target\ntarget_pose_right_topic: right/pose\ncamera_info_topic: /rig/left/camera_info\n"
      "check_robot_pose_frame: false\ntransform_target_poses: true\n",
      "test");
  EXPECT_EQ(s.frames.robot_base, "Cart");
  EXPECT_EQ(s.frames.robot_effector, "ECM");
  EXPECT_EQ(s.frames.camera, "decklink_frame");
  EXPECT_EQ(s.frames.camera_right, "right");
  EXPECT_EQ(s.frames.target, "target");
  EXPECT_EQ(s.camera_info_topic, "/rig/left/camera_info");  // topics keep theirs: a global name
  EXPECT_FALSE(s.check_robot_pose_frame);
  EXPECT_TRUE(s.transform_target_poses);
  const NodeSettings defaults;
  EXPECT_TRUE(defaults.check_robot_pose_frame);
  EXPECT_FALSE(defaults.transform_target_poses);
  EXPECT_EQ(normalizedFrame("/"), "");
  EXPECT_EQ(normalizedFrame("a/b"), "a/b");
}

TEST(NodeSettings, TimeOffsetIsANumberOrAutoAndAutoReadsTheLastEstimate) {
  const NodeSettings defaults = parseNodeSettings("{}", "p.yaml");
  EXPECT_EQ(defaults.pairing.time_offset_s, 0.0);
  EXPECT_FALSE(defaults.time_offset_auto);
  EXPECT_FALSE(defaults.estimate_time_offset);
  EXPECT_EQ(defaults.pairing.record_streams_s, 0.0);  // nothing recorded unless an estimate is wanted
  EXPECT_EQ(defaults.time_offset_file, "");           // none named
  NodeSettings copy = defaults;
  EXPECT_EQ(resolveTimeOffset(&copy, false), "");  // not auto: nothing to resolve

  const NodeSettings fixed = parseNodeSettings(
      "time_offset_s: 0.045\nestimate_time_offset: true\ntime_offset_history_s: 30\ntime_offset_max_s: 0.2", "p.yaml");
  EXPECT_DOUBLE_EQ(fixed.pairing.time_offset_s, 0.045);
  EXPECT_TRUE(fixed.estimate_time_offset);
  EXPECT_DOUBLE_EQ(fixed.pairing.record_streams_s, 30.0);
  EXPECT_DOUBLE_EQ(fixed.time_offset.max_offset_s, 0.2);
  EXPECT_DOUBLE_EQ(parseNodeSettings("time_offset_s: -0.01", "p.yaml").pairing.time_offset_s, -0.01);

  auto error = [](const std::string& yaml) {
    try {
      parseNodeSettings(yaml, "p.yaml");
    } catch (const HandEyeError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(error("time_offset_s: later").find("time_offset_s: expected a number (s) or auto"), std::string::npos);
  EXPECT_NE(error("time_offset_s: .nan").find("time_offset_s: expected a finite number"), std::string::npos);
  EXPECT_NE(error("time_offset_s: 4000").find("within +-3600 s"), std::string::npos);
  EXPECT_NE(error("time_offset_max_s: 0").find("time_offset_max_s: must be positive"), std::string::npos);
  EXPECT_NE(error("estimate_time_offset: sometimes").find("estimate_time_offset: expected true or false"),
            std::string::npos);

  // auto: 0 until a file holds an estimate, then that estimate.
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / ("handeye_node_settings_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const std::string file = (dir / "result.yaml").string();
  NodeSettings s = parseNodeSettings("time_offset_s: auto\ntime_offset_file: " + file, "p.yaml");
  EXPECT_TRUE(s.time_offset_auto);
  s.pairing.time_offset_s = 1.0;
  EXPECT_NE(resolveTimeOffset(&s, false).find("no estimate yet"), std::string::npos);
  EXPECT_EQ(s.pairing.time_offset_s, 0.0);
  CalibrationResult r = calibrate(generateSynthetic(SyntheticOptions()).samples, CalibrationOptions());
  saveResult(file, r);
  EXPECT_NE(resolveTimeOffset(&s, false).find("holds no time offset estimate"), std::string::npos);
  EXPECT_EQ(s.pairing.time_offset_s, 0.0);
  TimeOffsetEstimate e;
  e.offset_s = 0.0612;
  e.sigma_s = 0.0003;
  r.time_offset = TimeOffsetReport{0.0, e};
  saveResult(file, r);
  const std::string note = resolveTimeOffset(&s, false);
  EXPECT_NEAR(s.pairing.time_offset_s, 0.0612, 1e-12);
  EXPECT_NE(note.find("61.20 ms +- 0.30 ms"), std::string::npos) << note;
  EXPECT_NE(note.find("the estimate in " + file + " (time_offset_file)"), std::string::npos) << note;
  writeFileAtomically(file, "not: [a result");
  EXPECT_NE(resolveTimeOffset(&s, false).find("time offset 0 until an estimate is made"), std::string::npos);
  EXPECT_EQ(s.pairing.time_offset_s, 0.0);
  std::filesystem::remove_all(dir);
}

TEST(NodeSettings, AutoTimeOffsetNeverComesFromAnotherSessionsLeftoverResult) {
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / ("handeye_offset_source_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  // A result with an estimate where the default result_file of an unrelated, earlier session would be.
  const std::string leftover = (dir / "result.yaml").string();
  CalibrationResult r = calibrate(generateSynthetic(SyntheticOptions()).samples, CalibrationOptions());
  TimeOffsetEstimate e;
  e.offset_s = 0.0441;
  e.sigma_s = 0.0002;
  r.time_offset = TimeOffsetReport{0.0, e};
  saveResult(leftover, r);
  const NodeSettings s = parseNodeSettings("time_offset_s: auto\nresult_file: " + leftover, "p.yaml");

  // handeye_from_bag, or a node starting a new session: the leftover result is not read.
  NodeSettings fresh = s;
  fresh.pairing.time_offset_s = 1.0;
  const std::string note = resolveTimeOffset(&fresh, false);
  EXPECT_EQ(fresh.pairing.time_offset_s, 0.0) << note;
  EXPECT_NE(note.find("no time_offset_file named"), std::string::npos) << note;
  EXPECT_EQ(note.find(leftover), std::string::npos) << note;
  // The node resuming its own session: its own result_file, and the line says so.
  NodeSettings resumed = s;
  const std::string own = resolveTimeOffset(&resumed, true);
  EXPECT_NEAR(resumed.pairing.time_offset_s, 0.0441, 1e-12);
  EXPECT_NE(own.find("the estimate in " + leftover + " (this session's result_file: resume)"), std::string::npos)
      << own;
  // A file the user names: that one, whatever result_file holds.
  e.offset_s = -0.0123;
  r.time_offset = TimeOffsetReport{0.0, e};
  const std::string named_file = (dir / "named.yaml").string();
  saveResult(named_file, r);
  NodeSettings named = parseNodeSettings("time_offset_file: " + named_file, "p.yaml", s);
  const std::string from_named = resolveTimeOffset(&named, false);
  EXPECT_NEAR(named.pairing.time_offset_s, -0.0123, 1e-12);
  EXPECT_NE(from_named.find(named_file + " (time_offset_file)"), std::string::npos) << from_named;
  std::filesystem::remove_all(dir);
}

TEST(NodeSettings, TheNextPoseLogCountsThePosesReadFromTheWorkspaceFile) {
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / ("handeye_workspace_count_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const std::string path = (dir / "poses.yaml").string();
  {
    std::ofstream f(path);
    f << "poses:\n";
    for (int i = 0; i < 500; ++i) {
      f << "  - {translation: [" << 0.001 * i << ", 0, 0.1], rotation: [0, 0, 0, 1]}\n";
    }
  }
  // The candidates key (1000 by default) is what the rcm and box workspaces draw; a file has what it holds.
  const NodeSettings s = parseNodeSettings("next_pose: {workspace: file, poses_file: " + path + "}", "p.yaml");
  ASSERT_EQ(s.next_pose.candidates, 1000);
  const size_t read = loadCandidatesFile(s.next_pose.poses_file).size();
  ASSERT_EQ(read, 500u);
  const std::string line = nextPoseSummary(s.next_pose, read, true);
  EXPECT_NE(line.find("workspace file, 500 candidates read from " + path), std::string::npos) << line;
  EXPECT_EQ(line.find("1000"), std::string::npos) << line;
  EXPECT_EQ(line.find("view is not checked"), std::string::npos) << line;
  const NodeSettings rcm =
      parseNodeSettings(readConfig("demo_auto.yaml"), "demo_auto.yaml",
                        parseNodeSettings(readConfig("handeye_calibrator.yaml"), "handeye_calibrator.yaml"));
  const std::string drawn = nextPoseSummary(rcm.next_pose, 0, false);
  EXPECT_NE(drawn.find("workspace rcm, " + std::to_string(rcm.next_pose.candidates) + " candidates,"),
            std::string::npos)
      << drawn;
  EXPECT_NE(drawn.find("view is not checked"), std::string::npos) << drawn;
  std::filesystem::remove_all(dir);
}

TEST(NodeSettings, NextPoseKeysReachTheirFieldsAndBadOnesNameTheKey) {
  const NodeSettings off = parseNodeSettings(readConfig("handeye_calibrator.yaml"), "handeye_calibrator.yaml");
  EXPECT_EQ(off.next_pose.workspace, WorkspaceKind::None);
  // The guided demo's overlay: an RCM workspace in the simulated arm's joint ranges (deg, mm on disk; rad, m here).
  const NodeSettings s = parseNodeSettings(readConfig("demo_auto.yaml"), "demo_auto.yaml", off);
  const NextPoseSettings& n = s.next_pose;
  EXPECT_EQ(n.workspace, WorkspaceKind::Rcm);
  EXPECT_EQ(n.chain.convention, RcmConvention::Simple);
  EXPECT_NEAR(n.limits.lower(0), -10.0 * M_PI / 180.0, 1e-12);
  EXPECT_NEAR(n.limits.upper(2), 0.075, 1e-12);
  EXPECT_EQ(n.joint_names, (std::vector<std::string>{"outer_yaw", "outer_pitch", "insertion", "outer_roll"}));
  EXPECT_DOUBLE_EQ(n.options.prior_rotation_deg, 2.0);
  EXPECT_NEAR(Eigen::AngleAxisd(n.prior_hand_eye.linear()).angle(), M_PI / 2, 1e-6);
  const NodeSettings t = parseNodeSettings(
      "next_pose: {workspace: box, criterion: d_optimal, avoid_rotation_deg: 1.5, box: {min: [0, 0, 0], max: [0.1, "
      "0.1, "
      "0.1]}}",
      "p.yaml");
  EXPECT_EQ(t.next_pose.options.criterion, DesignCriterion::DOptimal);
  EXPECT_DOUBLE_EQ(t.next_pose.options.avoid_rotation_deg, 1.5);
  ASSERT_TRUE(t.next_pose.box);
  EXPECT_DOUBLE_EQ(t.next_pose.box->max().z(), 0.1);
  auto error = [](const std::string& yaml) {
    try {
      parseNodeSettings(yaml, "p.yaml");
    } catch (const HandEyeError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(error("next_pose: {candidatez: 10}").find("next_pose.candidatez: unknown parameter"), std::string::npos);
  EXPECT_NE(error("next_pose: {workspace: rcm}").find("lower and upper joint limits are required"), std::string::npos);
  EXPECT_NE(error("next_pose: {workspace: file}").find("next_pose.poses_file: required"), std::string::npos);
  EXPECT_NE(error("next_pose: {criterion: e_optimal}").find("next_pose.criterion"), std::string::npos);
  EXPECT_NE(error("next_pose: {box: {min: [0, 0, 0]}}").find("give both min and max"), std::string::npos);
  EXPECT_NE(error("next_pose: {candidates: 2.5}").find("whole number"), std::string::npos);
}
