// StepDecay: the learning rate by steps, decayed every k steps after a linear warmup, against its
// formula written out, and bad arguments.

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

#include "nn/schedule.hpp"

namespace {

TEST(StepDecay, DecaysByGammaEveryKSteps) {
  const nn::StepDecay d(1e-3, 0.5, 3);
  const double expected[] = {1e-3, 1e-3, 1e-3, 5e-4, 5e-4, 5e-4, 2.5e-4, 2.5e-4, 2.5e-4, 1.25e-4};
  for (long s = 0; s < 10; ++s) EXPECT_EQ(d.lr(s), expected[s]) << "step " << s;  // powers of 1/2: exact
  // torch's StepLR(step_size 100, gamma 0.9) after s steps: lr₀ · 0.9^⌊s/100⌋
  const nn::StepDecay t(0.01, 0.9, 100);
  for (long s : {0L, 99L, 100L, 250L, 1999L, 2000L})
    EXPECT_NEAR(t.lr(s) / (0.01 * std::pow(0.9, std::floor(double(s) / 100))), 1.0, 1e-15) << "step " << s;
}

TEST(StepDecay, WarmupRisesLinearlyToLr0ThenDecays) {
  const nn::StepDecay d(1e-3, 0.5, 10, 4);
  EXPECT_DOUBLE_EQ(d.lr(0), 1e-3 / 4);
  EXPECT_DOUBLE_EQ(d.lr(1), 2e-3 / 4);
  EXPECT_DOUBLE_EQ(d.lr(2), 3e-3 / 4);
  EXPECT_EQ(d.lr(3), 1e-3);
  EXPECT_EQ(d.lr(9), 1e-3);
  EXPECT_EQ(d.lr(10), 5e-4);
  // A warmup longer than the decay period: both factors at once.
  const nn::StepDecay long_warmup(1e-3, 0.5, 2, 8);
  EXPECT_DOUBLE_EQ(long_warmup.lr(5), 1e-3 * 0.25 * 6 / 8);
}

TEST(StepDecay, WithoutWarmupItIsThePerEpochFormulaBitForBit) {
  // The trainer's per-epoch decay is lr₀ · γ^⌊s / (steps an epoch)⌋: StepDecay with k = an epoch
  // gives the same bits, so runs without the new options keep their numbers.
  const double lr0 = 1e-3, gamma = 0.999;
  const long epoch = 7;
  const nn::StepDecay d(lr0, gamma, epoch);
  for (long s = 0; s < 200; ++s) EXPECT_EQ(d.lr(s), lr0 * std::pow(gamma, double(s / epoch))) << "step " << s;
}

TEST(StepDecay, BadArgumentsThrow) {
  EXPECT_THROW(nn::StepDecay(-1, 0.5, 10), std::invalid_argument);
  EXPECT_THROW(nn::StepDecay(1e-3, 0, 10), std::invalid_argument);
  EXPECT_THROW(nn::StepDecay(1e-3, NAN, 10), std::invalid_argument);
  EXPECT_THROW(nn::StepDecay(1e-3, 0.5, 0), std::invalid_argument);
  EXPECT_THROW(nn::StepDecay(1e-3, 0.5, 10, -1), std::invalid_argument);
  EXPECT_THROW(nn::StepDecay(1e-3, 0.5, 10).lr(-1), std::invalid_argument);
}

}  // namespace
