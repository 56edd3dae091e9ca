#pragma once
// The products over all the frames of a sequence at once: a weight's gradient is a sum over the
// frames, dW += Σ_f dg_fᵀ h_f, which stacks the frames' rows into one product with the T·B rows as
// its depth:
//
//   C [R, N] += Aᵀ B,   A [K, R], B [K, N]   (dW_hh += dGᵀ S: R = 3H, N = H, K = T·B)
//
// At H = 1024 the two recurrences' weight gradients are 20 of a training step's 64 GFLOP. In float
// with our kernel (nn/tile_kernel.hpp's 48 × 8 tile) they run 1.4× as fast as Eigen's product on
// one core (bench/product_bench.cpp, FramesProduct): Bᵀ is packed as the kernel's weight, once, and
// Aᵀ a chunk of kFramesChunk of its rows at a time into each thread's own buffer, the depth whole as in
// the frame products. The threads share Bᵀ's packing by panels and C by rows. Every entry is summed
// over k in order, so the numbers do not depend on the thread count. Elsewhere (double, Jet,
// MWAE_KERNEL=eigen, no AVX-512) it is Eigen's `C.noalias() += A.transpose() * B`.

#include <algorithm>
#include <type_traits>

#include "nn/packed_product.hpp"
#include "nn/thread_parts.hpp"
#include "nn/tile_kernel.hpp"

namespace nn::detail {

// Rows of Aᵀ packed at a time: 128 rows of a depth of 1600 are 0.8 MB, which stays in L2 while
// every panel of Bᵀ meets it.
inline constexpr Index kFramesChunk = 128;

// Each thread's chunk of Aᵀ, and the caller's packed Bᵀ: kept for the thread's life, so that a
// step allocates nothing once the first has sized them.
inline Tensor<float>& frames_chunk() {
  thread_local Tensor<float> buffer;
  return buffer;
}
inline Tensor<float>& frames_weight() {
  thread_local Tensor<float> buffer;
  return buffer;
}

template <typename T>
void add_frames_product(ConstRows<T> A, ConstRows<T> B, Rows<T> C) {
  const Index K = A.rows(), R = A.cols(), N = B.cols();
  eigen_assert(B.rows() == K && C.rows() == R && C.cols() == N && "add_frames_product: C [R, N] += Aᵀ [R, K] B [K, N]");
  if constexpr (std::is_same_v<T, float>) {
    if (tile::kAvailable && product_kernel() == Kernel::tile) {
      if (K == 0 || R == 0 || N == 0) return;
      Tensor<float>& weight = frames_weight();
      const Index threads = std::max<Index>(1, std::min<Index>(Eigen::nbThreads(), R / tile::kCols));
      const auto prepare = [&](const Team& team) {
        if (team.thread == 0 && weight.size() < tile::lhs_size(N, K)) resize_or_keep(weight, tile::lhs_size(N, K));
        if (frames_chunk().size() < tile::rhs_size(kFramesChunk, K))
          resize_or_keep(frames_chunk(), tile::rhs_size(kFramesChunk, K));
      };
      in_parallel(threads, prepare, [&](const Team& team, const Barrier& sync) {
        tile::pack_lhs([&](Index r, Index k) { return B(k, r); }, N, K, weight.data(), team.thread, team.size);
        sync();
        float* x = frames_chunk().data();
        const Range rows = team.share(R, tile::kCols);
        for (Index r0 = rows.begin; r0 < rows.begin + rows.count; r0 += kFramesChunk) {
          const Index n = std::min(kFramesChunk, rows.begin + rows.count - r0);
          tile::pack_rhs_transposed(A.data(), A.outerStride(), r0, n, K, x);
          tile::add_product(weight.data(), N, K, x, n, C.data() + r0 * C.outerStride(), C.outerStride());
        }
      });
      return;
    }
  }
  C.noalias() += A.transpose() * B;
}

}  // namespace nn::detail
