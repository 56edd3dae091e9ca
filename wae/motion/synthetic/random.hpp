#pragma once
// The synthetic motions' randomness: only std::mt19937_64's raw 64-bit outputs, never the standard
// library's distributions (whose algorithms differ between implementations), so that a seed gives
// the same motions with any standard library.

#include <cstdint>
#include <random>
#include <string>

namespace wae::synthetic {

// Uniform in [lo, hi) from the top 53 bits of one output.
inline double uniform(std::mt19937_64& rng, double lo = 0.0, double hi = 1.0) {
  return lo + (hi - lo) * static_cast<double>(rng() >> 11) * 0x1.0p-53;
}

// Seeds for independent streams: SplitMix64's finalizer mixes a seed and a key, so that each
// subject, action and sequence gets its own generator (synthetic_sequence).
inline std::uint64_t splitmix64(std::uint64_t x) {
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}
inline std::uint64_t mix(std::uint64_t a, std::uint64_t b) { return splitmix64(splitmix64(a) ^ b); }
inline std::uint64_t hash_string(const std::string& s) {
  std::uint64_t h = 0xcbf29ce484222325ULL;  // FNV-1a
  for (unsigned char c : s) h = (h ^ c) * 0x100000001b3ULL;
  return h;
}

}  // namespace wae::synthetic
