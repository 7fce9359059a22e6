// handeye_bench: the accuracy and speed benchmark against OpenCV (make bench; docs/benchmarks.md).
// A measurement, not a test: it writes CSV files of every trial, a Markdown summary and the inputs of
// scripts/plot_benchmarks.py under --out-dir.
#include <sys/utsname.h>
#include <unistd.h>

#include <boost/program_options.hpp>
#include <chrono>
#include <cstdio>
#include <ctime>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>

#include "command_line.h"
#include "handeye_ata/bench/harness.h"
#include "handeye_ata/core/error.h"

namespace po = boost::program_options;
using namespace handeye_ata;

namespace {

std::string cpuModel() {
  std::ifstream in("/proc/cpuinfo");
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind("model name", 0) == 0) return line.substr(line.find(':') + 2);
  }
  return "unknown CPU";
}

}  // namespace

int run(int argc, char** argv) {
  bench::BenchArgs args;
  std::string sections = "synthetic,unknown_noise,speed,real,time_offset";
  po::options_description desc(
      "handeye_bench: accuracy and speed of every method against OpenCV's cv::calibrateHandEye, on the paper's\n"
      "synthetic protocol (Fig. 5, Fig. 6 a-e, the target scenario), on noise nobody wrote down, and on real data "
      "sets.\n"
      "Usage: handeye_bench [options]\n\nOptions");
  // clang-format off
  desc.add_options()
    ("help,h", "print this help and exit")
    ("sections", po::value(&sections)->default_value(sections),
     "comma-separated: synthetic, unknown_noise, known_noise, pnp_noise, speed, real, samples, time_offset, mistakes "
     "(setup mistakes, make bench-mistakes)")
    ("samples", po::value(&args.samples_files),
     "samples section: a samples file with corners and a camera model (repeatable), e.g. from detect_target --poses")
    ("out-dir", po::value(&args.out_dir)->default_value(args.out_dir), "where the CSV and Markdown files go")
    ("datasets", po::value(&args.datasets_dir)->default_value(args.datasets_dir),
     "directory of the real data sets (skipped with a message when absent)")
    ("trials", po::value(&args.trials)->default_value(args.trials), "Monte Carlo trials per point")
    ("speed-repeats", po::value(&args.speed_repeats)->default_value(args.speed_repeats), "timed solves per cell")
    ("draws", po::value(&args.subset_draws)->default_value(args.subset_draws), "random subsets per N on real data")
    ("seed-offset", po::value(&args.seed_offset)->default_value(args.seed_offset),
     "mistakes, unknown_noise and pnp_noise sections: shift every seed by this (the same trials on other data)")
    ("fast", po::bool_switch(&args.fast), "few points, 10 trials, 10 repeats, 10 draws: for quick iterations");
  // clang-format on
  po::variables_map vm;
  if (const auto code = tools::parseCommandLine(argc, argv, "handeye_bench", desc, vm)) return *code;
  if (args.fast) {
    if (vm["trials"].defaulted()) args.trials = 10;
    if (vm["speed-repeats"].defaulted()) args.speed_repeats = 10;
    if (vm["draws"].defaulted()) args.subset_draws = 10;
  }
  try {
    args.markdown = bench::openOutput(args, "summary.md");
    utsname u{};
    uname(&u);
    char host[256] = "";
    gethostname(host, sizeof(host) - 1);
    const std::time_t now = std::time(nullptr);
    char date[64];
    std::strftime(date, sizeof(date), "%Y-%m-%d %H:%M UTC", std::gmtime(&now));
    std::fprintf(args.markdown, "# handeye_ata benchmark summary\n\n");
    std::fprintf(args.markdown, "Written by `handeye_bench");
    for (int i = 1; i < argc; ++i) std::fprintf(args.markdown, " %s", argv[i]);
    std::fprintf(args.markdown, "` on %s: %s, %ld cores, %s %s; %s.%s\n\n", date, cpuModel().c_str(),
                 sysconf(_SC_NPROCESSORS_ONLN), u.sysname, u.release, host,
                 args.fast ? " FAST MODE (few trials)." : "");
    const auto t0 = std::chrono::steady_clock::now();
    std::stringstream ss(sections);
    std::string s;
    while (std::getline(ss, s, ',')) {
      if (s == "synthetic") {
        bench::runSyntheticSection(args);
      } else if (s == "unknown_noise") {
        bench::runUnknownNoiseSection(args);
      } else if (s == "known_noise") {
        bench::runKnownNoiseSection(args);
      } else if (s == "pnp_noise") {
        bench::runPnpNoiseSection(args);
      } else if (s == "speed") {
        bench::runSpeedSection(args);
      } else if (s == "real") {
        bench::runRealSection(args);
      } else if (s == "samples") {
        bench::runSamplesSection(args);
      } else if (s == "time_offset") {
        bench::runTimeOffsetSection(args);
      } else if (s == "mistakes") {
        bench::runMistakesSection(args);
      } else {
        throw HandEyeError("unknown section '" + s +
                           "' (expected synthetic, unknown_noise, known_noise, pnp_noise, speed, real, samples, "
                           "time_offset or mistakes)");
      }
    }
    const double minutes = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() / 60.0;
    std::fprintf(args.markdown, "Total run time: %.1f min.\n", minutes);
    std::fclose(args.markdown);
    std::fprintf(stderr, "handeye_bench: wrote %s/summary.md (%.1f min)\n", args.out_dir.c_str(), minutes);
  } catch (const std::exception& e) {
    std::cerr << "handeye_bench: error: " << e.what() << "\n";
    return 1;
  }
  return 0;
}

int main(int argc, char** argv) {
  return tools::runMain("handeye_bench", [&] { return run(argc, argv); });
}
