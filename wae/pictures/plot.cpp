#include "wae/pictures/plot.hpp"

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <exception>
#include <fstream>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <string_view>

#include <fmt/format.h>

#include "nn/io/atomic_file.hpp"
#include "wae/motion/pi.hpp"

namespace wae {

// ---------------------------------------------------------------------------------------------
// Canvas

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

// ---------------------------------------------------------------------------------------------
// Reading pictures back

std::size_t RgbImage::count_near(Rgb colour, double tolerance, int x0, int y0, int x1, int y1) const {
  std::size_t n = 0;
  for (int y = std::max(0, y0); y < std::min(height, y1); ++y)
    for (int x = std::max(0, x0); x < std::min(width, x1); ++x) {
      const Rgb& p = at(x, y);
      if (std::abs(p.r - colour.r) <= tolerance && std::abs(p.g - colour.g) <= tolerance &&
          std::abs(p.b - colour.b) <= tolerance)
        ++n;
    }
  return n;
}

std::size_t RgbImage::count_ink(int x0, int y0, int x1, int y1) const {
  const std::size_t clamped_w = std::max(0, std::min(width, x1) - std::max(0, x0));
  const std::size_t clamped_h = std::max(0, std::min(height, y1) - std::max(0, y0));
  return clamped_w * clamped_h - count_near(Rgb{1, 1, 1}, 0.02, x0, y0, x1, y1);
}

RgbImage read_png(const std::string& path) {
  cairo_surface_t* png = cairo_image_surface_create_from_png(path.c_str());
  const cairo_status_t status = cairo_surface_status(png);
  if (status != CAIRO_STATUS_SUCCESS) {
    cairo_surface_destroy(png);
    throw std::runtime_error(fmt::format("{}: cannot read PNG: {}", path, cairo_status_to_string(status)));
  }
  RgbImage image;
  image.width = cairo_image_surface_get_width(png);
  image.height = cairo_image_surface_get_height(png);
  const cairo_format_t format = cairo_image_surface_get_format(png);
  if (format != CAIRO_FORMAT_RGB24 && format != CAIRO_FORMAT_ARGB32) {
    cairo_surface_destroy(png);
    throw std::runtime_error(fmt::format("{}: PNG of a pixel format other than RGB or RGBA", path));
  }
  cairo_surface_flush(png);
  const unsigned char* data = cairo_image_surface_get_data(png);
  const int stride = cairo_image_surface_get_stride(png);
  image.pixels.resize(static_cast<std::size_t>(image.width) * image.height);
  for (int y = 0; y < image.height; ++y)
    for (int x = 0; x < image.width; ++x) {
      // Cairo's pixels are native-endian 32-bit words 0xAARRGGBB (premultiplied alpha in ARGB32).
      std::uint32_t word;
      std::memcpy(&word, data + static_cast<std::size_t>(y) * stride + 4 * x, 4);
      image.pixels[static_cast<std::size_t>(y) * image.width + x] =
          Rgb{((word >> 16) & 0xff) / 255.0, ((word >> 8) & 0xff) / 255.0, (word & 0xff) / 255.0};
    }
  cairo_surface_destroy(png);
  return image;
}

// ---------------------------------------------------------------------------------------------
// CSV log

namespace {

std::vector<std::string_view> split_commas(std::string_view line) {
  std::vector<std::string_view> cells;
  std::size_t start = 0;
  while (true) {
    const std::size_t comma = line.find(',', start);
    if (comma == std::string_view::npos) {
      cells.push_back(line.substr(start));
      return cells;
    }
    cells.push_back(line.substr(start, comma - start));
    start = comma + 1;
  }
}

}  // namespace

const std::vector<double>& CsvLog::column(const std::string& name) const {
  for (std::size_t c = 0; c < columns.size(); ++c)
    if (columns[c] == name) return values[c];
  throw std::invalid_argument(
      fmt::format("{}: no column named '{}'; the columns are: {}", path, name, fmt::join(columns, ", ")));
}

CsvLog read_csv_log(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error(fmt::format("{}: cannot open: {}", path, std::strerror(errno)));
  std::ostringstream buffer;
  buffer << in.rdbuf();
  if (in.bad()) throw std::runtime_error(fmt::format("{}: read error", path));
  const std::string content = buffer.str();
  if (content.empty()) throw std::runtime_error(fmt::format("{}: empty file; expected a header line", path));

  // Lines end with '\n'; the one after the final newline, if empty, is not a line.
  std::vector<std::string_view> lines;
  std::string_view rest(content);
  while (!rest.empty()) {
    const std::size_t nl = rest.find('\n');
    std::string_view line = rest.substr(0, nl);
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    lines.push_back(line);
    if (nl == std::string_view::npos) break;
    rest.remove_prefix(nl + 1);
  }

  CsvLog log;
  log.path = path;
  for (std::string_view name : split_commas(lines[0])) {
    const std::size_t c = log.columns.size() + 1;
    if (name.empty()) throw std::runtime_error(fmt::format("{}:1: column {} has an empty name", path, c));
    if (name.find_first_of(" \t\"") != std::string_view::npos)
      throw std::runtime_error(fmt::format("{}:1: column {} name '{}' has a space or quote", path, c, name));
    for (std::size_t k = 0; k < log.columns.size(); ++k)
      if (log.columns[k] == name)
        throw std::runtime_error(fmt::format("{}:1: column {} '{}' repeats column {}", path, c, name, k + 1));
    log.columns.emplace_back(name);
  }
  log.values.assign(log.columns.size(), {});
  for (auto& v : log.values) v.reserve(lines.size() - 1);

  for (std::size_t l = 1; l < lines.size(); ++l) {
    const std::size_t line_no = l + 1;
    const std::vector<std::string_view> cells = split_commas(lines[l]);
    if (cells.size() != log.columns.size())
      throw std::runtime_error(fmt::format("{}:{}: {} cells, but the header has {} columns", path, line_no,
                                           cells.size(), log.columns.size()));
    for (std::size_t c = 0; c < cells.size(); ++c) {
      const std::string_view cell = cells[c];
      if (cell.empty()) {  // a value not logged at this step: a gap
        log.values[c].push_back(std::numeric_limits<double>::quiet_NaN());
        continue;
      }
      double value = 0;
      const auto [end, ec] = std::from_chars(cell.data(), cell.data() + cell.size(), value);
      const auto where = [&] { return fmt::format("{}:{}: column {} ('{}')", path, line_no, c + 1, log.columns[c]); };
      if (ec == std::errc::result_out_of_range)
        throw std::runtime_error(fmt::format("{}: \"{}\" is out of the range of a double", where(), cell));
      if (ec != std::errc() || end != cell.data() + cell.size())
        throw std::runtime_error(fmt::format("{}: \"{}\" is not a number", where(), cell));
      if (!std::isfinite(value))
        throw std::runtime_error(fmt::format("{}: \"{}\" is not a finite number", where(), cell));
      log.values[c].push_back(value);
    }
  }
  return log;
}

std::vector<Series> series_from_log(const CsvLog& log, const std::vector<std::string>& names,
                                    const std::string& x_column) {
  const std::vector<double>& x = log.column(x_column);
  for (std::size_t r = 0; r < x.size(); ++r)
    if (std::isnan(x[r]))
      throw std::invalid_argument(fmt::format("{}:{}: column '{}' (the x axis) is empty", log.path, r + 2, x_column));
  std::vector<Series> series;
  for (const std::string& name : names) series.push_back(Series{name, x, log.column(name)});
  return series;
}

// ---------------------------------------------------------------------------------------------
// Axes

namespace {

// 1, 2 or 5 × 10^k, the one nearest above or below `raw` on a log scale.
double nice_step(double raw) {
  const double magnitude = std::pow(10.0, std::floor(std::log10(raw)));
  const double normalized = raw / magnitude;
  if (normalized < 1.5) return magnitude;
  if (normalized < 3) return 2 * magnitude;
  if (normalized < 7) return 5 * magnitude;
  return 10 * magnitude;
}

std::vector<double> linear_ticks(double lo, double hi) {
  const double step = nice_step((hi - lo) / 6);
  std::vector<double> ticks;
  const double first = std::ceil(lo / step - 1e-9), last = std::floor(hi / step + 1e-9);
  for (double k = first; k <= last; k += 1) ticks.push_back(k * step + 0.0);  // + 0.0: no "-0"
  return ticks;
}

}  // namespace

std::vector<double> axis_ticks(double lo, double hi, bool log) {
  if (!(std::isfinite(lo) && std::isfinite(hi) && lo < hi) || (log && lo <= 0))
    throw std::invalid_argument(fmt::format("axis_ticks: bad range [{}, {}]{}", lo, hi, log ? " (log)" : ""));
  if (!log) return linear_ticks(lo, hi);
  const double llo = std::log10(lo), lhi = std::log10(hi);
  const int first = static_cast<int>(std::ceil(llo - 1e-9)), last = static_cast<int>(std::floor(lhi + 1e-9));
  std::vector<double> ticks;
  if (last - first + 1 >= 2) {
    const int stride = (last - first + 1 + 7) / 8;  // at most 8 labelled decades
    for (int k = first; k <= last; ++k)
      if (k % stride == 0) ticks.push_back(std::pow(10.0, k));
    return ticks;
  }
  for (int k = static_cast<int>(std::floor(llo)); k <= static_cast<int>(std::ceil(lhi)); ++k)
    for (double m : {1.0, 2.0, 5.0}) {
      const double v = m * std::pow(10.0, k);
      if (v >= lo * (1 - 1e-9) && v <= hi * (1 + 1e-9)) ticks.push_back(v);
    }
  if (ticks.size() >= 2) return ticks;
  return linear_ticks(lo, hi);
}

Rgb series_colour(std::size_t i) {
  // Ten distinct hues that stay apart for the common kinds of colour blindness in their first few.
  static const Rgb palette[10] = {
      {0.122, 0.467, 0.706}, {0.851, 0.373, 0.008}, {0.173, 0.627, 0.173}, {0.839, 0.153, 0.157},
      {0.580, 0.404, 0.741}, {0.549, 0.337, 0.294}, {0.890, 0.467, 0.761}, {0.498, 0.498, 0.498},
      {0.737, 0.741, 0.133}, {0.090, 0.745, 0.812}};
  return palette[i % 10];
}

namespace {

// Tick labels with as many decimals as the step needs, so one axis reads "0.0 0.5 1.0".
std::vector<std::string> tick_labels(const std::vector<double>& ticks, bool log) {
  std::vector<std::string> labels;
  double largest = 0;
  for (double t : ticks) largest = std::max(largest, std::abs(t));
  const double step = ticks.size() >= 2 ? ticks[1] - ticks[0] : 1;
  for (double t : ticks) {
    if (log || largest >= 1e6 || step < 1e-4) {
      labels.push_back(fmt::format("{:g}", t));
    } else {
      const int decimals = std::max(0, static_cast<int>(std::ceil(-std::log10(step) - 1e-9)));
      labels.push_back(fmt::format("{:.{}f}", t, decimals));
    }
  }
  return labels;
}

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

}  // namespace

void write_line_plot(const std::string& png_path, const std::vector<Series>& series, const PlotOptions& options) {
  const bool log_y = options.log_y;
  const auto drawable = [log_y](double y) { return !std::isnan(y) && (!log_y || y > 0); };
  // Validate, count what each series can show, and find the data's ranges (y in log10 if log_y).
  Range xr, yr;
  std::vector<std::size_t> hidden(series.size(), 0);
  for (std::size_t s = 0; s < series.size(); ++s) {
    const Series& se = series[s];
    if (se.x.size() != se.y.size())
      throw std::invalid_argument(fmt::format("write_line_plot {}: series '{}' has {} x values but {} y values",
                                              png_path, se.name, se.x.size(), se.y.size()));
    for (std::size_t i = 0; i < se.x.size(); ++i) {
      if (!std::isfinite(se.x[i]))
        throw std::invalid_argument(
            fmt::format("write_line_plot {}: series '{}' x[{}] = {} is not finite", png_path, se.name, i, se.x[i]));
      if (std::isinf(se.y[i]))
        throw std::invalid_argument(
            fmt::format("write_line_plot {}: series '{}' y[{}] = {} is infinite", png_path, se.name, i, se.y[i]));
      if (drawable(se.y[i])) {
        xr.add(se.x[i]);
        yr.add(log_y ? std::log10(se.y[i]) : se.y[i]);
      } else if (!std::isnan(se.y[i])) {
        ++hidden[s];
      }
    }
  }
  if (xr.empty())
    throw std::invalid_argument(fmt::format("write_line_plot {}: nothing to draw: no series has a {} value",
                                            png_path, log_y ? "positive" : "present"));
  xr = xr.padded(0.02, std::max(1.0, std::abs(xr.lo) * 0.1));
  yr = yr.padded(0.05, log_y ? 0.5 : std::max(1e-3, std::abs(yr.lo) * 0.1));
  const std::vector<double> xticks = axis_ticks(xr.lo, xr.hi, false);
  const std::vector<double> yticks =
      log_y ? axis_ticks(std::pow(10.0, yr.lo), std::pow(10.0, yr.hi), true) : axis_ticks(yr.lo, yr.hi, false);
  const std::vector<std::string> xlabels = tick_labels(xticks, false), ylabels = tick_labels(yticks, log_y);

  Canvas canvas(options.width, options.height);
  cairo_t* cr = canvas.cr();
  const double fs = options.font_size;
  const Rgb black{0, 0, 0}, grey{0.35, 0.35, 0.35};

  // Margins around the plot box, from the text they must hold.
  double ylabel_width = 0;
  for (const auto& l : ylabels) ylabel_width = std::max(ylabel_width, canvas.text_width(l, fs));
  const double tick = 5, gap = 4;
  const double left = 10 + (options.y_label.empty() ? 0 : fs * 1.3 + 6) + ylabel_width + gap + tick;
  const double top = options.title.empty() ? 14 : 14 + fs * 1.6 + 8;
  const double bottom = tick + gap + fs * 1.3 + (options.x_label.empty() ? 0 : fs * 1.3 + 6) + 10;
  const double right = std::max(20.0, xlabels.empty() ? 0 : canvas.text_width(xlabels.back(), fs) / 2 + 6);
  const double pw = options.width - left - right, ph = options.height - top - bottom;
  if (pw < 40 || ph < 40)
    throw std::invalid_argument(fmt::format("write_line_plot {}: {} x {} px leaves no room for the axes", png_path,
                                            options.width, options.height));
  const auto px = [&](double x) { return left + (x - xr.lo) / (xr.hi - xr.lo) * pw; };
  const auto py = [&](double y) { return top + ph - ((log_y ? std::log10(y) : y) - yr.lo) / (yr.hi - yr.lo) * ph; };
  const auto crisp = [](double v) { return std::round(v) + 0.5; };  // 1-px lines on pixel centres

  // Grid, frame, ticks and their numbers.
  cairo_set_line_width(cr, 1);
  cairo_set_source_rgb(cr, 0.9, 0.9, 0.9);
  for (double t : xticks) {
    cairo_move_to(cr, crisp(px(t)), top);
    cairo_line_to(cr, crisp(px(t)), top + ph);
  }
  for (double t : yticks) {
    cairo_move_to(cr, left, crisp(py(t)));
    cairo_line_to(cr, left + pw, crisp(py(t)));
  }
  cairo_stroke(cr);
  cairo_set_source_rgb(cr, 0, 0, 0);
  cairo_rectangle(cr, crisp(left), crisp(top), std::round(pw) - 1, std::round(ph) - 1);
  for (double t : xticks) {
    cairo_move_to(cr, crisp(px(t)), top + ph);
    cairo_line_to(cr, crisp(px(t)), top + ph + tick);
  }
  for (double t : yticks) {
    cairo_move_to(cr, left - tick, crisp(py(t)));
    cairo_line_to(cr, left, crisp(py(t)));
  }
  cairo_stroke(cr);
  for (std::size_t i = 0; i < xticks.size(); ++i)
    canvas.text(xlabels[i], px(xticks[i]), top + ph + tick + gap, fs, black, 0.5, 0);
  for (std::size_t i = 0; i < yticks.size(); ++i)
    canvas.text(ylabels[i], left - tick - gap, py(yticks[i]), fs, black, 1, 0.5);
  if (!options.title.empty()) canvas.text(options.title, left + pw / 2, 12, fs * 1.25, black, 0.5, 0);
  if (!options.x_label.empty())
    canvas.text(options.x_label, left + pw / 2, options.height - 8, fs, grey, 0.5, 1);
  if (!options.y_label.empty()) canvas.text(options.y_label, 10, top + ph / 2, fs, grey, 0.5, 0, true);

  // Each series as runs of pixel points: a missing value is skipped (the line joins the points
  // either side) or, with break_at_missing, ends a run.
  using Run = std::vector<std::pair<double, double>>;
  std::vector<std::vector<Run>> runs(series.size());
  for (std::size_t s = 0; s < series.size(); ++s) {
    runs[s].emplace_back();
    for (std::size_t i = 0; i < series[s].y.size(); ++i) {
      if (drawable(series[s].y[i])) {
        runs[s].back().emplace_back(px(series[s].x[i]), py(series[s].y[i]));
      } else if (options.break_at_missing && !runs[s].back().empty()) {
        runs[s].emplace_back();
      }
    }
  }

  // The series, clipped to the box: a run of two or more points is a line, a lone point a dot.
  cairo_save(cr);
  cairo_rectangle(cr, left, top, pw, ph);
  cairo_clip(cr);
  cairo_set_line_width(cr, options.line_width);
  cairo_set_line_join(cr, CAIRO_LINE_JOIN_ROUND);
  cairo_set_line_cap(cr, CAIRO_LINE_CAP_ROUND);
  for (std::size_t s = 0; s < series.size(); ++s) {
    const Rgb c = series_colour(s);
    cairo_set_source_rgb(cr, c.r, c.g, c.b);
    for (const Run& run : runs[s]) {
      if (run.size() == 1) {
        cairo_new_sub_path(cr);
        cairo_arc(cr, run[0].first, run[0].second, options.line_width * 1.2, 0, 2 * kPi);
        cairo_fill(cr);
      } else if (run.size() > 1) {
        cairo_move_to(cr, run[0].first, run[0].second);
        for (std::size_t k = 1; k < run.size(); ++k) cairo_line_to(cr, run[k].first, run[k].second);
        cairo_stroke(cr);
      }
    }
  }
  cairo_restore(cr);

  // Legend, in the corner of the box that hides the fewest of the lines' pixels.
  if (!series.empty()) {
    std::vector<std::string> names;
    double name_width = 0;
    for (std::size_t s = 0; s < series.size(); ++s) {
      std::string name = series[s].name;
      if (hidden[s] > 0) name += fmt::format(" ({} values ≤ 0 not shown)", hidden[s]);
      name_width = std::max(name_width, canvas.text_width(name, fs));
      names.push_back(std::move(name));
    }
    const double pad = 8, swatch = 24, row = fs * 1.5, inset = 8;
    const double w = pad + swatch + 6 + name_width + pad, h = pad + row * names.size() + pad - (row - fs * 1.2);
    const auto covered = [&](double x0, double y0) {  // line samples, about every 2 px, in the box
      std::size_t n = 0;
      const auto in_box = [&](double x, double y) { return x >= x0 && x <= x0 + w && y >= y0 && y <= y0 + h; };
      for (const auto& series_runs : runs)
        for (const Run& run : series_runs)
          for (std::size_t k = 0; k < run.size(); ++k) {
            if (in_box(run[k].first, run[k].second)) ++n;
            if (k == 0) continue;
            const double dx = run[k].first - run[k - 1].first, dy = run[k].second - run[k - 1].second;
            const int steps = static_cast<int>(std::min(1000.0, std::hypot(dx, dy) / 2));
            for (int m = 1; m < steps; ++m)
              if (in_box(run[k - 1].first + dx * m / steps, run[k - 1].second + dy * m / steps)) ++n;
          }
      return n;
    };
    // Candidate places on a 3 × 3 grid, corners first, then the sides' middles, then the centre;
    // the first of the least covered wins.
    const double xs[3] = {left + pw - w - inset, left + inset, left + (pw - w) / 2};
    const double ys[3] = {top + inset, top + ph - h - inset, top + (ph - h) / 2};
    const int places[9][2] = {{0, 0}, {1, 0}, {0, 1}, {1, 1}, {0, 2}, {1, 2}, {2, 0}, {2, 1}, {2, 2}};
    double x0 = xs[0], y0 = ys[0];
    std::size_t best = covered(x0, y0);
    for (int p = 1; p < 9 && best > 0; ++p) {
      const double cx = xs[places[p][0]], cy = ys[places[p][1]];
      const std::size_t n = covered(cx, cy);
      if (n < best) {
        best = n;
        x0 = cx;
        y0 = cy;
      }
    }
    cairo_rectangle(cr, crisp(x0), crisp(y0), std::round(w), std::round(h));
    cairo_set_source_rgba(cr, 1, 1, 1, 0.88);
    cairo_fill_preserve(cr);
    cairo_set_source_rgb(cr, 0.7, 0.7, 0.7);
    cairo_set_line_width(cr, 1);
    cairo_stroke(cr);
    for (std::size_t s = 0; s < names.size(); ++s) {
      const double yc = y0 + pad + row * s + fs * 0.6;
      const Rgb c = series_colour(s);
      cairo_set_source_rgb(cr, c.r, c.g, c.b);
      cairo_set_line_width(cr, options.line_width + 0.7);
      cairo_move_to(cr, x0 + pad, yc);
      cairo_line_to(cr, x0 + pad + swatch, yc);
      cairo_stroke(cr);
      canvas.text(names[s], x0 + pad + swatch + 6, yc, fs, black, 0, 0.5);
    }
  }
  canvas.write_png(png_path);
}

void plot_csv_log(const std::string& csv_path, const std::string& png_path, const std::vector<std::string>& names,
                  PlotOptions options, const std::string& x_column) {
  const CsvLog log = read_csv_log(csv_path);
  if (options.x_label == "step") options.x_label = x_column;
  write_line_plot(png_path, series_from_log(log, names, x_column), options);
}

}  // namespace wae
