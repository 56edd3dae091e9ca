#include "wae/pictures/canvas.hpp"

#include <exception>
#include <stdexcept>

#include <fmt/format.h>

#include "nn/io/atomic_file.hpp"
#include "wae/motion/pi.hpp"

namespace wae {

Canvas::Canvas(int width, int height) : width_(width), height_(height) {
  if (width < 1 || height < 1 || width > 16384 || height > 16384)
    throw std::invalid_argument(fmt::format("Canvas: size {} x {} px is outside 1..16384", width, height));
  // RGB24: the pictures are opaque, so the PNG needs no alpha channel.
  surface_ = cairo_image_surface_create(CAIRO_FORMAT_RGB24, width, height);
  if (cairo_surface_status(surface_) != CAIRO_STATUS_SUCCESS) {
    const std::string why = cairo_status_to_string(cairo_surface_status(surface_));
    cairo_surface_destroy(surface_);
    throw std::runtime_error(fmt::format("Canvas: cannot create a {} x {} image: {}", width, height, why));
  }
  cr_ = cairo_create(surface_);
  if (cairo_status(cr_) != CAIRO_STATUS_SUCCESS) {
    const std::string why = cairo_status_to_string(cairo_status(cr_));
    cairo_destroy(cr_);
    cairo_surface_destroy(surface_);
    throw std::runtime_error(fmt::format("Canvas: cannot draw on a {} x {} image: {}", width, height, why));
  }
  cairo_set_source_rgb(cr_, 1, 1, 1);
  cairo_paint(cr_);
}

Canvas::~Canvas() {
  cairo_destroy(cr_);
  cairo_surface_destroy(surface_);
}

void Canvas::text(const std::string& text, double x, double y, double size, Rgb colour, double anchor_x,
                  double anchor_y, bool rotate_ccw) const {
  cairo_save(cr_);
  cairo_select_font_face(cr_, "sans-serif", CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_NORMAL);
  cairo_set_font_size(cr_, size);
  cairo_text_extents_t ink;
  cairo_text_extents(cr_, text.c_str(), &ink);
  // Vertical anchors use the font's ascent and descent, not the ink, so that labels side by side
  // ("10", "0.5", "-2") share one baseline.
  cairo_font_extents_t font;
  cairo_font_extents(cr_, &font);
  cairo_translate(cr_, x, y);
  if (rotate_ccw) cairo_rotate(cr_, -kPi / 2);
  const double left = -ink.x_bearing - anchor_x * ink.width;
  const double baseline = font.ascent - anchor_y * (font.ascent + font.descent);
  cairo_move_to(cr_, left, baseline);
  cairo_set_source_rgb(cr_, colour.r, colour.g, colour.b);
  cairo_show_text(cr_, text.c_str());
  cairo_new_path(cr_);
  cairo_restore(cr_);
}

double Canvas::text_width(const std::string& text, double size) const {
  cairo_save(cr_);
  cairo_select_font_face(cr_, "sans-serif", CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_NORMAL);
  cairo_set_font_size(cr_, size);
  cairo_text_extents_t ink;
  cairo_text_extents(cr_, text.c_str(), &ink);
  cairo_restore(cr_);
  return ink.x_advance;
}

void Canvas::check(const std::string& what) const {
  if (cairo_status(cr_) != CAIRO_STATUS_SUCCESS)
    throw std::runtime_error(fmt::format("{}: drawing failed: {}", what, cairo_status_to_string(cairo_status(cr_))));
  if (cairo_surface_status(surface_) != CAIRO_STATUS_SUCCESS)
    throw std::runtime_error(
        fmt::format("{}: image failed: {}", what, cairo_status_to_string(cairo_surface_status(surface_))));
}

namespace {

// Cairo's PNG writer calls this with each chunk of bytes; a failure is kept to be rethrown after
// Cairo returns, since an exception must not cross Cairo's C frames.
struct PngSink {
  io::AtomicFile* file;
  std::exception_ptr error;
};

cairo_status_t write_png_chunk(void* closure, const unsigned char* data, unsigned int length) {
  auto* sink = static_cast<PngSink*>(closure);
  try {
    sink->file->write(data, length);
    return CAIRO_STATUS_SUCCESS;
  } catch (...) {
    sink->error = std::current_exception();
    return CAIRO_STATUS_WRITE_ERROR;
  }
}

}  // namespace

void Canvas::write_png(const std::string& path) const {
  check(path);
  cairo_surface_flush(surface_);
  io::AtomicFile file(path);  // a temporary file until commit(); removed if we throw first
  PngSink sink{&file, nullptr};
  const cairo_status_t status = cairo_surface_write_to_png_stream(surface_, write_png_chunk, &sink);
  if (sink.error) std::rethrow_exception(sink.error);
  if (status != CAIRO_STATUS_SUCCESS)
    throw std::runtime_error(fmt::format("{}: cannot encode PNG: {}", path, cairo_status_to_string(status)));
  file.commit();
}

}  // namespace wae
