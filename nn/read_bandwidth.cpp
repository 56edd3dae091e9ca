#include "nn/read_bandwidth.hpp"

#include <immintrin.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdint>
#include <cstring>
#include <stdexcept>
#include <thread>
#include <vector>

#include <fmt/format.h>

namespace nn {

namespace {

#if defined(__AVX512F__)
using Vec = __m512i;
constexpr int kInts = 16;
inline Vec zero() { return _mm512_setzero_si512(); }
inline Vec load(const std::int32_t* p) { return _mm512_loadu_si512(p); }
inline Vec add(Vec a, Vec b) { return _mm512_add_epi32(a, b); }
#elif defined(__AVX2__)
using Vec = __m256i;
constexpr int kInts = 8;
inline Vec zero() { return _mm256_setzero_si256(); }
inline Vec load(const std::int32_t* p) { return _mm256_loadu_si256(reinterpret_cast<const __m256i*>(p)); }
inline Vec add(Vec a, Vec b) { return _mm256_add_epi32(a, b); }
#else
struct Vec {
  std::int32_t v[4];
};
constexpr int kInts = 4;
inline Vec zero() { return {{0, 0, 0, 0}}; }
inline Vec load(const std::int32_t* p) { return {{p[0], p[1], p[2], p[3]}}; }
inline Vec add(Vec a, Vec b) {
  for (int i = 0; i < 4; ++i) a.v[i] += b.v[i];
  return a;
}
#endif

constexpr int kAccumulators = 8;  // independent loads in flight per thread, beyond what one chain would allow
constexpr std::size_t kStride = std::size_t(kAccumulators) * kInts;

std::int64_t lanes(const Vec& v) {
  std::int32_t x[kInts];
  std::memcpy(x, &v, sizeof x);
  std::int64_t s = 0;
  for (std::int32_t e : x) s += e;
  return s;
}

// `passes` sums of a[0, n); the int32 lanes are emptied into 64 bits after each pass, so they
// cannot overflow (a pass adds at most n / kStride to a lane).
std::int64_t sum(const std::int32_t* a, std::size_t n, std::int64_t passes) {
  std::int64_t total = 0;
  const std::size_t whole = n - n % kStride;
  for (std::int64_t p = 0; p < passes; ++p) {
    Vec acc[kAccumulators];
    for (Vec& v : acc) v = zero();
    for (std::size_t i = 0; i < whole; i += kStride)
#pragma GCC unroll 8
      for (int k = 0; k < kAccumulators; ++k) acc[k] = add(acc[k], load(a + i + std::size_t(k) * kInts));
    for (const Vec& v : acc) total += lanes(v);
    for (std::size_t i = whole; i < n; ++i) total += a[i];
  }
  return total;
}

}  // namespace

ReadBandwidth measure_read_bandwidth(int threads, std::size_t bytes, double seconds, int repeats) {
  if (threads < 1) throw std::invalid_argument("measure_read_bandwidth: threads must be at least 1");
  if (!(seconds > 0 && seconds < 1e6) || repeats < 1)
    throw std::invalid_argument(fmt::format(
        "measure_read_bandwidth: seconds = {} must be in (0, 10⁶), repeats = {} at least 1", seconds, repeats));
  if (bytes < 4096)
    throw std::invalid_argument(
        fmt::format("measure_read_bandwidth: {} bytes is too small to time (4096 at least)", bytes));
  using Clock = std::chrono::steady_clock;
  const std::size_t n = bytes / sizeof(std::int32_t);
  // Ones, so that a pass over a share sums to the share's length.
  const std::vector<std::int32_t> a(n, 1);
  auto share = [&](int t) {
    return std::pair(n * std::size_t(t) / std::size_t(threads), n * std::size_t(t + 1) / std::size_t(threads));
  };
  // Passes that take about `seconds` on one thread, from one pass (which also brings the array in).
  const auto t0 = Clock::now();
  volatile std::int64_t sink = sum(a.data(), n, 1);
  const double per_pass = std::chrono::duration<double>(Clock::now() - t0).count();
  const std::int64_t passes = std::max<std::int64_t>(2, std::int64_t(seconds * threads / std::max(per_pass, 1e-9)));
  double best = 0;
  for (int rep = 0; rep < repeats; ++rep) {
    std::atomic<int> ready{0};
    std::atomic<bool> go{false};
    std::vector<std::int64_t> out(static_cast<std::size_t>(threads));
    auto run = [&](int t) {
      const auto [begin, end] = share(t);
      out[std::size_t(t)] = sum(a.data() + begin, end - begin, passes);
    };
    std::vector<std::thread> team;
    for (int t = 1; t < threads; ++t)
      team.emplace_back([&, t] {
        ready.fetch_add(1);
        while (!go.load()) std::this_thread::yield();
        run(t);
      });
    while (ready.load() < threads - 1) std::this_thread::yield();
    const auto start = Clock::now();
    go.store(true);
    run(0);
    for (std::thread& t : team) t.join();
    const double s = std::chrono::duration<double>(Clock::now() - start).count();
    std::int64_t total = 0;
    for (std::int64_t v : out) total += v;
    if (total != std::int64_t(n) * passes)
      throw std::logic_error(
          fmt::format("measure_read_bandwidth: the sum {} is not {} entries × {} passes", total, n, passes));
    sink = sink + total;
    best = std::max(best, double(n * sizeof(std::int32_t)) * double(passes) / s / 1e9);
  }
  (void)sink;
  return {best, threads, n * sizeof(std::int32_t)};
}

}  // namespace nn
