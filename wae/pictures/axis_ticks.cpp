#include "wae/pictures/axis_ticks.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include <fmt/format.h>

namespace wae {

namespace {

// 1, 2 or 5 × 10^k, the one nearest above or below `raw` on a log scale.
double nice_step(double raw) {
  const double magnitude = std::pow(10.0, std::floor(std::log10(raw)));
  const double normalized = raw / magnitude;
  if (normalized < 1.5) return magnitude;
  if (normalized < 3) return 2 * magnitude;
  if (normalized < 7) return 5 * magnitude;
  return 10 * magnitude;
}

std::vector<double> linear_ticks(double lo, double hi) {
  const double step = nice_step((hi - lo) / 6);
  std::vector<double> ticks;
  const double first = std::ceil(lo / step - 1e-9), last = std::floor(hi / step + 1e-9);
  for (double k = first; k <= last; k += 1) ticks.push_back(k * step + 0.0);  // + 0.0: no "-0"
  return ticks;
}

}  // namespace

std::vector<double> axis_ticks(double lo, double hi, bool log) {
  if (!(std::isfinite(lo) && std::isfinite(hi) && lo < hi) || (log && lo <= 0))
    throw std::invalid_argument(fmt::format("axis_ticks: bad range [{}, {}]{}", lo, hi, log ? " (log)" : ""));
  if (!log) return linear_ticks(lo, hi);
  const double llo = std::log10(lo), lhi = std::log10(hi);
  const int first = static_cast<int>(std::ceil(llo - 1e-9)), last = static_cast<int>(std::floor(lhi + 1e-9));
  std::vector<double> ticks;
  if (last - first + 1 >= 2) {
    const int stride = (last - first + 1 + 7) / 8;  // at most 8 labelled decades
    for (int k = first; k <= last; ++k)
      if (k % stride == 0) ticks.push_back(std::pow(10.0, k));
    return ticks;
  }
  for (int k = static_cast<int>(std::floor(llo)); k <= static_cast<int>(std::ceil(lhi)); ++k)
    for (double m : {1.0, 2.0, 5.0}) {
      const double v = m * std::pow(10.0, k);
      if (v >= lo * (1 - 1e-9) && v <= hi * (1 + 1e-9)) ticks.push_back(v);
    }
  if (ticks.size() >= 2) return ticks;
  return linear_ticks(lo, hi);
}

std::vector<std::string> tick_labels(const std::vector<double>& ticks, bool log) {
  std::vector<std::string> labels;
  double largest = 0;
  for (double t : ticks) largest = std::max(largest, std::abs(t));
  const double step = ticks.size() >= 2 ? ticks[1] - ticks[0] : 1;
  for (double t : ticks) {
    if (log || largest >= 1e6 || step < 1e-4) {
      labels.push_back(fmt::format("{:g}", t));
    } else {
      const int decimals = std::max(0, static_cast<int>(std::ceil(-std::log10(step) - 1e-9)));
      labels.push_back(fmt::format("{:.{}f}", t, decimals));
    }
  }
  return labels;
}

}  // namespace wae
