#pragma once
// Products with a weight packed once: C [N, R] += x [N, K] · Aᵀ for many x and one A.
//
// Eigen's product copies both operands into its kernel's panel layout ("packs" them) on every
// call. A recurrence multiplies by the same weight at every frame, so T calls would repack the
// same numbers T times: a fifth of a GRU's time at H = 1024. Here the weight is packed once per
// sweep and every frame calls Eigen's own kernel (gebp) on it, packing only the frame's N rows:
// the same kernel, blocking and sums as `C.noalias() += x * Aᵀ`, and 20–45% faster per product
// (B 32, H 256 and 1024). It uses Eigen 3.4's internal API, which the build requires;
// gru_fused_test holds the result to Eigen's product.
//
// Threads: A's rows are cut into as many parts as Eigen has threads (Eigen::nbThreads(); each
// part at least kMinPartRows rows), each part packed on its own, and a product runs the parts
// in parallel with OpenMP, each thread packing the N rows of x itself (a few kB), so that a
// frame's product needs no synchronization but the barrier at its end. Every entry of C is
// summed by the same kernel over the same blocks of K whatever the parts, so the results do not
// depend on the number of threads.
//
//   Tensor<float> packed, x_packed;
//   nn::detail::pack_weight<float, Eigen::RowMajor>(W.data(), 3 * H, H, B, packed);  // once
//   for (...) nn::detail::add_product<float>(packed, 3 * H, H, h, x_packed, g);        // g += h Wᵀ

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

// Below this many rows a part's product is too short to be worth a thread's start.
inline constexpr Index kMinPartRows = 96;

// Eigen's cache blocking for the whole product, shared by all parts: panels of mc rows of A by
// kc of K. Each part's rows start at a multiple of the kernel's mr rows.
struct PanelBlocking {
  Index mc, kc, parts, part_rows;
  Index begin(Index p, Index R) const { return std::min(R, p * part_rows); }
  Index end(Index p, Index R) const { return std::min(R, (p + 1) * part_rows); }
};

template <typename T>
PanelBlocking panel_blocking(Index R, Index K, Index N) {
  Index kc = K, mc = R, nc = N;
  ei::computeProductBlockingSizes<T, T, Index>(kc, mc, nc, 1);
  constexpr Index mr = ei::gebp_traits<T, T>::mr;
  const Index parts = std::max<Index>(1, std::min<Index>(Eigen::nbThreads(), R / kMinPartRows));
  const Index part_rows = ((R + parts - 1) / parts + mr - 1) / mr * mr;
  return {mc, kc, parts, part_rows};
}

// Each panel starts on a 64-byte boundary, as the kernel's aligned loads expect.
template <typename T>
Index panel_aligned(Index offset) {
  constexpr Index step = std::max<Index>(1, 64 / Index(sizeof(T)));
  return (offset + step - 1) / step * step;
}

// Where part p's panels start in the packed weight: the parts before it, each panel aligned.
template <typename T>
Index part_offset(const PanelBlocking& b, Index p, Index R, Index K) {
  Index offset = 0;
  for (Index q = 0; q < p; ++q) {
    const Index rows = b.end(q, R) - b.begin(q, R);
    offset = panel_aligned<T>(offset + rows * K + ((rows + b.mc - 1) / b.mc) * ((K + b.kc - 1) / b.kc) * panel_aligned<T>(1));
  }
  return offset;
}

// packed = A [R, K] in the kernel's layout, for products with N rows. `Order` is how A's
// numbers lie in memory: RowMajor for A = W, ColMajor for A = Wᵀ read from W's storage.
template <typename T, int Order>
void pack_weight(const T* A, Index R, Index K, Index N, Tensor<T>& packed) {
  using Traits = ei::gebp_traits<T, T>;
  using Mapper = ei::const_blas_data_mapper<T, Index, Order>;
  ei::gemm_pack_lhs<T, Index, Mapper, Traits::mr, Traits::LhsProgress, typename Traits::LhsPacket4Packing, Order> pack;
  const PanelBlocking b = panel_blocking<T>(R, K, N);
  const Mapper a(A, Order == Eigen::RowMajor ? K : R);
  packed.resize(part_offset<T>(b, b.parts, R, K), 1);
  for (Index p = 0; p < b.parts; ++p) {
    Index offset = part_offset<T>(b, p, R, K);
    for (Index i = b.begin(p, R); i < b.end(p, R); i += b.mc)
      for (Index k = 0; k < K; k += b.kc) {
        const Index mc = std::min(b.mc, b.end(p, R) - i), kc = std::min(b.kc, K - k);
        pack(packed.data() + offset, a.getSubMapper(i, k), kc, mc);
        offset = panel_aligned<T>(offset + mc * kc);
      }
  }
}

// C [N, R] += x [N, K] · Aᵀ, with A packed by pack_weight for these R, K, N; x_packed is scratch.
template <typename T>
void add_product(const Tensor<T>& packed, Index R, Index K, ConstRows<T> x, Tensor<T>& x_packed, Rows<T> C) {
  using Traits = ei::gebp_traits<T, T>;
  using XMapper = ei::const_blas_data_mapper<T, Index, Eigen::ColMajor>;  // xᵀ [K, N]: x's rows
  using CMapper = ei::blas_data_mapper<T, Index, Eigen::ColMajor, Eigen::Unaligned, 1>;  // Cᵀ [R, N]
  const Index N = x.rows();
  const PanelBlocking b = panel_blocking<T>(R, K, N);
  const XMapper xt(x.data(), x.outerStride());
  const CMapper ct(C.data(), C.outerStride());
  // Each thread's copy of packed x; x_offset(k) is where the k-th panel of K starts in it.
  const Index x_size = panel_aligned<T>(((K + b.kc - 1) / b.kc) * panel_aligned<T>(b.kc * N));
  auto x_offset = [&](Index k) { return (k / b.kc) * panel_aligned<T>(b.kc * N); };
  x_packed.resize(b.parts * x_size, 1);
#ifdef _OPENMP
#pragma omp parallel for num_threads(b.parts) schedule(static, 1) if (b.parts > 1)
#endif
  for (Index p = 0; p < b.parts; ++p) {
    ei::gemm_pack_rhs<T, Index, XMapper, Traits::nr, Eigen::ColMajor> pack_x;
    ei::gebp_kernel<T, T, Index, CMapper, Traits::mr, Traits::nr> kernel;
    T* mine = x_packed.data() + p * x_size;
    for (Index k = 0; k < K; k += b.kc) pack_x(mine + x_offset(k), xt.getSubMapper(k, 0), std::min(b.kc, K - k), N);
    Index offset = part_offset<T>(b, p, R, K);
    for (Index i = b.begin(p, R); i < b.end(p, R); i += b.mc)
      for (Index k = 0; k < K; k += b.kc) {
        const Index mc = std::min(b.mc, b.end(p, R) - i), kc = std::min(b.kc, K - k);
        kernel(ct.getSubMapper(i, 0), packed.data() + offset, mine + x_offset(k), mc, kc, N, T(1));
        offset = panel_aligned<T>(offset + mc * kc);
      }
  }
}

}  // namespace nn::detail
