#pragma once
// The rows of a batch never meet in a recurrence: clip b's state at frame t depends on clip b's
// inputs and states only, forward and backward. So a fused GRU op cuts its batch into one part
// per thread, and each thread runs its rows through every frame, against the whole packed
// weight (nn/packed_product.hpp), with no synchronization until the last frame. Cutting the
// weight's rows instead would need a barrier at every frame, and leave the gates, the readout and
// the small products to one thread between them.
//
//   const nn::detail::BatchParts parts = nn::detail::batch_parts(B);
//   nn::detail::for_each_part(parts, [&](Index begin, Index rows) { ...rows begin … begin + rows − 1... });
//
// Every part starts on a multiple of the product kernel's nr rows, so each row meets the same
// arithmetic whatever the number of threads, and the recurrence's results do not depend on it
// (gru_fused_test). (Eigen's kernel sums a group of nr rows with other accumulators than a lone
// row: parts cut elsewhere change the last bits.)

#include <algorithm>
#include <exception>

#include <Eigen/Core>

#include "autodiff/tensor.hpp"

namespace nn::detail {

using ad::Index;

// Below this many rows a part is not worth a thread.
inline constexpr Index kMinPartRows = 8;

struct BatchParts {
  Index B, count, rows;  // count parts of `rows` rows each, the last of what remains of B
  Index begin(Index p) const { return p * rows; }
  Index size(Index p) const { return std::min(B, (p + 1) * rows) - p * rows; }
};

// n items (rows, or columns for add_column_sums) cut into as many parts as Eigen has threads
// (Eigen::nbThreads(): --threads, or OMP_NUM_THREADS), each a multiple of `align` items and
// none smaller than `min_part`, so that a short range stays on one thread.
inline BatchParts split_for_threads(Index n, Index align, Index min_part) {
  if (n <= 0) return {n, 0, 0};  // nothing to run
  const Index wanted = std::max<Index>(1, std::min<Index>(Eigen::nbThreads(), n / min_part));
  const Index each = ((n + wanted - 1) / wanted + align - 1) / align * align;
  return {n, (n + each - 1) / each, each};
}

// A batch's parts: multiples of the product kernel's nr rows, at least kMinPartRows each.
template <typename T = float>
BatchParts batch_parts(Index B) {
  return split_for_threads(B, Eigen::internal::gebp_traits<T, T>::nr, kMinPartRows);
}

// body(begin, rows) for every part, each on a thread of its own. An exception cannot leave an
// OpenMP region (the runtime would end the program), so each part's is caught on its thread and
// the first is rethrown here, after every thread has finished. The ops check their shapes and size
// their tensors before they call this; what can still throw inside is add_product's buffer for x,
// allocated in a thread's first products: its std::bad_alloc reaches the caller like any other.
template <typename F>
void for_each_part(const BatchParts& parts, F&& body) {
  std::exception_ptr error;
#ifdef _OPENMP
#pragma omp parallel for num_threads(parts.count) schedule(static, 1) if (parts.count > 1)
#endif
  for (Index p = 0; p < parts.count; ++p) {
    try {
      body(parts.begin(p), parts.size(p));
    } catch (...) {
#ifdef _OPENMP
#pragma omp critical(mwae_for_each_part_error)
#endif
      if (!error) error = std::current_exception();
    }
  }
  if (error) std::rethrow_exception(error);
}

}  // namespace nn::detail
