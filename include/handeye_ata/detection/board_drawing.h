// The printable board of a target (make_target): the pattern exactly as boardLayout describes it, at its
// physical size, on a page with a margin and, below the pattern, its dimensions, the target frame's axes and a
// scale bar to check the print against a ruler.
//
// PNG: at `dpi` (the pHYs chunk records it, so printing at 100 % gives the physical size); SVG: width and
// height in mm, user unit 1 mm; PDF: page size in points (1/72 in). All three are drawn by cairo from the same
// drawing code, and written atomically.
#pragma once

#include <string>

#include "handeye_ata/detection/target.h"

namespace handeye_ata {

struct BoardDrawingOptions {
  double dpi = 300.0;      // PNG resolution (dots per inch)
  double margin_m = 0.01;  // white page margin around the pattern's quiet zone (m)
  bool annotate = true;    // write the dimensions, axes and scale bar below the pattern
};

/// Page geometry (metres): page size, and where the target frame's origin lies from the page's top-left.
struct BoardPage {
  double width_m = 0.0, height_m = 0.0;
  double origin_x_m = 0.0, origin_y_m = 0.0;
};
BoardPage boardPage(const Target& target, const BoardDrawingOptions& options = BoardDrawingOptions());

/// Writes the board to `path`; the format follows the extension (.png, .svg, .pdf, any case). Throws
/// HandEyeError for another extension or a write failure.
void writeBoard(const Target& target, const std::string& path,
                const BoardDrawingOptions& options = BoardDrawingOptions());

}  // namespace handeye_ata
