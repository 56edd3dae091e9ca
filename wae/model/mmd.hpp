#pragma once
// The WAE-MMD penalty (Tolstikhin et al. 2018) with the multi-scale inverse multiquadrics kernel.
//
// Shapes: z [n, Z] the batch's codes, p [n, Z] fresh samples of the prior N(0, I_Z).
//   k(a, b) = Σ_s C_s / (C_s + ‖a − b‖²),  C_s = 2·Z·s,  s ∈ {0.1, 0.2, 0.5, 1, 2, 5, 10}
//   MMD = 1/(n(n−1)) Σ_{i≠j} k(z_i, z_j) + 1/(n(n−1)) Σ_{i≠j} k(p_i, p_j) − 2/n² Σ_{i,j} k(z_i, p_j)
// The unbiased estimator: the i = j terms (k = Σ_s 1, a constant) are left out of the first two sums.
// Composed from autodiff primitives, so its gradient is the tape's; docs/tutorial.md derives it.

#include <stdexcept>
#include <vector>

#include "autodiff/autodiff.hpp"

namespace wae {

inline const std::vector<double>& mmd_scales() {
  static const std::vector<double> s = {0.1, 0.2, 0.5, 1, 2, 5, 10};
  return s;
}

// ‖a_i − b_j‖² for every pair: ‖a_i‖² + ‖b_j‖² − 2 a_i·b_j  [n, m]
template <typename T>
ad::Var<T> pairwise_sq_distances(ad::Var<T> a, ad::Var<T> b) {
  auto aa = ad::sum_over_cols(ad::square(a));                 // [n, 1]
  auto bb = ad::transpose(ad::sum_over_cols(ad::square(b)));  // [1, m]
  return aa + bb - ad::scale(ad::matmul_nt(a, b), 2.0);
}

// Σ_s C_s / (C_s + d²) over the scales  [n, m]
template <typename T>
ad::Var<T> imq_kernel(ad::Var<T> d2, ad::Index latent) {
  ad::Var<T> k;
  for (double s : mmd_scales()) {
    const double C = 2.0 * double(latent) * s;
    auto term = ad::scale(ad::pow(d2 + C, -1.0), C);
    k = k.id() < 0 ? term : k + term;
  }
  return k;
}

namespace detail {

// The three sums of an MMD estimate, each pair (i, j) weighted by the constant w [n, n]:
//   w_self · Σ w_ij (k(z_i, z_j) + k(p_i, p_j))  −  w_cross · Σ w_ij k(z_i, p_j)
template <typename T>
ad::Var<T> weighted_mmd(ad::Var<T> z, ad::Var<T> p, const ad::Tensor<T>& self_pairs, const ad::Tensor<T>& cross_pairs,
                        double w_self, double w_cross) {
  ad::Tape<T>& tape = z.tape();
  const ad::Index Z = z.cols();
  auto self = tape.constant(self_pairs), cross = tape.constant(cross_pairs);
  auto k_zz = ad::sum(ad::mul(imq_kernel(pairwise_sq_distances(z, z), Z), self));
  auto k_pp = ad::sum(ad::mul(imq_kernel(pairwise_sq_distances(p, p), Z), self));
  auto k_zp = ad::sum(ad::mul(imq_kernel(pairwise_sq_distances(z, p), Z), cross));
  return ad::scale(k_zz, w_self) + ad::scale(k_pp, w_self) - ad::scale(k_zp, w_cross);
}

template <typename T>
void check_mmd_shapes(const char* op, const ad::Var<T>& z, const ad::Var<T>& p) {
  if (p.rows() != z.rows() || p.cols() != z.cols() || z.rows() < 2)
    throw std::invalid_argument(fmt::format("{}: codes {} and prior samples {} must both be [n >= 2, Z]", op,
                                            ad::shape_str(z.value()), ad::shape_str(p.value())));
}

}  // namespace detail

template <typename T>
ad::Var<T> mmd(ad::Var<T> z, ad::Var<T> p) {
  detail::check_mmd_shapes("mmd", z, p);
  const ad::Index n = z.rows();
  const ad::Tensor<T> off_diagonal = ad::Tensor<T>::Ones(n, n) - ad::Tensor<T>::Identity(n, n);
  return detail::weighted_mmd<T>(z, p, off_diagonal, ad::Tensor<T>::Ones(n, n), 1.0 / double(n * (n - 1)),
                                 2.0 / double(n * n));
}

// The MMD within each action: of the pairs (z_i, c_i) against (p_i, c_i), c [n, A] one-hot labels
// and p_i a prior draw for clip i, under the kernel k(z, z')·[c = c']. Only pairs of one action
// count, so it is 0 (in expectation) only when every action's codes are distributed as the prior:
// codes that fill the prior together while each action keeps to its own region pass mmd() but not
// this. The mean over the N pairs i ≠ j of one action, which are independent (i and p_i are not):
//   1/N Σ_{i≠j} [c_i = c_j] (k(z_i, z_j) + k(p_i, p_j) − 2 k(z_i, p_j))
// an unbiased estimate of the actions' MMDs averaged with weights n_a(n_a − 1)/N, in the units of
// mmd(), so that one weight means about as much for either (0 when no two clips share an action).
template <typename T>
ad::Var<T> mmd_within_actions(ad::Var<T> z, ad::Var<T> p, const ad::Tensor<T>& labels) {
  detail::check_mmd_shapes("mmd_within_actions", z, p);
  const ad::Index n = z.rows();
  if (labels.rows() != n)
    throw std::invalid_argument(fmt::format("mmd_within_actions: labels {} for {} codes", ad::shape_str(labels), n));
  // [c_i = c_j] for i ≠ j: an indicator, 0 or 1, and a constant whatever the scalar type (the
  // product c_i·c_j would carry a Jet's derivatives of the labels, which the tape does not).
  ad::Tensor<T> same = ad::Tensor<T>::Zero(n, n);
  double pairs = 0;
  for (ad::Index i = 0; i < n; ++i)
    for (ad::Index j = 0; j < n; ++j)
      if (i != j && labels.row(i).cwiseProduct(labels.row(j)).sum() > T(0.5)) same(i, j) = T(1), ++pairs;
  const double w = pairs > 0 ? 1.0 / pairs : 0.0;
  return detail::weighted_mmd<T>(z, p, same, same, w, 2 * w);
}

}  // namespace wae
