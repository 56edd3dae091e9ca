#pragma once
// Learning-rate schedules.
//
//   nn::ExponentialDecay decay(1e-3, 0.999);   // the seed's "decay 0.999 per epoch"
//   adam.set_lr(decay.lr(epoch));              // 1e-3 · 0.999^epoch
//
// A schedule is a pure function of the epoch (or step) count, so that resuming from a
// checkpoint needs only that count, not the schedule's history.

#include <cmath>
#include <stdexcept>

#include <fmt/format.h>

namespace nn {

// lr(k) = lr₀ · γᵏ, as torch.optim.lr_scheduler.ExponentialLR after k calls of step().
class ExponentialDecay {
 public:
  ExponentialDecay(double lr0, double gamma) : lr0_(lr0), gamma_(gamma) {
    if (!(lr0 >= 0) || !std::isfinite(lr0))
      throw std::invalid_argument(fmt::format("ExponentialDecay: lr0 = {} must be finite and ≥ 0", lr0));
    if (!(gamma > 0) || !std::isfinite(gamma))
      throw std::invalid_argument(fmt::format("ExponentialDecay: gamma = {} must be finite and > 0", gamma));
  }

  double lr(long epoch_or_step) const {
    if (epoch_or_step < 0)
      throw std::invalid_argument(fmt::format("ExponentialDecay: epoch {} is negative", epoch_or_step));
    return lr0_ * std::pow(gamma_, double(epoch_or_step));
  }
  double lr0() const { return lr0_; }
  double gamma() const { return gamma_; }

 private:
  double lr0_, gamma_;
};

}  // namespace nn
