#pragma once
// The PNG canvas that every picture draws on (line_plot.hpp, filmstrip.hpp): a white Cairo image,
// text placed by its anchors, and an atomic PNG write.
//
//   wae::Canvas canvas(200, 100);
//   cairo_rectangle(canvas.cr(), 10, 10, 50, 30);  // plain Cairo calls on canvas.cr()
//   cairo_fill(canvas.cr());
//   canvas.text("hello", 100, 50, 13, wae::Rgb{0, 0, 0}, 0.5, 0.5);  // centred on (100, 50)
//   canvas.write_png("hello.png");
//
// Pixel coordinates have their origin at the top left, y growing downwards, as Cairo's.
// Text uses Cairo's toy font API, face "sans-serif" (DejaVu Sans here, fonts-dejavu-core).

#include <cairo.h>

#include <string>

namespace wae {

struct Rgb {
  double r = 0, g = 0, b = 0;  // each in [0, 1]
};

// A white W × H image with a Cairo context to draw on. Every Cairo error is turned into an
// exception naming what was being drawn or written.
class Canvas {
 public:
  Canvas(int width, int height);  // throws std::invalid_argument unless 1 ≤ W, H ≤ 16384
  ~Canvas();
  Canvas(const Canvas&) = delete;
  Canvas& operator=(const Canvas&) = delete;

  cairo_t* cr() const { return cr_; }
  int width() const { return width_; }
  int height() const { return height_; }

  // Draws `text` in the toy "sans-serif" face, `size` px, so that the point (anchor_x, anchor_y)
  // of its ink box lands on (x, y): anchors 0 = left / top, 0.5 = centre, 1 = right / bottom.
  // rotate_ccw turns it a quarter turn anticlockwise (a y-axis label), about (x, y).
  void text(const std::string& text, double x, double y, double size, Rgb colour, double anchor_x, double anchor_y,
            bool rotate_ccw = false) const;
  // Width in px of `text` at `size` (its advance), for laying out margins.
  double text_width(const std::string& text, double size) const;

  // Throws std::runtime_error if Cairo has failed while drawing; `what` names the picture.
  void check(const std::string& what) const;
  // Writes the image as PNG to `path` atomically (io::AtomicFile: a temporary file, fsync, rename).
  // Throws std::runtime_error naming the path on any failure, and leaves no temporary file behind.
  void write_png(const std::string& path) const;

 private:
  int width_ = 0, height_ = 0;
  cairo_surface_t* surface_ = nullptr;
  cairo_t* cr_ = nullptr;
};

}  // namespace wae
