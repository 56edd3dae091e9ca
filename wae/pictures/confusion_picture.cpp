#include "wae/pictures/confusion_picture.hpp"

#include <algorithm>
#include <stdexcept>

#include <fmt/format.h>

#include "wae/pictures/canvas.hpp"

namespace wae {

void write_confusion_picture(const std::string& png_path, const Eigen::MatrixXi& counts,
                             const std::vector<std::string>& names, const std::string& title) {
  const int C = int(names.size());
  if (counts.rows() != C || counts.cols() != C || C == 0)
    throw std::invalid_argument(fmt::format("write_confusion_picture {}: counts [{}, {}] for {} names", png_path,
                                            counts.rows(), counts.cols(), C));
  if (counts.minCoeff() < 0)
    throw std::invalid_argument(fmt::format("write_confusion_picture {}: a count is negative", png_path));
  constexpr double kCell = 34, kFont = 11, kTop = 44;
  double label_width = 0;
  {
    const Canvas measure(1, 1);
    for (const std::string& n : names) label_width = std::max(label_width, measure.text_width(n, kFont));
  }
  const double left = label_width + 30, top = kTop + label_width + 10;
  Canvas canvas(int(left + C * kCell + 20), int(top + C * kCell + 30));
  cairo_t* cr = canvas.cr();
  const Rgb black{0, 0, 0};
  canvas.text(title, canvas.width() / 2.0, 12, 13, black, 0.5, 0.5);
  canvas.text("label given", left + C * kCell / 2, kTop - 8, kFont, black, 0.5, 0.5);
  canvas.text("true action", 10, top + C * kCell / 2, kFont, black, 0.5, 0.5, /*rotate_ccw=*/true);
  for (int i = 0; i < C; ++i) {
    canvas.text(names[i], left - 6, top + (i + 0.5) * kCell, kFont, black, 1, 0.5);
    canvas.text(names[i], left + (i + 0.5) * kCell, top - 6, kFont, black, 0, 0.5, /*rotate_ccw=*/true);
    const long row = counts.row(i).sum();
    for (int j = 0; j < C; ++j) {
      const double share = row > 0 ? double(counts(i, j)) / double(row) : 0;
      // white to (0.08, 0.24, 0.55) as the share grows
      cairo_set_source_rgb(cr, 1 - 0.92 * share, 1 - 0.76 * share, 1 - 0.45 * share);
      cairo_rectangle(cr, left + j * kCell, top + i * kCell, kCell, kCell);
      cairo_fill(cr);
      if (counts(i, j) > 0)  // a percentage; "<1" where a few clips round to none
        canvas.text(100 * share < 0.5 ? std::string("<1") : fmt::format("{:.0f}", 100 * share),
                    left + (j + 0.5) * kCell, top + (i + 0.5) * kCell, kFont, share > 0.5 ? Rgb{1, 1, 1} : black, 0.5,
                    0.5);
    }
  }
  cairo_set_source_rgb(cr, 0.5, 0.5, 0.5);
  cairo_set_line_width(cr, 1);
  cairo_rectangle(cr, left, top, C * kCell, C * kCell);
  cairo_stroke(cr);
  canvas.check(png_path);
  canvas.write_png(png_path);
}

}  // namespace wae
