#pragma once
// Operations along time on a batch of sequences in the GRU's time-major layout: x [T·B, C], where
// row t·B + b is frame t of sequence b. Each is a composition of the tape's ops (their derivatives
// are the ops' own, checked against Jets; std_over_time's composition also in model_test.cpp's
// moment-term check).
//
//   auto speed = nn::time_differences(X, B, 1);                 // [(T−1)·B, C]
//   auto mean = nn::mean_over_time(ad::abs(speed), B);          // [B, C]
//   auto spread = nn::std_over_time(X, B, 1e-6);                // [B, C]
//   auto flat = nn::sequences_as_rows(X, B);                    // [B, T·C], and back:
//   auto again = nn::rows_as_sequences(flat, C);                // [T·B, C]

#include <stdexcept>
#include <vector>

#include <fmt/format.h>

#include "autodiff/autodiff.hpp"

namespace nn {

// Δᵏx: the k-th differences along time, [(T−k)·B, C]; Δx_t = x_{t+1} − x_t.
template <typename T>
ad::Var<T> time_differences(ad::Var<T> x, ad::Index batch, int order) {
  if (batch <= 0 || order < 0 || x.rows() % batch != 0 || x.rows() / batch <= order)
    throw std::invalid_argument(
        fmt::format("time_differences: {} rows of batch {} hold too few frames for order {}", x.rows(), batch, order));
  for (int k = 0; k < order; ++k) {
    const ad::Index rows = x.rows() - batch;
    x = ad::slice_rows(x, batch, rows) - ad::slice_rows(x, 0, rows);
  }
  return x;
}

// Each sequence's mean over its frames, [T·B, C] → [B, C]: a product with the constant [B, T·B]
// matrix of 1/T where row r belongs to sequence r mod B, one op whatever T.
template <typename T>
ad::Var<T> mean_over_time(ad::Var<T> x, ad::Index batch) {
  if (batch <= 0 || x.rows() % batch != 0 || x.rows() == 0)
    throw std::invalid_argument(
        fmt::format("mean_over_time: {} rows are not whole frames of batch {}", x.rows(), batch));
  const ad::Index rows = x.rows();
  ad::Tensor<T> average = ad::Tensor<T>::Zero(batch, rows);
  for (ad::Index r = 0; r < rows; ++r) average(r % batch, r) = T(double(batch) / double(rows));
  return ad::matmul(x.tape().constant(average), x);
}

// Each sequence's std over its frames, √(mean_t (x_t − x̄)² + ε), [T·B, C] → [B, C]. The mean is
// spread back over the frames by a constant [T·B, B] product and subtracted before squaring (not
// mean(x²) − x̄², which cancels to below zero in float for a channel that barely moves); ε > 0
// keeps the derivative 1/(2√·) finite for a channel held still.
template <typename T>
ad::Var<T> std_over_time(ad::Var<T> x, ad::Index batch, double epsilon) {
  if (!(epsilon > 0)) throw std::invalid_argument(fmt::format("std_over_time: ε = {} must be > 0", epsilon));
  const ad::Var<T> mean = mean_over_time(x, batch);
  const ad::Index rows = x.rows();
  ad::Tensor<T> spread = ad::Tensor<T>::Zero(rows, batch);
  for (ad::Index r = 0; r < rows; ++r) spread(r, r % batch) = T(1);
  const ad::Var<T> centred = x - ad::matmul(x.tape().constant(spread), mean);
  const ad::Var<T> variance = mean_over_time(ad::square(centred), batch);
  return ad::sqrt(variance + epsilon);
}

// Each sequence as one row, [T·B, C] → [B, T·C]: row b holds frames 0 … T−1 of sequence b side by
// side (column t·C + c is channel c of frame t), for a layer that reads a whole clip at once.
template <typename T>
ad::Var<T> sequences_as_rows(ad::Var<T> x, ad::Index batch) {
  if (batch <= 0 || x.rows() % batch != 0 || x.rows() == 0)
    throw std::invalid_argument(
        fmt::format("sequences_as_rows: {} rows are not whole frames of batch {}", x.rows(), batch));
  std::vector<ad::Var<T>> frames;
  for (ad::Index r = 0; r < x.rows(); r += batch) frames.push_back(ad::slice_rows(x, r, batch));
  return ad::concat_cols(frames);
}

// The inverse: [B, T·C] → [T·B, C], frame t of sequence b at row t·B + b.
template <typename T>
ad::Var<T> rows_as_sequences(ad::Var<T> y, ad::Index channels) {
  if (channels <= 0 || y.cols() % channels != 0 || y.cols() == 0)
    throw std::invalid_argument(
        fmt::format("rows_as_sequences: {} columns are not whole frames of {} channels", y.cols(), channels));
  std::vector<ad::Var<T>> frames;
  for (ad::Index c = 0; c < y.cols(); c += channels) frames.push_back(ad::slice_cols(y, c, channels));
  return ad::concat_rows(frames);
}

}  // namespace nn
