#include "wae/pictures/line_plot.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <utility>

#include <fmt/format.h>

#include "wae/motion/pi.hpp"
#include "wae/pictures/axis_ticks.hpp"

namespace wae {

Rgb series_colour(std::size_t i) {
  // Ten distinct hues that stay apart for the common kinds of colour blindness in their first few.
  static const Rgb palette[10] = {{0.122, 0.467, 0.706}, {0.851, 0.373, 0.008}, {0.173, 0.627, 0.173},
                                  {0.839, 0.153, 0.157}, {0.580, 0.404, 0.741}, {0.549, 0.337, 0.294},
                                  {0.890, 0.467, 0.761}, {0.498, 0.498, 0.498}, {0.737, 0.741, 0.133},
                                  {0.090, 0.745, 0.812}};
  return palette[i % 10];
}

namespace {

// ---------------------------------------------------------------------------------------------
// Ranges: what the data spans, padded so that no point sits on the frame

struct Range {
  double lo = std::numeric_limits<double>::infinity();
  double hi = -std::numeric_limits<double>::infinity();
  void add(double v) {
    lo = std::min(lo, v);
    hi = std::max(hi, v);
  }
  bool empty() const { return !(lo <= hi); }
  // Widens by `fraction` of the span on each side; a single value gets ± `half_if_single`.
  Range padded(double fraction, double half_if_single) const {
    if (hi > lo) return Range{lo - fraction * (hi - lo), hi + fraction * (hi - lo)};
    return Range{lo - half_if_single, hi + half_if_single};
  }
};

bool drawable(double y, bool log_y) { return !std::isnan(y) && (!log_y || y > 0); }

// The padded ranges of the drawable points (y in log10 on a log axis) and, for each series, how
// many of its values a log axis cannot show (the ones ≤ 0).
struct Extent {
  Range x, y;
  std::vector<std::size_t> hidden;
};

void check_series(const std::string& png_path, const Series& se) {
  if (se.x.size() != se.y.size())
    throw std::invalid_argument(fmt::format("write_line_plot {}: series '{}' has {} x values but {} y values", png_path,
                                            se.name, se.x.size(), se.y.size()));
  for (std::size_t i = 0; i < se.x.size(); ++i) {
    if (!std::isfinite(se.x[i]))
      throw std::invalid_argument(
          fmt::format("write_line_plot {}: series '{}' x[{}] = {} is not finite", png_path, se.name, i, se.x[i]));
    if (std::isinf(se.y[i]))
      throw std::invalid_argument(
          fmt::format("write_line_plot {}: series '{}' y[{}] = {} is infinite", png_path, se.name, i, se.y[i]));
  }
}

Extent measure(const std::string& png_path, const std::vector<Series>& series, bool log_y) {
  Extent e;
  e.hidden.assign(series.size(), 0);
  for (std::size_t s = 0; s < series.size(); ++s) {
    check_series(png_path, series[s]);
    for (std::size_t i = 0; i < series[s].x.size(); ++i) {
      const double y = series[s].y[i];
      if (drawable(y, log_y)) {
        e.x.add(series[s].x[i]);
        e.y.add(log_y ? std::log10(y) : y);
      } else if (!std::isnan(y)) {
        ++e.hidden[s];
      }
    }
  }
  if (e.x.empty())
    throw std::invalid_argument(fmt::format("write_line_plot {}: nothing to draw: no series has a {} value", png_path,
                                            log_y ? "positive" : "present"));
  e.x = e.x.padded(0.02, std::max(1.0, std::abs(e.x.lo) * 0.1));
  e.y = e.y.padded(0.05, log_y ? 0.5 : std::max(1e-3, std::abs(e.y.lo) * 0.1));
  return e;
}

struct Ticks {
  std::vector<double> x, y;
  std::vector<std::string> x_labels, y_labels;
};

Ticks choose_ticks(const Extent& e, bool log_y) {
  Ticks t;
  t.x = axis_ticks(e.x.lo, e.x.hi, false);
  t.y = log_y ? axis_ticks(std::pow(10.0, e.y.lo), std::pow(10.0, e.y.hi), true) : axis_ticks(e.y.lo, e.y.hi, false);
  t.x_labels = tick_labels(t.x, false);
  t.y_labels = tick_labels(t.y, log_y);
  return t;
}

// ---------------------------------------------------------------------------------------------
// The frame: the plot box in pixels, and the map from data to it

constexpr double kTick = 5, kGap = 4;  // a tick's length, and the gap from it to its number, px

struct Frame {
  double left, top, width, height;  // the box, px
  Range xr, yr;                     // the data that spans it (y in log10 on a log axis)
  bool log_y;
  double px(double x) const { return left + (x - xr.lo) / (xr.hi - xr.lo) * width; }
  double py(double y) const { return top + height - ((log_y ? std::log10(y) : y) - yr.lo) / (yr.hi - yr.lo) * height; }
};

double crisp(double v) { return std::round(v) + 0.5; }  // 1-px lines on pixel centres

// The margins around the box, from the text they must hold.
Frame lay_out(const Canvas& canvas, const PlotOptions& options, const Ticks& ticks, const Extent& e,
              const std::string& png_path) {
  const double fs = options.font_size;
  double ylabel_width = 0;
  for (const auto& l : ticks.y_labels) ylabel_width = std::max(ylabel_width, canvas.text_width(l, fs));
  const double left = 10 + (options.y_label.empty() ? 0 : fs * 1.3 + 6) + ylabel_width + kGap + kTick;
  const double top = options.title.empty() ? 14 : 14 + fs * 1.6 + 8;
  const double bottom = kTick + kGap + fs * 1.3 + (options.x_label.empty() ? 0 : fs * 1.3 + 6) + 10;
  const double right =
      std::max(20.0, ticks.x_labels.empty() ? 0 : canvas.text_width(ticks.x_labels.back(), fs) / 2 + 6);
  const double pw = options.width - left - right, ph = options.height - top - bottom;
  if (pw < 40 || ph < 40)
    throw std::invalid_argument(fmt::format("write_line_plot {}: {} x {} px leaves no room for the axes", png_path,
                                            options.width, options.height));
  return Frame{left, top, pw, ph, e.x, e.y, options.log_y};
}

// ---------------------------------------------------------------------------------------------
// Axes: grid, frame, ticks, their numbers, title and labels

void draw_grid_and_ticks(cairo_t* cr, const Frame& f, const Ticks& ticks) {
  const double bottom = f.top + f.height, right = f.left + f.width;
  cairo_set_line_width(cr, 1);
  cairo_set_source_rgb(cr, 0.9, 0.9, 0.9);
  for (double t : ticks.x) {
    cairo_move_to(cr, crisp(f.px(t)), f.top);
    cairo_line_to(cr, crisp(f.px(t)), bottom);
  }
  for (double t : ticks.y) {
    cairo_move_to(cr, f.left, crisp(f.py(t)));
    cairo_line_to(cr, right, crisp(f.py(t)));
  }
  cairo_stroke(cr);
  cairo_set_source_rgb(cr, 0, 0, 0);
  cairo_rectangle(cr, crisp(f.left), crisp(f.top), std::round(f.width) - 1, std::round(f.height) - 1);
  for (double t : ticks.x) {
    cairo_move_to(cr, crisp(f.px(t)), bottom);
    cairo_line_to(cr, crisp(f.px(t)), bottom + kTick);
  }
  for (double t : ticks.y) {
    cairo_move_to(cr, f.left - kTick, crisp(f.py(t)));
    cairo_line_to(cr, f.left, crisp(f.py(t)));
  }
  cairo_stroke(cr);
}

void draw_axis_text(const Canvas& canvas, const Frame& f, const Ticks& ticks, const PlotOptions& options) {
  const double fs = options.font_size;
  const Rgb black{0, 0, 0}, grey{0.35, 0.35, 0.35};
  for (std::size_t i = 0; i < ticks.x.size(); ++i)
    canvas.text(ticks.x_labels[i], f.px(ticks.x[i]), f.top + f.height + kTick + kGap, fs, black, 0.5, 0);
  for (std::size_t i = 0; i < ticks.y.size(); ++i)
    canvas.text(ticks.y_labels[i], f.left - kTick - kGap, f.py(ticks.y[i]), fs, black, 1, 0.5);
  if (!options.title.empty()) canvas.text(options.title, f.left + f.width / 2, 12, fs * 1.25, black, 0.5, 0);
  if (!options.x_label.empty())
    canvas.text(options.x_label, f.left + f.width / 2, options.height - 8, fs, grey, 0.5, 1);
  if (!options.y_label.empty()) canvas.text(options.y_label, 10, f.top + f.height / 2, fs, grey, 0.5, 0, true);
}

// ---------------------------------------------------------------------------------------------
// Series: runs of pixel points, drawn as lines and dots

using Run = std::vector<std::pair<double, double>>;  // pixel points joined by a line

// Each series as runs: a missing value is skipped (the line joins the points either side) or,
// with break_at_missing, ends a run.
std::vector<std::vector<Run>> pixel_runs(const std::vector<Series>& series, const Frame& f, bool break_at_missing) {
  std::vector<std::vector<Run>> runs(series.size());
  for (std::size_t s = 0; s < series.size(); ++s) {
    runs[s].emplace_back();
    for (std::size_t i = 0; i < series[s].y.size(); ++i) {
      if (drawable(series[s].y[i], f.log_y)) {
        runs[s].back().emplace_back(f.px(series[s].x[i]), f.py(series[s].y[i]));
      } else if (break_at_missing && !runs[s].back().empty()) {
        runs[s].emplace_back();
      }
    }
  }
  return runs;
}

// The series, clipped to the box: a run of two or more points is a line, a lone point a dot.
void draw_series(cairo_t* cr, const Frame& f, const std::vector<std::vector<Run>>& runs, double line_width) {
  cairo_save(cr);
  cairo_rectangle(cr, f.left, f.top, f.width, f.height);
  cairo_clip(cr);
  cairo_set_line_width(cr, line_width);
  cairo_set_line_join(cr, CAIRO_LINE_JOIN_ROUND);
  cairo_set_line_cap(cr, CAIRO_LINE_CAP_ROUND);
  for (std::size_t s = 0; s < runs.size(); ++s) {
    const Rgb c = series_colour(s);
    cairo_set_source_rgb(cr, c.r, c.g, c.b);
    for (const Run& run : runs[s]) {
      if (run.size() == 1) {
        cairo_new_sub_path(cr);
        cairo_arc(cr, run[0].first, run[0].second, line_width * 1.2, 0, 2 * kPi);
        cairo_fill(cr);
      } else if (run.size() > 1) {
        cairo_move_to(cr, run[0].first, run[0].second);
        for (std::size_t k = 1; k < run.size(); ++k) cairo_line_to(cr, run[k].first, run[k].second);
        cairo_stroke(cr);
      }
    }
  }
  cairo_restore(cr);
}

// ---------------------------------------------------------------------------------------------
// Legend: one row a series, in the place that hides the fewest of the lines' pixels

struct Box {
  double x0, y0, w, h;
  bool holds(double x, double y) const { return x >= x0 && x <= x0 + w && y >= y0 && y <= y0 + h; }
};

// The lines' samples, about every 2 px, that fall in `box`.
std::size_t covered(const std::vector<std::vector<Run>>& runs, const Box& box) {
  std::size_t n = 0;
  for (const auto& series_runs : runs)
    for (const Run& run : series_runs)
      for (std::size_t k = 0; k < run.size(); ++k) {
        if (box.holds(run[k].first, run[k].second)) ++n;
        if (k == 0) continue;
        const double dx = run[k].first - run[k - 1].first, dy = run[k].second - run[k - 1].second;
        const int steps = static_cast<int>(std::min(1000.0, std::hypot(dx, dy) / 2));
        for (int m = 1; m < steps; ++m)
          if (box.holds(run[k - 1].first + dx * m / steps, run[k - 1].second + dy * m / steps)) ++n;
      }
  return n;
}

// Candidate places on a 3 × 3 grid inset in the frame, corners first, then the sides' middles,
// then the centre; the first of the least covered wins.
Box place_legend(const Frame& f, const std::vector<std::vector<Run>>& runs, double w, double h) {
  const double inset = 8;
  const double xs[3] = {f.left + f.width - w - inset, f.left + inset, f.left + (f.width - w) / 2};
  const double ys[3] = {f.top + inset, f.top + f.height - h - inset, f.top + (f.height - h) / 2};
  const int places[9][2] = {{0, 0}, {1, 0}, {0, 1}, {1, 1}, {0, 2}, {1, 2}, {2, 0}, {2, 1}, {2, 2}};
  Box best{xs[0], ys[0], w, h};
  std::size_t least = covered(runs, best);
  for (int p = 1; p < 9 && least > 0; ++p) {
    const Box candidate{xs[places[p][0]], ys[places[p][1]], w, h};
    const std::size_t n = covered(runs, candidate);
    if (n < least) {
      least = n;
      best = candidate;
    }
  }
  return best;
}

// Each series' name, with how many of its values a log axis left out.
std::vector<std::string> legend_names(const std::vector<Series>& series, const std::vector<std::size_t>& hidden) {
  std::vector<std::string> names;
  for (std::size_t s = 0; s < series.size(); ++s) {
    std::string name = series[s].name;
    if (hidden[s] > 0) name += fmt::format(" ({} values ≤ 0 not shown)", hidden[s]);
    names.push_back(std::move(name));
  }
  return names;
}

void draw_legend(const Canvas& canvas, const Frame& f, const std::vector<std::string>& names,
                 const std::vector<std::vector<Run>>& runs, const PlotOptions& options) {
  cairo_t* cr = canvas.cr();
  const double fs = options.font_size;
  double name_width = 0;
  for (const std::string& name : names) name_width = std::max(name_width, canvas.text_width(name, fs));
  const double pad = 8, swatch = 24, row = fs * 1.5;
  const double w = pad + swatch + 6 + name_width + pad, h = pad + row * names.size() + pad - (row - fs * 1.2);
  const Box box = place_legend(f, runs, w, h);
  cairo_rectangle(cr, crisp(box.x0), crisp(box.y0), std::round(w), std::round(h));
  cairo_set_source_rgba(cr, 1, 1, 1, 0.88);
  cairo_fill_preserve(cr);
  cairo_set_source_rgb(cr, 0.7, 0.7, 0.7);
  cairo_set_line_width(cr, 1);
  cairo_stroke(cr);
  for (std::size_t s = 0; s < names.size(); ++s) {
    const double yc = box.y0 + pad + row * s + fs * 0.6;
    const Rgb c = series_colour(s);
    cairo_set_source_rgb(cr, c.r, c.g, c.b);
    cairo_set_line_width(cr, options.line_width + 0.7);
    cairo_move_to(cr, box.x0 + pad, yc);
    cairo_line_to(cr, box.x0 + pad + swatch, yc);
    cairo_stroke(cr);
    canvas.text(names[s], box.x0 + pad + swatch + 6, yc, fs, Rgb{0, 0, 0}, 0, 0.5);
  }
}

}  // namespace

void write_line_plot(const std::string& png_path, const std::vector<Series>& series, const PlotOptions& options) {
  const Extent extent = measure(png_path, series, options.log_y);
  const Ticks ticks = choose_ticks(extent, options.log_y);
  Canvas canvas(options.width, options.height);
  const Frame frame = lay_out(canvas, options, ticks, extent, png_path);
  draw_grid_and_ticks(canvas.cr(), frame, ticks);
  draw_axis_text(canvas, frame, ticks, options);
  const std::vector<std::vector<Run>> runs = pixel_runs(series, frame, options.break_at_missing);
  draw_series(canvas.cr(), frame, runs, options.line_width);
  if (!series.empty()) draw_legend(canvas, frame, legend_names(series, extent.hidden), runs, options);
  canvas.write_png(png_path);
}

}  // namespace wae
