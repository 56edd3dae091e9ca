#pragma once
// Random draws over std::mt19937_64 that give the same numbers with every standard library.
//
// The C++ standard fixes std::mt19937_64's output sequence (its 10000th output from the default
// seed is 9981545732273789042), but not the algorithms of std::uniform_int_distribution,
// std::uniform_real_distribution or std::normal_distribution: libstdc++, libc++ and MSVC turn the
// same outputs into different numbers. A training run resumed from a checkpoint (which saves the
// engine's state) is then exact on one standard library only. These draws are written out here, so
// a seed means the same weights, clips and prior samples everywhere (up to the last bit of the C
// library's log, which only standard_normal uses).
//
//   std::mt19937_64 rng(7);
//   double u = ad::uniform01(rng);                 // [0, 1), one engine output
//   double w = ad::uniform_real(rng, -0.1, 0.1);   // [−0.1, 0.1), one output
//   std::uint64_t k = ad::uniform_index(rng, 10);  // {0, …, 9}, each 1/10: usually one output
//   double z = ad::standard_normal(rng);           // N(0, 1): two outputs, more when rejected
//
// Each draw reads whole outputs of the engine and keeps no state of its own, so the engine's
// state (what a checkpoint saves) is all there is to resume.

#include <cmath>
#include <cstdint>
#include <random>
#include <stdexcept>

namespace ad {

// Uniform on [0, 1): the top 53 bits of one output times 2⁻⁵³, so every multiple of 2⁻⁵³ below 1
// is equally likely and 1 itself never comes.
inline double uniform01(std::mt19937_64& rng) { return static_cast<double>(rng() >> 11) * 0x1.0p-53; }

// Uniform on [lo, hi): lo + (hi − lo) · uniform01, in one fused multiply-add. (When it rounds up, hi
// itself can come, as with std::uniform_real_distribution.) std::fma is rounded once by definition,
// where `lo + (hi − lo) * u` is rounded once or twice as the compiler chooses to fuse it or not.
inline double uniform_real(std::mt19937_64& rng, double lo, double hi) { return std::fma(hi - lo, uniform01(rng), lo); }

// Uniform on {0, 1, …, n − 1}, n ≥ 1, with no modulo bias. x mod n alone would favour the
// residues below 2⁶⁴ mod n: they have one more x each. So outputs x < 2⁶⁴ mod n are drawn again;
// the x that remain are a whole number of runs of n, and x mod n is exactly uniform. At most
// half of the outputs are rejected (for n just over 2⁶³), none when n is a power of 2.
inline std::uint64_t uniform_index(std::mt19937_64& rng, std::uint64_t n) {
  if (n == 0) throw std::invalid_argument("ad::uniform_index: n must be at least 1");
  const std::uint64_t rejected = (0 - n) % n;  // (2⁶⁴ − n) mod n = 2⁶⁴ mod n, in unsigned arithmetic
  for (;;) {
    const std::uint64_t x = rng();
    if (x >= rejected) return x % n;
  }
}

// Standard normal N(0, 1), by Marsaglia's polar method: (u, v) uniform on the square [−1, 1)²,
// kept when s = u² + v² lies in (0, 1) (a fraction π/4 of the time), gives two independent normals
// u·√(−2 ln s / s) and v·√(−2 ln s / s). The second is dropped, so that no draw is kept between
// calls (a checkpoint saves the engine only). Polar rather than Box–Muller: no sin or cos, whose
// last bits differ more between C libraries than those of log. s is one std::fma, for the same
// reason as in uniform_real; it matters here, as log(s) near s = 1 magnifies s's last bit.
inline double standard_normal(std::mt19937_64& rng) {
  for (;;) {
    const double u = 2.0 * uniform01(rng) - 1.0;  // 2x and its difference with 1 are exact
    const double v = 2.0 * uniform01(rng) - 1.0;
    const double s = std::fma(u, u, v * v);
    if (s > 0.0 && s < 1.0) return u * std::sqrt(-2.0 * std::log(s) / s);
  }
}

}  // namespace ad
