#pragma once
// Where an axis puts its ticks, and the numbers written at them.
//
//   wae::axis_ticks(0, 1, false)       → {0, 0.2, 0.4, 0.6, 0.8, 1}
//   wae::axis_ticks(5e-4, 2, true)     → {0.001, 0.01, 0.1, 1}
//   wae::tick_labels({0, 0.5, 1}, false) → {"0.0", "0.5", "1.0"}

#include <string>
#include <vector>

namespace wae {

// The tick positions for an axis spanning [lo, hi] (lo < hi):
// linear: the multiples of 1, 2 or 5 × 10^k inside [lo, hi], 3 to 11 of them;
// log (lo > 0): the powers of ten inside [lo, hi] (every m-th one, at most 8), or the
// 1, 2, 5 × 10^k inside when the range holds fewer than two powers of ten, or, when even those
// are fewer than two, the linear ticks.
std::vector<double> axis_ticks(double lo, double hi, bool log);

// The numbers at the ticks, with as many decimals as the step needs, so one axis reads
// "0.0 0.5 1.0"; on a log axis, and for very large or very fine steps, in the shortest form ("1e-05").
std::vector<std::string> tick_labels(const std::vector<double>& ticks, bool log);

}  // namespace wae
