#pragma once
// Our own micro-kernel for the packed products of nn/packed_product.hpp, in AVX-512:
// C [n, R] += x [n, K] · Aᵀ with A packed once a sweep and x once a frame.
//
// The register tile is 48 rows of A (3 vectors of 16 floats) by 8 rows of x: 24 accumulators, 3
// vector loads of A and 8 broadcasts of x per 24 FMAs, of the 32 registers. Eigen 3.4's kernel on
// AVX-512 keeps 48 × 4 (12 accumulators, 7 loads per 12 FMAs), which leaves the FMA pipes waiting
// on loads more often. The depth is not split: a tile's 24 sums stay in registers over the whole
// of K and are added to C once. docs/performance.md, "Our kernel", tells the budget in full.
//
// Layouts (floats; every panel starts on a 64-byte boundary when the buffer does):
//   A, panel p of 48 rows (the last of 16, 32 or 48, zero-padded to whole vectors):
//     for k: its rows' A(r, k), 48 (or 16, 32) in a row. Panel p starts at p · 48 · K.
//   x, panel j of 8 rows (the last zero-padded): for k: x(8j … 8j + 7, k). Panel j starts at j · 8 · K.
// Each tile's sums run over k in order, one FMA each, so the numbers do not depend on how the rows
// of A are cut among threads: the kernel is deterministic and independent of the thread count.
//
// Without AVX-512 (tile::kAvailable false) the products use Eigen's kernel (packed_product.hpp).

#include <algorithm>
#include <cstdint>
#include <stdexcept>

#include <Eigen/Core>

#if defined(__AVX512F__)
#include <immintrin.h>
#endif

namespace nn::detail::tile {

using Index = Eigen::Index;

constexpr Index kVector = 16;     // floats in a zmm register
constexpr Index kPanelRows = 48;  // rows of A in a tile: 3 vectors
constexpr Index kCols = 8;        // rows of x in a tile

#if defined(__AVX512F__)
constexpr bool kAvailable = true;
#else
constexpr bool kAvailable = false;
#endif

inline Index panels(Index R) { return (R + kPanelRows - 1) / kPanelRows; }
inline Index padded_rows(Index R) { return (R + kVector - 1) / kVector * kVector; }
inline Index padded_cols(Index n) { return (n + kCols - 1) / kCols * kCols; }
// Floats of a packed A [R, K] and of a packed x [n, K].
inline Index lhs_size(Index R, Index K) { return padded_rows(R) * K; }
inline Index rhs_size(Index n, Index K) { return padded_cols(n) * K; }

// Panels first, first + step, … of A [R, K] into `out`, where A(r, k) = a(r, k).
template <typename Read>
void pack_lhs(Read a, Index R, Index K, float* out, Index first = 0, Index step = 1) {
  for (Index p = first; p < panels(R); p += step) {
    const Index r0 = p * kPanelRows, rows = std::min(kPanelRows, R - r0), width = padded_rows(rows);
    float* panel = out + r0 * K;
    for (Index k = 0; k < K; ++k)
      for (Index i = 0; i < width; ++i) panel[k * width + i] = i < rows ? a(r0 + i, k) : 0.0f;
  }
}

// x [n, K] (row b at x + b · stride) into `out`, which holds rhs_size(n, K) floats.
inline void pack_rhs(const float* x, Index stride, Index n, Index K, float* out) {
  for (Index j0 = 0; j0 < n; j0 += kCols) {
    float* panel = out + j0 * K;
    const Index cols = std::min(kCols, n - j0);
    for (Index k = 0; k < K; ++k) {
      for (Index c = 0; c < cols; ++c) panel[k * kCols + c] = x[(j0 + c) * stride + k];
      for (Index c = cols; c < kCols; ++c) panel[k * kCols + c] = 0.0f;
    }
  }
}

// x = Aᵀ for columns first … first + n − 1 of A [K, ·] (row k at a + k · stride), into `out` as
// pack_rhs would pack that x [n, K]: the all-frames products' left side (nn/frames_product.hpp).
inline void pack_rhs_transposed(const float* a, Index stride, Index first, Index n, Index K, float* out) {
  for (Index j0 = 0; j0 < n; j0 += kCols) {
    float* panel = out + j0 * K;
    const Index cols = std::min(kCols, n - j0);
    for (Index k = 0; k < K; ++k) {
      const float* row = a + k * stride + first + j0;
      for (Index c = 0; c < cols; ++c) panel[k * kCols + c] = row[c];
      for (Index c = cols; c < kCols; ++c) panel[k * kCols + c] = 0.0f;
    }
  }
}

#if defined(__AVX512F__)

// One tile: V vectors of a panel of A by one panel of x over all of K, added to C at (row j0,
// column r0) for its `rows` valid rows of A and `cols` valid rows of x.
template <int V>
inline void tile(const float* a, const float* x, Index K, float* C, Index ldc, Index rows, Index cols) {
  __m512 acc[V][kCols];
#pragma GCC unroll 8
  for (int c = 0; c < kCols; ++c)
#pragma GCC unroll 3
    for (int v = 0; v < V; ++v) acc[v][c] = _mm512_setzero_ps();
  for (Index k = 0; k < K; ++k) {
    // The weight's stream comes from L2 (a panel of 48 · 1024 floats is 192 KiB): ask for it a
    // few steps of k ahead, one line per vector.
#pragma GCC unroll 3
    for (int v = 0; v < V; ++v)
      _mm_prefetch(reinterpret_cast<const char*>(a + (k + 8) * V * kVector + v * kVector), _MM_HINT_T0);
    __m512 w[V];
#pragma GCC unroll 3
    for (int v = 0; v < V; ++v) w[v] = _mm512_loadu_ps(a + k * V * kVector + v * kVector);
#pragma GCC unroll 8
    for (int c = 0; c < kCols; ++c) {
      const __m512 b = _mm512_set1_ps(x[k * kCols + c]);
#pragma GCC unroll 3
      for (int v = 0; v < V; ++v) acc[v][c] = _mm512_fmadd_ps(w[v], b, acc[v][c]);
    }
  }
  for (int c = 0; c < cols; ++c)
    for (int v = 0; v < V; ++v) {
      float* out = C + c * ldc + v * kVector;
      const Index left = rows - v * kVector;
      if (left >= kVector) {
        _mm512_storeu_ps(out, _mm512_add_ps(_mm512_loadu_ps(out), acc[v][c]));
      } else {
        const __mmask16 m = __mmask16((1u << left) - 1);
        _mm512_mask_storeu_ps(out, m, _mm512_add_ps(_mm512_maskz_loadu_ps(m, out), acc[v][c]));
      }
    }
}

// C [n, R] (row b at C + b · ldc) += x · Aᵀ, A packed by pack_lhs, x by pack_rhs. A panel of A
// meets every panel of x before the next, so that it is read from L2 n / 8 times and the weight
// streams from memory once.
inline void add_product(const float* a, Index R, Index K, const float* x, Index n, float* C, Index ldc) {
  for (Index p = 0; p < panels(R); ++p) {
    const Index r0 = p * kPanelRows, rows = std::min(kPanelRows, R - r0);
    const float* panel = a + r0 * K;
    for (Index j0 = 0; j0 < n; j0 += kCols) {
      const Index cols = std::min(kCols, n - j0);
      float* c = C + j0 * ldc + r0;
      const float* xp = x + j0 * K;
      if (rows > 2 * kVector)
        tile<3>(panel, xp, K, c, ldc, rows, cols);
      else if (rows > kVector)
        tile<2>(panel, xp, K, c, ldc, rows, cols);
      else
        tile<1>(panel, xp, K, c, ldc, rows, cols);
    }
  }
}

#else

// Never called: product_kernel() chooses the tile kernel only where the build has AVX-512.
inline void add_product(const float*, Index, Index, const float*, Index, float*, Index) {
  throw std::logic_error("nn::detail::tile::add_product: this build has no AVX-512");
}

#endif

}  // namespace nn::detail::tile
