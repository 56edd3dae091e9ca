#pragma once
// A confusion matrix as a PNG: one row a true class, one column a label given, each cell shaded by
// the share of its row's clips (white 0, dark blue 1) and printed as a percentage.

#include <string>
#include <vector>

#include <Eigen/Core>

namespace wae {

// counts [C, C] of whole numbers ≥ 0, names C of them; throws naming the path when they disagree
// or a count is negative, and as Canvas::write_png.
void write_confusion_picture(const std::string& png_path, const Eigen::MatrixXi& counts,
                             const std::vector<std::string>& names, const std::string& title);

}  // namespace wae
