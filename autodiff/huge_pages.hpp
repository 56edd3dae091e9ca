#pragma once
// resize_streamed(t, rows, cols): t.resize(rows, cols), and when that allocates a large block, the
// kernel's advice to back it with transparent huge pages (2 MiB) before anything touches it.
//
// A fresh block from malloc is mapped lazily: its first write to each 4 KiB page faults into the
// kernel. On the VMs we run on a fault costs about 9 µs, so the encoder's input product for 256
// clips ([12800, 768] floats, 39 MB) took 84 ms to write the bias rows into fresh memory, four times
// the recurrence that follows. A huge page faults once for 512 small ones. A training step reuses
// its tape's memory and never faults after the first step; inference (sample, reconstruct, evaluate)
// builds a new tape for each call, so its large buffers are fresh every time.
//
// Debian's kernels default to THP "madvise": huge pages only where asked, which this does. Under
// "always" it changes nothing, and under "never" the advice is ignored. The advice stays with the
// address range: a block that malloc carved from its heap, not mapped alone, leaves it to whatever
// is allocated there later, which then also faults in 2 MiB at a time.

#include <cstdint>

#if __has_include(<sys/mman.h>)
#include <sys/mman.h>
#endif

#include "autodiff/tensor.hpp"

namespace ad {

template <typename T>
void resize_streamed(Tensor<T>& t, Index rows, Index cols) {
  [[maybe_unused]] const Index before = t.size();
  t.resize(rows, cols);
#ifdef MADV_HUGEPAGE
  constexpr std::uintptr_t kHugePage = std::uintptr_t(2) << 20;
  // Eigen allocates anew exactly when the size changes (the new block may start where the old one
  // did); the same size keeps the block, which was touched already.
  if (t.size() == before) return;
  const auto begin = reinterpret_cast<std::uintptr_t>(t.data());
  const std::uintptr_t end = begin + sizeof(T) * std::uintptr_t(t.size());
  const std::uintptr_t first = (begin + kHugePage - 1) & ~(kHugePage - 1), last = end & ~(kHugePage - 1);
  // Advice only: when the kernel declines, the block is used as it is.
  if (last > first) (void)madvise(reinterpret_cast<void*>(first), last - first, MADV_HUGEPAGE);
#endif
}

}  // namespace ad
