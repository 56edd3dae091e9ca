// The confusion matrix picture: each cell shaded by its row's share, and bad input refused.

#include <gtest/gtest.h>

#include <filesystem>
#include <stdexcept>

#include "tests/temp_folder.hpp"
#include "tests/wae/pictures/png_reader.hpp"
#include "wae/pictures/confusion_picture.hpp"

// Under LeakSanitizer (MWAE_SANITIZE): fontconfig keeps its configuration; see line_plot_test.cpp.
extern "C" const char* __lsan_default_suppressions() { return "leak:libfontconfig.so\n"; }

namespace {

class ConfusionPicture : public TempFolder {};

// The shade of a share s, as confusion_picture.cpp draws it.
wae::Rgb shade(double s) { return {1 - 0.92 * s, 1 - 0.76 * s, 1 - 0.45 * s}; }

TEST_F(ConfusionPicture, ShadesEachCellByItsRowsShare) {
  Eigen::MatrixXi counts(2, 2);
  counts << 3, 1, 0, 4;  // shares 0.75, 0.25 / 0, 1
  const std::string png = path("confusion.png");
  wae::write_confusion_picture(png, counts, {"walking", "sitting"}, "test");
  const RgbImage im = read_png(png);
  // A cell is 34 × 34 px; the printed percentage covers some of it.
  for (double s : {0.75, 0.25, 1.0}) EXPECT_GT(im.count_near(shade(s), 0.01, 0, 0, im.width, im.height), 700u) << s;
  EXPECT_LT(im.count_near(shade(0.5), 0.01, 0, 0, im.width, im.height), 50u);  // no cell is half
}

TEST_F(ConfusionPicture, RefusesCountsThatDoNotFitTheNames) {
  const std::string png = path("bad.png");
  EXPECT_THROW(wae::write_confusion_picture(png, Eigen::MatrixXi::Zero(2, 3), {"a", "b"}, ""), std::invalid_argument);
  Eigen::MatrixXi negative = Eigen::MatrixXi::Zero(2, 2);
  negative(0, 1) = -1;
  EXPECT_THROW(wae::write_confusion_picture(png, negative, {"a", "b"}, ""), std::invalid_argument);
  EXPECT_FALSE(std::filesystem::exists(png));
}

}  // namespace
