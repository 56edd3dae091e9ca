#pragma once
// Learning-rate schedules.
//
//   nn::ExponentialDecay decay(1e-3, 0.999);   // the seed's "decay 0.999 per epoch"
//   adam.set_lr(decay.lr(epoch));              // 1e-3 · 0.999^epoch
//
//   nn::StepDecay steps(1e-3, 0.5, 1000, 100); // halve every 1000 steps, 100 steps of warmup
//   adam.set_lr(steps.lr(adam.step_count()));  // before each step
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

// lr(s) = lr₀ · w(s) · γ^⌊s / k⌋, with the linear warmup w(s) = min(1, (s + 1) / W) (1 when W = 0),
// where s counts the steps taken before this one (0 for the first). The decay is torch's
// StepLR(step_size k, gamma) stepped once per optimizer step; the warmup starts at lr₀ / W and
// reaches lr₀ at s = W − 1. Counted in steps, it means the same with one action (an epoch of a few
// steps) as with fifteen, where a per-epoch decay changes meaning with the data's size.
class StepDecay {
 public:
  StepDecay(double lr0, double gamma, long every, long warmup = 0)
      : lr0_(lr0), gamma_(gamma), every_(every), warmup_(warmup) {
    if (!(lr0 >= 0) || !std::isfinite(lr0))
      throw std::invalid_argument(fmt::format("StepDecay: lr0 = {} must be finite and ≥ 0", lr0));
    if (!(gamma > 0) || !std::isfinite(gamma))
      throw std::invalid_argument(fmt::format("StepDecay: gamma = {} must be finite and > 0", gamma));
    if (every < 1) throw std::invalid_argument(fmt::format("StepDecay: every = {} steps must be ≥ 1", every));
    if (warmup < 0) throw std::invalid_argument(fmt::format("StepDecay: warmup = {} steps must be ≥ 0", warmup));
  }

  double lr(long step) const {
    if (step < 0) throw std::invalid_argument(fmt::format("StepDecay: step {} is negative", step));
    double lr = lr0_ * std::pow(gamma_, double(step / every_));    // ⌊s / k⌋: integer division
    if (step < warmup_) lr *= double(step + 1) / double(warmup_);  // w(s) = 1 from s = W − 1 on
    return lr;
  }
  double lr0() const { return lr0_; }
  double gamma() const { return gamma_; }
  long every() const { return every_; }
  long warmup() const { return warmup_; }

 private:
  double lr0_, gamma_;
  long every_, warmup_;
};

}  // namespace nn
