#pragma once
// The smooth curves over time that set the synthetic motions' angles: transitions, humps and slow
// random wobbles.

#include <algorithm>
#include <array>
#include <cmath>
#include <random>

#include "wae/motion/pi.hpp"
#include "wae/motion/synthetic/random.hpp"

namespace wae::synthetic {

inline double rad(double deg) { return deg * kPi / 180.0; }

// 0 below a, 1 above b, the cubic 3s² − 2s³ between.
inline double smoothstep(double a, double b, double x) {
  const double s = std::clamp((x - a) / (b - a), 0.0, 1.0);
  return s * s * (3.0 - 2.0 * s);
}

// sin(π s) for s = (x − a)/(b − a) inside [a, b], else 0: a hump over a transition.
inline double hump(double a, double b, double x) {
  const double s = (x - a) / (b - a);
  return (s <= 0.0 || s >= 1.0) ? 0.0 : std::sin(kPi * s);
}

// The minimum-jerk profile 10s³ − 15s⁴ + 6s⁵: from 0 to 1 with zero speed and acceleration at both ends.
inline double min_jerk(double s) { return s * s * s * (10.0 - 15.0 * s + 6.0 * s * s); }

// A soft minimum, below both and within τ·ln 2 of the smaller.
inline double soft_min(double a, double b, double tau) {
  return std::min(a, b) - tau * std::log1p(std::exp(-std::abs(a - b) / tau));
}

// A slow random wander: amp · Σ_k w_k sin(2π f_k t + φ_k), three terms with frequencies in
// [lo, hi] Hz and weights summing to 1, so it stays within ±amp.
class Wobble {
 public:
  Wobble() = default;
  Wobble(std::mt19937_64& rng, double amp, double lo = 0.15, double hi = 1.2) : amp_(amp) {
    double total = 0;
    for (int k = 0; k < 3; ++k) {
      f_[k] = uniform(rng, lo, hi);
      phase_[k] = uniform(rng, 0.0, 2.0 * kPi);
      w_[k] = uniform(rng, 0.3, 1.0);
      total += w_[k];
    }
    for (double& w : w_) w /= total;
  }
  double operator()(double t) const {
    double v = 0;
    for (int k = 0; k < 3; ++k) v += w_[k] * std::sin(2.0 * kPi * f_[k] * t + phase_[k]);
    return amp_ * v;
  }

 private:
  double amp_ = 0;
  std::array<double, 3> f_{}, phase_{}, w_{};
};

}  // namespace wae::synthetic
