// A whole small training run: a GRU with a Linear readout, fitted with Adam (with clipping and
// a decaying learning rate) to a toy sequence task, until the held-out loss is 10× lower.
//
// The task: at each frame t, output the input of frame t − 2 (zeros before). The GRU must carry
// two frames of memory in its state, which a readout of the current input alone cannot.

#include <gtest/gtest.h>

#include <chrono>
#include <cstdio>
#include <random>
#include <string>

#include "autodiff/autodiff.hpp"
#include "nn/adam.hpp"
#include "nn/clip.hpp"
#include "nn/gru.hpp"
#include "nn/linear.hpp"
#include "nn/schedule.hpp"

namespace {

using nn::Index;
using nn::Tensor;

constexpr Index kFrames = 10, kBatch = 32, kInput = 2, kHidden = 16, kDelay = 2;

struct Recall : nn::Module<float> {
  nn::GRU<float> gru;
  nn::Linear<float> readout;

  explicit Recall(std::mt19937_64& rng) : gru(kInput, kHidden, rng), readout(kHidden, kInput, rng) {}

  void collect(const std::string& prefix, nn::ConstNamedParameters<float>& out) const override {
    gru.collect(prefix + "gru.", out);
    readout.collect(prefix + "readout.", out);
  }

  // mean over frames, batch and features of (y_t − x_{t−2})²;  X [T·B, D] time-major
  ad::Var<float> loss(ad::Tape<float>& tape, const Tensor<float>& X) {
    const Index shift = kDelay * kBatch;  // frame t of the target holds frame t − 2 of X
    Tensor<float> target = Tensor<float>::Zero(X.rows(), X.cols());
    target.bottomRows(X.rows() - shift) = X.topRows(X.rows() - shift);
    place_on(tape);
    const nn::GRUOutput<float> h =
        gru.forward(tape.constant(X), tape.constant(Tensor<float>::Zero(kBatch, kHidden)), kBatch);
    return ad::mean(ad::square(readout.forward(h.states) - tape.constant(target)));
  }
};

Tensor<float> batch(std::mt19937_64& rng) {
  std::uniform_real_distribution<float> u(-1, 1);
  Tensor<float> X(kFrames * kBatch, kInput);
  for (Index e = 0; e < X.size(); ++e) X.data()[e] = u(rng);
  return X;
}

TEST(Training, GruWithAdamLearnsToRecallTheFrameTwoBack) {
  std::mt19937_64 rng(2024);
  Recall model(rng);
  const Tensor<float> held_out = batch(rng);
  ad::Tape<float> tape;
  auto evaluate = [&] {
    tape.clear();
    ad::NoGrad<float> no_grad(tape);
    return model.loss(tape, held_out).value()(0, 0);
  };

  nn::Adam<float>::Options o;
  o.lr = 1e-2;
  nn::NamedParameters<float> params = model.parameters();
  nn::Adam<float> adam(params, o);
  const nn::ExponentialDecay decay(o.lr, 0.999);

  const float initial = evaluate();
  float loss = initial;
  const auto start = std::chrono::steady_clock::now();
  int step = 0;
  for (; step < 2000 && loss > initial / 10; ++step) {
    tape.clear();
    model.zero_grad();
    tape.backward(model.loss(tape, batch(rng)));
    model.take_grads();
    nn::clip_grad_norm(params, 1.0);
    adam.set_lr(decay.lr(step));
    adam.step();
    if (step % 20 == 19) loss = evaluate();
  }
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::printf("held-out loss %.4f → %.4f in %d Adam steps, %.2f s\n", initial, loss, step, seconds);
  EXPECT_GT(initial, 0.2f) << "the task should start hard: targets are U(−1, 1), variance 1/3";
  EXPECT_LT(loss, initial / 10) << "not 10× lower after " << step << " steps";
  EXPECT_EQ(adam.step_count(), step);
}

}  // namespace
