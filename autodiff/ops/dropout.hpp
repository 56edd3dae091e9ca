#pragma once
// Dropout (Srivastava et al. 2014), "inverted": in training each entry is kept with probability
// 1 − p and scaled by 1 / (1 − p), so that its expected value is x itself and evaluation needs no
// rescaling; in evaluation it is the identity.
//
//   std::mt19937_64 masks(seed);                       // the caller owns the masks' generator
//   auto h = ad::dropout(x, 0.2, masks, training);     // training: a fresh mask; else y = x
//
// The mask is data, not a variable: it is drawn before the node is recorded and saved in it, and
// no gradient flows into it. A generator seeded the same way draws the same mask, which is what
// makes dropout checkable (the Jet and the double run of gradcheck see one mask) and a resumed
// run exact. Whether to drop is the explicit `training` argument, not the tape's NoGrad state:
// a loss computed without gradients can still be a training loss, and a student reading the call
// sees which mode it is in.

#include <cstdint>
#include <random>
#include <stdexcept>

#include "autodiff/tape.hpp"

namespace ad {

// A keep-mask [rows, cols]: each entry 1 with probability 1 − p, else 0, independently. Drawn from
// the generator's raw 64-bit output (53 bits as a uniform in [0, 1)), so that the same seed gives
// the same mask with any standard library.
template <typename T>
Tensor<T> dropout_mask(Index rows, Index cols, double p, std::mt19937_64& rng) {
  if (!(p >= 0 && p < 1)) throw std::invalid_argument(fmt::format("dropout: p = {} must be in [0, 1)", p));
  Tensor<T> mask(rows, cols);
  for (Index k = 0; k < mask.size(); ++k) {
    const double u = double(rng() >> 11) * 0x1.0p-53;
    mask.data()[k] = u >= p ? T(1) : T(0);
  }
  return mask;
}

// y = x ⊙ m / (1 − p);  dx += dy ⊙ m / (1 − p)
template <typename T>
Var<T> dropout(Var<T> x, const Tensor<T>& mask, double p) {
  if (!(p >= 0 && p < 1)) throw std::invalid_argument(fmt::format("dropout: p = {} must be in [0, 1)", p));
  if (mask.rows() != x.rows() || mask.cols() != x.cols())
    throw std::invalid_argument(
        fmt::format("dropout: input {} and mask {} differ in shape", shape_str(x.value()), shape_str(mask)));
  Node<T>& y = x.tape().record("dropout", {x}, [](Tape<T>& t, const Node<T>& n) {
    t.accumulate(n.a(), n.grad.cwiseProduct(n.saved[0]) * T(n.c));
  });
  y.c = 1 / (1 - p);
  y.saved.resize(1);
  y.saved[0] = mask;  // same shape as last step's: Eigen keeps the buffer
  y.value = x.value().cwiseProduct(mask) * T(y.c);
  return x.tape().finish(y);
}

// In training, a fresh mask from `rng`; otherwise (or with p = 0) x itself, and nothing is drawn.
template <typename T>
Var<T> dropout(Var<T> x, double p, std::mt19937_64& rng, bool training) {
  if (!(p >= 0 && p < 1)) throw std::invalid_argument(fmt::format("dropout: p = {} must be in [0, 1)", p));
  if (!training || p == 0) return x;
  return dropout(x, dropout_mask<T>(x.rows(), x.cols(), p, rng), p);
}

}  // namespace ad
