#pragma once
// Parameter initialization, as PyTorch's reset_parameters() does it.
//
// Linear and GRU draw every weight and bias from U(−k, k), with k = 1/√in (Linear) or
// k = 1/√H (GRU): the variance k²/3 keeps the pre-activations of a fresh layer near unit scale.
//
//   std::mt19937_64 rng(42);
//   nn::Tensor<float> W = nn::uniform<float>(4, 3, 1.0 / std::sqrt(3.0), rng);  // [4, 3]
//
// The draws are made in double (ad::uniform_real: the same numbers with every standard library)
// and rounded to T, so a float and a double model built from the same seed hold the same numbers
// (up to that rounding). They do not reproduce torch's own random stream: to compare with torch,
// copy the weights.

#include <cmath>
#include <random>
#include <stdexcept>

#include "autodiff/random.hpp"
#include "autodiff/tensor.hpp"

namespace nn {

using ad::Index;
using ad::Tensor;

// A [rows, cols] tensor of independent draws from U(−k, k), filled in row-major order.
template <typename T>
Tensor<T> uniform(Index rows, Index cols, double k, std::mt19937_64& rng) {
  if (rows < 0 || cols < 0)
    throw std::invalid_argument(fmt::format("nn::uniform: negative shape {}", ad::shape_str(rows, cols)));
  if (!(k >= 0) || !std::isfinite(k))
    throw std::invalid_argument(fmt::format("nn::uniform: the bound k = {} must be finite and ≥ 0", k));
  Tensor<T> t(rows, cols);
  for (Index e = 0; e < t.size(); ++e) t.data()[e] = T(ad::uniform_real(rng, -k, k));
  return t;
}

}  // namespace nn
