// Running a tool as a user does, for the tests of the command-line programs.
#pragma once

#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace handeye_ata {
namespace test {

struct CommandRun {
  int code = -1;    // exit code, -1 when it did not exit normally
  std::string out;  // stdout (with stderr too when merged)
  std::string err;  // stderr, when not merged
};

/// Runs `command` through the shell; `merge_stderr` sends stderr into `out` as a terminal shows it.
inline CommandRun runCommand(const std::string& command, bool merge_stderr) {
  CommandRun r;
  const std::string err_path =
      (std::filesystem::temp_directory_path() / ("handeye_ata_err_" + std::to_string(getpid()))).string();
  FILE* p = popen((command + (merge_stderr ? " 2>&1" : " 2>" + err_path)).c_str(), "r");
  if (!p) return r;
  std::array<char, 4096> buf;
  size_t n;
  while ((n = fread(buf.data(), 1, buf.size(), p)) > 0) r.out.append(buf.data(), n);
  const int status = pclose(p);
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  if (!merge_stderr) {
    std::ifstream in(err_path);
    std::stringstream ss;
    ss << in.rdbuf();
    r.err = ss.str();
    std::filesystem::remove(err_path);
  }
  return r;
}

}  // namespace test
}  // namespace handeye_ata
