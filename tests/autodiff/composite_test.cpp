// Composite functions verified end to end with the public gradcheck.

#include <gtest/gtest.h>

#include <Eigen/QR>

#include "autodiff/autodiff.hpp"
#include "autodiff/gradcheck.hpp"
#include "tests/autodiff/op_cases.hpp"

namespace {

using ad_test::input;

void expect_ok(const ad::GradcheckReport& r) {
  EXPECT_TRUE(r.ok()) << r.summary();
  EXPECT_LE(r.worst_jet(), 1e-10);
}

// Two-layer tanh network: y = tanh(tanh(x W1ᵀ + b1) W2ᵀ + b2), mean squared error to targets.
TEST(Composite, TwoLayerTanhNetwork) {
  ad_test::input_rng().seed(ad_test::kInputSeed);  // the same inputs whichever tests ran before
  auto f = [](auto& tape, const auto& p) {
    auto x = p[0], w1 = p[1], b1 = p[2], w2 = p[3], b2 = p[4];
    auto h = ad::tanh(ad::matmul_nt(x, w1) + b1);
    auto y = ad::tanh(ad::matmul_nt(h, w2) + b2);
    using S = typename std::decay_t<decltype(tape)>::Scalar;
    auto target = tape.constant(ad::Tensor<S>::Constant(y.rows(), y.cols(), S(0.25)));
    return ad::mean(ad::square(y - target));
  };
  expect_ok(ad::gradcheck(f, {input(5, 4), input(6, 4), input(1, 6), input(3, 6), input(1, 3)}));
}

// h ← tanh(W h + U x_t) over 20 steps, with x_t the rows of X; the loss reads the last h.
TEST(Composite, TwentyStepRecurrence) {
  ad_test::input_rng().seed(ad_test::kInputSeed);
  auto f = [](auto&, const auto& p) {
    auto W = p[0], U = p[1], X = p[2], h = p[3];
    for (int t = 0; t < 20; ++t) h = ad::tanh(ad::matmul_nt(h, W) + ad::matmul_nt(ad::slice_rows(X, t, 1), U));
    return ad::sum(h);
  };
  // h_0 must still matter at t = 20, whatever the draws: W = 0.95·Q with Q orthogonal shrinks a
  // perturbation of h by 0.95 a step, and small h and inputs keep tanh' near 1 (0.95^20 ≈ 0.36).
  // A plain random W of this size had let d sum(h_20) / d h_0 fall to 1e-8 with some draws,
  // below what a finite difference resolves.
  const ad::Tensor<double> Q = Eigen::HouseholderQR<ad::Tensor<double>>(input(4, 4)).householderQ();
  expect_ok(ad::gradcheck(f, {0.95 * Q, input(4, 3), 0.1 * input(20, 3), 0.3 * input(1, 4)}));
}

// The checker must be able to fail: a function whose "derivative" is wrong by construction
// (the value flows through detach, so the tape misses a path the Jets see) is caught.
TEST(Composite, GradcheckCatchesAMissingGradientPath) {
  ad_test::input_rng().seed(ad_test::kInputSeed);
  auto f = [](auto& tape, const auto& x) { return ad::sum(ad::mul(x[0], tape.detach(x[0]))); };
  const ad::GradcheckReport r = ad::gradcheck(f, {input(2, 3)});
  EXPECT_FALSE(r.ok());
  EXPECT_GT(r.worst_jet(), 1e-3);
}

}  // namespace
