#pragma once
// Reductions. Shapes: x [R, C]; sum → [1, 1], sum_over_rows → [1, C], sum_over_cols → [R, 1];
// groupwise_norm with group size g → [R, C/g].

#include <cmath>
#include <stdexcept>

#include "autodiff/ops/arithmetic.hpp"
#include "autodiff/tape.hpp"

namespace ad {

// y = Σ x;  dx += dy (every entry)
template <typename T>
Var<T> sum(Var<T> x) {
  Node<T>& y = x.tape().record("sum", {x}, [](Tape<T>& t, const Node<T>& n) {
    const Tensor<T>& x = t.value(n.a());
    t.accumulate(n.a(), Tensor<T>::Constant(x.rows(), x.cols(), n.grad(0, 0)));
  });
  y.value.resize(1, 1);
  y.value(0, 0) = x.value().sum();
  return x.tape().finish(y);
}

// y_c = Σ_r x_rc  [1, C];  dx_rc += dy_c
template <typename T>
Var<T> sum_over_rows(Var<T> x) {
  Node<T>& y = x.tape().record("sum_over_rows", {x}, [](Tape<T>& t, const Node<T>& n) {
    t.accumulate(n.a(), n.grad.replicate(t.value(n.a()).rows(), 1));
  });
  y.value = x.value().colwise().sum();
  return x.tape().finish(y);
}

// y_r = Σ_c x_rc  [R, 1];  dx_rc += dy_r
template <typename T>
Var<T> sum_over_cols(Var<T> x) {
  Node<T>& y = x.tape().record("sum_over_cols", {x}, [](Tape<T>& t, const Node<T>& n) {
    t.accumulate(n.a(), n.grad.replicate(1, t.value(n.a()).cols()));
  });
  y.value = x.value().rowwise().sum();
  return x.tape().finish(y);
}

// Means, composed: a sum scaled by one over the count.
template <typename T>
Var<T> mean(Var<T> x) {
  return scale(sum(x), 1.0 / double(x.value().size()));
}
template <typename T>
Var<T> mean_over_rows(Var<T> x) {
  return scale(sum_over_rows(x), 1.0 / double(x.rows()));
}
template <typename T>
Var<T> mean_over_cols(Var<T> x) {
  return scale(sum_over_cols(x), 1.0 / double(x.cols()));
}

// The Euclidean norm of each group of g consecutive columns (one joint's 3 angles):
// y_rk = ‖x_r,[kg, kg+g)‖;  dx_r,kg+j += dy_rk · x_r,kg+j / y_rk  (0 where y_rk = 0)
template <typename T>
Var<T> groupwise_norm(Var<T> x, Index g) {
  if (g <= 0 || x.cols() % g != 0)
    throw std::invalid_argument(fmt::format("groupwise_norm: {} columns do not split into groups of {}", x.cols(), g));
  Node<T>& y = x.tape().record("groupwise_norm", {x}, [](Tape<T>& t, const Node<T>& n) {
    Tensor<T>* dx = t.grad_of(n.a());
    if (!dx) return;
    const Tensor<T>& x = t.value(n.a());
    const Index g = n.i;
    for (Index r = 0; r < n.value.rows(); ++r)
      for (Index k = 0; k < n.value.cols(); ++k)
        if (n.value(r, k) != T(0))
          dx->row(r).segment(k * g, g) += (n.grad(r, k) / n.value(r, k)) * x.row(r).segment(k * g, g);
  });
  y.i = g;
  const Tensor<T>& xv = x.value();
  y.value.resize(xv.rows(), xv.cols() / g);
  for (Index r = 0; r < xv.rows(); ++r)
    for (Index k = 0; k < y.value.cols(); ++k) {
      using std::sqrt;
      y.value(r, k) = sqrt(xv.row(r).segment(k * g, g).squaredNorm());
    }
  return x.tape().finish(y);
}

}  // namespace ad
