// The canvas: its size limits, text placed by its anchors, and PNGs written atomically that read
// back pixel for pixel.

#include <gtest/gtest.h>

#include "tests/temp_folder.hpp"

#include <unistd.h>
#include <algorithm>
#include <filesystem>
#include <stdexcept>
#include <string>

#include <fmt/format.h>

#include "tests/temporary_files.hpp"
#include "tests/wae/pictures/png_reader.hpp"
#include "wae/pictures/canvas.hpp"

// Under LeakSanitizer (MWAE_SANITIZE): fontconfig, loaded by Cairo's toy font API, keeps its
// configuration for the life of the process; see line_plot_test.cpp.
extern "C" const char* __lsan_default_suppressions() { return "leak:libfontconfig.so\n"; }

namespace {

namespace fs = std::filesystem;

class CanvasTest : public TempFolder {};

// The ink's bounding box, as [x0, x1) × [y0, y1).
struct Box {
  int x0, y0, x1, y1;
};
Box ink_box(const RgbImage& im) {
  Box b{im.width, im.height, -1, -1};
  for (int y = 0; y < im.height; ++y)
    for (int x = 0; x < im.width; ++x)
      if (im.count_ink(x, y, x + 1, y + 1) == 1) {
        b = Box{std::min(b.x0, x), std::min(b.y0, y), std::max(b.x1, x + 1), std::max(b.y1, y + 1)};
      }
  return b;
}

TEST(Canvas, RefusesSizesOutsideTheLimits) {
  EXPECT_THROW(wae::Canvas(0, 10), std::invalid_argument);
  EXPECT_THROW(wae::Canvas(10, -1), std::invalid_argument);
  EXPECT_THROW(wae::Canvas(16385, 10), std::invalid_argument);
  const wae::Canvas fine(16384, 1);
  EXPECT_EQ(fine.width(), 16384);
}

TEST_F(CanvasTest, WritesAWhitePictureWithWhatWasDrawnExactly) {
  const wae::Canvas canvas(40, 30);
  cairo_set_source_rgb(canvas.cr(), 1, 0, 0);
  cairo_rectangle(canvas.cr(), 10, 5, 20, 10);  // on pixel edges: no antialiasing
  cairo_fill(canvas.cr());
  const std::string png = path("rect.png");
  canvas.write_png(png);
  EXPECT_TRUE(temporary_files(png).empty());
  const RgbImage im = read_png(png);
  ASSERT_EQ(im.width, 40);
  ASSERT_EQ(im.height, 30);
  EXPECT_EQ(im.count_near(wae::Rgb{1, 0, 0}, 0, 10, 5, 30, 15), 200u);
  EXPECT_EQ(im.count_ink(0, 0, 40, 30), 200u);  // the rest stays white
}

TEST_F(CanvasTest, TextLandsOnItsAnchor) {
  // Centred on (100, 50): the ink's box is centred there (within the font's uneven ascent and
  // descent); anchored at its left, it starts at x = 100.
  const wae::Canvas centred(200, 100);
  centred.text("Hello", 100, 50, 20, wae::Rgb{0, 0, 0}, 0.5, 0.5);
  centred.write_png(path("centred.png"));
  const Box c = ink_box(read_png(path("centred.png")));
  EXPECT_NEAR((c.x0 + c.x1) / 2.0, 100, 2);
  EXPECT_NEAR((c.y0 + c.y1) / 2.0, 50, 4);
  EXPECT_NEAR(c.x1 - c.x0, centred.text_width("Hello", 20), 4);

  const wae::Canvas left(200, 100);
  left.text("Hello", 100, 50, 20, wae::Rgb{0, 0, 0}, 0, 0.5);
  left.write_png(path("left.png"));
  EXPECT_NEAR(ink_box(read_png(path("left.png"))).x0, 100, 1);

  // Turned a quarter anticlockwise, the text runs up: taller than wide.
  const wae::Canvas turned(100, 200);
  turned.text("Hello", 50, 100, 20, wae::Rgb{0, 0, 0}, 0.5, 0.5, true);
  turned.write_png(path("turned.png"));
  const Box t = ink_box(read_png(path("turned.png")));
  EXPECT_GT(t.y1 - t.y0, 2 * (t.x1 - t.x0));
  EXPECT_NEAR((t.y0 + t.y1) / 2.0, 100, 2);
}

TEST_F(CanvasTest, WritingIntoAMissingFolderThrowsNamingThePathAndLeavesNothing) {
  const wae::Canvas canvas(10, 10);
  const std::string png = path("no/such/folder/x.png");
  try {
    canvas.write_png(png);
    ADD_FAILURE() << "no error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(png), std::string::npos) << e.what();
  }
  EXPECT_TRUE(temporary_files(png).empty());
}

}  // namespace
