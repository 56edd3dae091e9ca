#pragma once
// Rotation matrices from axis-angle vectors, and products of small matrices stored one per row:
// what forward kinematics is made of.
// Shapes: N rows; expmap_to_rotation of [N, 3k] (k vectors r a row) → [N, 9k] (k 3×3 matrices,
// each row-major); rowwise_matmul of [N, m·k] and [N, k·n] → [N, m·n] (one product a row).

#include <Eigen/Core>
#include <cmath>
#include <initializer_list>
#include <stdexcept>

#include "autodiff/tape.hpp"

namespace ad {

namespace detail {

// Σ cₙ sⁿ by Horner's rule.
template <typename T>
T polynomial(const T& s, std::initializer_list<double> c) {
  T p(0);
  for (auto it = c.end(); it != c.begin();) p = p * s + T(*--it);
  return p;
}

// Rodrigues' coefficients as functions of s = θ²:
//   a = sin θ / θ,  b = (1 − cos θ) / θ²,  da = a'(s) = (cos θ − a) / 2s,  db = b'(s) = (a − 2b) / 2s.
// Below s = 0.01 their Taylor series, where the closed forms lose digits to cancellation and are
// 0/0 at θ = 0 (an unused joint is exactly 0); a series' truncation error there is below 1e-14.
template <typename T>
struct Rodrigues {
  T a, b, da, db;
};

template <typename T>
Rodrigues<T> rodrigues(const T& s) {
  using std::cos;
  using std::sin;
  using std::sqrt;
  if (s < T(1e-2))  // da and db are the term-by-term derivatives of a and b
    return {polynomial(s, {1.0, -1.0 / 6, 1.0 / 120, -1.0 / 5040, 1.0 / 362880}),
            polynomial(s, {1.0 / 2, -1.0 / 24, 1.0 / 720, -1.0 / 40320, 1.0 / 3628800}),
            polynomial(s, {-1.0 / 6, 2.0 / 120, -3.0 / 5040, 4.0 / 362880}),
            polynomial(s, {-1.0 / 24, 2.0 / 720, -3.0 / 40320, 4.0 / 3628800})};
  // With the half angle h = θ/2: sin θ = 2 sin h cos h and 1 − cos θ = 2 sin² h, which does not cancel.
  const T h = sqrt(s) / T(2), sh = sin(h), ch = cos(h);
  const T a = sh * ch / h, b = T(2) * sh * sh / s, cos_theta = T(1) - s * b;
  return {a, b, (cos_theta - a) / (T(2) * s), (a - T(2) * b) / (T(2) * s)};
}

// Row r of x, read as a rows × cols row-major matrix.
template <typename T>
Eigen::Map<const Tensor<T>> row_as_matrix(const Tensor<T>& x, Index r, Index rows, Index cols) {
  return {x.data() + r * x.cols(), rows, cols};
}
template <typename T>
Eigen::Map<Tensor<T>> row_as_matrix(Tensor<T>& x, Index r, Index rows, Index cols) {
  return {x.data() + r * x.cols(), rows, cols};
}

}  // namespace detail

// Per vector r (θ = ‖r‖, s = θ², W = [r]×): R = I + a W + b W² (Rodrigues; a, b above), and
// W² = r rᵀ − s I gives the form computed.  Per upstream gradient G (3×3) of R:
//   dr_i += ⟨G, ∂R/∂r_i⟩,  ∂R/∂r_i = 2r_i a' W + a [e_i]× + 2r_i b' W² + b ([e_i]× W + W [e_i]×).
// With ⟨G, [u]×⟩ = u·ω, ω = (G₂₁ − G₁₂, G₀₂ − G₂₀, G₁₀ − G₀₁), and [u]×[v]× = v uᵀ − (u·v) I:
//   dr += (2a' r·ω + 2b' (rᵀG r − s tr G) − 2b tr G) r + a ω + b (G + Gᵀ) r
template <typename T>
Var<T> expmap_to_rotation(Var<T> x) {
  if (x.cols() % 3 != 0)
    throw std::invalid_argument(
        fmt::format("expmap_to_rotation: shape {} is not rows of 3-vectors", shape_str(x.value())));
  using M3 = Eigen::Matrix<T, 3, 3, Eigen::RowMajor>;
  using V3 = Eigen::Matrix<T, 3, 1>;
  Node<T>& y = x.tape().record("expmap_to_rotation", {x}, [](Tape<T>& t, const Node<T>& n) {
    Tensor<T>* dx = t.grad_of(n.a());
    if (!dx) return;
    const Tensor<T>& x = t.value(n.a());
    for (Index row = 0; row < x.rows(); ++row)
      for (Index g = 0; g < x.cols() / 3; ++g) {
        const V3 r = x.row(row).template segment<3>(3 * g).transpose();
        const Eigen::Map<const M3> G(&n.grad(row, 9 * g));
        const T s = r.squaredNorm(), trace = G.trace();
        const V3 omega(G(2, 1) - G(1, 2), G(0, 2) - G(2, 0), G(1, 0) - G(0, 1));
        const detail::Rodrigues<T> c = detail::rodrigues(s);
        const T along_r = T(2) * c.da * r.dot(omega) + T(2) * c.db * (r.dot(G * r) - s * trace) - T(2) * c.b * trace;
        const V3 dr = along_r * r + c.a * omega + c.b * (G + G.transpose()) * r;
        dx->row(row).template segment<3>(3 * g) += dr.transpose();
      }
  });
  const Tensor<T>& xv = x.value();
  y.value.resize(xv.rows(), 3 * xv.cols());
  for (Index row = 0; row < xv.rows(); ++row)
    for (Index g = 0; g < xv.cols() / 3; ++g) {
      const V3 r = xv.row(row).template segment<3>(3 * g).transpose();
      const T s = r.squaredNorm();
      const detail::Rodrigues<T> c = detail::rodrigues(s);
      M3 W;
      W << T(0), -r(2), r(1),  //
          r(2), T(0), -r(0),   //
          -r(1), r(0), T(0);
      Eigen::Map<M3>(&y.value(row, 9 * g)) = (T(1) - c.b * s) * M3::Identity() + c.a * W + c.b * r * r.transpose();
    }
  return x.tape().finish(y);
}

// y_r = A_r·B_r for every row r, A_r [m, k] and B_r [k, n] row-major in the rows of a and b;
// dA_r += dY_r·B_rᵀ,  dB_r += A_rᵀ·dY_r
template <typename T>
Var<T> rowwise_matmul(Var<T> a, Var<T> b, Index m, Index k, Index n) {
  if (m <= 0 || k <= 0 || n <= 0 || a.cols() != m * k || b.cols() != k * n || a.rows() != b.rows())
    throw std::invalid_argument(
        fmt::format("rowwise_matmul: shapes {} and {} are not N rows of {}×{} and {}×{} "
                    "matrices",
                    shape_str(a.value()), shape_str(b.value()), m, k, k, n));
  Node<T>& y = a.tape().record("rowwise_matmul", {a, b}, [](Tape<T>& t, const Node<T>& node) {
    const Tensor<T>& a = t.value(node.a());
    const Tensor<T>& b = t.value(node.b());
    const Index m = node.i, n = node.j, k = a.cols() / m;
    Tensor<T>* da = t.grad_of(node.a());
    Tensor<T>* db = t.grad_of(node.b());  // the same tensor as da when a and b are one input: both add
    for (Index r = 0; r < a.rows(); ++r) {
      const auto dY = detail::row_as_matrix(node.grad, r, m, n);
      if (da) detail::row_as_matrix(*da, r, m, k).noalias() += dY * detail::row_as_matrix(b, r, k, n).transpose();
      if (db) detail::row_as_matrix(*db, r, k, n).noalias() += detail::row_as_matrix(a, r, m, k).transpose() * dY;
    }
  });
  y.i = m;
  y.j = n;
  y.value.resize(a.rows(), m * n);
  for (Index r = 0; r < a.rows(); ++r)
    detail::row_as_matrix(y.value, r, m, n).noalias() =
        detail::row_as_matrix(a.value(), r, m, k) * detail::row_as_matrix(b.value(), r, k, n);
  return a.tape().finish(y);
}

}  // namespace ad
