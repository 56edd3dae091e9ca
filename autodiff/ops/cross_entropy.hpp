#pragma once
// The cross-entropy of a softmax against class labels: the loss of a classifier (an action
// recognizer's). Logits x [B, C], one label per row in [0, C); the result is each row's loss [B, 1]:
//
//   y_b = log Σ_c exp(x_bc) − x_b,l_b  = −log softmax(x_b)_l_b
//   dx_bc += dy_b · (softmax(x_b)_c − [c = l_b])
//
// The log-sum-exp subtracts each row's largest logit first, so that no exp overflows. The labels
// are data, not a variable: they are checked, one-hot coded and saved in the node with the
// softmax's gradient factor, which the forward has at hand.

#include <cmath>
#include <stdexcept>
#include <vector>

#include "autodiff/tape.hpp"

namespace ad {

template <typename T>
Var<T> softmax_cross_entropy(Var<T> x, const std::vector<Index>& labels) {
  const Index B = x.rows(), C = x.cols();
  if (Index(labels.size()) != B)
    throw std::invalid_argument(
        fmt::format("softmax_cross_entropy: {} labels for logits {} (one a row)", labels.size(), shape_str(x.value())));
  for (Index b = 0; b < B; ++b)
    if (labels[std::size_t(b)] < 0 || labels[std::size_t(b)] >= C)
      throw std::invalid_argument(fmt::format("softmax_cross_entropy: label {} of row {} is not a class of 0 … {}",
                                              labels[std::size_t(b)], b, C - 1));
  Node<T>& y = x.tape().record("softmax_cross_entropy", {x}, [](Tape<T>& t, const Node<T>& n) {
    t.accumulate(n.a(), n.grad.col(0).asDiagonal() * n.saved[0]);
  });
  const Tensor<T>& xv = x.value();
  y.value.resize(B, 1);
  y.saved.resize(1);
  Tensor<T>& factor = y.saved[0];  // softmax − one-hot, [B, C]
  factor.resize(B, C);
  for (Index b = 0; b < B; ++b) {
    using std::exp;
    using std::log;
    T top = xv(b, 0);
    for (Index c = 1; c < C; ++c)
      if (xv(b, c) > top) top = xv(b, c);
    T total(0);
    for (Index c = 0; c < C; ++c) total += (factor(b, c) = exp(xv(b, c) - top));
    for (Index c = 0; c < C; ++c) factor(b, c) /= total;
    const Index l = labels[std::size_t(b)];
    y.value(b, 0) = top + log(total) - xv(b, l);
    factor(b, l) -= T(1);
  }
  return x.tape().finish(y);
}

}  // namespace ad
