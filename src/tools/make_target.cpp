// make_target: the printable board of a target file, as PNG (at a DPI), SVG (mm) or PDF.
#include <boost/program_options.hpp>
#include <cstdio>
#include <iostream>
#include <string>

#include "command_line.h"
#include "handeye_ata/core/error.h"
#include "handeye_ata/detection/board_drawing.h"
#include "handeye_ata/detection/target.h"

namespace po = boost::program_options;
using namespace handeye_ata;

int run(int argc, char** argv) {
  std::string target_path, out;
  BoardDrawingOptions o;
  double margin_mm = o.margin_m * 1000.0;
  po::options_description desc(
      "make_target: draw the printable board of a target exactly as configured, with its dimensions on it.\n"
      "Usage: make_target TARGET.yaml --out target.png|target.svg|target.pdf [options]\n"
      "PNG is written at --dpi (recorded in the file); SVG in millimetres; PDF at its physical page size.\n"
      "Print at 100 % and check the scale bar with a ruler.\n\nOptions");
  // clang-format off
  desc.add_options()
    ("help,h", "print this help and exit")
    ("out,o", po::value(&out), "output file; the extension picks the format: .png, .svg, .pdf (required)")
    ("dpi", po::value(&o.dpi)->default_value(o.dpi), "PNG resolution (dots per inch)")
    ("margin-mm", po::value(&margin_mm)->default_value(margin_mm), "white page margin around the pattern (mm)")
    ("no-annotate", po::bool_switch(), "leave out the dimensions, axes and scale bar");
  // clang-format on
  po::options_description hidden;
  hidden.add_options()("target", po::value(&target_path));
  po::positional_options_description positional;
  positional.add("target", 1);
  po::variables_map vm;
  if (const auto code = tools::parseCommandLine(argc, argv, "make_target", desc, vm, &positional, &hidden))
    return *code;
  if (target_path.empty() || out.empty())
    return tools::usageError("make_target", "TARGET.yaml and --out FILE are required");
  o.margin_m = margin_mm / 1000.0;
  o.annotate = !vm["no-annotate"].as<bool>();
  try {
    const Target target = loadTarget(target_path);
    writeBoard(target, out, o);
    const BoardPage page = boardPage(target, o);
    std::printf(
        "wrote %s: %s; page %.1f x %.1f mm, target origin %.2f mm right of and %.2f mm below the page's "
        "top-left corner\n",
        out.c_str(), describeTarget(target).c_str(), page.width_m * 1000.0, page.height_m * 1000.0,
        page.origin_x_m * 1000.0, page.origin_y_m * 1000.0);
  } catch (const std::exception& e) {
    std::cerr << "make_target: " << tools::oneLine(e.what()) << "\n";
    return 1;
  }
  return 0;
}

int main(int argc, char** argv) {
  return tools::runMain("make_target", [&] { return run(argc, argv); });
}
