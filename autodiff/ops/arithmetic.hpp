#pragma once
// Elementwise arithmetic with broadcasting.
//
// Shapes: a [R, C] and b [R, C], or either one a row [1, C], a column [R, 1] or a scalar [1, 1]
// that is repeated to [R, C] (a bias added to a batch). The backward of a broadcast input sums
// the upstream gradient over the repeated axis (Tape::accumulate_reduced).

#include <stdexcept>
#include <utility>

#include "autodiff/tape.hpp"

namespace ad {

// The [R, C] that a and b broadcast to, or a throw naming the op and both shapes.
template <typename T>
std::pair<Index, Index> broadcast_shape(const char* op, const Var<T>& a, const Var<T>& b) {
  auto dim = [&](Index x, Index y) {
    if (x == y || y == 1) return x;
    if (x == 1) return y;
    throw std::invalid_argument(
        fmt::format("{}: shapes {} and {} do not broadcast", op, shape_str(a.value()), shape_str(b.value())));
  };
  const Index rows = dim(a.rows(), b.rows());
  const Index cols = dim(a.cols(), b.cols());
  return {rows, cols};
}

// x repeated to [rows, cols] (x's own shape when it already is).
template <typename T>
auto broadcast(const Tensor<T>& x, Index rows, Index cols) {
  return x.replicate(rows / x.rows(), cols / x.cols());
}

// y = a + b;  da += dy,  db += dy
template <typename T>
Var<T> add(Var<T> a, Var<T> b) {
  const auto [R, C] = broadcast_shape("add", a, b);
  Node<T>& y = a.tape().record("add", {a, b}, [](Tape<T>& t, const Node<T>& n) {
    t.accumulate_reduced(n.a(), n.grad);
    t.accumulate_reduced(n.b(), n.grad);
  });
  y.value = broadcast(a.value(), R, C) + broadcast(b.value(), R, C);
  return a.tape().finish(y);
}

// y = a − b;  da += dy,  db −= dy
template <typename T>
Var<T> sub(Var<T> a, Var<T> b) {
  const auto [R, C] = broadcast_shape("sub", a, b);
  Node<T>& y = a.tape().record("sub", {a, b}, [](Tape<T>& t, const Node<T>& n) {
    t.accumulate_reduced(n.a(), n.grad);
    t.accumulate_reduced(n.b(), -n.grad);
  });
  y.value = broadcast(a.value(), R, C) - broadcast(b.value(), R, C);
  return a.tape().finish(y);
}

// y = a ⊙ b;  da += dy ⊙ b,  db += dy ⊙ a
template <typename T>
Var<T> mul(Var<T> a, Var<T> b) {
  const auto [R, C] = broadcast_shape("mul", a, b);
  Node<T>& y = a.tape().record("mul", {a, b}, [](Tape<T>& t, const Node<T>& n) {
    const Index R = n.value.rows(), C = n.value.cols();
    const Tensor<T>& a = t.value(n.a());
    const Tensor<T>& b = t.value(n.b());
    t.accumulate_reduced(n.a(), n.grad.cwiseProduct(broadcast(b, R, C)));
    t.accumulate_reduced(n.b(), n.grad.cwiseProduct(broadcast(a, R, C)));
  });
  y.value = broadcast(a.value(), R, C).cwiseProduct(broadcast(b.value(), R, C));
  return a.tape().finish(y);
}

// y = a / b;  da += dy / b,  db −= dy ⊙ y / b
template <typename T>
Var<T> div(Var<T> a, Var<T> b) {
  const auto [R, C] = broadcast_shape("div", a, b);
  Node<T>& y = a.tape().record("div", {a, b}, [](Tape<T>& t, const Node<T>& n) {
    const Index R = n.value.rows(), C = n.value.cols();
    const Tensor<T>& b = t.value(n.b());
    t.accumulate_reduced(n.a(), n.grad.cwiseQuotient(broadcast(b, R, C)));
    t.accumulate_reduced(n.b(), -n.grad.cwiseProduct(n.value).cwiseQuotient(broadcast(b, R, C)));
  });
  y.value = broadcast(a.value(), R, C).cwiseQuotient(broadcast(b.value(), R, C));
  return a.tape().finish(y);
}

// y = −x;  dx −= dy
template <typename T>
Var<T> neg(Var<T> x) {
  Node<T>& y = x.tape().record("neg", {x}, [](Tape<T>& t, const Node<T>& n) { t.accumulate(n.a(), -n.grad); });
  y.value = -x.value();
  return x.tape().finish(y);
}

// y = c·x for a constant c;  dx += c·dy
template <typename T>
Var<T> scale(Var<T> x, double c) {
  Node<T>& y =
      x.tape().record("scale", {x}, [](Tape<T>& t, const Node<T>& n) { t.accumulate(n.a(), n.grad * T(n.c)); });
  y.c = c;
  y.value = x.value() * T(c);
  return x.tape().finish(y);
}

// y = x + c for a constant c;  dx += dy
template <typename T>
Var<T> add_scalar(Var<T> x, double c) {
  Node<T>& y = x.tape().record("add_scalar", {x}, [](Tape<T>& t, const Node<T>& n) { t.accumulate(n.a(), n.grad); });
  y.c = c;
  y.value = (x.value().array() + T(c)).matrix();
  return x.tape().finish(y);
}

template <typename T>
Var<T> operator+(Var<T> a, Var<T> b) {
  return add(a, b);
}
template <typename T>
Var<T> operator-(Var<T> a, Var<T> b) {
  return sub(a, b);
}
template <typename T>
Var<T> operator-(Var<T> x) {
  return neg(x);
}
template <typename T>
Var<T> operator*(double c, Var<T> x) {
  return scale(x, c);
}
template <typename T>
Var<T> operator+(Var<T> x, double c) {
  return add_scalar(x, c);
}

}  // namespace ad
