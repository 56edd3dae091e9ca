// softmax_cross_entropy's values, worked by hand, and its refusals (its derivatives are checked
// against Jets with every op, in op_checks.cpp).

#include <gtest/gtest.h>

#include <cmath>

#include "autodiff/autodiff.hpp"

namespace {

using ad::Index;
using ad::Tensor;

TEST(SoftmaxCrossEntropy, ValuesAndGradientByHand) {
  ad::Tape<double> tape;
  Tensor<double> logits(3, 3);
  logits << 0, 0, 0,  // uniform: log 3 whatever the label
      1, 2, 3,        // label 2: log(e + e² + e³) − 3
      -800, 0, 800;   // label 0: 1600 (exp(800) overflows without the largest taken out)
  auto x = tape.leaf(logits);
  auto y = ad::softmax_cross_entropy(x, {1, 2, 0});
  EXPECT_NEAR(y.value()(0, 0), std::log(3.0), 1e-15);
  EXPECT_NEAR(y.value()(1, 0), std::log(std::exp(1.0) + std::exp(2.0) + std::exp(3.0)) - 3.0, 1e-15);
  EXPECT_DOUBLE_EQ(y.value()(2, 0), 1600.0);
  tape.backward(ad::sum(y));
  // dx = softmax − one-hot: row 0 (1/3, −2/3, 1/3); row 2 (−1, 0, 1) to rounding
  EXPECT_NEAR(x.grad()(0, 0), 1.0 / 3, 1e-15);
  EXPECT_NEAR(x.grad()(0, 1), -2.0 / 3, 1e-15);
  EXPECT_NEAR(x.grad()(2, 0), -1.0, 1e-15);
  EXPECT_NEAR(x.grad()(2, 2), 1.0, 1e-15);
  EXPECT_NEAR(x.grad().row(1).sum(), 0.0, 1e-15);  // a softmax sums to 1, the one-hot too
}

TEST(SoftmaxCrossEntropy, RefusesLabelsThatDoNotFit) {
  ad::Tape<double> tape;
  auto x = tape.leaf(Tensor<double>::Zero(2, 4));
  try {
    ad::softmax_cross_entropy(x, {0});
    ADD_FAILURE() << "one label for two rows was taken";
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "softmax_cross_entropy: 1 labels for logits [2, 4] (one a row)");
  }
  try {
    ad::softmax_cross_entropy(x, {0, 4});
    ADD_FAILURE() << "label 4 of 4 classes was taken";
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "softmax_cross_entropy: label 4 of row 1 is not a class of 0 … 3");
  }
}

}  // namespace
