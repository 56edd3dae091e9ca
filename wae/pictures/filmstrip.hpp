#pragma once
// Filmstrips of motion as PNG (the seed paper's Fig. 3): one row per motion, in each row a stick
// figure of the H3.6M skeleton at every k-th frame, side by side.
//
// Worked example: two 50-frame clips (T × 99 exp-map frames), every 5th frame, seen from the side:
//   std::vector<wae::FilmstripRow> rows = {
//       {"real", wae::forward_kinematics_sequence(real)},
//       {"sampled", wae::forward_kinematics_sequence(sampled)}};
//   wae::FilmstripOptions opt;
//   opt.every = 5;  opt.view = wae::View::side;
//   wae::write_filmstrip("walking.png", rows, opt);   // 2 rows × 10 figures
//
// The picture: left limbs in one colour, right limbs in another, the spine and head in a third
// (wae::Side of skeleton.hpp); a white background; one scale (px per mm) for every figure of
// every row, so sizes compare across rows; the label of each row, if any, at its left; where a row
// has a boundary (what was seen, then what was predicted), its predicted figures on a grey ground.
//
// Geometry. Poses are in mm, y up (H3.6M's frame, skeleton.hpp). Each figure is drawn relative to
// its root (the body does not travel across the strip), and each row's figures are shifted
// together to centre the row's extent in its cells. A figure's heading is its "left"
// direction L: the right hip → left hip line, projected on the floor (xz) plane; its front is
// F = L × up (the body in its rest pose faces +z with L = +x). The views are orthographic:
//   front: the camera faces the body, image right = L, nearer = F (the body's left on the right);
//   side:  the camera at the body's right, image right = F (the body walks rightwards), nearer = −L.
// Nearer bones are drawn over farther ones.
// Upright: the data's root rotations are per-frame increments (docs/data.md §4), so FK leaves the
// body leaning as its pelvis tilts (S1 walking: the neck up to 25° off vertical). With `upright`,
// each row is turned, the same for all its figures, so that their mean hips → neck direction is
// vertical; the lean of one figure against another stays.
// Floor: with `on_floor`, each figure is raised or lowered so that its lowest joint is on its
// row's floor line (a walk keeps its feet on the ground); without, its root is at a fixed height.
//
// Image size: width  = 2·margin + label column + (figures in the longest row) · cell_width,
//             height = 2·margin + rows · cell_height,
// the label column being 0 px when no row has a label.

#include <cstddef>
#include <string>
#include <vector>

#include "wae/motion/skeleton.hpp"
#include "wae/pictures/canvas.hpp"

namespace wae {

enum class View { front, side };

// Which way each figure is turned before it is projected.
enum class Heading {
  world,        // as it is: L = +x, whatever the body's own heading
  first_frame,  // each row turned so that its first figure's L is the view's L; turns within the
                // row stay visible (a walk that curves)
  each_frame,   // each figure turned on its own
};

struct FilmstripRow {
  std::string label;        // may be empty
  std::vector<Pose> poses;  // T ≥ 1 poses; figures are drawn at t = 0, every, 2·every, ... < T
  int boundary = -1;        // ≥ 0: the figures of frames ≥ this one (a prediction) are on a grey
                            // ground, a line before the first of them; < 0: none
};

struct FilmstripOptions {
  int every = 5;  // k: draw every k-th frame (k ≥ 1)
  View view = View::side;
  Heading heading = Heading::first_frame;
  bool upright = true;
  bool on_floor = true;
  int cell_width = 80, cell_height = 170;  // px per figure
  int margin = 10;                         // px around everything
  double line_width = 2.5;                 // px
  double font_size = 14;                   // px, labels
  Rgb left{0.16, 0.45, 0.85};              // left limbs: blue
  Rgb right{0.86, 0.20, 0.17};             // right limbs: red
  Rgb centre{0.20, 0.20, 0.20};            // hips, spine, neck, head: near black
};

// The most rows a picture of these options holds (a picture is at most 16384 px a side).
std::size_t filmstrip_max_rows(const FilmstripOptions& options);

// Draws the rows and writes the PNG atomically to `path`. Throws std::invalid_argument on no
// rows, an empty row, a non-finite position (naming row, frame and joint), or bad options
// (naming the option); std::runtime_error naming the path when drawing or writing fails.
void write_filmstrip(const std::string& path, const std::vector<FilmstripRow>& rows,
                     const FilmstripOptions& options = {});

}  // namespace wae
