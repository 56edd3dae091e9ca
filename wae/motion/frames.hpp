#pragma once
// Motion as a matrix: one frame a row (T × 99 raw Human3.6M values, or T × D normalized dims), in
// double, as the data pipeline, the skeleton and the metrics share it.

#include <Eigen/Core>

namespace wae {

using Frames = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

}  // namespace wae
