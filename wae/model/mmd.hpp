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

template <typename T>
ad::Var<T> mmd(ad::Var<T> z, ad::Var<T> p) {
  const ad::Index n = z.rows(), Z = z.cols();
  if (p.rows() != n || p.cols() != Z || n < 2)
    throw std::invalid_argument(fmt::format("mmd: codes {} and prior samples {} must both be [n >= 2, Z]",
                                            ad::shape_str(z.value()), ad::shape_str(p.value())));
  ad::Tape<T>& tape = z.tape();
  const ad::Tensor<T> off_diagonal = ad::Tensor<T>::Ones(n, n) - ad::Tensor<T>::Identity(n, n);
  auto mask = tape.constant(off_diagonal);
  const double within = 1.0 / double(n * (n - 1)), across = 2.0 / double(n * n);
  auto k_zz = ad::sum(ad::mul(imq_kernel(pairwise_sq_distances(z, z), Z), mask));
  auto k_pp = ad::sum(ad::mul(imq_kernel(pairwise_sq_distances(p, p), Z), mask));
  auto k_zp = ad::sum(imq_kernel(pairwise_sq_distances(z, p), Z));
  return ad::scale(k_zz, within) + ad::scale(k_pp, within) - ad::scale(k_zp, across);
}

}  // namespace wae
