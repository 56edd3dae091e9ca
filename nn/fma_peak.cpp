#include "nn/fma_peak.hpp"

#include <immintrin.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdint>
#include <cstring>
#include <stdexcept>
#include <thread>
#include <vector>

namespace nn {

namespace {

#if defined(__AVX512F__)
using Vec = __m512;
constexpr int kFloats = 16;
constexpr const char* kIsa = "avx512f";
inline Vec splat(float v) { return _mm512_set1_ps(v); }
inline Vec fma(Vec a, Vec b, Vec c) { return _mm512_fmadd_ps(a, b, c); }
#elif defined(__AVX2__) && defined(__FMA__)
using Vec = __m256;
constexpr int kFloats = 8;
constexpr const char* kIsa = "avx2+fma";
inline Vec splat(float v) { return _mm256_set1_ps(v); }
inline Vec fma(Vec a, Vec b, Vec c) { return _mm256_fmadd_ps(a, b, c); }
#else
struct Vec {
  float v[4];
};
constexpr int kFloats = 4;
constexpr const char* kIsa = "generic";
inline Vec splat(float x) { return {{x, x, x, x}}; }
inline Vec fma(Vec a, Vec b, Vec c) {
  for (int i = 0; i < 4; ++i) c.v[i] = a.v[i] * b.v[i] + c.v[i];
  return c;
}
#endif

// Not _mm512_reduce_add_ps: GCC 12 warns inside it (-Wuninitialized).
inline float sum(const Vec& v) {
  float f[kFloats];
  std::memcpy(f, &v, sizeof f);
  float s = 0;
  for (float x : f) s += x;
  return s;
}

constexpr int kChains = 16;            // independent accumulators: more than pipes × latency on any core we know
constexpr std::int64_t kRound = 4096;  // FMAs of each chain between two looks at the clock

// `rounds` rounds of kChains independent chains, acc ← acc·a + b with a just below 1, so the values
// stay finite and the work cannot be folded away (the result is returned).
float chains(std::int64_t rounds) {
  Vec acc[kChains];
  for (int c = 0; c < kChains; ++c) acc[c] = splat(1.0f + 0.001f * float(c));
  const Vec a = splat(0.999999f), b = splat(1e-6f);
  for (std::int64_t r = 0; r < rounds; ++r)
    for (std::int64_t i = 0; i < kRound; ++i)
#pragma GCC unroll 16
      for (int c = 0; c < kChains; ++c) acc[c] = fma(acc[c], a, b);
  float s = 0;
  for (int c = 0; c < kChains; ++c) s += sum(acc[c]);
  return s;
}

double flop_per_round() { return 2.0 * kFloats * kChains * double(kRound); }

}  // namespace

FmaPeak measure_fma_peak(int threads, double seconds, int repeats) {
  if (threads < 1) throw std::invalid_argument("measure_fma_peak: threads must be at least 1");
  using Clock = std::chrono::steady_clock;
  // Rounds that take about `seconds` on one thread, from a short calibration.
  const auto t0 = Clock::now();
  volatile float sink = chains(64);
  const double per_round = std::chrono::duration<double>(Clock::now() - t0).count() / 64;
  const std::int64_t rounds = std::max<std::int64_t>(1, std::int64_t(seconds / std::max(per_round, 1e-9)));
  double best = 0;
  for (int rep = 0; rep < repeats; ++rep) {
    std::atomic<int> ready{0};
    std::atomic<bool> go{false};
    std::vector<float> out(static_cast<std::size_t>(threads));
    std::vector<std::thread> team;
    for (int t = 1; t < threads; ++t)
      team.emplace_back([&, t] {
        ready.fetch_add(1);
        while (!go.load()) std::this_thread::yield();
        out[std::size_t(t)] = chains(rounds);
      });
    while (ready.load() < threads - 1) std::this_thread::yield();
    const auto start = Clock::now();
    go.store(true);
    out[0] = chains(rounds);
    for (std::thread& t : team) t.join();
    const double s = std::chrono::duration<double>(Clock::now() - start).count();
    for (float v : out) sink = sink + v;
    best = std::max(best, flop_per_round() * double(rounds) * threads / s / 1e9);
  }
  (void)sink;
  return {best, threads, kFloats, kIsa};
}

}  // namespace nn
