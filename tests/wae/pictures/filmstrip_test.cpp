// Filmstrips: the PNG is read back and looked at cell by cell — its size, ink in every figure,
// which limb colour is where (views, heading, depth order), upright rows, feet on one floor, and
// one scale for all rows; then bad input, and real H3.6M walking when H36M_DIR is set.

#include <gtest/gtest.h>

#include "tests/temp_folder.hpp"

#include <unistd.h>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <Eigen/Geometry>

#include "tests/temporary_files.hpp"
#include "tests/wae/pictures/png_reader.hpp"
#include "wae/motion/h36m.hpp"
#include "wae/motion/pi.hpp"
#include "wae/motion/skeleton.hpp"
#include "wae/pictures/filmstrip.hpp"

// Under LeakSanitizer (MWAE_SANITIZE): fontconfig, which Cairo's toy font API loads, keeps its
// parsed configuration and font patterns for the life of the process (only FcFini frees them).
// Those are the only allocations let go; a leak of ours has no fontconfig frame and is reported.
extern "C" const char* __lsan_default_suppressions() { return "leak:libfontconfig.so\n"; }

namespace {

namespace fs = std::filesystem;
using wae::Pose;

class FilmstripTest : public TempFolder {
 protected:
  // Draws and reads back.
  RgbImage draw(const std::vector<wae::FilmstripRow>& rows, const wae::FilmstripOptions& opt,
                const std::string& name = "strip.png") const {
    wae::write_filmstrip(path(name), rows, opt);
    EXPECT_TRUE(temporary_files(path(name)).empty());
    return read_png(path(name));
  }
};

// The pixel rectangle of figure `column` in row `row` (no labels).
struct Cell {
  int x0, y0, x1, y1;
};
Cell cell(const wae::FilmstripOptions& o, int row, int column) {
  const int x0 = o.margin + column * o.cell_width, y0 = o.margin + row * o.cell_height;
  return {x0, y0, x0 + o.cell_width, y0 + o.cell_height};
}

const double kTol = 0.12;  // per channel: the line's core pixels, not its antialiased rim

std::size_t count(const RgbImage& im, wae::Rgb c, const Cell& k) {
  return im.count_near(c, kTol, k.x0, k.y0, k.x1, k.y1);
}

// The bounding box of the pixels of colour c (or of any ink, when c is null) inside k.
struct Box {
  int x0 = 1 << 30, y0 = 1 << 30, x1 = -1, y1 = -1;  // inclusive
  bool empty() const { return x1 < 0; }
  int width() const { return x1 - x0 + 1; }
  int height() const { return y1 - y0 + 1; }
};
Box box_of(const RgbImage& im, const Cell& k, const wae::Rgb* c = nullptr) {
  Box b;
  for (int y = k.y0; y < k.y1; ++y)
    for (int x = k.x0; x < k.x1; ++x) {
      const bool hit = c ? im.count_near(*c, kTol, x, y, x + 1, y + 1) == 1 : im.count_ink(x, y, x + 1, y + 1) == 1;
      if (!hit) continue;
      b.x0 = std::min(b.x0, x);
      b.y0 = std::min(b.y0, y);
      b.x1 = std::max(b.x1, x);
      b.y1 = std::max(b.y1, y);
    }
  return b;
}

// Mean column of the pixels of colour c inside k.
double mean_x(const RgbImage& im, wae::Rgb c, const Cell& k) {
  double sum = 0, n = 0;
  for (int y = k.y0; y < k.y1; ++y)
    for (int x = k.x0; x < k.x1; ++x)
      if (im.count_near(c, kTol, x, y, x + 1, y + 1) == 1) {
        sum += x;
        n += 1;
      }
  return n > 0 ? sum / n : std::nan("");
}

// A body standing straight, facing +z, its arms hanging at its sides: the zero frame (whose arms
// point straight up) with each shoulder turned out to the side and each arm turned down.
Pose standing_pose() {
  Eigen::RowVectorXd frame = Eigen::RowVectorXd::Zero(wae::kFrameDims);
  frame(wae::expmap_dim(16) + 2) = wae::kPi / 2;        // LeftShoulder: +y → +x
  frame(wae::expmap_dim(17) + 2) = wae::kPi / 2 - 0.2;  // LeftArm: then down, a little out
  frame(wae::expmap_dim(24) + 2) = -wae::kPi / 2;
  frame(wae::expmap_dim(25) + 2) = -(wae::kPi / 2 - 0.2);
  return wae::forward_kinematics(frame);
}

TEST(StandingPose, IsWhatTheTestsAssume) {
  const Pose p = standing_pose();
  EXPECT_GT(p(19, 0), 150);  // left hand at +x, below the neck
  EXPECT_LT(p(19, 1), p(13, 1) - 300);
  EXPECT_LT(p(27, 0), -150);
  EXPECT_GT(p(15, 1), p(22, 1) + 500);  // the head above the hands
}

// The pose turned by R about its root.
Pose turned(const Pose& p, const Eigen::Matrix3d& R) {
  Pose out;
  for (int j = 0; j < wae::kNumJoints; ++j) out.row(j) = (R * (p.row(j) - p.row(0)).transpose()).transpose() + p.row(0);
  return out;
}
Eigen::Matrix3d about(const Eigen::Vector3d& axis, double radians) {
  return Eigen::AngleAxisd(radians, axis.normalized()).toRotationMatrix();
}

TEST_F(FilmstripTest, SizeFollowsTheRowsAndTheLongestRow) {
  wae::FilmstripOptions opt;
  opt.every = 5;
  // 20 poses → figures at t = 0, 5, 10, 15; 12 → 0, 5, 10; 1 → 0.
  const std::vector<wae::FilmstripRow> rows = {{"", std::vector<Pose>(20, standing_pose())},
                                               {"", std::vector<Pose>(12, standing_pose())},
                                               {"", {standing_pose()}}};
  const RgbImage im = draw(rows, opt);
  EXPECT_EQ(im.width, 2 * opt.margin + 4 * opt.cell_width);
  EXPECT_EQ(im.height, 2 * opt.margin + 3 * opt.cell_height);
  const int figures[3] = {4, 3, 1};
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 4; ++c) {
      const Cell k = cell(opt, r, c);
      const std::size_t ink = im.count_ink(k.x0, k.y0, k.x1, k.y1);
      if (c < figures[r]) {
        EXPECT_GT(ink, 100u) << "row " << r << " figure " << c;
      } else {
        EXPECT_EQ(ink, 0u) << "row " << r << " cell " << c << " should be blank";
      }
    }
  // The margin is white all round.
  EXPECT_EQ(im.count_ink(0, 0, im.width, opt.margin), 0u);
  EXPECT_EQ(im.count_ink(0, 0, opt.margin, im.height), 0u);
}

// A row with a boundary: the figures from the boundary's frame on stand on a grey ground (a corner
// of their cells, away from the figure, is grey), the ones before it and the other rows on white.
TEST_F(FilmstripTest, ABoundaryPutsThePredictedFiguresOnGrey) {
  wae::FilmstripOptions opt;
  opt.every = 5;
  wae::FilmstripRow seen_then_predicted{"", std::vector<Pose>(20, standing_pose()), 8};  // figures 0, 5 | 10, 15
  const RgbImage im = draw({seen_then_predicted, {"", std::vector<Pose>(20, standing_pose())}}, opt);
  const wae::Rgb grey{0.92, 0.92, 0.92}, white{1, 1, 1};
  for (int c = 0; c < 4; ++c) {
    const Cell k = cell(opt, 0, c), other = cell(opt, 1, c);
    const Cell corner{k.x1 - 8, k.y0 + 1, k.x1 - 2, k.y0 + 7};  // 36 px away from the figure and the line
    // Grey and white are 0.08 apart: a tolerance of 0.03 tells them apart.
    EXPECT_EQ(im.count_near(c >= 2 ? grey : white, 0.03, corner.x0, corner.y0, corner.x1, corner.y1), 36u)
        << "figure " << c;
    EXPECT_EQ(im.count_near(white, 0.03, other.x1 - 8, other.y0 + 1, other.x1 - 2, other.y0 + 7), 36u)
        << "row 1, figure " << c;
  }
}

TEST_F(FilmstripTest, FrontViewShowsBothSidesInTheirColoursWithTheBodysLeftOnTheRight) {
  wae::FilmstripOptions opt;
  opt.view = wae::View::front;
  // The rest pose faces +z; the same body turned to face +x, −x and −z: each row is turned to the
  // camera by its first figure's hips (Heading::first_frame), so all four look the same.
  const Eigen::Vector3d up(0, 1, 0);
  std::vector<wae::FilmstripRow> rows;
  for (double yaw : {0.0, wae::kPi / 2, -wae::kPi / 2, wae::kPi})
    rows.push_back({"", {turned(standing_pose(), about(up, yaw))}});
  const RgbImage im = draw(rows, opt);
  for (int r = 0; r < 4; ++r) {
    const Cell k = cell(opt, r, 0);
    EXPECT_GT(count(im, opt.left, k), 40u) << "row " << r;
    EXPECT_GT(count(im, opt.right, k), 40u) << "row " << r;
    EXPECT_GT(count(im, opt.centre, k), 20u) << "row " << r;
    const double centre = (k.x0 + k.x1) / 2.0;
    EXPECT_GT(mean_x(im, opt.left, k), centre + 5) << "row " << r << ": the left leg belongs on the image's right";
    EXPECT_LT(mean_x(im, opt.right, k), centre - 5) << "row " << r;
  }

  // Heading::world does not turn the body: from +z, a body facing −z shows its back, its left
  // on the image's left.
  opt.heading = wae::Heading::world;
  const RgbImage back = draw({{"", {turned(standing_pose(), about(up, wae::kPi))}}}, opt, "back.png");
  const Cell k = cell(opt, 0, 0);
  EXPECT_LT(mean_x(back, opt.left, k), (k.x0 + k.x1) / 2.0 - 5);
  EXPECT_GT(mean_x(back, opt.right, k), (k.x0 + k.x1) / 2.0 + 5);
}

TEST_F(FilmstripTest, SideViewIsFromTheBodysRightFacingRightNearerBonesOnTop) {
  wae::FilmstripOptions opt;
  opt.view = wae::View::side;
  const RgbImage im = draw({{"", {standing_pose()}}}, opt);
  const Cell k = cell(opt, 0, 0);
  // The legs coincide from the side: the right one, nearer the camera, hides the left one.
  const Box figure = box_of(im, k);
  ASSERT_FALSE(figure.empty());
  const Cell legs{k.x0, figure.y1 - figure.height() / 3, k.x1, figure.y1 + 1};
  EXPECT_GT(count(im, opt.right, legs), 100u);
  EXPECT_EQ(count(im, opt.left, legs), 0u) << "the far leg shows through the near one";
  // The toes point forward: right of the (vertical) shins, so the body walks rightwards.
  const int feet_top = figure.y1 - 6;
  const int shin = static_cast<int>(std::lround(mean_x(im, opt.right, {k.x0, feet_top - 30, k.x1, feet_top - 10})));
  EXPECT_GT(im.count_ink(shin + 3, feet_top, k.x1, figure.y1 + 1), 20u);
  EXPECT_EQ(im.count_ink(k.x0, feet_top, shin - 3, figure.y1 + 1), 0u);
}

TEST_F(FilmstripTest, UprightTurnsALeaningRowUpright) {
  // The standing body leant to its side by 30° (about its front–back axis), seen from the front.
  const Pose leaning = turned(standing_pose(), about(Eigen::Vector3d::UnitZ(), wae::kPi / 6));
  wae::FilmstripOptions opt;
  opt.view = wae::View::front;
  opt.cell_width = 160;  // wide enough that the height sets the scale
  const Cell k = cell(opt, 0, 0);
  opt.upright = true;
  const RgbImage straight = draw({{"", {leaning, leaning}}}, opt, "straight.png");
  const Box spine = box_of(straight, k, &opt.centre);
  ASSERT_FALSE(spine.empty());
  EXPECT_LE(spine.width(), 2 * opt.line_width + 2) << "the spine should be a vertical line";
  EXPECT_GT(spine.height(), 40);
  opt.upright = false;
  const RgbImage leant = draw({{"", {leaning, leaning}}}, opt, "leant.png");
  EXPECT_GT(box_of(leant, k, &opt.centre).width(), 15) << "without upright the lean stays";
}

TEST_F(FilmstripTest, OnFloorStandsEveryFigureOnTheRowsFloor) {
  // Standing, and with both knees bent by 1 rad (joints 2 and 7, about x): a shorter figure.
  Eigen::RowVectorXd frame = Eigen::RowVectorXd::Zero(wae::kFrameDims);
  frame(wae::expmap_dim(16) + 2) = wae::kPi / 2;
  frame(wae::expmap_dim(17) + 2) = wae::kPi / 2 - 0.2;
  frame(wae::expmap_dim(24) + 2) = -wae::kPi / 2;
  frame(wae::expmap_dim(25) + 2) = -(wae::kPi / 2 - 0.2);
  const Pose standing = wae::forward_kinematics(frame);
  EXPECT_TRUE(standing.isApprox(standing_pose()));
  frame(wae::expmap_dim(2)) = 1.0;
  frame(wae::expmap_dim(7)) = 1.0;
  const Pose crouching = wae::forward_kinematics(frame);
  wae::FilmstripOptions opt;
  opt.every = 1;
  opt.view = wae::View::front;
  const std::vector<wae::FilmstripRow> rows = {{"", {standing, crouching}}};
  opt.on_floor = true;
  const RgbImage floor = draw(rows, opt, "floor.png");
  const Box a = box_of(floor, cell(opt, 0, 0)), b = box_of(floor, cell(opt, 0, 1));
  EXPECT_NEAR(a.y1, b.y1, 1) << "both figures' feet on one line";
  EXPECT_GT(b.y0 - a.y0, 5) << "the crouching figure is shorter";
  opt.on_floor = false;
  const RgbImage root = draw(rows, opt, "root.png");
  const Box c = box_of(root, cell(opt, 0, 0)), d = box_of(root, cell(opt, 0, 1));
  EXPECT_NEAR(c.y0, d.y0, 1) << "roots at one height: the heads level";
  EXPECT_LT(d.y1, c.y1 - 5) << "the crouching figure's feet above the standing one's";
}

TEST_F(FilmstripTest, OneScaleForEveryRow) {
  // The same body at full and half size: the half-size figure is drawn half as tall.
  Pose half = standing_pose();
  half *= 0.5;
  wae::FilmstripOptions opt;
  opt.view = wae::View::front;
  const RgbImage im = draw({{"", {standing_pose()}}, {"", {half}}}, opt);
  const Box big = box_of(im, cell(opt, 0, 0)), small = box_of(im, cell(opt, 1, 0));
  ASSERT_FALSE(big.empty());
  ASSERT_FALSE(small.empty());
  EXPECT_GT(big.height(), opt.cell_height / 2) << "the tallest row fills its cell";
  // Lines add line_width to both boxes: compare the spans of the joints' centres.
  const double lw = opt.line_width;
  EXPECT_NEAR((small.height() - lw) / (big.height() - lw), 0.5, 0.03);
  EXPECT_NEAR((small.width() - lw) / (big.width() - lw), 0.5, 0.05);
}

TEST_F(FilmstripTest, LabelsGetAColumnOfTheirOwn) {
  wae::FilmstripOptions opt;
  const std::vector<wae::FilmstripRow> plain = {{"", {standing_pose()}}, {"", {standing_pose()}}};
  const std::vector<wae::FilmstripRow> labelled = {{"real", {standing_pose()}}, {"sampled", {standing_pose()}}};
  const RgbImage a = draw(plain, opt, "plain.png"), b = draw(labelled, opt, "labelled.png");
  const int label_column = b.width - a.width;
  EXPECT_GT(label_column, 30) << "room for 'sampled'";
  EXPECT_EQ(b.height, a.height);
  for (int r = 0; r < 2; ++r) {
    const int y0 = opt.margin + r * opt.cell_height;
    EXPECT_GT(b.count_ink(opt.margin, y0, opt.margin + label_column, y0 + opt.cell_height), 30u) << "row " << r;
  }
}

TEST_F(FilmstripTest, BadInputIsAnErrorThatSaysWhat) {
  const auto message = [&](const std::vector<wae::FilmstripRow>& rows, const wae::FilmstripOptions& opt,
                           const std::string& png) -> std::string {
    try {
      wae::write_filmstrip(png, rows, opt);
    } catch (const std::exception& e) {
      return e.what();
    }
    return "no error";
  };
  const wae::FilmstripOptions opt;
  const std::string png = path("bad.png");
  EXPECT_NE(message({}, opt, png).find("no rows"), std::string::npos);
  EXPECT_NE(message({{"a", {standing_pose()}}, {"b", {}}}, opt, png).find("row 1 ('b') has no poses"),
            std::string::npos);
  Pose broken = standing_pose();
  broken(5, 1) = std::nan("");
  const std::string nan =
      message({{"a", {standing_pose()}}, {"b", {standing_pose(), standing_pose(), broken}}}, opt, png);
  EXPECT_NE(nan.find("row 1 ('b') frame 2 joint 5"), std::string::npos) << nan;
  wae::FilmstripOptions zero = opt;
  zero.every = 0;
  EXPECT_NE(message({{"a", {standing_pose()}}}, zero, png).find("option every"), std::string::npos);
  wae::FilmstripOptions tiny = opt;
  tiny.cell_width = 12;
  EXPECT_NE(message({{"a", {standing_pose()}}}, tiny, png).find("cell_width"), std::string::npos);
  EXPECT_FALSE(fs::exists(png));

  const std::string nowhere = path("no/such/folder/strip.png");
  EXPECT_NE(message({{"a", {standing_pose()}}}, opt, nowhere).find(nowhere), std::string::npos);
  EXPECT_TRUE(temporary_files(nowhere).empty());
}

// Real walking: 2 s of S1 at 25 Hz, every 5th frame, from the front and the side.
TEST_F(FilmstripTest, RealWalkingStandsUprightWithBothSidesInEveryFigure) {
  const char* dir = std::getenv("H36M_DIR");
  if (!dir) GTEST_SKIP() << "H36M_DIR is not set";
  const wae::Frames all = wae::read_expmap_file(wae::h36m_dataset_dir(dir) + "/S1/walking_1.txt");
  ASSERT_GE(all.rows(), 300);
  wae::Frames clip(50, wae::kFrameDims);
  for (int t = 0; t < 50; ++t) clip.row(t) = all.row(200 + 2 * t);
  const std::vector<wae::FilmstripRow> rows = {{"", wae::forward_kinematics_sequence(clip)}};
  for (const wae::View view : {wae::View::front, wae::View::side}) {
    wae::FilmstripOptions opt;
    opt.view = view;
    const RgbImage im = draw(rows, opt, view == wae::View::front ? "front.png" : "side.png");
    ASSERT_EQ(im.width, 2 * opt.margin + 10 * opt.cell_width);
    int floor = -1;
    for (int c = 0; c < 10; ++c) {
      const Cell k = cell(opt, 0, c);
      EXPECT_GT(count(im, opt.left, k), 40u) << "figure " << c;
      EXPECT_GT(count(im, opt.right, k), 40u) << "figure " << c;
      const Box b = box_of(im, k);
      ASSERT_FALSE(b.empty());
      EXPECT_GT(b.height(), 1.5 * b.width()) << "figure " << c << " should stand, not lie";
      // The head is on top: the top rows of the figure hold the centre colour, not a limb's.
      const Cell head{k.x0, b.y0, k.x1, b.y0 + 6};
      EXPECT_GT(count(im, opt.centre, head), 3u) << "figure " << c;
      EXPECT_EQ(count(im, opt.left, head) + count(im, opt.right, head), 0u) << "figure " << c;
      if (floor < 0) floor = b.y1;
      EXPECT_NEAR(b.y1, floor, 1) << "figure " << c << " off the floor";
    }
  }
}

}  // namespace
