#pragma once
// Matrix products and the transpose.
// Shapes: a [M, K], b [K, N] for matmul; b [N, K] for matmul_nt (x·Wᵀ with W stored
// [out, in], as PyTorch's Linear does).

#include <stdexcept>

#include "autodiff/tape.hpp"

namespace ad {

// y = a·b  [M, N];  da += dy·bᵀ,  db += aᵀ·dy
template <typename T>
Var<T> matmul(Var<T> a, Var<T> b) {
  if (a.cols() != b.rows())
    throw std::invalid_argument(
        fmt::format("matmul: shapes {} and {} do not multiply", shape_str(a.value()), shape_str(b.value())));
  Node<T>& y = a.tape().record("matmul", {a, b}, [](Tape<T>& t, const Node<T>& n) {
    t.accumulate(n.a(), n.grad * t.value(n.b()).transpose());
    t.accumulate(n.b(), t.value(n.a()).transpose() * n.grad);
  });
  y.value.noalias() = a.value() * b.value();
  return a.tape().finish(y);
}

// y = a·bᵀ  [M, N];  da += dy·b,  db += dyᵀ·a
template <typename T>
Var<T> matmul_nt(Var<T> a, Var<T> b) {
  if (a.cols() != b.cols())
    throw std::invalid_argument(
        fmt::format("matmul_nt: shapes {} and {} do not multiply as a·bᵀ", shape_str(a.value()), shape_str(b.value())));
  Node<T>& y = a.tape().record("matmul_nt", {a, b}, [](Tape<T>& t, const Node<T>& n) {
    t.accumulate(n.a(), n.grad * t.value(n.b()));
    t.accumulate(n.b(), n.grad.transpose() * t.value(n.a()));
  });
  y.value.noalias() = a.value() * b.value().transpose();
  return a.tape().finish(y);
}

// y = xᵀ  [C, R];  dx += dyᵀ
template <typename T>
Var<T> transpose(Var<T> x) {
  Node<T>& y =
      x.tape().record("transpose", {x}, [](Tape<T>& t, const Node<T>& n) { t.accumulate(n.a(), n.grad.transpose()); });
  y.value = x.value().transpose();
  return x.tape().finish(y);
}

}  // namespace ad
