#pragma once
// autodiff: tape-based reverse-mode differentiation over Eigen matrices.
//
// A worked example: fit y = tanh(x·W) by gradient descent.
//
//   ad::Tape<float> tape;
//   ad::Tensor<float> W = ad::Tensor<float>::Random(3, 1);
//   for (int step = 0; step < 100; ++step) {
//     tape.clear();                                         // reuse the tape's memory
//     auto w = tape.leaf(W);                                // [3, 1], needs a gradient
//     auto x = tape.constant(X);                            // [B, 3], data
//     auto err = ad::tanh(ad::matmul(x, w)) - tape.constant(Y);
//     auto loss = ad::mean(ad::square(err));                // [1, 1]
//     tape.backward(loss);
//     W -= 0.1f * w.grad();
//   }
//
// Every op is a template over the scalar type, so the same code runs in float to train, in
// double to check, and in ceres::Jet to obtain exact directional derivatives (gradcheck.hpp).
// See docs/autodiff.md for how the tape works and how to add an op.

#include "autodiff/ops/arithmetic.hpp"
#include "autodiff/ops/cross_entropy.hpp"
#include "autodiff/ops/dropout.hpp"
#include "autodiff/ops/matmul.hpp"
#include "autodiff/ops/reduce.hpp"
#include "autodiff/ops/rotation.hpp"
#include "autodiff/ops/shape.hpp"
#include "autodiff/ops/unary.hpp"
#include "autodiff/tape.hpp"
#include "autodiff/tensor.hpp"
