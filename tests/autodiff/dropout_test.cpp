// Dropout's behaviour beyond its derivative (which the verification suite checks against Jets):
// the identity at p = 0 and in evaluation, the kept fraction, the preserved mean, the mask fixed
// by its seed, and bad arguments.

#include <gtest/gtest.h>

#include <random>

#include "autodiff/autodiff.hpp"

namespace {

using F = ad::Tensor<float>;

F gaussian(ad::Index rows, ad::Index cols, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<float> normal;
  F t(rows, cols);
  for (ad::Index k = 0; k < t.size(); ++k) t.data()[k] = normal(rng);
  return t;
}

TEST(Dropout, PZeroIsTheIdentityAndDrawsNothing) {
  ad::Tape<float> tape;
  const F X = gaussian(6, 7, 1);
  auto x = tape.leaf(X);
  std::mt19937_64 masks(2), untouched(2);
  auto y = ad::dropout(x, 0.0, masks, true);
  EXPECT_EQ(y.id(), x.id());
  EXPECT_EQ(masks, untouched);
  // An explicit all-ones mask at p = 0 records the op, and passes values and gradients unchanged.
  auto z = ad::dropout(x, F(F::Ones(6, 7)), 0.0);
  EXPECT_EQ(z.value(), X);
  const F dy = gaussian(6, 7, 3);
  tape.backward(z, dy);
  EXPECT_EQ(x.grad(), dy);
}

TEST(Dropout, EvaluationIsTheIdentityEvenWithGradients) {
  ad::Tape<float> tape;
  auto x = tape.leaf(gaussian(6, 7, 4));
  std::mt19937_64 masks(5), untouched(5);
  EXPECT_EQ(ad::dropout(x, 0.5, masks, false).id(), x.id());
  EXPECT_EQ(masks, untouched);
}

TEST(Dropout, KeptFractionIsOneMinusPAndTheMeanIsPreserved) {
  const ad::Index R = 400, C = 500;  // 200k entries: the kept fraction's sd is √(p(1−p)/n) ≈ 0.001
  ad::Tape<float> tape;
  const F X = F::Constant(R, C, 2.0f);
  auto x = tape.constant(X);
  for (double p : {0.1, 0.5, 0.8}) {
    std::mt19937_64 masks(6);
    const F y = ad::dropout(x, p, masks, true).value();
    const double kept = double((y.array() != 0).count()) / double(y.size());
    EXPECT_NEAR(kept, 1 - p, 0.005) << "p " << p;  // 5 sd
    // Kept entries are x / (1 − p), so the mean stays 2 in expectation.
    EXPECT_NEAR(y.cast<double>().mean(), 2.0, 2.0 * 0.005 / (1 - p)) << "p " << p;
    const float scaled = float(2.0 / (1 - p));
    for (ad::Index k = 0; k < y.size(); ++k)
      if (y.data()[k] != 0) {
        ASSERT_FLOAT_EQ(y.data()[k], scaled);
      }
  }
}

TEST(Dropout, TheSameSeedGivesTheSameMaskAndTheGradientFollowsIt) {
  ad::Tape<float> tape;
  auto x = tape.leaf(gaussian(20, 30, 7));
  std::mt19937_64 a(8), b(8), c(9);
  auto ya = ad::dropout(x, 0.5, a, true);
  auto yb = ad::dropout(x, 0.5, b, true);
  auto yc = ad::dropout(x, 0.5, c, true);
  EXPECT_EQ(ya.value(), yb.value());
  EXPECT_NE(ya.value(), yc.value());
  // Two masks drawn in a row from one generator differ: each call draws a fresh one.
  std::mt19937_64 d(8);
  const F first = ad::dropout(x, 0.5, d, true).value(), second = ad::dropout(x, 0.5, d, true).value();
  EXPECT_EQ(first, ya.value());
  EXPECT_NE(first, second);
  // d sum(y) / dx = m / (1 − p): 2 where kept, 0 where dropped.
  tape.backward(ad::sum(ya));
  const F expected = (ya.value().array() != 0).cast<float>() * 2.0f;
  EXPECT_EQ(x.grad(), expected);
}

TEST(Dropout, BadArgumentsThrowNamingTheOp) {
  ad::Tape<float> tape;
  auto x = tape.leaf(gaussian(3, 4, 10));
  std::mt19937_64 masks(11);
  for (double p : {-0.1, 1.0, 1.5, std::nan("")}) {
    try {
      ad::dropout(x, p, masks, true);
      ADD_FAILURE() << "p " << p << " accepted";
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find("dropout: p = "), std::string::npos) << e.what();
    }
  }
  try {
    ad::dropout(x, F(F::Ones(4, 3)), 0.5);
    ADD_FAILURE() << "a mask of the wrong shape was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("dropout: input [3, 4] and mask [4, 3]"), std::string::npos) << e.what();
  }
}

}  // namespace
