// handeye_bench_speed: median wall time of one calibrate() call per method and refinement, on seeded
// synthetic data by the paper's protocol. A benchmark, not a test: run it with `make bench`.
#include <algorithm>
#include <boost/program_options.hpp>
#include <chrono>
#include <cstdio>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#include "command_line.h"
#include "handeye_ata/core/calibration.h"
#include "handeye_ata/core/error.h"
#include "handeye_ata/core/synthetic.h"

namespace po = boost::program_options;
using namespace handeye_ata;

namespace {
std::vector<std::string> split(const std::string& s) {
  std::vector<std::string> out;
  std::stringstream ss(s);
  std::string item;
  while (std::getline(ss, item, ',')) out.push_back(item);
  return out;
}
}  // namespace

int main(int argc, char** argv) {
  std::string poses_list = "10,40,100", methods = "ata,idq,tsai,park,daniilidis", refines = "none,motion,pose";
  std::string pairs = "all";
  int repeats = 50;
  uint64_t seed = 1;
  po::options_description desc(
      "handeye_bench_speed: median wall time of one calibration per method and refinement\n"
      "(synthetic data, paper protocol: motion range 10 deg / 10 mm, noise 0.2 deg / 0.4 mm).\n\nOptions");
  // clang-format off
  desc.add_options()
    ("help,h", "print this help and exit")
    ("poses", po::value(&poses_list)->default_value(poses_list), "comma-separated numbers of poses")
    ("methods", po::value(&methods)->default_value(methods), "comma-separated methods")
    ("refines", po::value(&refines)->default_value(refines), "comma-separated refinements")
    ("pairs", po::value(&pairs)->default_value(pairs), "motion pairing: all|consecutive")
    ("repeats", po::value(&repeats)->default_value(repeats), "timed solves per cell (each on new data)")
    ("seed", po::value(&seed)->default_value(seed), "first random seed");
  // clang-format on
  po::variables_map vm;
  if (const auto code = tools::parseCommandLine(argc, argv, "handeye_bench_speed", desc, vm)) return *code;
  try {
    std::printf("| poses | method | refine | median ms | min ms | max ms |\n|---|---|---|---|---|---|\n");
    for (const auto& np : split(poses_list)) {
      const int n = std::stoi(np);
      for (const auto& m : split(methods)) {
        for (const auto& r : split(refines)) {
          CalibrationOptions o;
          o.method = m;
          o.refine = parseRefinement(r);
          o.motions.pairing = parsePairing(pairs);
          o.refinement.sigmas = {0.2, 0.0004, 0.2, 0.0004};
          std::vector<double> ms;
          for (int k = 0; k < repeats; ++k) {
            SyntheticOptions so;
            so.num_poses = n;
            so.robot_noise_rotation_deg = so.camera_noise_rotation_deg = 0.2;
            so.robot_noise_translation_m = so.camera_noise_translation_m = 0.0004;
            so.seed = seed + k;
            const SampleSet set = generateSynthetic(so).samples;
            const auto t0 = std::chrono::steady_clock::now();
            calibrate(set, o);
            ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
          }
          std::sort(ms.begin(), ms.end());
          std::printf("| %d | %s | %s | %.3f | %.3f | %.3f |\n", n, m.c_str(), r.c_str(), ms[ms.size() / 2], ms.front(),
                      ms.back());
          std::fflush(stdout);
        }
      }
    }
  } catch (const std::exception& e) {
    std::cerr << "handeye_bench_speed: error: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
