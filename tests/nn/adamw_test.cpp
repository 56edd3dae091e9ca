// AdamW (nn::Adam with Options::decoupled): against torch.optim.AdamW's equations computed here
// independently in double, entry by entry, over several steps with an lr change; weight decay 0
// is Adam bit for bit; the decay is not L2 (it never enters the moments).
//
// torch.optim.AdamW, as its documentation states the algorithm, for t = 1, 2, …:
//   θ ← θ − γλθ;  m ← β₁m + (1 − β₁)g;  v ← β₂v + (1 − β₂)g²;
//   m̂ = m / (1 − β₁ᵗ);  v̂ = v / (1 − β₂ᵗ);  θ ← θ − γ m̂ / (√v̂ + ε)

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <vector>

#include "nn/adam.hpp"
#include "tests/nn/torch_reference.hpp"

namespace {

using nn::Index;
using nn::Tensor;
using torch_reference::filled;

template <typename T>
nn::Parameter<T> parameter(const Tensor<T>& value) {
  return nn::Parameter<T>(value, {value.rows(), value.cols()});
}

// The gradient at step t, and the lr used at step t (halved from step 4, as a schedule would).
Tensor<double> gradient(long t) { return filled<double>(3, 4, 0.7 + 0.3 * double(t), 1.5); }
double lr_at(long t, double lr) { return t >= 4 ? lr / 2 : lr; }

// The equations above, one scalar at a time, in double.
std::vector<Tensor<double>> adamw_by_hand(const Tensor<double>& theta0, const nn::Adam<double>::Options& o,
                                          long steps) {
  std::vector<Tensor<double>> out;
  Tensor<double> theta = theta0, m = Tensor<double>::Zero(3, 4), v = Tensor<double>::Zero(3, 4);
  for (long t = 1; t <= steps; ++t) {
    const Tensor<double> g = gradient(t);
    const double lr = lr_at(t, o.lr);
    for (Index e = 0; e < theta.size(); ++e) {
      double& th = theta.data()[e];
      double& mm = m.data()[e];
      double& vv = v.data()[e];
      const double ge = g.data()[e];
      th = th - lr * o.weight_decay * th;
      mm = o.beta1 * mm + (1 - o.beta1) * ge;
      vv = o.beta2 * vv + (1 - o.beta2) * ge * ge;
      const double m_hat = mm / (1 - std::pow(o.beta1, double(t)));
      const double v_hat = vv / (1 - std::pow(o.beta2, double(t)));
      th = th - lr * m_hat / (std::sqrt(v_hat) + o.eps);
    }
    out.push_back(theta);
  }
  return out;
}

template <typename T>
std::vector<Tensor<double>> adamw_by_optimizer(const Tensor<double>& theta0, const nn::Adam<double>::Options& od,
                                               long steps) {
  typename nn::Adam<T>::Options o;
  o.lr = od.lr, o.beta1 = od.beta1, o.beta2 = od.beta2, o.eps = od.eps, o.weight_decay = od.weight_decay;
  o.decoupled = od.decoupled;
  nn::Parameter<T> theta = parameter<T>(theta0.cast<T>());
  nn::Adam<T> adam({{"theta", &theta}}, o);
  std::vector<Tensor<double>> out;
  for (long t = 1; t <= steps; ++t) {
    theta.grad = gradient(t).cast<T>();
    adam.set_lr(lr_at(t, od.lr));
    adam.step();
    out.push_back(theta.value.template cast<double>());
  }
  return out;
}

void expect_follows_the_equations(const nn::Adam<double>::Options& o) {
  const Tensor<double> theta0 = filled<double>(3, 4, 0.2, 2.0);
  const std::vector<Tensor<double>> expected = adamw_by_hand(theta0, o, 6);
  const std::vector<Tensor<double>> in_double = adamw_by_optimizer<double>(theta0, o, 6);
  const std::vector<Tensor<double>> in_float = adamw_by_optimizer<float>(theta0, o, 6);
  for (size_t t = 0; t < expected.size(); ++t) {
    EXPECT_LT((in_double[t] - expected[t]).cwiseAbs().maxCoeff(), 1e-14) << "double, step " << t + 1;
    EXPECT_LT((in_float[t] - expected[t]).cwiseAbs().maxCoeff(), 2e-6) << "float, step " << t + 1;
  }
  // The decay must be visible at this size, or the comparison above would not test it.
  nn::Adam<double>::Options no_decay = o;
  no_decay.weight_decay = 0;
  EXPECT_GT((adamw_by_hand(theta0, no_decay, 6).back() - expected.back()).cwiseAbs().maxCoeff(), 1e-4);
}

TEST(AdamW, FollowsTorchsEquationsWithItsDefaults) {
  const nn::Adam<double>::Options o = nn::Adam<double>::Options::adamw();
  EXPECT_EQ(o.weight_decay, 0.01);  // torch.optim.AdamW's default
  EXPECT_TRUE(o.decoupled);
  EXPECT_EQ(o.lr, 1e-3);
  nn::Adam<double>::Options strong = o;
  strong.lr = 0.05;  // lr·λ = 5e-4 a step: the decay moves θ by more than rounding
  expect_follows_the_equations(strong);
}

TEST(AdamW, FollowsTorchsEquationsWithTunedBetasEpsAndDecay) {
  nn::Adam<double>::Options o = nn::Adam<double>::Options::adamw(0.3);
  o.lr = 0.02, o.beta1 = 0.8, o.beta2 = 0.95, o.eps = 1e-6;
  expect_follows_the_equations(o);
}

// With g = 0 the Adam step is 0 (m = v = 0), so one AdamW step is the decay alone, θ(1 − lr·λ);
// Adam's L2 decay instead feeds λθ into the moments and moves θ by about lr.
TEST(AdamW, DecayIsDecoupledFromTheMoments) {
  nn::Parameter<double> w = parameter<double>(Tensor<double>::Constant(1, 2, 2.0));
  nn::Adam<double>::Options o = nn::Adam<double>::Options::adamw(0.5);
  o.lr = 0.01;
  nn::Adam<double> adamw({{"w", &w}}, o);
  adamw.step();
  EXPECT_EQ(w.value(0, 0), 2.0 * (1 - 0.01 * 0.5));
  EXPECT_EQ((*adamw.state()[0].second)(0, 0), 0.0) << "the decay entered m";
  EXPECT_EQ((*adamw.state()[1].second)(0, 0), 0.0) << "the decay entered v";
}

// weight_decay 0 with decoupled on is Adam, to the bit, over steps with an lr change.
TEST(AdamW, ZeroDecayIsAdamBitForBit) {
  const Tensor<float> theta0 = filled<float>(3, 4, 0.2, 2.0);
  std::vector<Tensor<float>> results;
  for (bool decoupled : {false, true}) {
    nn::Adam<float>::Options o;
    o.lr = 0.01;
    o.decoupled = decoupled;
    nn::Parameter<float> theta = parameter<float>(theta0);
    nn::Adam<float> adam({{"theta", &theta}}, o);
    for (long t = 1; t <= 6; ++t) {
      theta.grad = gradient(t).cast<float>();
      adam.set_lr(lr_at(t, 0.01));
      adam.step();
    }
    results.push_back(theta.value);
    for (auto& [name, s] : adam.state()) results.push_back(*s);
  }
  for (size_t k = 0; k < 3; ++k)
    EXPECT_EQ(std::memcmp(results[k].data(), results[k + 3].data(), sizeof(float) * size_t(results[k].size())), 0)
        << "tensor " << k << " (θ, m, v)";
}

}  // namespace
