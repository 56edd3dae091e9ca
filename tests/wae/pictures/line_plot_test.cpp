// Line plots: tick choice, and PNGs that show what they should (read back and looked at pixel by
// pixel).

#include <gtest/gtest.h>

#include "tests/temp_folder.hpp"

#include <unistd.h>
#include <cmath>
#include <filesystem>
#include <limits>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "tests/temporary_files.hpp"
#include "tests/wae/pictures/png_reader.hpp"
#include "wae/pictures/axis_ticks.hpp"
#include "wae/pictures/line_plot.hpp"

// Under LeakSanitizer (MWAE_SANITIZE): fontconfig, which Cairo's toy font API loads, keeps its
// parsed configuration and font patterns for the life of the process (only FcFini frees them).
// Those are the only allocations let go; a leak of ours has no fontconfig frame and is reported.
extern "C" const char* __lsan_default_suppressions() { return "leak:libfontconfig.so\n"; }

namespace {

namespace fs = std::filesystem;
const double kNaN = std::numeric_limits<double>::quiet_NaN();

// A fresh folder per test, removed at the end.
class LinePlotTest : public TempFolder {};

bool contains(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

// Ticks: inside the range, evenly spaced by 1, 2 or 5 × 10^k, between 3 and 11 of them.
TEST(AxisTicks, LinearTicksAreNiceAndInside) {
  for (const auto& [lo, hi] : std::vector<std::pair<double, double>>{
           {0, 1}, {-0.3, 0.7}, {0, 5000}, {1.2e-4, 3.7e-4}, {-1e7, 3e7}, {0.97, 1.03}, {3, 4}}) {
    const auto t = wae::axis_ticks(lo, hi, false);
    ASSERT_GE(t.size(), 3u) << lo << ".." << hi;
    EXPECT_LE(t.size(), 11u) << lo << ".." << hi;
    const double step = t[1] - t[0];
    const double mantissa = step / std::pow(10.0, std::floor(std::log10(step) + 1e-9));
    EXPECT_TRUE(std::abs(mantissa - 1) < 1e-6 || std::abs(mantissa - 2) < 1e-6 || std::abs(mantissa - 5) < 1e-6)
        << "step " << step;
    for (std::size_t i = 0; i < t.size(); ++i) {
      EXPECT_GE(t[i], lo - 1e-9 * step);
      EXPECT_LE(t[i], hi + 1e-9 * step);
      EXPECT_NEAR(std::remainder(t[i], step), 0, 1e-6 * step);
      if (i > 0) {
        EXPECT_NEAR(t[i] - t[i - 1], step, 1e-6 * step);
      }
    }
  }
}

TEST(AxisTicks, LogTicksArePowersOfTenOrOneTwoFive) {
  EXPECT_EQ(wae::axis_ticks(5e-4, 2, true), (std::vector<double>{1e-3, 1e-2, 1e-1, 1}));
  // Sixteen decades: every second one, at most eight labels.
  const auto wide = wae::axis_ticks(1e-12, 1e3, true);
  EXPECT_LE(wide.size(), 8u);
  EXPECT_GE(wide.size(), 4u);
  for (double t : wide) EXPECT_NEAR(std::log10(t), std::round(std::log10(t)), 1e-9);
  // Less than a decade: 1, 2, 5 × 10^k.
  const auto narrow = wae::axis_ticks(0.15, 0.9, true);
  ASSERT_EQ(narrow.size(), 2u);
  EXPECT_DOUBLE_EQ(narrow[0], 0.2);
  EXPECT_DOUBLE_EQ(narrow[1], 0.5);
  // Fewer than two of those: linear ticks.
  EXPECT_EQ(wae::axis_ticks(0.3, 0.9, true), wae::axis_ticks(0.3, 0.9, false));
  EXPECT_THROW(wae::axis_ticks(0, 1, true), std::invalid_argument);
  EXPECT_THROW(wae::axis_ticks(2, 1, false), std::invalid_argument);
}

// The columns [x0, x1) that hold a pixel of `colour` in rows [y0, y1).
std::vector<bool> columns_with(const RgbImage& im, wae::Rgb colour, int y0, int y1) {
  std::vector<bool> has(im.width);
  for (int x = 0; x < im.width; ++x) has[x] = im.count_near(colour, 0.12, x, y0, x + 1, y1) > 0;
  return has;
}

TEST_F(LinePlotTest, PngHasTheSizeAndShowsEachSeriesWhereItsDataIs) {
  // Series 0 rises from bottom left to top right, series 1 falls: each must have ink in both of
  // its own quadrants. The legend sits in a corner where neither line runs.
  wae::Series up{"up", {}, {}}, down{"down", {}, {}};
  for (int i = 0; i <= 100; ++i) {
    up.x.push_back(i);
    up.y.push_back(i);
    down.x.push_back(i);
    down.y.push_back(100 - i * 0.5);
  }
  wae::PlotOptions opt;
  opt.width = 640;
  opt.height = 420;
  opt.title = "title";
  opt.y_label = "loss";
  const std::string png = path("plot.png");
  wae::write_line_plot(png, {up, down}, opt);
  EXPECT_TRUE(temporary_files(png).empty());
  const RgbImage im = read_png(png);
  ASSERT_EQ(im.width, 640);
  ASSERT_EQ(im.height, 420);
  const int w = im.width, h = im.height;
  const wae::Rgb c0 = wae::series_colour(0), c1 = wae::series_colour(1);
  // "up": bottom left and top right; "down": top left (high) and right middle (y = 50).
  EXPECT_GT(im.count_near(c0, 0.12, w / 8, h / 2, w / 2, h), 100u);
  EXPECT_GT(im.count_near(c0, 0.12, w / 2, 0, w, h / 2), 100u);
  EXPECT_GT(im.count_near(c1, 0.12, w / 8, 0, w / 2, h / 2), 100u);
  EXPECT_GT(im.count_near(c1, 0.12, w / 2, h / 4, w, 3 * h / 4), 100u);
  // Text and axes: ink in the left margin (tick numbers), the bottom margin and the title band.
  EXPECT_GT(im.count_ink(0, h / 4, 40, 3 * h / 4), 50u);
  EXPECT_GT(im.count_ink(w / 4, h - 40, 3 * w / 4, h), 50u);
  EXPECT_GT(im.count_ink(w / 3, 0, 2 * w / 3, 30), 20u);
}

TEST_F(LinePlotTest, MissingValuesAreSkippedOrBreakTheLine) {
  // A flat line at mid height with x = 30..70 missing: joined by default, a gap when asked.
  wae::Series s{"flat", {}, {}};
  for (int i = 0; i <= 100; ++i) {
    s.x.push_back(i);
    s.y.push_back(i > 30 && i < 70 ? kNaN : 1.0);
  }
  s.y[100] = 0.0;  // a drop at the end, so that the y range is not a single value
  const wae::Rgb c = wae::series_colour(0);
  for (const bool breaks : {false, true}) {
    wae::PlotOptions opt;
    opt.break_at_missing = breaks;
    const std::string png = path(breaks ? "broken.png" : "joined.png");
    wae::write_line_plot(png, {s}, opt);
    const RgbImage im = read_png(png);
    // The line runs in the top half (y = 1 near the top of the range); the legend is clear of it.
    const std::vector<bool> has = columns_with(im, c, 0, im.height / 3);
    int first = -1, last = -1, longest_gap = 0, gap = 0;
    for (int x = 0; x < im.width; ++x) {
      if (!has[x]) {
        ++gap;
        continue;
      }
      if (first >= 0) longest_gap = std::max(longest_gap, gap);
      if (first < 0) first = x;
      last = x;
      gap = 0;
    }
    ASSERT_GE(first, 0);
    EXPECT_GT(last - first, im.width / 2);
    if (breaks) {
      EXPECT_GT(longest_gap, im.width / 4) << "the missing stretch should be blank";
    } else {
      EXPECT_LE(longest_gap, 2) << "the line should join across the missing stretch";
    }
  }
}

TEST_F(LinePlotTest, LogScaleDrawsPositiveValuesAndRejectsNothingToDraw) {
  wae::Series mmd{"mmd", {0, 1, 2, 3, 4}, {0.5, -0.01, 0.05, 0.0, 0.005}};
  wae::PlotOptions opt;
  opt.log_y = true;
  const std::string png = path("log.png");
  wae::write_line_plot(png, {mmd}, opt);
  const RgbImage im = read_png(png);
  EXPECT_GT(im.count_near(wae::series_colour(0), 0.12, 0, 0, im.width, im.height), 200u);

  wae::Series negative{"neg", {0, 1}, {-1, 0}};
  EXPECT_THROW(wae::write_line_plot(path("neg.png"), {negative}, opt), std::invalid_argument);
  EXPECT_FALSE(fs::exists(path("neg.png")));
}

TEST_F(LinePlotTest, BadSeriesAreErrorsNamingTheSeries) {
  const auto message = [&](const std::vector<wae::Series>& s) -> std::string {
    try {
      wae::write_line_plot(path("bad.png"), s);
    } catch (const std::invalid_argument& e) {
      return e.what();
    }
    return "no error";
  };
  EXPECT_TRUE(contains(message({{"loss", {0, 1}, {1}}}), "series 'loss' has 2 x values but 1 y values"));
  EXPECT_TRUE(contains(message({{"loss", {0, kNaN}, {1, 2}}}), "series 'loss' x[1]"));
  EXPECT_TRUE(contains(message({{"loss", {0, 1}, {1, std::numeric_limits<double>::infinity()}}}),
                       "series 'loss' y[1] = inf is infinite"));
  EXPECT_TRUE(contains(message({{"loss", {0, 1}, {kNaN, kNaN}}}), "nothing to draw"));
  EXPECT_TRUE(contains(message({}), "nothing to draw"));
}

TEST_F(LinePlotTest, WritingIntoAMissingFolderThrowsNamingThePathAndLeavesNothing) {
  const std::string png = path("no/such/folder/plot.png");
  try {
    wae::write_line_plot(png, {{"loss", {0, 1}, {1, 2}}});
    ADD_FAILURE() << "no error";
  } catch (const std::runtime_error& e) {
    EXPECT_TRUE(contains(e.what(), png)) << e.what();
  }
  EXPECT_TRUE(temporary_files(png).empty());
  EXPECT_THROW(read_png(png), std::runtime_error);
}

TEST_F(LinePlotTest, DefaultSizeAndAMetricLoggedEveryFifthStepIsStillALine) {
  // As the training curves: a loss at every step, a validation metric at every fifth (NaN between).
  wae::Series loss{"loss", {}, {}}, val{"val", {}, {}};
  for (int i = 0; i < 50; ++i) {
    loss.x.push_back(i * 10);
    loss.y.push_back(2.0 / (i + 1));
    val.x.push_back(i * 10);
    val.y.push_back(i % 5 == 0 ? 0.1 + 0.01 * i : kNaN);
  }
  const std::string png = path("curves.png");
  wae::write_line_plot(png, {loss, val});
  const RgbImage im = read_png(png);
  EXPECT_EQ(im.width, wae::PlotOptions{}.width);
  EXPECT_EQ(im.height, wae::PlotOptions{}.height);
  EXPECT_GT(im.count_near(wae::series_colour(0), 0.12, 0, 0, im.width, im.height), 200u);
  EXPECT_GT(im.count_near(wae::series_colour(1), 0.12, 0, 0, im.width, im.height), 200u);
}

}  // namespace
