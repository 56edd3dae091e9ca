#pragma once
// Gradient clipping by the global norm, as torch.nn.utils.clip_grad_norm_ (norm 2).
//
//   const double norm = nn::clip_grad_norm(params, 5.0);   // after take_grads(), before step()
//
// The norm is over all gradients together, ‖g‖ = √(Σ_p ‖g_p‖²), so clipping rescales every
// parameter's gradient by the same factor and keeps the update's direction.

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <vector>

#include <Eigen/Core>

#include "nn/parameter.hpp"

namespace nn {

namespace detail {

inline constexpr Index kClipChunk = Index(1) << 16;  // entries: 256 kB of floats
inline Index chunk_count(Index size) { return (size + kClipChunk - 1) / kClipChunk; }

// f(chunk, begin, n) for fixed chunks of `size` entries, the chunks shared among Eigen's threads.
// Each chunk's work is the same whatever the thread count, so anything summed per chunk and then
// in chunk order comes out the same bits on any number of threads.

template <typename F>
void for_each_chunk(Index size, F&& f) {
  const Index chunks = chunk_count(size);
#ifdef _OPENMP
#pragma omp parallel for num_threads(Eigen::nbThreads()) schedule(static) if (chunks > 1)
#endif
  for (Index c = 0; c < chunks; ++c) f(c, c * kClipChunk, std::min(kClipChunk, size - c * kClipChunk));
}

}  // namespace detail

// ‖g‖ = √(Σ g²) over every gradient in `params`;  g ← g·c/(‖g‖ + 10⁻⁶) when that factor is < 1
// (torch's rule: it clips as soon as ‖g‖ > c − 10⁻⁶). Returns ‖g‖ before clipping. Throws,
// naming the parameter, when a gradient holds NaN or inf: scaling would spread it to all. Both
// passes share the threads by fixed chunks (the update's tenth of a step at H 1024, issue 31).
template <typename T>
double clip_grad_norm(NamedParameters<T>& params, double max_norm) {
  if (!(max_norm > 0) || !std::isfinite(max_norm))
    throw std::invalid_argument(fmt::format("clip_grad_norm: max_norm = {} must be finite and > 0", max_norm));
  using Vector = Eigen::Map<Eigen::Matrix<T, Eigen::Dynamic, 1>>;
  double sum_sq = 0;  // in double: a float sum of millions of squares would lose the small ones
  std::vector<double> parts;
  for (auto& [name, p] : params) {
    T* g = p->grad.data();
    parts.assign(std::size_t(detail::chunk_count(p->grad.size())), 0.0);
    detail::for_each_chunk(p->grad.size(), [&](Index c, Index begin, Index n) {
      parts[std::size_t(c)] = Vector(g + begin, n).template cast<double>().squaredNorm();
    });
    double s = 0;
    for (double part : parts) s += part;
    if (!std::isfinite(s))
      throw std::runtime_error(fmt::format("clip_grad_norm: the gradient of '{}' is not finite (NaN or inf)", name));
    sum_sq += s;
  }
  const double norm = std::sqrt(sum_sq);
  const double factor = max_norm / (norm + 1e-6);
  if (factor < 1)
    for (auto& [name, p] : params) {
      T* g = p->grad.data();
      detail::for_each_chunk(p->grad.size(), [&](Index, Index begin, Index n) { Vector(g + begin, n) *= T(factor); });
    }
  return norm;
}

}  // namespace nn
