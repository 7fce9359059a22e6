// The session's samples on disk (src/io/sample_store.cpp): every change is on disk at once, resume,
// backups instead of overwrites, and corrupt or mismatched files refused without losing anything.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <optional>
#include <random>

#include "handeye_ata/core/error.h"
#include "handeye_ata/io/sample_store.h"
#include "handeye_ata/io/yaml_io.h"
#include "test_util.h"

using namespace handeye_ata;
namespace fs = std::filesystem;

namespace {

class SampleStoreTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("handeye_store_" + std::to_string(getpid()) + "_" +
                                        ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    path_ = (dir_ / "session" / "samples.yaml").string();
    header_.setup = handeye_ata::Setup::EyeInHand;
    header_.frames.robot_base = "base_link";
    header_.frames.robot_effector = "tool0";
    header_.frames.camera = "cam_optical";
    header_.frames.camera_right = "";
    header_.frames.target = "board";
  }
  void TearDown() override { fs::remove_all(dir_); }

  Sample sample(int k) {
    std::mt19937_64 rng(100 + k);
    Sample s;
    s.stamp = 10.0 + k;
    s.base_T_effector = test::randomPose(rng);
    s.camera_T_target = test::randomPose(rng);
    return s;
  }
  std::vector<fs::path> backups() {
    std::vector<fs::path> out;
    for (const auto& e : fs::directory_iterator(fs::path(path_).parent_path())) {
      if (e.path().filename() != "samples.yaml") out.push_back(e.path());
    }
    return out;
  }
  void writeText(const std::string& path, const std::string& text) {
    fs::create_directories(fs::path(path).parent_path());
    std::ofstream(path) << text;
  }

  fs::path dir_;
  std::string path_;
  SampleSet header_;
};

}  // namespace

TEST_F(SampleStoreTest, EverySampleIsOnDiskAsSoonAsItIsTaken) {
  SampleStore store(header_, path_);
  EXPECT_NE(store.open(false).find("new session"), std::string::npos);
  EXPECT_EQ(loadSamples(path_).samples.size(), 0u);  // the session file exists from the start
  for (int k = 0; k < 4; ++k) {
    store.add(sample(k));
    const SampleSet on_disk = loadSamples(path_);
    ASSERT_EQ(on_disk.samples.size(), static_cast<size_t>(k + 1));
    EXPECT_EQ(on_disk.frames.robot_effector, "tool0");
    EXPECT_EQ(on_disk.samples[k].stamp, 10.0 + k);
    EXPECT_POSE_NEAR(on_disk.samples[k].base_T_effector, sample(k).base_T_effector, 1e-12, 1e-12);
  }
  store.remove(1);
  EXPECT_EQ(loadSamples(path_).samples.size(), 3u);
  EXPECT_EQ(loadSamples(path_).samples[1].stamp, 12.0);
  EXPECT_THROW(store.remove(3), HandEyeError);
  EXPECT_THROW(store.remove(-1), HandEyeError);
  store.setStereoExtrinsic(makePose(Eigen::Vector3d::Zero(), Eigen::Vector3d(0.005, 0, 0)));
  ASSERT_TRUE(loadSamples(path_).left_T_right.has_value());
  EXPECT_NEAR(loadSamples(path_).left_T_right->translation().x(), 0.005, 1e-15);
}

TEST_F(SampleStoreTest, ResumeReloadsTheSessionAndANewSessionKeepsTheOldFile) {
  {
    SampleStore store(header_, path_);
    store.open(false);
    for (int k = 0; k < 3; ++k) store.add(sample(k));
  }
  SampleStore resumed(header_, path_);
  EXPECT_NE(resumed.open(true).find("resumed 3 samples"), std::string::npos);
  ASSERT_EQ(resumed.samples().size(), 3u);
  EXPECT_POSE_NEAR(resumed.samples()[2].camera_T_target, sample(2).camera_T_target, 1e-12, 1e-12);
  resumed.add(sample(3));

  SampleStore fresh(header_, path_);
  const std::string account = fresh.open(false);
  EXPECT_NE(account.find("previous session's 4 samples kept as"), std::string::npos) << account;
  EXPECT_EQ(fresh.samples().size(), 0u);
  const auto b = backups();
  ASSERT_EQ(b.size(), 1u);
  EXPECT_EQ(loadSamples(b[0].string()).samples.size(), 4u);
  EXPECT_EQ(loadSamples(path_).samples.size(), 0u);
}

TEST_F(SampleStoreTest, ResetKeepsABackup) {
  SampleStore store(header_, path_);
  store.open(false);
  EXPECT_EQ(store.reset(), "");  // nothing to keep
  store.add(sample(0));
  store.add(sample(1));
  const std::string backup = store.reset();
  ASSERT_FALSE(backup.empty());
  EXPECT_NE(backup.find("samples.yaml.reset-"), std::string::npos);
  EXPECT_EQ(loadSamples(backup).samples.size(), 2u);
  EXPECT_EQ(store.samples().size(), 0u);
  EXPECT_EQ(loadSamples(path_).samples.size(), 0u);
}

TEST_F(SampleStoreTest, CorruptOrMismatchedFilesAreRefusedAndTheCurrentSamplesKept) {
  SampleStore store(header_, path_);
  store.open(false);
  store.add(sample(0));
  store.add(sample(1));
  const std::string corrupt = (dir_ / "corrupt.yaml").string();
  writeText(corrupt, "format: handeye_ata/samples-1\nsetup: eye_in_hand\nsamples: [{robot: {translation: [1, 2]");
  try {
    store.load(corrupt);
    FAIL() << "a corrupt file was loaded";
  } catch (const HandEyeError& e) {
    EXPECT_NE(std::string(e.what()).find("corrupt.yaml: invalid YAML"), std::string::npos) << e.what();
  }
  const std::string bad_quaternion = (dir_ / "badq.yaml").string();
  writeText(bad_quaternion,
            "format: handeye_ata/samples-1\nsetup: eye_in_hand\nframes: {robot_base: base_link, robot_effector: "
            "tool0, camera: cam_optical, target: board}\nsamples:\n  - robot: {translation: [0, 0, 0], rotation: [0, "
            "0, 0, 2]}\n    camera: {translation: [0, 0, 0], rotation: [0, 0, 0, 1]}\n");
  EXPECT_THROW(store.load(bad_quaternion), HandEyeError);

  SampleSet other = header_;
  other.setup = handeye_ata::Setup::EyeOnBase;
  other.samples = {sample(5), sample(6), sample(7)};
  const std::string wrong_setup = (dir_ / "eob.yaml").string();
  saveSamples(wrong_setup, other);
  try {
    store.load(wrong_setup);
    FAIL() << "a mismatched file was loaded";
  } catch (const HandEyeError& e) {
    EXPECT_NE(std::string(e.what()).find("setup is eye_on_base, this session is eye_in_hand"), std::string::npos)
        << e.what();
    EXPECT_NE(std::string(e.what()).find("current samples are kept"), std::string::npos);
  }
  other.setup = handeye_ata::Setup::EyeInHand;
  other.frames.camera = "other_camera";
  const std::string wrong_frame = (dir_ / "frame.yaml").string();
  saveSamples(wrong_frame, other);
  try {
    store.load(wrong_frame);
    FAIL() << "a mismatched file was loaded";
  } catch (const HandEyeError& e) {
    EXPECT_NE(std::string(e.what()).find("frames.camera is 'other_camera'"), std::string::npos) << e.what();
  }
  // Nothing changed, in memory or on disk.
  ASSERT_EQ(store.samples().size(), 2u);
  EXPECT_EQ(loadSamples(path_).samples.size(), 2u);

  // A matching file replaces the samples; the session's previous ones are kept as a backup.
  other.frames = header_.frames;
  const std::string good = (dir_ / "good.yaml").string();
  saveSamples(good, other);
  const std::string backup = store.load(good);
  EXPECT_EQ(store.samples().size(), 3u);
  EXPECT_EQ(loadSamples(path_).samples.size(), 3u);
  EXPECT_EQ(loadSamples(backup).samples.size(), 2u);
}

TEST_F(SampleStoreTest, ResumingACorruptOrMismatchedFileStartsEmptyAndKeepsTheFile) {
  writeText(path_, "this: [is not a samples file");
  SampleStore store(header_, path_);
  const std::string account = store.open(true);
  EXPECT_NE(account.find("cannot resume"), std::string::npos) << account;
  EXPECT_NE(account.find("invalid YAML"), std::string::npos) << account;
  EXPECT_EQ(store.samples().size(), 0u);
  auto b = backups();
  ASSERT_EQ(b.size(), 1u);
  std::ifstream in(b[0]);
  std::string kept((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_EQ(kept, "this: [is not a samples file");

  SampleSet other = header_;
  other.frames.target = "another_board";
  other.samples = {sample(1)};
  saveSamples(path_, other);
  SampleStore again(header_, path_);
  const std::string account2 = again.open(true);
  EXPECT_NE(account2.find("frames.target is 'another_board'"), std::string::npos) << account2;
  EXPECT_EQ(backups().size(), 2u);
}

TEST(SessionPath, DefaultsUnderRosHomeAndExpandsTilde) {
  // Restored at the end: the other tests of this binary run in the same environment.
  const char* old_home = std::getenv("HOME");
  const std::string home = old_home ? old_home : "";
  const char* old_ros_home = std::getenv("ROS_HOME");
  const std::optional<std::string> ros_home = old_ros_home ? std::optional<std::string>(old_ros_home) : std::nullopt;
  setenv("HOME", "/home/someone", 1);
  unsetenv("ROS_HOME");
  EXPECT_EQ(sessionPath("", "samples.yaml"), "/home/someone/.ros/handeye_ata/samples.yaml");
  EXPECT_EQ(sessionPath("~/x/r.yaml", "samples.yaml"), "/home/someone/x/r.yaml");
  EXPECT_EQ(sessionPath("/abs/r.yaml", "samples.yaml"), "/abs/r.yaml");
  setenv("ROS_HOME", "/data/ros", 1);
  EXPECT_EQ(sessionPath("", "result.yaml"), "/data/ros/handeye_ata/result.yaml");
  unsetenv("ROS_HOME");
  if (ros_home) setenv("ROS_HOME", ros_home->c_str(), 1);
  setenv("HOME", home.c_str(), 1);
}

TEST_F(SampleStoreTest, AFailedWriteKeepsTheSamplesInMemoryAndCountsOnlyWhatIsStored) {
  SampleStore store(header_, path_);
  store.open(false);
  store.add(sample(0));
  store.add(sample(1));
  ASSERT_EQ(store.stored(), 2u);
  ASSERT_FALSE(store.behind());
  // The session's folder goes away and a file takes its name: every write fails (ENOTDIR), as on a full disk.
  const fs::path session = fs::path(path_).parent_path(), moved = dir_ / "moved";
  fs::rename(session, moved);
  writeText(session.string(), "not a folder");
  EXPECT_THROW(store.add(sample(2)), HandEyeError);
  EXPECT_THROW(store.add(sample(3)), HandEyeError);
  EXPECT_EQ(store.samples().size(), 4u);  // nothing lost
  EXPECT_EQ(store.stored(), 2u);          // and nothing counted that is not on disk
  EXPECT_TRUE(store.behind());
  EXPECT_NE(store.writeError().find("Not a directory"), std::string::npos) << store.writeError();
  EXPECT_FALSE(store.retry());
  EXPECT_EQ(loadSamples((moved / "samples.yaml").string()).samples.size(), 2u);  // the old file is intact
  // The folder is back: the retry writes everything.
  fs::remove(session);
  fs::rename(moved, session);
  EXPECT_TRUE(store.retry());
  EXPECT_FALSE(store.behind());
  EXPECT_EQ(store.writeError(), "");
  EXPECT_EQ(store.stored(), 4u);
  EXPECT_EQ(loadSamples(path_).samples.size(), 4u);
}

TEST_F(SampleStoreTest, ReplaceChecksLikeLoad) {
  SampleStore store(header_, path_);
  store.open(false);
  store.add(sample(0));
  SampleSet other = header_;
  other.frames.camera = "another_camera";
  other.samples = {sample(5), sample(6)};
  EXPECT_THROW(store.replace(other, "other.yaml"), HandEyeError);
  EXPECT_EQ(store.samples().size(), 1u);
  other.frames.camera = header_.frames.camera;
  store.replace(other, "other.yaml");
  EXPECT_EQ(store.samples().size(), 2u);
  EXPECT_EQ(store.stored(), 2u);
}
