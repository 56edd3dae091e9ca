#pragma once
// Line plots of training curves as PNG (the seed paper's Fig. 2), and the PNG canvas that the
// pictures of motion (filmstrip.hpp) draw on too.
//
// Worked example: a training log `train.csv` of the form
//   step,loss,recon,mmd
//   0,1.92,1.80,1.2
//   100,0.85,0.80,
//   200,0.61,0.58,0.3
// is read and drawn, its empty cell skipped by the "mmd" line:
//   wae::CsvLog log = wae::read_csv_log("train.csv");
//   wae::PlotOptions opt;
//   opt.title = "Training";  opt.y_label = "loss";  opt.log_y = true;
//   wae::write_line_plot("curves.png", wae::series_from_log(log, {"recon", "mmd"}), opt);
//
// Vocabulary: a series is N points (x_i, y_i), drawn as a line in the given order; y_i = NaN is a
// missing value, not drawn (PlotOptions::break_at_missing: whether the line breaks there; a lone
// point between breaks is drawn as a dot).
// Pixel coordinates have their origin at the top left, y growing downwards, as Cairo's.
// Text uses Cairo's toy font API, face "sans-serif" (DejaVu Sans here, fonts-dejavu-core).

#include <cairo.h>

#include <cstddef>
#include <string>
#include <vector>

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
  void text(const std::string& text, double x, double y, double size, Rgb colour, double anchor_x,
            double anchor_y, bool rotate_ccw = false) const;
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

// An image read back from a PNG file, as opaque RGB: what the tests (and a user's script) look
// at to see what was drawn.
struct RgbImage {
  int width = 0, height = 0;
  std::vector<Rgb> pixels;  // row-major, pixels[y * width + x]

  const Rgb& at(int x, int y) const { return pixels[static_cast<std::size_t>(y) * width + x]; }
  // The pixels in columns [x0, x1) and rows [y0, y1) (clamped to the image) within `tolerance`
  // of `colour` in every channel.
  std::size_t count_near(Rgb colour, double tolerance, int x0, int y0, int x1, int y1) const;
  // The pixels there that differ from white by more than 0.02 in some channel: the ink.
  std::size_t count_ink(int x0, int y0, int x1, int y1) const;
};

// Reads a PNG (any Cairo can load; an alpha channel is dropped after Cairo premultiplies by it,
// so transparent pixels read as black). Throws std::runtime_error naming the path.
RgbImage read_png(const std::string& path);

// A training log read from CSV: a header of unique column names, then one row per line, every
// cell a finite number or empty (missing, stored as NaN). Columns are stored column by column.
struct CsvLog {
  std::string path;
  std::vector<std::string> columns;
  std::vector<std::vector<double>> values;  // values[c][r]: column c, data row r
  // The values of the column named `name`; throws std::invalid_argument naming the file and the
  // columns it has.
  const std::vector<double>& column(const std::string& name) const;
  std::size_t rows() const { return values.empty() ? 0 : values.front().size(); }
};

// Reads a CSV log strictly: no quotes, no spaces around cells, the same number of cells on every
// line, numbers as C++'s std::from_chars reads them (so "1e-3", not "+1" nor " 1" nor "nan").
// A final newline is optional; a trailing '\r' is dropped. Throws std::runtime_error
// "<path>:<line>: ..." naming the column (by number and name) at fault.
CsvLog read_csv_log(const std::string& path);

struct Series {
  std::string name;
  std::vector<double> x;  // finite
  std::vector<double> y;  // finite or NaN (missing); same length as x
};

// One series per name in `names`, in that order, with x from column `x_column`. Throws
// std::invalid_argument if a column is missing or an x cell is empty (naming file and line).
std::vector<Series> series_from_log(const CsvLog& log, const std::vector<std::string>& names,
                                    const std::string& x_column = "step");

struct PlotOptions {
  int width = 800, height = 500;  // px
  std::string title;
  std::string x_label = "step";
  std::string y_label;
  bool log_y = false;  // log10 y axis; values ≤ 0 are then missing, and the legend says how many
  // A missing value (NaN) is skipped: the line joins the points either side, so a metric logged
  // every 100th step of a log is still a line. With break_at_missing it breaks the line instead.
  bool break_at_missing = false;
  double font_size = 13;
  double line_width = 1.8;
};

// Draws the series into one set of axes: ticks with numbers, a light grid, title, axis labels
// and a legend (in the corner, or else the place, that hides the least of the lines), each
// series in its own colour; writes the PNG atomically to `png_path`. Throws std::invalid_argument (naming the series) on mismatched lengths or
// non-finite x / infinite y, or when no series has a point to draw; std::runtime_error naming
// the path when writing fails.
void write_line_plot(const std::string& png_path, const std::vector<Series>& series,
                     const PlotOptions& options = {});

// read_csv_log + series_from_log + write_line_plot; an x_label left at its default "step"
// becomes x_column.
void plot_csv_log(const std::string& csv_path, const std::string& png_path,
                  const std::vector<std::string>& names, PlotOptions options = {},
                  const std::string& x_column = "step");

// The tick positions for an axis spanning [lo, hi] (lo < hi):
// linear: the multiples of 1, 2 or 5 × 10^k inside [lo, hi], 3 to 11 of them;
// log (lo > 0): the powers of ten inside [lo, hi] (every m-th one, at most 8), or the
// 1, 2, 5 × 10^k inside when the range holds fewer than two powers of ten, or, when even those
// are fewer than two, the linear ticks.
std::vector<double> axis_ticks(double lo, double hi, bool log);

// The colour of series i in a plot (a fixed palette of ten, then repeating).
Rgb series_colour(std::size_t i);

}  // namespace wae
