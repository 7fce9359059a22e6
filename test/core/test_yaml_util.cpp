// The shared YAML readers: what yaml-cpp accepts silently is refused (a key given twice, a key that is not text,
// a second document), and files that are not small regular files are refused before anything is read.
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <string>

#include "handeye_ata/core/error.h"
#include "handeye_ata/core/yaml_util.h"

using namespace handeye_ata;

namespace {

std::string errorOf(const std::string& text) {
  try {
    loadYaml(text, "f.yaml");
  } catch (const HandEyeError& e) {
    return e.what();
  }
  return "";
}

std::string readError(const std::string& path, size_t max_bytes = kMaxSettingsFileBytes) {
  try {
    readTextFile(path, max_bytes);
  } catch (const HandEyeError& e) {
    return e.what();
  }
  return "";
}

class TempDir : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = std::filesystem::temp_directory_path() / ("handeye_yaml_util_" + std::to_string(getpid()));
    std::filesystem::create_directories(dir_);
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  std::string path(const std::string& name) const { return (dir_ / name).string(); }
  std::filesystem::path dir_;
};

}  // namespace

TEST(LoadYaml, DuplicateKeysAreRefusedWithBothLines) {
  // yaml-cpp keeps the first of two equal keys: eye_on_base would win over the eye_in_hand meant below it.
  const std::string e = errorOf("format: x\nsetup: eye_on_base\nsetup: eye_in_hand\n");
  EXPECT_EQ(e, "f.yaml: line 3: duplicate key 'setup' (first on line 2; a key may appear once in a mapping)");
  EXPECT_NE(errorOf("a: {b: 1, c: 2, b: 3}\n").find("duplicate key 'b'"), std::string::npos);
  EXPECT_NE(errorOf("s:\n  - {x: 1}\n  - {x: 2, x: 3}\n").find("line 3: duplicate key 'x'"), std::string::npos);
  // Quoting does not make another key.
  EXPECT_NE(errorOf("k: 1\n\"k\": 2\n").find("duplicate key 'k'"), std::string::npos);
  // The same key in different mappings, or as a value, is fine.
  EXPECT_EQ(errorOf("a: {x: 1}\nb: {x: 2}\nx: x\n"), "");
}

TEST(LoadYaml, KeysMustBeText) {
  EXPECT_EQ(errorOf("? [a]\n: 1\n"), "f.yaml: line 1: a key must be plain text, not a list");
  EXPECT_NE(errorOf("{a: 1}: 2\n").find("not a mapping"), std::string::npos);
  EXPECT_NE(errorOf("~: 5\n").find("not null"), std::string::npos);
  EXPECT_NE(errorOf("a: &k key\n*k : 2\n").find("not an alias"), std::string::npos);
  // Text that looks like a number or a boolean is text as a key.
  EXPECT_EQ(errorOf("1: a\ntrue: b\n"), "");
}

TEST(LoadYaml, OneDocumentPerFile) {
  EXPECT_EQ(errorOf("a: 1\n---\na: 2\n"), "f.yaml: more than one YAML document (a file holds one)");
  EXPECT_EQ(errorOf("---\na: 1\n...\n"), "");
  EXPECT_TRUE(loadYaml("", "f.yaml").IsNull());
}

TEST(LoadYaml, SyntaxErrorsNameTheSource) {
  EXPECT_EQ(errorOf("a: [1, 2\n").rfind("f.yaml: invalid YAML: ", 0), 0u);
  EXPECT_EQ(errorOf(std::string(100000, '[') + std::string(100000, ']')).rfind("f.yaml: invalid YAML: ", 0), 0u);
}

TEST(LoadYaml, AnAliasBombIsNotExpanded) {
  // Nine levels of nine aliases each: 387 million leaves if anything walked them.
  std::string bomb = "l0: &l0 [x, x, x, x, x, x, x, x, x]\n";
  for (int level = 1; level < 9; ++level) {
    bomb += "l" + std::to_string(level) + ": &l" + std::to_string(level) + " [";
    for (int k = 0; k < 9; ++k) bomb += std::string(k ? ", " : "") + "*l" + std::to_string(level - 1);
    bomb += "]\n";
  }
  const auto t0 = std::chrono::steady_clock::now();
  EXPECT_TRUE(loadYaml(bomb, "bomb.yaml").IsMap());
  // Linear in the text: a generous bound that a walk of the expanded tree could never meet.
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), 5.0);
}

TEST_F(TempDir, ReadTextFileRefusesWhatIsNotASmallRegularFile) {
  const std::string fifo = path("pipe");
  ASSERT_EQ(mkfifo(fifo.c_str(), 0600), 0);
  // A named pipe with no writer would block a plain open() or read() forever.
  EXPECT_EQ(readError(fifo), fifo + ": not a regular file (a named pipe)");
  EXPECT_EQ(readError("/dev/zero"), "/dev/zero: not a regular file (a character device)");
  EXPECT_EQ(readError(dir_.string()), dir_.string() + ": not a regular file (a directory)");
  EXPECT_EQ(readError(path("missing")).rfind(path("missing") + ": cannot open (", 0), 0u);
  const std::string big = path("big.yaml");
  {
    std::ofstream out(big);
    out << std::string(2000, 'x');
  }
  EXPECT_EQ(readError(big, 1000).rfind(big + ": too large (", 0), 0u) << readError(big, 1000);
  EXPECT_EQ(readTextFile(big, 2000).size(), 2000u);
  EXPECT_EQ(checkInputFile(big, 2000), 2000u);
  EXPECT_THROW(checkInputFile(fifo, 2000), HandEyeError);
}

TEST(ParsePose, TranslationsBeyondTheBoundAreRefused) {
  const YAML::Node far = loadYaml("{translation: [1e308, 0, 0], rotation: [0, 0, 0, 1]}", "f");
  try {
    parsePose(far, "samples[0].robot");
    FAIL() << "accepted";
  } catch (const YamlFieldError& e) {
    EXPECT_EQ(std::string(e.what()),
              "samples[0].robot.translation: translation of 1e+308 m is beyond the 1000 m a "
              "pose may have");
  }
  EXPECT_NO_THROW(parsePose(loadYaml("{translation: [999, 0, 0], rotation: [0, 0, 0, 1]}", "f"), "p"));
}
