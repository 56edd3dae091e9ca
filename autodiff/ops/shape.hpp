#pragma once
// Ops that move entries without arithmetic: concatenation, slicing, row reversal.
// Shapes: concat_rows of [R_i, C] → [Σ R_i, C]; concat_cols of [R, C_i] → [R, Σ C_i];
// slice_rows(x, begin, count) of [R, C] → [count, C]; reverse_rows [R, C] → [R, C].

#include <stdexcept>
#include <vector>

#include "autodiff/tape.hpp"

namespace ad {

// y = [x₁; x₂; …] stacked vertically;  dx_i += the rows of dy that came from x_i
template <typename T>
Var<T> concat_rows(const std::vector<Var<T>>& xs) {
  if (xs.empty()) throw std::invalid_argument("concat_rows: no inputs");
  Index rows = 0;
  for (const Var<T>& x : xs) {
    if (x.cols() != xs[0].cols())
      throw std::invalid_argument(fmt::format("concat_rows: shapes {} and {} differ in columns",
                                              shape_str(xs[0].value()), shape_str(x.value())));
    rows += x.rows();
  }
  Node<T>& y = xs[0].tape().record("concat_rows", xs, [](Tape<T>& t, const Node<T>& n) {
    Index r = 0;
    for (Index in : n.inputs) {
      const Index rows = t.value(in).rows();
      t.accumulate(in, n.grad.middleRows(r, rows));
      r += rows;
    }
  });
  y.value.resize(rows, xs[0].cols());
  Index r = 0;
  for (const Var<T>& x : xs) {
    y.value.middleRows(r, x.rows()) = x.value();
    r += x.rows();
  }
  return xs[0].tape().finish(y);
}

// y = [x₁ x₂ …] side by side;  dx_i += the columns of dy that came from x_i
template <typename T>
Var<T> concat_cols(const std::vector<Var<T>>& xs) {
  if (xs.empty()) throw std::invalid_argument("concat_cols: no inputs");
  Index cols = 0;
  for (const Var<T>& x : xs) {
    if (x.rows() != xs[0].rows())
      throw std::invalid_argument(
          fmt::format("concat_cols: shapes {} and {} differ in rows", shape_str(xs[0].value()), shape_str(x.value())));
    cols += x.cols();
  }
  Node<T>& y = xs[0].tape().record("concat_cols", xs, [](Tape<T>& t, const Node<T>& n) {
    Index c = 0;
    for (Index in : n.inputs) {
      const Index cols = t.value(in).cols();
      t.accumulate(in, n.grad.middleCols(c, cols));
      c += cols;
    }
  });
  y.value.resize(xs[0].rows(), cols);
  Index c = 0;
  for (const Var<T>& x : xs) {
    y.value.middleCols(c, x.cols()) = x.value();
    c += x.cols();
  }
  return xs[0].tape().finish(y);
}

// y = x[begin : begin + count, :];  dx[begin : begin + count, :] += dy
template <typename T>
Var<T> slice_rows(Var<T> x, Index begin, Index count) {
  if (begin < 0 || count < 0 || begin + count > x.rows())
    throw std::invalid_argument(
        fmt::format("slice_rows: rows [{}, {}) out of range for shape {}", begin, begin + count, shape_str(x.value())));
  Node<T>& y = x.tape().record("slice_rows", {x}, [](Tape<T>& t, const Node<T>& n) {
    if (Tensor<T>* dx = t.grad_of(n.a())) dx->middleRows(n.i, n.value.rows()) += n.grad;
  });
  y.i = begin;
  y.value = x.value().middleRows(begin, count);
  return x.tape().finish(y);
}

// y = x[:, begin : begin + count];  dx[:, begin : begin + count] += dy
template <typename T>
Var<T> slice_cols(Var<T> x, Index begin, Index count) {
  if (begin < 0 || count < 0 || begin + count > x.cols())
    throw std::invalid_argument(fmt::format("slice_cols: columns [{}, {}) out of range for shape {}", begin,
                                            begin + count, shape_str(x.value())));
  Node<T>& y = x.tape().record("slice_cols", {x}, [](Tape<T>& t, const Node<T>& n) {
    if (Tensor<T>* dx = t.grad_of(n.a())) dx->middleCols(n.i, n.value.cols()) += n.grad;
  });
  y.i = begin;
  y.value = x.value().middleCols(begin, count);
  return x.tape().finish(y);
}

// y_r = x_(R−1−r) (time reversed when rows are frames);  dx += dy reversed the same way
template <typename T>
Var<T> reverse_rows(Var<T> x) {
  Node<T>& y = x.tape().record("reverse_rows", {x},
                               [](Tape<T>& t, const Node<T>& n) { t.accumulate(n.a(), n.grad.colwise().reverse()); });
  y.value = x.value().colwise().reverse();
  return x.tape().finish(y);
}

}  // namespace ad
