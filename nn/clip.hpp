#pragma once
// Gradient clipping by the global norm, as torch.nn.utils.clip_grad_norm_ (norm 2).
//
//   const double norm = nn::clip_grad_norm(params, 5.0);   // after take_grads(), before step()
//
// The norm is over all gradients together, ‖g‖ = √(Σ_p ‖g_p‖²), so clipping rescales every
// parameter's gradient by the same factor and keeps the update's direction.

#include <cmath>
#include <stdexcept>

#include "nn/parameter.hpp"

namespace nn {

// ‖g‖ = √(Σ g²) over every gradient in `params`;  g ← g·c/(‖g‖ + 10⁻⁶) when that factor is < 1
// (torch's rule: it clips as soon as ‖g‖ > c − 10⁻⁶). Returns ‖g‖ before clipping. Throws,
// naming the parameter, when a gradient holds NaN or inf: scaling would spread it to all.
template <typename T>
double clip_grad_norm(NamedParameters<T>& params, double max_norm) {
  if (!(max_norm > 0) || !std::isfinite(max_norm))
    throw std::invalid_argument(fmt::format("clip_grad_norm: max_norm = {} must be finite and > 0", max_norm));
  double sum_sq = 0;  // in double: a float sum of millions of squares would lose the small ones
  for (auto& [name, p] : params) {
    const double s = p->grad.template cast<double>().squaredNorm();
    if (!std::isfinite(s))
      throw std::runtime_error(fmt::format("clip_grad_norm: the gradient of '{}' is not finite (NaN or inf)", name));
    sum_sq += s;
  }
  const double norm = std::sqrt(sum_sq);
  const double factor = max_norm / (norm + 1e-6);
  if (factor < 1)
    for (auto& [name, p] : params) p->grad *= T(factor);
  return norm;
}

}  // namespace nn
