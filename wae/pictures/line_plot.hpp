#pragma once
// Line plots of training curves as PNG (the seed paper's Fig. 2): series held in memory, drawn
// into one set of axes.
//
// Worked example: three logged steps of two losses, the second not logged at step 100:
//   const double missing = std::numeric_limits<double>::quiet_NaN();
//   wae::Series recon{"recon", {0, 100, 200}, {1.80, 0.80, 0.58}};
//   wae::Series mmd{"mmd", {0, 100, 200}, {1.2, missing, 0.3}};
//   wae::PlotOptions opt;
//   opt.title = "Training";  opt.y_label = "loss";  opt.log_y = true;
//   wae::write_line_plot("curves.png", {recon, mmd}, opt);  // "mmd" joins step 0 to step 200
//
// Vocabulary: a series is N points (x_i, y_i), drawn as a line in the given order; y_i = NaN is a
// missing value, not drawn (PlotOptions::break_at_missing: whether the line breaks there; a lone
// point between breaks is drawn as a dot). The axes' ticks come from axis_ticks.hpp, the image
// and its text from canvas.hpp.

#include <cstddef>
#include <string>
#include <vector>

#include "wae/pictures/canvas.hpp"

namespace wae {

struct Series {
  std::string name;
  std::vector<double> x;  // finite
  std::vector<double> y;  // finite or NaN (missing); same length as x
};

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
// series in its own colour; writes the PNG atomically to `png_path`. Throws
// std::invalid_argument (naming the series) on mismatched lengths or non-finite x / infinite y,
// or when no series has a point to draw; std::runtime_error naming the path when writing fails.
void write_line_plot(const std::string& png_path, const std::vector<Series>& series, const PlotOptions& options = {});

// The colour of series i in a plot (a fixed palette of ten, then repeating).
Rgb series_colour(std::size_t i);

}  // namespace wae
