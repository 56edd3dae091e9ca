#pragma once
// What the tests against torch share: the inputs tests/nn/make_torch_reference.py gives torch, the
// numbers it printed as a tensor, and a comparison that prints both sides when it fails.

#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "nn/parameter.hpp"

namespace torch_reference {

using nn::Index;
using nn::Tensor;

// Entry e (row-major) = amp · sin(phase + 0.7 e): the same inputs make_torch_reference.py gives torch.
template <typename T>
Tensor<T> filled(Index rows, Index cols, double phase, double amp) {
  Tensor<T> t(rows, cols);
  for (Index e = 0; e < t.size(); ++e) t.data()[e] = T(amp * std::sin(phase + 0.7 * double(e)));
  return t;
}

inline Tensor<double> reference(Index rows, Index cols, const std::vector<double>& values) {
  EXPECT_EQ(Index(values.size()), rows * cols);
  return Eigen::Map<const Tensor<double>>(values.data(), rows, cols);
}

// max |actual − expected| ≤ tol
template <typename T>
void expect_close(const Tensor<T>& actual, const Tensor<double>& expected, double tol, const std::string& what) {
  ASSERT_EQ(actual.rows(), expected.rows()) << what;
  ASSERT_EQ(actual.cols(), expected.cols()) << what;
  const Tensor<double> a = actual.template cast<double>();
  const double err = (a - expected).cwiseAbs().maxCoeff();
  EXPECT_LE(err, tol) << what << ": max difference " << err << "\nexpected\n" << expected << "\nactual\n" << a;
}

}  // namespace torch_reference
