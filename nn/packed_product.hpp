#pragma once
// Products with a weight packed once: C [n, R] += x [n, K] · Aᵀ for many x and one A.
//
// Eigen's product copies both operands into its kernel's panel layout ("packs" them) on every
// call. A recurrence multiplies by the same weight at every frame, so T calls would repack the
// same numbers T times: a fifth of a GRU's time at H = 1024. Here the weight is packed once per
// sweep and every frame calls a kernel on it, packing only the frame's rows. The kernel is ours
// for float where the build has AVX-512 (nn/tile_kernel.hpp: 94% of the FMA peak on a frame's
// product, where Eigen's reaches 66%), else Eigen's own (gebp): the same kernel, blocking and sums
// as `C.noalias() += x * Aᵀ`, and 20–45% faster per product than it (B 32, H 256 and 1024). Eigen's
// path uses Eigen 3.4's internal API, which the build requires; gru_fused_test holds the result to
// Eigen's product, tile_kernel_test ours to a triple loop.
//
// The blocking (panels of mc rows of A by kc of K) is chosen once for a batch of N rows, from the
// shapes only. A team of threads that shares a recurrence by hidden units (nn/thread_parts.hpp)
// shares each weight by its rows: each thread packs its own rows (weight_part, pack_weight_part)
// into its own part of one buffer, packs x once, and multiplies it by every group of rows it holds.
// A weight may hold several groups (a GRU's r, z and n thirds), each cut alike, so that a thread's
// units of all three gates come from its one part. A team that shares the batch instead packs the
// whole weight together, each thread its share of the panels, and every thread multiplies all of it.
//
//   Tensor<float> packed;                          // inside nn::detail::in_parallel, on each thread:
//   const WeightPart w = weight_part<float>(team, true, H, H, B, 3);  // its rows of each third of W
//   pack_weight_part<float, Eigen::RowMajor>(W.data(), H, w, team, packed);          // once a sweep
//   const float* hp = PackedRows<float>::pack(w.blocking, h);                   // once a frame
//   for (c : 0, 1, 2) add_packed_product<float>(packed.data() + w.offset, w.blocking, c, hp, B, g_c);
//
// Eigen's kernel sums a micro-panel's rows in one of several ways (at the end of a panel it sums
// even and odd k apart), and a row's place in its panel depends on how the rows are cut, so its
// numbers depend on the number of threads, to rounding. Ours sums every entry in one order: its
// numbers do not.

#include <algorithm>
#include <atomic>
#include <cstdlib>
#include <cstring>
#include <stdexcept>
#include <string>
#include <type_traits>

#include <Eigen/Core>

#include "autodiff/tensor.hpp"
#include "nn/thread_parts.hpp"
#include "nn/tile_kernel.hpp"

namespace nn::detail {

using ad::Index;
using ad::Tensor;

namespace ei = Eigen::internal;

// Which kernel the float products run: ours (nn/tile_kernel.hpp, the default where the build has
// AVX-512: 1.4x Eigen's on a frame's product) or Eigen's gebp (everywhere else, and double and Jet
// always). The environment's MWAE_KERNEL=tile|eigen chooses at start, set_product_kernel later
// (bench --kernel, the tests). Each blocking records the kernel it was made for, so a weight packed
// for one kernel is never multiplied by the other; change it only between sweeps.
enum class Kernel { eigen, tile };

inline std::atomic<Kernel>& kernel_choice() {
  static std::atomic<Kernel> choice = [] {
    const char* env = std::getenv("MWAE_KERNEL");
    if (env != nullptr && std::strcmp(env, "eigen") == 0) return Kernel::eigen;
    if (env == nullptr || std::strcmp(env, "tile") == 0) return tile::kAvailable ? Kernel::tile : Kernel::eigen;
    throw std::invalid_argument(std::string("MWAE_KERNEL=") + env + ": the kernels are 'eigen' and 'tile'");
  }();
  return choice;
}
inline Kernel product_kernel() { return kernel_choice().load(); }
// Returns the kernel in use after the call: the tile kernel only where the build has AVX-512.
inline Kernel set_product_kernel(Kernel k) {
  kernel_choice().store(k == Kernel::tile && !tile::kAvailable ? Kernel::eigen : k);
  return product_kernel();
}
inline const char* kernel_name(Kernel k) { return k == Kernel::tile ? "tile (AVX-512, 48x8)" : "eigen (gebp)"; }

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

// Eigen's one-thread cache blocking for a group of R rows of A [groups·R, K] times N rows, and
// where each panel of the packed weight starts: group g's panel (i, k) holds its rows i·mc … by
// columns k·kc …, row block after row block, group after group, every panel aligned.
//
// For the tile kernel (`tile`), a group is one block of all its rows by all of K (mc = R, kc = K),
// in nn/tile_kernel.hpp's layout.
struct PanelBlocking {
  Index R, K, mc, kc, groups = 1;
  bool tile = false;
  Index row_blocks() const { return (R + mc - 1) / mc; }
  Index k_blocks() const { return (K + kc - 1) / kc; }
  Index rows(Index i) const { return std::min(mc, R - i * mc); }
  Index depth(Index k) const { return std::min(kc, K - k * kc); }
  template <typename T>
  Index row_block_size(Index i) const {
    if (tile) return tile::lhs_size(R, K);
    return (k_blocks() - 1) * panel_aligned<T>(rows(i) * kc) + panel_aligned<T>(rows(i) * depth(k_blocks() - 1));
  }
  template <typename T>
  Index group_size() const {
    if (R == 0) return 0;
    return (row_blocks() - 1) * row_block_size<T>(0) + row_block_size<T>(row_blocks() - 1);
  }
  template <typename T>
  Index offset(Index g, Index i, Index k) const {
    return g * group_size<T>() + i * row_block_size<T>(0) + k * panel_aligned<T>(rows(i) * kc);
  }
  template <typename T>
  Index size() const {
    return groups * group_size<T>();
  }
};

// Eigen's one-thread blocking for these shapes (none for R = 0: a thread with no rows), or the
// tile kernel's one block for float when it is chosen.
template <typename T>
PanelBlocking panel_blocking(Index R, Index K, Index N, Index groups = 1) {
  if (R == 0) return {0, K, 1, std::max<Index>(K, 1), groups};
  if (std::is_same_v<T, float> && product_kernel() == Kernel::tile)
    return {R, K, R, std::max<Index>(K, 1), groups, true};
  Index kc = K, mc = R, nc = N;
  ei::computeProductBlockingSizes<T, T, Index>(kc, mc, nc, 1);
  return {R, K, mc, kc, groups};
}

// Rows r0 … r0 + b.R − 1 of each of the `groups` weights of R rows stacked in A [groups·R, K],
// into `out` in the kernel's layout, for products with up to N rows (b = panel_blocking(b.R, K, N,
// groups)). `Order` is how A's numbers lie in memory: RowMajor for A = W, ColMajor for A = Wᵀ read
// from W's storage.
template <typename T, int Order>
void pack_rows(const T* A, Index R, Index r0, const PanelBlocking& b, T* out, Index first = 0, Index step = 1) {
  if constexpr (std::is_same_v<T, float>) {
    if (b.tile) {  // the tile kernel's panels of 48 rows, each group's in turn, shared as Eigen's are
      const Index ld = Order == Eigen::RowMajor ? b.K : b.groups * R, per_group = tile::panels(b.R);
      for (Index g = 0; g < b.groups; ++g) {
        const Index row0 = g * R + r0;
        const auto a = [&](Index r, Index k) {
          return Order == Eigen::RowMajor ? A[(row0 + r) * ld + k] : A[k * ld + row0 + r];
        };
        const Index mine = ((first - g * per_group) % step + step) % step;  // this thread's first panel of group g
        tile::pack_lhs(a, b.R, b.K, out + b.offset<T>(g, 0, 0), mine, step);
      }
      return;
    }
  }
  using Traits = ei::gebp_traits<T, T>;
  using Mapper = ei::const_blas_data_mapper<T, Index, Order>;
  const Mapper a(A, Order == Eigen::RowMajor ? b.K : b.groups * R);
  ei::gemm_pack_lhs<T, Index, Mapper, Traits::mr, Traits::LhsProgress, typename Traits::LhsPacket4Packing, Order> pack;
  const Index per_group = b.row_blocks() * b.k_blocks();
  for (Index p = first; p < b.groups * per_group; p += step) {  // panels first, first + step, ...
    const Index g = p / per_group, i = p % per_group / b.k_blocks(), k = p % b.k_blocks();
    pack(out + b.offset<T>(g, i, k), a.getSubMapper(g * R + r0 + i * b.mc, k * b.kc), b.depth(k), b.rows(i));
  }
}

// A thread's part of a weight that a team shares by rows: its rows of each group (a multiple of
// the vector width, so that its gates run on whole packets), their blocking, and where its panels
// start in the buffer that holds every thread's part, one after the other. A team that shares a
// frame by batch rows (by_units false) multiplies the whole weight on every thread: one part, which
// the threads pack together (`shared`).
struct WeightPart {
  Range rows;
  PanelBlocking blocking;
  Index offset, total;  // its part's start, and the whole buffer's size
  bool shared;
};

template <typename T>
WeightPart weight_part(const Team& team, bool by_units, Index R, Index K, Index N, Index groups = 1) {
  if (!by_units) {
    const PanelBlocking b = panel_blocking<T>(R, K, N, groups);
    return {Range{0, R}, b, 0, b.size<T>(), team.size > 1};
  }
  WeightPart part{};
  Index at = 0;
  for (Index t = 0; t < team.size; ++t) {
    const Range rows = Team{t, team.size}.share_rows<T>(R);
    const PanelBlocking b = panel_blocking<T>(rows.count, K, N, groups);
    if (t == team.thread) part = {rows, b, at, 0, false};
    at += b.size<T>();
  }
  part.total = at;
  return part;
}

// The thread's part of A [groups·R, K] into `packed`, which holds part.total numbers: its own
// rows, or its share of the panels of a shared part. A thread reads its own part only, so only a
// shared part needs a barrier before the products.
template <typename T, int Order>
void pack_weight_part(const T* A, Index R, const WeightPart& part, const Team& team, Tensor<T>& packed) {
  eigen_assert(packed.size() == part.total && "pack_weight_part: the buffer is not sized for the team's parts");
  if (part.shared)
    pack_rows<T, Order>(A, R, 0, part.blocking, packed.data(), team.thread, team.size);
  else
    pack_rows<T, Order>(A, R, part.rows.begin, part.blocking, packed.data() + part.offset);
}

// x [n, K] in the kernel's layout for products with weights of this K (and blocking), in a buffer
// of the calling thread's own, kept for the thread's life, so that a step allocates nothing: pack
// it once and multiply it by every group and part of rows it meets (add_packed_product). Packing
// again on the same thread overwrites it. reserve() makes the buffer's room beforehand, so that a
// thread that must not throw later (between barriers) can take its allocation first.
// packed.resize(size, 1) with the strong guarantee: Eigen's resize frees the old block before it
// allocates the new one, and when that allocation throws, the tensor keeps its old size over freed
// memory. Here a failed allocation leaves `packed` as it was.
template <typename T>
void resize_or_keep(Tensor<T>& packed, Index size) {
  if (packed.size() == size) return;
  Tensor<T> fresh(size, 1);
  packed.swap(fresh);
}

template <typename T>
class PackedRows {
 public:
  static void reserve(const PanelBlocking& b, Index n) {
    Tensor<T>& buffer = storage();
    const Index size = b.tile ? tile::rhs_size(n, b.K) : offset(b, n, b.k_blocks());
    if (buffer.size() < size) resize_or_keep(buffer, size);
  }
  static const T* pack(const PanelBlocking& b, ConstRows<T> x) {
    using Traits = ei::gebp_traits<T, T>;
    using XMapper = ei::const_blas_data_mapper<T, Index, Eigen::ColMajor>;  // xᵀ [K, n]: x's rows
    const Index n = x.rows();
    reserve(b, n);
    T* data = storage().data();
    if constexpr (std::is_same_v<T, float>) {
      if (b.tile) {
        tile::pack_rhs(x.data(), x.outerStride(), n, b.K, data);
        return data;
      }
    }
    const XMapper xt(x.data(), x.outerStride());
    ei::gemm_pack_rhs<T, Index, XMapper, Traits::nr, Eigen::ColMajor> pack_x;
    for (Index k = 0; k < b.k_blocks(); ++k)
      pack_x(data + offset(b, n, k), xt.getSubMapper(k * b.kc, 0), b.depth(k), n);
    return data;
  }
  // x's k-th panel of K starts here
  static Index offset(const PanelBlocking& b, Index n, Index k) { return k * panel_aligned<T>(b.kc * n); }

 private:
  static Tensor<T>& storage() {
    static thread_local Tensor<T> buffer;
    return buffer;
  }
};

// What a team's thread takes before its body (in in_parallel's prepare, where an allocation may
// throw): thread 0 sizes the buffer of every thread's part, and each thread the room of its packed x
// of up to n rows. The body's first barrier comes after, so no thread packs into a buffer resized
// under it.
template <typename T>
void reserve_weight_part(const WeightPart& part, const Team& team, Index n, Tensor<T>& packed) {
  if (team.thread == 0) resize_or_keep(packed, part.total);
  PackedRows<T>::reserve(part.blocking, n);
}

// C [n, b.R] += x [n, K] · A_gᵀ for group g of a part packed by pack_rows (`packed` its start),
// with x packed by PackedRows::pack for the same blocking.
template <typename T>
void add_packed_product(const T* packed, const PanelBlocking& b, Index g, const T* x_packed, Index n, Rows<T> C) {
  using Traits = ei::gebp_traits<T, T>;
  using CMapper = ei::blas_data_mapper<T, Index, Eigen::ColMajor, Eigen::Unaligned, 1>;  // Cᵀ [R, n]
  eigen_assert(g < b.groups && C.cols() == b.R && C.rows() == n && "add_packed_product: C is not the part's shape");
  if constexpr (std::is_same_v<T, float>) {
    if (b.tile)
      return tile::add_product(packed + b.offset<T>(g, 0, 0), b.R, b.K, x_packed, n, C.data(), C.outerStride());
  }
  const CMapper ct(C.data(), C.outerStride());
  ei::gebp_kernel<T, T, Index, CMapper, Traits::mr, Traits::nr> kernel;
  for (Index i = 0; i < b.row_blocks(); ++i)
    for (Index k = 0; k < b.k_blocks(); ++k)
      kernel(ct.getSubMapper(i * b.mc, 0), packed + b.offset<T>(g, i, k), x_packed + PackedRows<T>::offset(b, n, k),
             b.rows(i), b.depth(k), n, T(1));
}

}  // namespace nn::detail
