#pragma once
// The machine's read bandwidth, measured: the second ceiling of a roofline beside the FMA peak
// (nn/fma_peak.hpp). A kernel that reads b bytes for every f FLOP can run no faster than
// bandwidth × f / b, so the two rates together say whether a part of the step is bound by its
// arithmetic or by its loads (docs/performance.md, "The roofline of the step").
//
// Every thread sums its share of an int32 array with eight independent vector accumulators (the
// widest vectors the build has), again and again: enough loads in flight to keep the memory
// system busy, and nothing else in the loop. The array's size picks the level it is read from:
// far beyond the last-level cache, it is the memory's rate; a few MB, a cache's. The sum is
// checked against the array's known contents, so a loop that skipped part of its reads fails
// rather than reporting a rate it never reached.

#include <cstddef>

namespace nn {

struct ReadBandwidth {
  double gbps;  // bytes read a second, in 10⁹, summed over the threads
  int threads;
  std::size_t bytes;  // the array's size
};

// Each of `threads` threads reads its share of a `bytes` array about `seconds` long; the best of
// `repeats` runs is reported. Throws std::invalid_argument on threads < 1, bytes < 4 kB, seconds
// not in (0, 10⁶) or repeats < 1.
ReadBandwidth measure_read_bandwidth(int threads, std::size_t bytes, double seconds = 0.2, int repeats = 3);

}  // namespace nn
