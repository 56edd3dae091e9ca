#pragma once
// The machine's arithmetic peak, measured: what no product can beat, so the fraction of it that a
// product reaches says how good its kernel is (docs/performance.md, "The real ceiling").
//
// A register-only loop of independent fused multiply-adds on the widest vectors the build has
// (AVX-512: 16 floats; AVX2: 8; else 4 as plain arithmetic). Each core has some FMA pipes of a
// latency of a few cycles; enough independent chains (here 16 accumulators) keep every pipe busy
// every cycle, and nothing is read from memory, so the rate is the cores' and nothing else's.

#include <string>

namespace nn {

struct FmaPeak {
  double gflops;  // float operations a second (an FMA counts as 2), summed over the threads
  int threads;
  int vector_floats;  // floats a vector instruction of the build holds
  std::string isa;    // "avx512f", "avx2+fma" or "generic"
};

// Every thread runs the loop at once for about `seconds`; the best of `repeats` runs is reported.
FmaPeak measure_fma_peak(int threads, double seconds = 0.2, int repeats = 3);

}  // namespace nn
