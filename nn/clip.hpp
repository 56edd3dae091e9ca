#pragma once
// Gradient clipping by the global norm, as torch.nn.utils.clip_grad_norm_ (norm 2).
//
//   const double norm = nn::clip_grad_norm(params, 5.0);   // after take_grads(), before step()
//   // or, folded into the update (one pass over the gradients fewer):
//   const double norm = nn::grad_norm(params);
//   adam.step(nn::clip_factor(norm, 5.0));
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

// Σ g², in double. Sixteen independent lanes, which the compiler keeps in vector registers: the
// obvious Eigen expression, cast<double>().squaredNorm(), runs entry by entry, 9× slower (2.3 ms
// of a step at H 1024). The order of the sum depends only on n, not on the thread count.
template <typename T>
double sum_of_squares(const T* g, Index n) {
  constexpr int kLanes = 16;
  double lane[kLanes] = {};
  Index i = 0;
  for (; i + kLanes <= n; i += kLanes)
    for (int k = 0; k < kLanes; ++k) lane[k] += double(g[i + k]) * double(g[i + k]);
  double s = 0;
  for (double l : lane) s += l;
  for (; i < n; ++i) s += double(g[i]) * double(g[i]);
  return s;
}

inline void check_max_norm(double max_norm) {
  if (!(max_norm > 0) || !std::isfinite(max_norm))
    throw std::invalid_argument(fmt::format("clip_grad_norm: max_norm = {} must be finite and > 0", max_norm));
}

}  // namespace detail

// ‖g‖ = √(Σ g²) over every gradient in `params`. Throws, naming the parameter, when a gradient
// holds NaN or inf: clipping would spread it to all. The pass shares the threads by fixed chunks
// and sums them in chunk order, so the norm is the same bits on any thread count.
template <typename T>
double grad_norm(const NamedParameters<T>& params) {
  double sum_sq = 0;  // in double: a float sum of millions of squares would lose the small ones
  std::vector<double> parts;
  for (const auto& [name, p] : params) {
    const T* g = p->grad.data();
    parts.assign(std::size_t(detail::chunk_count(p->grad.size())), 0.0);
    detail::for_each_chunk(p->grad.size(), [&](Index c, Index begin, Index n) {
      parts[std::size_t(c)] = detail::sum_of_squares(g + begin, n);
    });
    double s = 0;
    for (double part : parts) s += part;
    if (!std::isfinite(s))
      throw std::runtime_error(fmt::format("grad_norm: the gradient of '{}' is not finite (NaN or inf)", name));
    sum_sq += s;
  }
  return std::sqrt(sum_sq);
}

// The factor that clips a gradient of norm `norm` to `max_norm`: c/(‖g‖ + 10⁻⁶) when that is < 1,
// else 1 (torch's rule: it clips as soon as ‖g‖ > c − 10⁻⁶).
inline double clip_factor(double norm, double max_norm) {
  detail::check_max_norm(max_norm);
  return std::min(1.0, max_norm / (norm + 1e-6));
}

// g ← g·clip_factor(‖g‖, c), every gradient; returns ‖g‖ before clipping. A trainer that steps
// an optimizer next can pass the factor to its step() instead (Adam::step(grad_scale)), which
// saves this function's second pass over the gradients; the update is the same bits.
template <typename T>
double clip_grad_norm(NamedParameters<T>& params, double max_norm) {
  detail::check_max_norm(max_norm);  // before any work
  const double norm = grad_norm(params), factor = clip_factor(norm, max_norm);
  if (factor < 1)
    for (auto& [name, p] : params) {
      T* g = p->grad.data();
      detail::for_each_chunk(p->grad.size(), [&](Index, Index begin, Index n) {
        Eigen::Map<Eigen::Matrix<T, Eigen::Dynamic, 1>>(g + begin, n) *= T(factor);
      });
    }
  return norm;
}

}  // namespace nn
