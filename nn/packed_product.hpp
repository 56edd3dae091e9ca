#pragma once
// Products with a weight packed once: C [n, R] += x [n, K] · Aᵀ for many x and one A.
//
// Eigen's product copies both operands into its kernel's panel layout ("packs" them) on every
// call. A recurrence multiplies by the same weight at every frame, so T calls would repack the
// same numbers T times: a fifth of a GRU's time at H = 1024. Here the weight is packed once per
// sweep and every frame calls Eigen's own kernel (gebp) on it, packing only the frame's rows:
// the same kernel, blocking and sums as `C.noalias() += x * Aᵀ`, and 20–45% faster per product
// (B 32, H 256 and 1024). It uses Eigen 3.4's internal API, which the build requires;
// gru_fused_test holds the result to Eigen's product.
//
// The blocking (panels of mc rows of A by kc of K) is chosen once for a batch of N rows, and a
// product may take any n ≤ N of them: nn/batch_parts.hpp runs the parts of a batch on their own
// threads, each part's rows against the whole weight. Every entry of C is summed by the same
// kernel over the same blocks of K whatever rows share the call, so the numbers do not depend
// on how the batch is cut, as long as the cuts fall on multiples of the kernel's nr rows.
//
//   Tensor<float> packed;
//   nn::detail::pack_weight<float, Eigen::RowMajor>(W.data(), 3 * H, H, B, packed);  // once
//   for (...) nn::detail::add_product<float>(packed, 3 * H, H, B, h, g);              // g += h Wᵀ

#include <algorithm>

#include <Eigen/Core>

#include "autodiff/tensor.hpp"

namespace nn::detail {

using ad::Index;
using ad::Tensor;

namespace ei = Eigen::internal;

// A view of rows or columns of a Tensor (a block of a row-major matrix, no copy).
template <typename T>
using Rows = Eigen::Ref<Tensor<T>>;
template <typename T>
using ConstRows = const Eigen::Ref<const Tensor<T>>&;

// Each panel starts 64 bytes after a multiple of the packed buffer's start (which Eigen's
// allocator aligns to the widest packet), so that every panel is as aligned as the buffer.
template <typename T>
Index panel_aligned(Index offset) {
  constexpr Index step = std::max<Index>(1, 64 / Index(sizeof(T)));
  return (offset + step - 1) / step * step;
}

// Eigen's one-thread cache blocking for A [R, K] times N rows, and where each panel of the
// packed weight starts: panel (i, k) holds rows i·mc … of A by columns k·kc …, row block after
// row block, every panel aligned.
struct PanelBlocking {
  Index R, K, mc, kc;
  Index row_blocks() const { return (R + mc - 1) / mc; }
  Index k_blocks() const { return (K + kc - 1) / kc; }
  Index rows(Index i) const { return std::min(mc, R - i * mc); }
  Index depth(Index k) const { return std::min(kc, K - k * kc); }
  template <typename T>
  Index row_block_size(Index i) const {
    return (k_blocks() - 1) * panel_aligned<T>(rows(i) * kc) + panel_aligned<T>(rows(i) * depth(k_blocks() - 1));
  }
  template <typename T>
  Index offset(Index i, Index k) const {
    return i * row_block_size<T>(0) + k * panel_aligned<T>(rows(i) * kc);
  }
  template <typename T>
  Index size() const {
    return (row_blocks() - 1) * row_block_size<T>(0) + row_block_size<T>(row_blocks() - 1);
  }
};

template <typename T>
PanelBlocking panel_blocking(Index R, Index K, Index N) {
  Index kc = K, mc = R, nc = N;
  ei::computeProductBlockingSizes<T, T, Index>(kc, mc, nc, 1);
  return {R, K, mc, kc};
}

// packed = A [R, K] in the kernel's layout, for products with up to N rows. `Order` is how A's
// numbers lie in memory: RowMajor for A = W, ColMajor for A = Wᵀ read from W's storage. The
// panels are independent copies, so both cores share them.
template <typename T, int Order>
void pack_weight(const T* A, Index R, Index K, Index N, Tensor<T>& packed) {
  using Traits = ei::gebp_traits<T, T>;
  using Mapper = ei::const_blas_data_mapper<T, Index, Order>;
  const PanelBlocking b = panel_blocking<T>(R, K, N);
  const Mapper a(A, Order == Eigen::RowMajor ? K : R);
  packed.resize(b.size<T>(), 1);
  const Index panels = b.row_blocks() * b.k_blocks();
#ifdef _OPENMP
#pragma omp parallel for num_threads(Eigen::nbThreads()) schedule(static) if (panels > 1 && R * K >= (Index(1) << 16))
#endif
  for (Index p = 0; p < panels; ++p) {
    ei::gemm_pack_lhs<T, Index, Mapper, Traits::mr, Traits::LhsProgress, typename Traits::LhsPacket4Packing, Order> pack;
    const Index i = p / b.k_blocks(), k = p % b.k_blocks();
    pack(packed.data() + b.offset<T>(i, k), a.getSubMapper(i * b.mc, k * b.kc), b.depth(k), b.rows(i));
  }
}

// C [n, R] += x [n, K] · Aᵀ, with A packed by pack_weight for these R, K and N ≥ n. Each thread
// packs its x into a buffer of its own, kept for the thread's life, so a step allocates nothing.
template <typename T>
void add_product(const Tensor<T>& packed, Index R, Index K, Index N, ConstRows<T> x, Rows<T> C) {
  using Traits = ei::gebp_traits<T, T>;
  using XMapper = ei::const_blas_data_mapper<T, Index, Eigen::ColMajor>;  // xᵀ [K, n]: x's rows
  using CMapper = ei::blas_data_mapper<T, Index, Eigen::ColMajor, Eigen::Unaligned, 1>;  // Cᵀ [R, n]
  const Index n = x.rows();
  const PanelBlocking b = panel_blocking<T>(R, K, N);
  eigen_assert(packed.size() == b.size<T>() && n <= N && "add_product: the weight was packed for another R, K or N");
  const XMapper xt(x.data(), x.outerStride());
  const CMapper ct(C.data(), C.outerStride());
  // x's k-th panel of K starts at x_offset(k).
  auto x_offset = [&](Index k) { return k * panel_aligned<T>(b.kc * n); };
  static thread_local Tensor<T> x_packed;
  if (x_packed.size() < x_offset(b.k_blocks())) x_packed.resize(x_offset(b.k_blocks()), 1);
  ei::gemm_pack_rhs<T, Index, XMapper, Traits::nr, Eigen::ColMajor> pack_x;
  ei::gebp_kernel<T, T, Index, CMapper, Traits::mr, Traits::nr> kernel;
  for (Index k = 0; k < b.k_blocks(); ++k) pack_x(x_packed.data() + x_offset(k), xt.getSubMapper(k * b.kc, 0), b.depth(k), n);
  for (Index i = 0; i < b.row_blocks(); ++i)
    for (Index k = 0; k < b.k_blocks(); ++k)
      kernel(ct.getSubMapper(i * b.mc, 0), packed.data() + b.offset<T>(i, k), x_packed.data() + x_offset(k), b.rows(i),
             b.depth(k), n, T(1));
}

}  // namespace nn::detail
