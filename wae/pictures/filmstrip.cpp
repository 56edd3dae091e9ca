#include "wae/pictures/filmstrip.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <tuple>
#include <utility>

#include <fmt/format.h>
#include <Eigen/Geometry>

namespace wae {

namespace {

constexpr long kMaxSide = 16384;  // px: Canvas's limit

const Eigen::Vector3d kUp(0, 1, 0);

// The view's image-right and toward-the-camera directions, for a body whose left is L.
struct Camera {
  Eigen::Vector3d right, nearer;
};

Camera camera_for(const Eigen::Vector3d& L, View view) {
  const Eigen::Vector3d F = L.cross(kUp);  // the body's front
  if (view == View::front) return {L, F};
  return {F, -L};
}

// The body's left direction on the floor: right hip → left hip, with y dropped; +x if the hips
// are level with each other in the floor plane (a degenerate pose).
Eigen::Vector3d left_direction(const Pose& pose, int left_hip, int right_hip) {
  Eigen::Vector3d L = (pose.row(left_hip) - pose.row(right_hip)).transpose();
  L.y() = 0;
  const double n = L.norm();
  return n > 1e-9 ? Eigen::Vector3d(L / n) : Eigen::Vector3d::UnitX();
}

int hip(Side side) {
  const auto& skeleton = h36m_skeleton();
  for (int j = 0; j < kNumJoints; ++j)
    if (skeleton[j].parent == 0 && skeleton[j].side == side) return j;
  throw std::logic_error("filmstrip: the skeleton has no hip on one side");
}

int joint_named(const std::string& name) {
  const auto& skeleton = h36m_skeleton();
  for (int j = 0; j < kNumJoints; ++j)
    if (skeleton[j].name == name) return j;
  throw std::logic_error("filmstrip: the skeleton has no joint " + name);
}

// One figure in view coordinates (mm), a joint a row: h across the image from the root, v up,
// d toward the camera.
using Projected = Eigen::Matrix<double, kNumJoints, 3, Eigen::RowMajor>;

void check_options(const FilmstripOptions& o) {
  const auto bad = [](const std::string& what) { throw std::invalid_argument("write_filmstrip: option " + what); };
  if (o.every < 1) bad(fmt::format("every = {}: must be ≥ 1", o.every));
  if (!(o.line_width > 0 && o.line_width <= 20)) bad(fmt::format("line_width = {}: must be in (0, 20]", o.line_width));
  if (!(o.font_size > 0 && o.font_size <= 200)) bad(fmt::format("font_size = {}: must be in (0, 200]", o.font_size));
  const double least = 2 * (o.line_width + 3) + 10;  // room for the strokes and a figure
  if (o.cell_width < least || o.cell_height < least)
    bad(fmt::format("cell_width × cell_height = {} × {}: each must be ≥ {} px at line_width {}", o.cell_width,
                    o.cell_height, least, o.line_width));
  if (o.margin < 0) bad(fmt::format("margin = {}: must be ≥ 0", o.margin));
}

}  // namespace

void write_filmstrip(const std::string& path, const std::vector<FilmstripRow>& rows, const FilmstripOptions& options) {
  check_options(options);
  if (rows.empty()) throw std::invalid_argument(fmt::format("write_filmstrip {}: no rows", path));
  for (std::size_t r = 0; r < rows.size(); ++r) {
    if (rows[r].poses.empty())
      throw std::invalid_argument(
          fmt::format("write_filmstrip {}: row {} ('{}') has no poses", path, r, rows[r].label));
    for (std::size_t t = 0; t < rows[r].poses.size(); ++t)
      for (int j = 0; j < kNumJoints; ++j)
        if (!rows[r].poses[t].row(j).allFinite())
          throw std::invalid_argument(
              fmt::format("write_filmstrip {}: row {} ('{}') frame {} joint {} ({}) is not finite", path, r,
                          rows[r].label, t, j, h36m_skeleton()[j].name));
  }

  // Project every figure that will be drawn, relative to its root.
  const int left_hip = hip(Side::left), right_hip = hip(Side::right), neck = joint_named("Neck");
  std::vector<std::vector<Projected>> figures(rows.size());
  for (std::size_t r = 0; r < rows.size(); ++r) {
    std::vector<Pose> rel;  // the drawn poses, root at the origin, turned upright if asked
    for (std::size_t t = 0; t < rows[r].poses.size(); t += options.every)
      rel.push_back(rows[r].poses[t].rowwise() - rows[r].poses[t].row(0));
    if (options.upright) {
      Eigen::Vector3d spine = Eigen::Vector3d::Zero();
      for (const Pose& p : rel) spine += p.row(neck).transpose().normalized();
      if (spine.norm() > 1e-9) {
        const Eigen::Matrix3d R = Eigen::Quaterniond::FromTwoVectors(spine, kUp).toRotationMatrix();
        for (Pose& p : rel) p = p * R.transpose();  // each row v becomes (R v)ᵀ
      }
    }
    for (const Pose& p : rel) {
      Eigen::Vector3d L = Eigen::Vector3d::UnitX();
      if (options.heading == Heading::first_frame) L = left_direction(rel.front(), left_hip, right_hip);
      if (options.heading == Heading::each_frame) L = left_direction(p, left_hip, right_hip);
      const Camera cam = camera_for(L, options.view);
      Projected fig;
      fig.col(0) = p * cam.right;
      fig.col(1) = p.col(1);
      fig.col(2) = p * cam.nearer;
      if (options.on_floor) fig.col(1).array() -= fig.col(1).minCoeff();
      figures[r].push_back(fig);
    }
  }

  // One scale for all: the widest row fits its cells' width, the tallest its height. A row's
  // range is centred in its cells, the same shift for all its figures, so a body whose feet
  // reach far forward (sitting) still uses the whole cell.
  double widest = 0, tallest = 0;
  std::vector<double> row_h_mid(rows.size()), row_v_mid(rows.size());
  for (std::size_t r = 0; r < rows.size(); ++r) {
    double h_lo = 0, h_hi = 0, v_lo = figures[r].front()(0, 1), v_hi = v_lo;
    for (const Projected& f : figures[r]) {
      h_lo = std::min(h_lo, f.col(0).minCoeff());
      h_hi = std::max(h_hi, f.col(0).maxCoeff());
      v_lo = std::min(v_lo, f.col(1).minCoeff());
      v_hi = std::max(v_hi, f.col(1).maxCoeff());
    }
    widest = std::max(widest, h_hi - h_lo);
    tallest = std::max(tallest, v_hi - v_lo);
    row_h_mid[r] = (h_lo + h_hi) / 2;
    row_v_mid[r] = (v_lo + v_hi) / 2;
  }
  const double pad = options.line_width + 3;
  double scale = std::numeric_limits<double>::infinity();  // px per mm
  if (widest > 0) scale = (options.cell_width - 2 * pad) / widest;
  if (tallest > 0) scale = std::min(scale, (options.cell_height - 2 * pad) / tallest);
  if (!std::isfinite(scale)) scale = 1;  // every figure collapsed to a point

  std::size_t columns = 0;
  bool labelled = false;
  for (std::size_t r = 0; r < rows.size(); ++r) {
    columns = std::max(columns, figures[r].size());
    labelled = labelled || !rows[r].label.empty();
  }
  double label_width = 0;
  if (labelled) {
    const Canvas ruler(1, 1);
    for (const FilmstripRow& row : rows)
      label_width = std::max(label_width, ruler.text_width(row.label, options.font_size));
    label_width = std::ceil(label_width) + 12;
  }
  const long width =
      2L * options.margin + static_cast<long>(label_width) + static_cast<long>(columns) * options.cell_width;
  const long height = 2L * options.margin + static_cast<long>(rows.size()) * options.cell_height;
  if (width > kMaxSide || height > kMaxSide)
    throw std::invalid_argument(
        fmt::format("write_filmstrip {}: the picture would be {} x {} px (more than 16384); "
                    "draw fewer frames (option every) or rows",
                    path, width, height));
  Canvas canvas(static_cast<int>(width), static_cast<int>(height));
  cairo_t* cr = canvas.cr();
  cairo_set_line_width(cr, options.line_width);
  cairo_set_line_cap(cr, CAIRO_LINE_CAP_ROUND);

  const auto& skeleton = h36m_skeleton();
  const std::vector<std::pair<int, int>> bones = h36m_bones();
  std::vector<std::tuple<double, bool, std::size_t>> order(bones.size());  // (depth, is centre, bone)
  for (std::size_t r = 0; r < rows.size(); ++r) {
    const double top = options.margin + static_cast<double>(r) * options.cell_height;
    if (!rows[r].label.empty())
      canvas.text(rows[r].label, options.margin, top + options.cell_height / 2.0, options.font_size, Rgb{0, 0, 0}, 0,
                  0.5);
    if (rows[r].boundary >= 0) {  // the first figure at or after the boundary, and every one after it
      const std::size_t first = std::size_t((rows[r].boundary + options.every - 1) / options.every);
      if (first < figures[r].size()) {
        const double left = options.margin + label_width + double(first) * options.cell_width;
        cairo_set_source_rgb(cr, 0.92, 0.92, 0.92);
        cairo_rectangle(cr, left, top, double(figures[r].size() - first) * options.cell_width, options.cell_height);
        cairo_fill(cr);
        cairo_set_source_rgb(cr, 0.45, 0.45, 0.45);
        cairo_move_to(cr, left, top + 4);
        cairo_line_to(cr, left, top + options.cell_height - 4);
        cairo_stroke(cr);
      }
    }
    for (std::size_t c = 0; c < figures[r].size(); ++c) {
      const Projected& hvd = figures[r][c];
      const double cx = options.margin + label_width + (c + 0.5) * options.cell_width;
      const double cy = top + options.cell_height / 2.0;
      const auto x = [&](int j) { return cx + (hvd(j, 0) - row_h_mid[r]) * scale; };
      const auto y = [&](int j) { return cy - (hvd(j, 1) - row_v_mid[r]) * scale; };
      // Farthest first; at equal depth the centre's bones last, because the shoulders' first
      // bones (Spine1 → LeftShoulder, Spine1 → RightShoulder) lie exactly on the neck's.
      for (std::size_t b = 0; b < bones.size(); ++b)
        order[b] = {hvd(bones[b].first, 2) + hvd(bones[b].second, 2), skeleton[bones[b].second].side == Side::centre,
                    b};
      std::sort(order.begin(), order.end());
      for (const auto& [depth, centre, b] : order) {
        const auto [parent, child] = bones[b];
        const Side side = skeleton[child].side;
        const Rgb colour = side == Side::left ? options.left : side == Side::right ? options.right : options.centre;
        cairo_set_source_rgb(cr, colour.r, colour.g, colour.b);
        cairo_move_to(cr, x(parent), y(parent));
        cairo_line_to(cr, x(child), y(child));
        cairo_stroke(cr);
      }
    }
  }
  canvas.check(path);
  canvas.write_png(path);
}

std::size_t filmstrip_max_rows(const FilmstripOptions& o) {
  if (o.cell_height < 1 || o.margin < 0)
    throw std::invalid_argument(
        fmt::format("filmstrip_max_rows: cell height {} and margin {} px", o.cell_height, o.margin));
  return std::size_t(std::max(0L, (kMaxSide - 2L * o.margin) / o.cell_height));
}

}  // namespace wae
