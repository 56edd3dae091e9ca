#pragma once
// Tensor<T>: the dense 2-D matrix every op reads and writes.
//
// Shapes: rows are the batch (B) or another enumerated axis, columns the features.
// Row-major, because a batch row is what the products and the per-frame slices touch.
// T is float (training), double (checks) or ceres::Jet<double, N> (verification).

#include <Eigen/Core>
#include <string>

#include <fmt/format.h>

namespace ad {

using Index = Eigen::Index;

template <typename T>
using Tensor = Eigen::Matrix<T, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

inline std::string shape_str(Index rows, Index cols) { return fmt::format("[{}, {}]", rows, cols); }

template <typename T>
std::string shape_str(const Tensor<T>& t) {
  return shape_str(t.rows(), t.cols());
}

}  // namespace ad
