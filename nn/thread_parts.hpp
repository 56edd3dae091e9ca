#pragma once
// How the fused ops share their work among the threads (Eigen::nbThreads(): --threads, or
// OMP_NUM_THREADS).
//
// A recurrence's frames come one after the other, so the threads share the frames' work in one
// of two ways (frame_share):
// - by batch rows, when each thread gets at least kMinPartRows of them: each runs its rows through
//   every frame against the whole weight, and the threads never wait for each other within a
//   sweep, so a thread that the system preempts holds up its partner once a sweep, not once a frame;
// - by hidden units, for a smaller batch, which could not use a second core otherwise: each thread
//   owns a part of the units (its rows of the weights that make their gates, and the gates
//   themselves), reads only its part of each weight at every frame, and the threads meet at a
//   barrier once or twice a frame, when a frame's state is whole.
// docs/performance.md ("Sharing a frame") has the measurements behind the choice.
//
//   nn::detail::in_parallel(nn::detail::recurrence_threads(H), prepare, [&](const Team& team, const Barrier& sync) {
//     const FrameShare share = frame_share<float>(team, B, H);   // its rows and its units
//     for (...) { ... frame f's share ...; if (share.by_units) sync(); }
//   });
//
// Cut by units, each thread packs its own rows of the weights (nn/packed_product.hpp: weight_part),
// so the parts are as even as whole packets allow. Eigen's kernel sums a row by its place in a
// packed panel, so the results depend on the number of threads, to rounding (gru_fused_test).
//
// for_each_part runs independent parts (the columns of a bias's gradient, say) without barriers.

#include <algorithm>
#include <atomic>
#include <exception>

#include <Eigen/Core>
#ifdef _OPENMP
#include <omp.h>
#endif

#include "autodiff/tensor.hpp"

namespace nn::detail {

using ad::Index;

struct Parts {
  Index n, count, each;  // count parts of `each` items, the last of what remains of n
  Index begin(Index p) const { return p * each; }
  Index size(Index p) const { return std::min(n, (p + 1) * each) - p * each; }
};

// n items cut into as many parts as Eigen has threads, each a multiple of `align` items and none
// smaller than `min_part`, so that a short range stays on one thread.
inline Parts split_for_threads(Index n, Index align, Index min_part) {
  if (n <= 0) return {n, 0, 0};  // nothing to run
  const Index wanted = std::max<Index>(1, std::min<Index>(Eigen::nbThreads(), n / min_part));
  const Index each = ((n + wanted - 1) / wanted + align - 1) / align * align;
  return {n, (n + each - 1) / each, each};
}

// Below this many hidden units a thread does not pay for its barriers.
inline constexpr Index kMinPartUnits = 16;

// How many threads a recurrence of H hidden units takes: Eigen's, as long as each has its units.
inline Index recurrence_threads(Index H) {
  return std::max<Index>(1, std::min<Index>(Eigen::nbThreads(), H / kMinPartUnits));
}

// From this many batch rows a thread, a recurrence's threads take rows, not units.
inline constexpr Index kMinPartRows = 16;

// The first item and the count of a thread's part.
struct Range {
  Index begin, count;
};

// One thread of an in_parallel region: its number and how many share the work.
struct Team {
  Index thread, size;
  // Its part of n items cut into `size` parts, each a multiple of `align` items (the last takes
  // what remains; a thread may get none).
  Range share(Index n, Index align) const {
    const Index each = ((n + size - 1) / size + align - 1) / align * align;
    const Index begin = std::min(n, thread * each);
    return {begin, std::min(n, begin + each) - begin};
  }
  // Its part of a recurrence's units, or of a readout's outputs: whole packets of T, so that its
  // gates run on whole vectors.
  template <typename T>
  Range share_rows(Index n) const {
    return share(n, Eigen::internal::packet_traits<T>::size);
  }
};

// A thread's share of a recurrence of B rows and H units: a part of the batch with every unit,
// when each thread gets kMinPartRows rows (the threads then never wait for each other within a
// sweep), or else the whole batch with a part of the units (they meet once a frame).
struct FrameShare {
  Range rows, units;
  bool by_units;
};

template <typename T>
FrameShare frame_share(const Team& team, Index B, Index H) {
  if (B >= kMinPartRows * team.size) return {team.share(B, Eigen::internal::gebp_traits<T, T>::nr), Range{0, H}, false};
  return {Range{0, B}, team.share_rows<T>(H), true};
}

// All threads of an in_parallel region wait in it until every one has reached it.
struct Barrier {
  void operator()() const {
#ifdef _OPENMP
#pragma omp barrier
#endif
  }
};

// body(begin, count) for every part, each on a thread of its own. An exception cannot leave an
// OpenMP region (the runtime would end the program), so each part's is caught on its thread and
// the first is rethrown here, after every thread has finished.
template <typename F>
void for_each_part(const Parts& parts, F&& body) {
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

// A region of `threads` threads (fewer if the runtime gives fewer; each thread learns its Team):
// prepare(team) first on every thread (what can throw: the buffers a thread allocates, such as
// PackedRows::reserve), then, unless one of them threw, body(team, sync) on every thread, where
// sync() is a barrier of all of them. A thread that left the body early would leave the others at
// a barrier forever, so the body must not throw (it runs on memory that is already there);
// prepare's exception is rethrown here.
template <typename Prepare, typename Body>
void in_parallel(Index threads, Prepare&& prepare, Body&& body) {
  std::exception_ptr error;
  std::atomic<bool> failed{false};
  const Barrier sync;
#ifdef _OPENMP
#pragma omp parallel num_threads(threads) if (threads > 1)
#endif
  {
#ifdef _OPENMP
    const Team team{omp_get_thread_num(), omp_get_num_threads()};
#else
    const Team team{0, 1};
#endif
    try {
      prepare(team);
    } catch (...) {
#ifdef _OPENMP
#pragma omp critical(mwae_in_parallel_error)
#endif
      if (!error) error = std::current_exception();
      failed = true;
    }
    sync();
    if (!failed) body(team, sync);
  }
  if (error) std::rethrow_exception(error);
}

}  // namespace nn::detail
