// The draws of autodiff/random.hpp: their sequences for a fixed seed are pinned, and their bounds
// and moments are those of their distributions. The expected values were computed apart from this
// code, by a Python transcription of mt19937_64 (checked against the standard's 10000th output) and
// of random.hpp's formulas, its fma exact in rationals and rounded once.
#include "autodiff/random.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <random>
#include <stdexcept>
#include <vector>

namespace {

TEST(Random, TheEngineIsTheStandardOne) {
  // The standard's own check of mt19937_64: the sequences below rest on it.
  std::mt19937_64 rng;
  rng.discard(9999);
  EXPECT_EQ(rng(), 9981545732273789042ULL);
}

TEST(Random, SequencesForAFixedSeedArePinned) {
  std::mt19937_64 rng(42);
  for (double expected : {0.755155532954539, 0.6390313938546974, 0.7521452007480266, 0.13627268363243705})
    EXPECT_EQ(ad::uniform01(rng), expected);

  rng.seed(42);
  for (double expected : {0.12757776647726948, 0.06951569692734871, 0.1260726003740133, -0.18186365818378147,
                          0.20163448321418914, -0.20296584411858148, 0.037285152054131965, -0.06355615027190759})
    EXPECT_EQ(ad::uniform_real(rng, -0.25, 0.25), expected);

  rng.seed(42);
  for (std::uint64_t expected : {6, 4, 0, 2, 1, 8, 6, 4, 0, 7, 5, 2}) EXPECT_EQ(ad::uniform_index(rng, 10), expected);

  rng.seed(42);
  for (std::uint64_t expected :
       {95102796975956694ULL, 11788048577503494824ULL, 39571969185577738ULL, 2827313398146275669ULL})
    EXPECT_EQ(ad::uniform_index(rng, std::uint64_t(3) << 62), expected);

  // log's last bit may differ between C libraries: equal to within 4 ulps.
  rng.seed(42);
  for (double expected : {1.2938204232729367, 0.3979773961837886, 1.118555052457478, -1.4922470037224238,
                          -0.3088086717637429, 1.4133667356902182})
    EXPECT_DOUBLE_EQ(ad::standard_normal(rng), expected);
}

TEST(Random, DrawsReadOnlyTheEngine) {
  // No hidden state: two engines in the same state give the same draws, whatever came before.
  std::mt19937_64 a(3), b(3);
  (void)ad::standard_normal(a);
  (void)ad::standard_normal(b);
  for (int k = 0; k < 100; ++k) {
    EXPECT_EQ(ad::standard_normal(a), ad::standard_normal(b));
    EXPECT_EQ(ad::uniform_index(a, 7), ad::uniform_index(b, 7));
  }
}

TEST(Random, UniformStaysInItsBoundsWithItsMoments) {
  std::mt19937_64 rng(1);
  const int n = 200000;
  double sum = 0, sum2 = 0;
  for (int k = 0; k < n; ++k) {
    const double u = ad::uniform01(rng);
    ASSERT_GE(u, 0.0);
    ASSERT_LT(u, 1.0);
    sum += u;
    sum2 += u * u;
  }
  // Mean 1/2 and variance 1/12; the bounds are 5 standard errors.
  const double mean = sum / n, var = sum2 / n - mean * mean;
  EXPECT_NEAR(mean, 0.5, 5 * std::sqrt(1.0 / 12 / n));
  EXPECT_NEAR(var, 1.0 / 12, 5 * std::sqrt(1.0 / 180 / n));
  for (int k = 0; k < 1000; ++k) {
    const double w = ad::uniform_real(rng, -3.0, -2.0);
    ASSERT_GE(w, -3.0);
    ASSERT_LE(w, -2.0);
  }
}

TEST(Random, UniformIndexIsUnbiased) {
  std::mt19937_64 rng(2);
  // Every value of a small range, about equally often: χ² with 9 degrees of freedom is below 27.9
  // with probability 0.999.
  const int n = 100000, bins = 10;
  std::vector<int> count(bins, 0);
  for (int k = 0; k < n; ++k) {
    const std::uint64_t i = ad::uniform_index(rng, bins);
    ASSERT_LT(i, std::uint64_t(bins));
    ++count[i];
  }
  double chi2 = 0;
  for (int c : count) chi2 += (c - n / double(bins)) * (c - n / double(bins)) / (n / double(bins));
  EXPECT_LT(chi2, 27.9);

  // n = 3·2⁶² shows a modulo bias at its largest: x mod n would put half of the draws below 2⁶²
  // (which x and x + n both reach), where a uniform index puts a third.
  const std::uint64_t big = std::uint64_t(3) << 62;
  const int draws = 30000;
  int low = 0;
  for (int k = 0; k < draws; ++k) low += ad::uniform_index(rng, big) < (std::uint64_t(1) << 62);
  EXPECT_NEAR(double(low) / draws, 1.0 / 3, 5 * std::sqrt(2.0 / 9 / draws));

  EXPECT_EQ(ad::uniform_index(rng, 1), 0u);
  EXPECT_THROW(ad::uniform_index(rng, 0), std::invalid_argument);
}

TEST(Random, StandardNormalHasTheMomentsOfNZeroOne) {
  std::mt19937_64 rng(4);
  const int n = 200000;
  double m1 = 0, m2 = 0, m3 = 0, m4 = 0;
  int within_one = 0;
  for (int k = 0; k < n; ++k) {
    const double z = ad::standard_normal(rng);
    ASSERT_TRUE(std::isfinite(z));
    m1 += z, m2 += z * z, m3 += z * z * z, m4 += z * z * z * z;
    within_one += std::abs(z) < 1.0;
  }
  m1 /= n, m2 /= n, m3 /= n, m4 /= n;
  // Moments 0, 1, 0, 3; the standard errors are √(1/n), √(2/n), √(15/n), √(96/n); bounds of 5 of them.
  EXPECT_NEAR(m1, 0.0, 5 * std::sqrt(1.0 / n));
  EXPECT_NEAR(m2, 1.0, 5 * std::sqrt(2.0 / n));
  EXPECT_NEAR(m3, 0.0, 5 * std::sqrt(15.0 / n));
  EXPECT_NEAR(m4, 3.0, 5 * std::sqrt(96.0 / n));
  // P(|z| < 1) = erf(1/√2) = 0.682689…
  const double p = std::erf(1.0 / std::sqrt(2.0));
  EXPECT_NEAR(double(within_one) / n, p, 5 * std::sqrt(p * (1 - p) / n));
}

}  // namespace
