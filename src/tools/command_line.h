// What every tool's main() does with its command line: parse it, answer --help, and turn a usage error
// into one line on stderr and exit code 2 (1 is kept for bad input files, 0 for success).
#pragma once

#include <boost/program_options.hpp>
#include <iostream>
#include <optional>
#include <string>

namespace handeye_ata {
namespace tools {

namespace po = boost::program_options;

/// "PROGRAM: MESSAGE (see --help)" on stderr; returns 2, the usage-error exit code.
inline int usageError(const std::string& program, const std::string& message) {
  std::cerr << program << ": " << message << " (see --help)\n";
  return 2;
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
