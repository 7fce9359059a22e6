// What every tool's main() does with its command line: parse it, answer --help, and turn a usage error
// into one line on stderr and exit code 2 (1 is kept for bad input files, 0 for success); and with what goes
// wrong after it: any exception becomes one line on stderr and exit code 1 (runMain).
#pragma once

#include <fcntl.h>
#include <unistd.h>

#include <boost/program_options.hpp>
#include <exception>
#include <iostream>
#include <new>
#include <optional>
#include <string>

#include "handeye_ata/core/error.h"

namespace handeye_ata {
namespace tools {

namespace po = boost::program_options;

/// `text` on one line: line breaks (OpenCV's and yaml-cpp's messages have them) become spaces, and the
/// spaces at either end go.
inline std::string oneLine(const std::string& text) {
  std::string out;
  for (char c : text) {
    const bool space = c == '\n' || c == '\r' || c == '\t' || c == ' ';
    if (space && (out.empty() || out.back() == ' ')) continue;
    out.push_back(space ? ' ' : c);
  }
  while (!out.empty() && out.back() == ' ') out.pop_back();
  return out;
}

/// "PROGRAM: MESSAGE (see --help)" on stderr; returns 2, the usage-error exit code.
inline int usageError(const std::string& program, const std::string& message) {
  std::cerr << program << ": " << oneLine(message) << " (see --help)\n";
  return 2;
}

/// "PROGRAM: error: MESSAGE" on stderr; returns 1, the bad-input exit code.
inline int inputError(const std::string& program, const std::string& message) {
  std::cerr << program << ": error: " << oneLine(message) << "\n";
  return 1;
}

/// While it lives (and `active`), what the libraries write to stderr themselves (libpng's warnings, which no
/// API silences) goes to /dev/null; the tool's own messages come after it.
class QuietStderr {
 public:
  explicit QuietStderr(bool active) {
    if (!active) return;
    std::cerr.flush();
    saved_ = ::dup(STDERR_FILENO);
    const int null_fd = ::open("/dev/null", O_WRONLY | O_CLOEXEC);
    if (saved_ < 0 || null_fd < 0 || ::dup2(null_fd, STDERR_FILENO) < 0) restore();
    if (null_fd >= 0) ::close(null_fd);
  }
  ~QuietStderr() { restore(); }
  QuietStderr(const QuietStderr&) = delete;
  QuietStderr& operator=(const QuietStderr&) = delete;

 private:
  void restore() {
    if (saved_ < 0) return;
    ::dup2(saved_, STDERR_FILENO);
    ::close(saved_);
    saved_ = -1;
  }
  int saved_ = -1;
};

/// Runs a tool's body and returns its exit code; whatever it throws becomes one line and exit code 1: the
/// message of a HandEyeError (bad input, naming the file and field), "out of memory", or any other exception
/// as an internal error.
template <class Body>
int runMain(const std::string& program, Body&& body) {
  try {
    return body();
  } catch (const HandEyeError& e) {
    return inputError(program, e.what());
  } catch (const std::bad_alloc&) {
    return inputError(program, "out of memory");
  } catch (const std::exception& e) {
    return inputError(program, std::string("internal error: ") + e.what());
  }
}

/// Parses the command line into `vm`. Returns the exit code to stop with (0 after printing --help, 2 on a
/// usage error) or nullopt to go on. `hidden` options (positional arguments) are parsed but not listed;
/// `help_epilogue` is printed after the options by --help.
inline std::optional<int> parseCommandLine(int argc, char** argv, const std::string& program,
                                           const po::options_description& visible, po::variables_map& vm,
                                           const po::positional_options_description* positional = nullptr,
                                           const po::options_description* hidden = nullptr,
                                           const std::string& help_epilogue = "") {
  po::options_description all;
  all.add(visible);
  if (hidden) all.add(*hidden);
  try {
    po::command_line_parser parser(argc, argv);
    parser.options(all);
    if (positional) parser.positional(*positional);
    po::store(parser.run(), vm);
    po::notify(vm);
  } catch (const po::error& e) {
    return usageError(program, e.what());
  }
  if (vm.count("help")) {
    std::cout << visible << "\n" << help_epilogue;
    return 0;
  }
  return std::nullopt;
}

}  // namespace tools
}  // namespace handeye_ata
