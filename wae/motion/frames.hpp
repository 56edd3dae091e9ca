#pragma once
// Motion as a matrix: one frame a row (T × 99 raw Human3.6M values, or T × D normalized dims), in
// double, as the data pipeline, the skeleton and the metrics share it.

#include <Eigen/Core>

namespace wae {

// Values a frame of the Human3.6M exponential-map files holds: the root translation (3) and 32
// joints × 3 (skeleton.hpp holds the joints). Normalized frames have fewer dims (D, normalization.hpp).
inline constexpr int kFrameDims = 99;

using Frames = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

}  // namespace wae
