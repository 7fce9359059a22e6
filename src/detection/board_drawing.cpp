#include "handeye_ata/detection/board_drawing.h"

#include <cairo-pdf.h>
#include <cairo-svg.h>
#include <cairo.h>
#include <png.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <sstream>
#include <vector>

#include "handeye_ata/core/error.h"
#include "handeye_ata/core/yaml_util.h"

namespace handeye_ata {

namespace {

constexpr double kTextHeight = 0.0032;  // m, annotation font size
constexpr double kTextBand = 0.024;     // m below the pattern for three lines and the scale bar

std::string lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return std::tolower(c); });
  return s;
}

std::string mm(double metres) {
  std::ostringstream s;
  s.precision(4);
  s << metres * 1000.0;
  return s.str();
}

cairo_status_t appendToString(void* closure, const unsigned char* data, unsigned int length) {
  static_cast<std::string*>(closure)->append(reinterpret_cast<const char*>(data), length);
  return CAIRO_STATUS_SUCCESS;
}

std::vector<std::string> annotation(const Target& target, const std::string& format_note) {
  const Rect e = boardLayout(target).extent;
  return {
      describeTarget(target),
      "pattern with white border " + mm(e.x1 - e.x0) + " x " + mm(e.y1 - e.y0) +
          " mm; print at 100 % (no fit to page)" + format_note,
      std::string("target frame: x right, y down, z into the board; origin: ") +
          (target.type == TargetType::Chessboard ? std::string("top-left inner corner")
           : target.type == TargetType::Charuco  ? std::string("top-left outer corner of the board")
                                                 : "top-left corner of tag " + std::to_string(target.first_id)),
  };
}

void selectFont(cairo_t* cr, double size) {
  cairo_select_font_face(cr, "DejaVu Sans", CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_NORMAL);
  cairo_set_font_size(cr, size);
}

// Width (m) of the widest annotation line, measured with the same font on a scratch surface.
double annotationWidth(const std::vector<std::string>& lines) {
  cairo_surface_t* surface = cairo_image_surface_create(CAIRO_FORMAT_A8, 1, 1);
  cairo_t* cr = cairo_create(surface);
  selectFont(cr, kTextHeight);
  double width = 0.0;
  for (const auto& line : lines) {
    cairo_text_extents_t ext;
    cairo_text_extents(cr, line.c_str(), &ext);
    width = std::max(width, ext.x_advance);
  }
  cairo_destroy(cr);
  cairo_surface_destroy(surface);
  return width;
}

// Draws the page in metres (the caller scales the context to its device unit).
void drawPage(cairo_t* cr, const Target& target, const BoardDrawingOptions& o, const BoardPage& page,
              const std::string& format_note) {
  const BoardLayout layout = boardLayout(target);
  cairo_set_source_rgb(cr, 1, 1, 1);
  cairo_paint(cr);  // the whole surface: a PNG's rounded pixel size may exceed the page by a fraction
  cairo_save(cr);
  cairo_translate(cr, page.origin_x_m, page.origin_y_m);
  cairo_set_source_rgb(cr, 0, 0, 0);
  // One path for all rectangles: touching cells merge without anti-aliasing seams.
  for (const Rect& r : layout.black) cairo_rectangle(cr, r.x0, r.y0, r.x1 - r.x0, r.y1 - r.y0);
  cairo_fill(cr);
  cairo_restore(cr);
  if (!o.annotate) return;

  const Rect& e = layout.extent;
  const double left = page.origin_x_m + e.x0, top = page.origin_y_m + e.y1 + 0.002;
  const double line_height = kTextHeight * 1.35;
  cairo_set_source_rgb(cr, 0, 0, 0);
  selectFont(cr, kTextHeight);
  const std::vector<std::string> lines = annotation(target, format_note);
  for (size_t i = 0; i < lines.size(); ++i) {
    cairo_move_to(cr, left, top + (i + 1) * line_height);
    cairo_show_text(cr, lines[i].c_str());
  }
  // Scale bar: the largest of 100, 50, 20, 10 mm that fits the pattern's width.
  double bar = 0.1;
  while (bar > e.x1 - e.x0 && bar > 0.01) bar = bar == 0.1 ? 0.05 : (bar == 0.05 ? 0.02 : 0.01);
  const double y = top + (lines.size() + 1) * line_height - 0.35 * kTextHeight;
  cairo_set_line_width(cr, 0.0003);
  cairo_move_to(cr, left, y);
  cairo_line_to(cr, left + bar, y);
  for (double x : {left, left + bar}) {
    cairo_move_to(cr, x, y - 0.0015);
    cairo_line_to(cr, x, y + 0.0015);
  }
  cairo_stroke(cr);
  cairo_move_to(cr, left + bar + 0.002, y + 0.35 * kTextHeight);
  cairo_show_text(cr, ("check: this bar is " + mm(bar) + " mm").c_str());
  // Axes of the target frame in the margin left of and above the pattern (arrows along +x and +y).
  const double len = std::min(0.008, 0.8 * o.margin_m);
  if (len < 0.003) return;
  const double ax = page.origin_x_m + e.x0 - 0.8 * o.margin_m, ay = page.origin_y_m + e.y0 - 0.8 * o.margin_m;
  const double head = 0.25 * len;
  cairo_move_to(cr, ax + len, ay);
  cairo_line_to(cr, ax, ay);
  cairo_line_to(cr, ax, ay + len);
  cairo_move_to(cr, ax + len - head, ay - 0.5 * head);
  cairo_line_to(cr, ax + len, ay);
  cairo_line_to(cr, ax + len - head, ay + 0.5 * head);
  cairo_move_to(cr, ax - 0.5 * head, ay + len - head);
  cairo_line_to(cr, ax, ay + len);
  cairo_line_to(cr, ax + 0.5 * head, ay + len - head);
  cairo_stroke(cr);
  selectFont(cr, 0.4 * len);
  cairo_move_to(cr, ax + len + 0.1 * len, ay + 0.15 * len);
  cairo_show_text(cr, "x");
  cairo_move_to(cr, ax - 0.15 * len, ay + len + 0.45 * len);
  cairo_show_text(cr, "y");
}

std::string encodePng(cairo_surface_t* surface, double dpi) {
  cairo_surface_flush(surface);
  const int width = cairo_image_surface_get_width(surface), height = cairo_image_surface_get_height(surface);
  const int stride = cairo_image_surface_get_stride(surface);
  const unsigned char* data = cairo_image_surface_get_data(surface);
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, nullptr);
  png_infop info = png ? png_create_info_struct(png) : nullptr;
  if (!png || !info) throw HandEyeError("PNG: cannot create the encoder");
  std::string bytes;
  std::vector<png_byte> row(width);
  if (setjmp(png_jmpbuf(png))) {
    png_destroy_write_struct(&png, &info);
    throw HandEyeError("PNG: encoding failed");
  }
  png_set_write_fn(
      png, &bytes,
      [](png_structp p, png_bytep d, png_size_t n) {
        static_cast<std::string*>(png_get_io_ptr(p))->append(reinterpret_cast<const char*>(d), n);
      },
      nullptr);
  png_set_IHDR(png, info, width, height, 8, PNG_COLOR_TYPE_GRAY, PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT,
               PNG_FILTER_TYPE_DEFAULT);
  const png_uint_32 ppm = static_cast<png_uint_32>(std::lround(dpi / 0.0254));
  png_set_pHYs(png, info, ppm, ppm, PNG_RESOLUTION_METER);
  png_write_info(png, info);
  for (int y = 0; y < height; ++y) {
    const uint32_t* src = reinterpret_cast<const uint32_t*>(data + y * stride);
    // The page is grey only: any channel of cairo's xRGB is the grey level.
    for (int x = 0; x < width; ++x) row[x] = static_cast<png_byte>(src[x] & 0xff);
    png_write_row(png, row.data());
  }
  png_write_end(png, info);
  png_destroy_write_struct(&png, &info);
  return bytes;
}

void check(cairo_surface_t* surface, cairo_t* cr, const std::string& path) {
  const cairo_status_t status = cr ? cairo_status(cr) : cairo_surface_status(surface);
  if (status != CAIRO_STATUS_SUCCESS) {
    throw HandEyeError(path + ": drawing failed (" + cairo_status_to_string(status) + ")");
  }
}

}  // namespace

BoardPage boardPage(const Target& target, const BoardDrawingOptions& o) {
  const Rect e = boardLayout(target).extent;
  BoardPage p;
  p.width_m = (e.x1 - e.x0) + 2.0 * o.margin_m;
  p.height_m = (e.y1 - e.y0) + 2.0 * o.margin_m + (o.annotate ? kTextBand : 0.0);
  p.origin_x_m = o.margin_m - e.x0;
  p.origin_y_m = o.margin_m - e.y0;
  // Room for the text lines (the widest PNG note is the longest).
  if (o.annotate) {
    p.width_m = std::max(p.width_m, o.margin_m + annotationWidth(annotation(target, ", this PNG is 1200 dpi")) + 0.005);
  }
  return p;
}

void writeBoard(const Target& target, const std::string& path, const BoardDrawingOptions& o) {
  if (!(o.dpi > 0.0) || !(o.margin_m >= 0.0)) {
    throw HandEyeError("make_target: dpi must be positive, margin not negative");
  }
  const size_t dot = path.rfind('.');
  const std::string ext = dot == std::string::npos ? "" : lower(path.substr(dot + 1));
  const BoardPage page = boardPage(target, o);
  std::string bytes;
  if (ext == "png") {
    const double px_per_m = o.dpi / 0.0254;
    const int w = static_cast<int>(std::lround(page.width_m * px_per_m));
    const int h = static_cast<int>(std::lround(page.height_m * px_per_m));
    if (w > 30000 || h > 30000)
      throw HandEyeError(path + ": " + std::to_string(w) + " x " + std::to_string(h) +
                         " px is too large; lower --dpi or use SVG/PDF");
    cairo_surface_t* surface = cairo_image_surface_create(CAIRO_FORMAT_RGB24, w, h);
    cairo_t* cr = cairo_create(surface);
    cairo_scale(cr, px_per_m, px_per_m);
    std::ostringstream note;
    note << ", this PNG is " << o.dpi << " dpi";
    drawPage(cr, target, o, page, note.str());
    check(surface, cr, path);
    cairo_destroy(cr);
    bytes = encodePng(surface, o.dpi);
    cairo_surface_destroy(surface);
  } else if (ext == "svg" || ext == "pdf") {
    cairo_surface_t* surface;
    double scale;
    if (ext == "svg") {
      // User unit = document unit = mm, so every length in the file is in millimetres.
      surface =
          cairo_svg_surface_create_for_stream(appendToString, &bytes, page.width_m * 1000.0, page.height_m * 1000.0);
      cairo_svg_surface_set_document_unit(surface, CAIRO_SVG_UNIT_MM);
      scale = 1000.0;
    } else {
      surface = cairo_pdf_surface_create_for_stream(appendToString, &bytes, page.width_m / 0.0254 * 72.0,
                                                    page.height_m / 0.0254 * 72.0);
      scale = 72.0 / 0.0254;
    }
    cairo_t* cr = cairo_create(surface);
    cairo_scale(cr, scale, scale);
    drawPage(cr, target, o, page, "");
    check(surface, cr, path);
    cairo_destroy(cr);
    cairo_surface_finish(surface);
    check(surface, nullptr, path);
    cairo_surface_destroy(surface);
  } else {
    throw HandEyeError(path + ": unknown image format '" + ext + "' (use .png, .svg or .pdf)");
  }
  writeFileAtomically(path, bytes);
}

}  // namespace handeye_ata
