// The classifier two-sample test: chance on two draws of one distribution, certainty on two that a
// line separates, and clear errors on sets it cannot compare.

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "tests/expect_error.hpp"
#include "wae/evaluation/c2st.hpp"

namespace {

// [n, f] draws of N(μ, I), μ = (shift, 0, ..., 0)
Eigen::MatrixXd gaussian(Eigen::Index n, Eigen::Index f, double shift, std::mt19937_64& rng) {
  std::normal_distribution<double> normal;
  Eigen::MatrixXd x(n, f);
  for (Eigen::Index i = 0; i < n; ++i)
    for (Eigen::Index j = 0; j < f; ++j) x(i, j) = normal(rng) + (j == 0 ? shift : 0.0);
  return x;
}

TEST(C2st, IsChanceOnTwoDrawsOfOneDistribution) {
  // 200 rows each, 8 features. Under the null the accuracy over the 400 held-out rows has std
  // 0.5/√400 = 0.025; ±0.1 is four of those, so a correct test fails this with odds ~1e-4 per
  // seed, and a classifier that leaks its test rows (e.g. standardizing on them) or a label mix-up
  // would not stay this close to 0.5 on every seed below.
  for (std::uint64_t seed : {1, 2, 3}) {
    std::mt19937_64 rng(seed);
    const Eigen::MatrixXd a = gaussian(200, 8, 0, rng), b = gaussian(200, 8, 0, rng);
    wae::C2stOptions o;
    o.seed = seed;
    const wae::C2stResult r = wae::classifier_two_sample_test(a, b, o);
    EXPECT_NEAR(r.accuracy, 0.5, 0.1) << "seed " << seed;
    EXPECT_EQ(r.rows_each, 200);
    EXPECT_EQ(r.fold_accuracy.size(), 5u);
  }
}

TEST(C2st, IsCertainOnTwoWellSeparatedDistributions) {
  // Means 8σ apart along one feature: the best line errs on a row with probability Φ(−4) ≈ 3e-5,
  // so all 200 held-out rows are right unless the fit fails; 0.98 leaves room for 4 errors.
  std::mt19937_64 rng(1);
  const Eigen::MatrixXd a = gaussian(100, 8, 0, rng), b = gaussian(100, 8, 8, rng);
  EXPECT_GE(wae::classifier_two_sample_test(a, b).accuracy, 0.98);
  // Unequal sizes are thinned to the smaller: 300 rows against 100 still score 100 each.
  const Eigen::MatrixXd big = gaussian(300, 8, 8, rng);
  const wae::C2stResult r = wae::classifier_two_sample_test(a, big);
  EXPECT_EQ(r.rows_each, 100);
  EXPECT_GE(r.accuracy, 0.98);
}

TEST(C2st, RefusesSetsItCannotCompare) {
  std::mt19937_64 rng(1);
  const Eigen::MatrixXd a = gaussian(20, 3, 0, rng);
  expect_error([&] { wae::classifier_two_sample_test(a, gaussian(20, 4, 0, rng)); },
               "the first set has 3 features, the second 4");
  expect_error([&] { wae::classifier_two_sample_test(a, gaussian(4, 3, 0, rng)); }, "5 folds");
  Eigen::MatrixXd nan = a;
  nan(3, 1) = std::nan("");
  expect_error([&] { wae::classifier_two_sample_test(a, nan); }, "NaN");
  wae::C2stOptions o;
  o.folds = 1;
  expect_error([&] { wae::classifier_two_sample_test(a, a, o); }, "folds 1");
}

}  // namespace
