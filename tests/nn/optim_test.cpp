// Adam, SGD, clip_grad_norm and ExponentialDecay: against steps computed by hand, against
// torch.optim / torch.nn.utils numbers, and their state for checkpoints. Over 400 lines: the
// reference numbers of every optimizer step are spelled out here, where a reader can check them.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "nn/adam.hpp"
#include "nn/clip.hpp"
#include "nn/schedule.hpp"
#include "nn/sgd.hpp"
#include "tests/eigen_threads.hpp"
#include "tests/nn/torch_reference.hpp"

namespace {

using nn::Index;
using nn::Tensor;

using torch_reference::expect_close;
using torch_reference::filled;
using torch_reference::reference;

template <typename T>
nn::Parameter<T> parameter(const Tensor<T>& value) {
  return nn::Parameter<T>(value, {value.rows(), value.cols()});
}

template <typename T>
Tensor<T> row(std::initializer_list<double> values) {
  Tensor<T> t(1, Index(values.size()));
  Index e = 0;
  for (double v : values) t(0, e++) = T(v);
  return t;
}

// Printed by tests/nn/make_torch_reference.py: one parameter θ₀ = filled(2, 3, 2, 1) and the gradient
// g_t = filled(2, 3, 2 + t, 1) at step t; row t − 1 holds θ after step t.
// torch.optim.Adam, defaults, 5 steps (rows: θ after step t)
const std::vector<double> kAdamDefault = {
    0.9082974268965434,  0.42837988021495604, -0.2545411020373398, -0.8172771110752115,  -0.9951646088573645,
    -0.7065403255239062, 0.9089061984439147,  0.42935108947584466, -0.25355181576836283, -0.8164759401468923,
    -0.9952479816514052, -0.707415361426288,  0.9096989511894951,  0.43030573520518334,  -0.25285104448683104,
    -0.8163768245705869, -0.9958127394677848, -0.7083438389773892, 0.9104610110665396,   0.43087196039934095,
    -0.2527304615875672, -0.8166808206783157, -0.9964825563237876, -0.7090681295041922,  0.9107798408156325,
    0.4309282255038087,  -0.2529086020607024, -0.8170433989437407, -0.9968847323472074,  -0.7092551593347989};
// Adam lr 0.01, betas (0.8, 0.95), eps 1e-6, weight_decay 0.1; lr 0.005 from step 4
const std::vector<double> kAdamTuned = {
    0.899297469919703,   0.43737985970412874, -0.2455411122605993, -0.8082771209885561,  -0.9861646265594349,
    -0.7155402563982912, 0.9045991513303555,  0.44716014804112947, -0.23567871993652345, -0.8001195929576828,
    -0.9855246667031898, -0.7242196535038453, 0.9124371737022079,  0.45662832858719354,  -0.22900746898728602,
    -0.7989139539133266, -0.9908285751784773, -0.7335446584649681, 0.9159847183588512,   0.45881942096028105,
    -0.2288736420105528, -0.8005362866610397, -0.9940323037704584, -0.7366802725217033,  0.9164801327123687,
    0.45805136711395583, -0.2303679449392046, -0.8023346114421396, -0.9952210920476571,  -0.7364499409572459};
// torch.optim.SGD lr 0.1, 4 steps
const std::vector<double> kSgdPlain = {
    0.895185426019695,    0.4803634943246791,  -0.1603808946378796, -0.725695642831637,   -0.9497043908944649,
    -0.7270523243791734,  0.9708656755504878,  0.5803558200810892,  -0.08310444588228089, -0.7074793924044275,
    -0.9991157260083258,  -0.8208523220566474, 1.0667581030168016,  0.635424374340853,    -0.09475936636733025,
    -0.7803762964170151,  -1.0989700605457862, -0.9007010333189964, 1.0946996528366941,   0.5949393822791932,
    -0.18463017594849293, -0.8773652775015237, -1.1574617798349622, -0.8931859212728155};
// SGD lr 0.1, momentum 0.9, weight_decay 0.01, 4 steps
const std::vector<double> kSgdMomentum = {
    0.8942761285928693,  0.4799361144444453,  -0.16012535353585278, -0.7248773657205726,  -0.9487082262856291,
    -0.7263467840536031, 0.9555429335855381,  0.6267491148759649,   0.003185394215162405, -0.6218764671181886,
    -0.9544601088780139, -0.8381462475819135, 1.1056199426116684,   0.8133226204092203,   0.13850696131181153,
    -0.6014506859215123, -1.0585366776397427, -1.0177763297721598,  1.2675251806124666,   0.9399404607070811,
    0.17028705515632125, -0.6794550132430908, -1.209638772136835,   -1.1709105153674284};
// torch.nn.utils.clip_grad_norm_, max_norm 1
const double kClipNorm = 4.2131264448986965;
const std::vector<double> kClipA = {0.06699061915667277,  -0.2515167878674191, -0.45173191949924363,
                                    -0.43949047088462495, -0.220549786584929,  0.10211890853113655};
const std::vector<double> kClipB = {0.019738620764314565, -0.29045306554092665, -0.4640401366679291,
                                    -0.41938188069285715};
// torch.optim.lr_scheduler.ExponentialLR(gamma 0.999) from lr 1e-3; lr after k steps
const std::vector<std::pair<long, double>> kExponentialLR = {
    {1, 0.000999}, {10, 0.000990044880209748}, {1000, 0.0003676954247709632}};

// θ after each step of `opt`, from the same θ₀ and gradients as the torch reference.
template <typename T, typename Optimizer, typename Options>
Tensor<double> run(Options o, int steps, int change_lr_at = 0, double new_lr = 0) {
  nn::Parameter<T> theta = parameter<T>(filled<T>(2, 3, 2.0, 1.0));
  Optimizer opt({{"theta", &theta}}, o);
  Tensor<double> out(steps, 6);
  for (int t = 1; t <= steps; ++t) {
    if (t == change_lr_at) opt.set_lr(new_lr);
    theta.grad = filled<T>(2, 3, 2.0 + t, 1.0);
    opt.step();
    out.row(t - 1) = Eigen::Map<const Eigen::Matrix<T, 1, 6>>(theta.value.data()).template cast<double>();
  }
  return out;
}

// θ stays below 2 in size: in float, its rounding (≤ 1.2e-7) at the start and after each of ≤ 5
// steps bounds the difference from torch's float64 by 1e-6; in double, likewise, by 1e-15.
template <typename T>
double tolerance();
template <>
double tolerance<double>() {
  return 1e-15;
}
template <>
double tolerance<float>() {
  return 1e-6;
}

template <typename T>
class OptimTyped : public ::testing::Test {};
using Scalars = ::testing::Types<float, double>;
TYPED_TEST_SUITE(OptimTyped, Scalars);

TYPED_TEST(OptimTyped, AdamMatchesTorchWithDefaults) {
  using T = TypeParam;
  const Tensor<double> theta = run<T, nn::Adam<T>>(typename nn::Adam<T>::Options{}, 5);
  expect_close(theta, reference(5, 6, kAdamDefault), tolerance<T>(), "θ after steps 1..5");
}

TYPED_TEST(OptimTyped, AdamMatchesTorchWithBetasEpsWeightDecayAndAnLrChange) {
  using T = TypeParam;
  typename nn::Adam<T>::Options o;
  o.lr = 0.01;
  o.beta1 = 0.8;
  o.beta2 = 0.95;
  o.eps = 1e-6;
  o.weight_decay = 0.1;
  const Tensor<double> theta = run<T, nn::Adam<T>>(o, 5, 4, 0.005);
  expect_close(theta, reference(5, 6, kAdamTuned), tolerance<T>(), "θ after steps 1..5");
}

TYPED_TEST(OptimTyped, SgdMatchesTorch) {
  using T = TypeParam;
  typename nn::SGD<T>::Options plain;
  plain.lr = 0.1;
  expect_close(run<T, nn::SGD<T>>(plain, 4), reference(4, 6, kSgdPlain), tolerance<T>(), "plain SGD");
  typename nn::SGD<T>::Options momentum = plain;
  momentum.momentum = 0.9;
  momentum.weight_decay = 0.01;
  expect_close(run<T, nn::SGD<T>>(momentum, 4), reference(4, 6, kSgdMomentum), tolerance<T>(),
               "SGD, momentum 0.9, weight decay 0.01");
}

TYPED_TEST(OptimTyped, ClipGradNormMatchesTorch) {
  using T = TypeParam;
  nn::Parameter<T> a = parameter<T>(Tensor<T>::Zero(2, 3)), b = parameter<T>(Tensor<T>::Zero(1, 4));
  a.grad = filled<T>(2, 3, 3.0, 2.0);
  b.grad = filled<T>(1, 4, 3.1, 2.0);
  nn::NamedParameters<T> ps = {{"a", &a}, {"b", &b}};
  const double norm = nn::clip_grad_norm(ps, 1.0);
  // The norm, accumulated in double, sees only the rounding of the T gradients (|g| ≤ 2): 6e-8
  // relative in float; in double, a few last-place differences from torch's norm of norms.
  EXPECT_NEAR(norm, kClipNorm, (std::is_same_v<T, float> ? 4e-7 : 4e-15));
  // Clipped values below 0.5: three roundings (g, the factor, the product) of 6e-8 relative in float.
  const double tol = std::is_same_v<T, float> ? 1e-7 : 1e-15;
  expect_close(a.grad, reference(2, 3, kClipA), tol, "clipped a");
  expect_close(b.grad, reference(1, 4, kClipB), tol, "clipped b");
}

// The first step from m = v = 0: m̂ = g and v̂ = g² exactly, so θ₁ = θ₀ − lr·g/(|g| + ε).
TEST(Adam, FirstStepIsLrTimesTheSignOfTheGradient) {
  nn::Parameter<double> theta = parameter<double>(row<double>({1, -2, 0.5}));
  theta.grad = row<double>({0.5, -4, 1e-8});
  nn::Adam<double>::Options o;
  o.lr = 0.1;
  nn::Adam<double> adam({{"theta", &theta}}, o);
  adam.step();
  EXPECT_NEAR(theta.value(0, 0), 1 - 0.1 * 0.5 / (0.5 + 1e-8), 1e-16);
  EXPECT_NEAR(theta.value(0, 1), -2 + 0.1 * 4 / (4 + 1e-8), 1e-16);
  EXPECT_NEAR(theta.value(0, 2), 0.5 - 0.1 * 0.5, 1e-16);  // a gradient of size ε moves half as far
  EXPECT_EQ(adam.step_count(), 1);
}

// Two steps with gradients g₁, g₂, written out from the paper's recurrences:
//   m₂ = β₁(1 − β₁)g₁ + (1 − β₁)g₂,  v₂ = β₂(1 − β₂)g₁² + (1 − β₂)g₂²,
//   θ₂ = θ₁ − lr·(m₂/(1 − β₁²)) / (√(v₂/(1 − β₂²)) + ε).
TEST(Adam, SecondStepFollowsThePaper) {
  const double lr = 0.05, b1 = 0.8, b2 = 0.9, eps = 1e-3, g1 = 0.3, g2 = -1.2, theta0 = 0.7;
  nn::Parameter<double> theta = parameter<double>(row<double>({theta0}));
  nn::Adam<double>::Options o;
  o.lr = lr;
  o.beta1 = b1;
  o.beta2 = b2;
  o.eps = eps;
  nn::Adam<double> adam({{"theta", &theta}}, o);
  theta.grad(0, 0) = g1;
  adam.step();
  const double theta1 = theta0 - lr * g1 / (std::abs(g1) + eps);
  EXPECT_NEAR(theta.value(0, 0), theta1, 1e-15);
  theta.grad(0, 0) = g2;
  adam.step();
  const double m2 = b1 * (1 - b1) * g1 + (1 - b1) * g2;
  const double v2 = b2 * (1 - b2) * g1 * g1 + (1 - b2) * g2 * g2;
  const double theta2 = theta1 - lr * (m2 / (1 - b1 * b1)) / (std::sqrt(v2 / (1 - b2 * b2)) + eps);
  EXPECT_NEAR(theta.value(0, 0), theta2, 1e-15);
  EXPECT_NEAR((*adam.state()[0].second)(0, 0), m2, 1e-16) << "m";
  EXPECT_NEAR((*adam.state()[1].second)(0, 0), v2, 1e-16) << "v";
}

// A tensor of more than one chunk (65536 entries) is updated chunk by chunk on both cores: every
// entry as the paper's two steps computed in double, and the same numbers on one thread.
TEST(Adam, LargeTensorsFollowThePaperOnEveryThread) {
  const Index n = 2 * 65536 + 123;
  const double lr = 0.01, b1 = 0.9, b2 = 0.999, eps = 1e-8;
  const Tensor<float> theta0 = filled<float>(1, n, 0.1, 1.0), g1 = filled<float>(1, n, 0.2, 1.0),
                      g2 = filled<float>(1, n, 0.3, 2.0);
  std::vector<Tensor<float>> results;
  for (int threads : {1, 2}) {
    EigenThreads guard(threads);
    nn::Parameter<float> theta = parameter<float>(theta0);
    nn::Adam<float>::Options o;
    o.lr = lr;
    nn::Adam<float> adam({{"theta", &theta}}, o);
    theta.grad = g1;
    adam.step();
    theta.grad = g2;
    adam.step();
    results.push_back(theta.value);
  }
  EXPECT_TRUE(results[0] == results[1]) << "max difference " << (results[0] - results[1]).cwiseAbs().maxCoeff();
  double worst = 0;
  for (Index e = 0; e < n; ++e) {
    const double a = g1(0, e), b = g2(0, e);
    const double theta1 = theta0(0, e) - lr * a / (std::abs(a) + eps);
    const double m = b1 * (1 - b1) * a + (1 - b1) * b, v = b2 * (1 - b2) * a * a + (1 - b2) * b * b;
    const double theta2 = theta1 - lr * (m / (1 - b1 * b1)) / (std::sqrt(v / (1 - b2 * b2)) + eps);
    worst = std::max(worst, std::abs(double(results[1](0, e)) - theta2));
  }
  EXPECT_LT(worst, 1e-6) << "worst entry's distance from the two steps in double";
}

// torch's L2 decay joins the gradient before the moments (Adam, not AdamW): with g = 0 and
// λ = 0.5, the first step sees g = 0.5·θ and so still moves θ by lr towards 0.
TEST(Adam, WeightDecayIsAddedToTheGradient) {
  nn::Parameter<double> theta = parameter<double>(row<double>({2, -4}));
  nn::Adam<double>::Options o;
  o.lr = 0.01;
  o.weight_decay = 0.5;
  nn::Adam<double> adam({{"theta", &theta}}, o);
  adam.step();
  EXPECT_NEAR(theta.value(0, 0), 2 - 0.01 * 1 / (1 + 1e-8), 1e-16);
  EXPECT_NEAR(theta.value(0, 1), -4 + 0.01 * 2 / (2 + 1e-8), 1e-16);
  EXPECT_EQ(theta.grad, row<double>({0, 0})) << "step() must not write the gradient";
}

TEST(Adam, StateIsNamedAndRestoresExactly) {
  nn::Parameter<float> w = parameter<float>(filled<float>(2, 3, 0.1, 1)),
                       b = parameter<float>(filled<float>(1, 3, 0.2, 1));
  nn::Adam<float>::Options o;
  o.lr = 0.01;
  nn::Adam<float> adam({{"layer.weight", &w}, {"layer.bias", &b}}, o);
  auto state = adam.state();
  ASSERT_EQ(state.size(), 4u);
  EXPECT_EQ(state[0].first, "exp_avg.layer.weight");
  EXPECT_EQ(state[1].first, "exp_avg_sq.layer.weight");
  EXPECT_EQ(state[2].first, "exp_avg.layer.bias");
  EXPECT_EQ(state[3].first, "exp_avg_sq.layer.bias");
  EXPECT_EQ(state[0].second->rows(), 2);
  EXPECT_EQ(state[2].second->cols(), 3);
  EXPECT_TRUE(state[1].second->isZero());
  for (int t = 1; t <= 3; ++t) {
    w.grad = filled<float>(2, 3, 0.3 * t, 1);
    b.grad = filled<float>(1, 3, 0.4 * t, 1);
    adam.step();
  }
  EXPECT_FALSE(state[1].second->isZero()) << "state() must point at the live moments";

  // A "checkpoint": parameters, moments and step count copied into a fresh optimizer.
  nn::Parameter<float> w2 = w, b2 = b;
  nn::Adam<float> resumed({{"layer.weight", &w2}, {"layer.bias", &b2}}, o);
  auto restored = resumed.state();
  for (size_t k = 0; k < state.size(); ++k) {
    ASSERT_EQ(restored[k].first, state[k].first);
    *restored[k].second = *state[k].second;
  }
  resumed.set_step_count(adam.step_count());
  EXPECT_EQ(resumed.step_count(), 3);
  for (int t = 4; t <= 6; ++t) {
    w.grad = w2.grad = filled<float>(2, 3, 0.3 * t, 1);
    b.grad = b2.grad = filled<float>(1, 3, 0.4 * t, 1);
    adam.step();
    resumed.step();
  }
  EXPECT_EQ(w.value, w2.value);
  EXPECT_EQ(b.value, b2.value);

  // Without the step count, the bias corrections differ and so does the update.
  nn::Parameter<float> w3 = w;
  nn::Adam<float> fresh({{"w", &w3}}, o);
  *fresh.state()[0].second = *state[0].second;
  *fresh.state()[1].second = *state[1].second;
  w.grad = w3.grad = filled<float>(2, 3, 0.5, 1);
  adam.step();
  fresh.step();
  EXPECT_NE(w.value, w3.value);
}

TEST(Adam, SetLrAppliesToTheNextStep) {
  nn::Parameter<double> a = parameter<double>(row<double>({1})), b = parameter<double>(row<double>({1}));
  nn::Adam<double>::Options o;
  nn::Adam<double> slow({{"a", &a}}, o), fast({{"b", &b}}, o);
  fast.set_lr(3e-3);
  EXPECT_EQ(fast.lr(), 3e-3);
  EXPECT_EQ(slow.lr(), 1e-3);
  a.grad(0, 0) = b.grad(0, 0) = 2;
  slow.step();
  fast.step();
  EXPECT_NEAR(1 - b.value(0, 0), 3 * (1 - a.value(0, 0)), 1e-15);
}

TEST(Adam, BadOptionsAndGradientsThrowNamingTheCulprit) {
  nn::Parameter<double> w = parameter<double>(row<double>({1, 2}));
  auto message = [](auto&& call) {
    try {
      call();
    } catch (const std::exception& e) {
      return std::string(e.what());
    }
    return std::string("no exception");
  };
  auto with = [&](auto set) {
    nn::Adam<double>::Options o;
    set(o);
    return message([&] { nn::Adam<double>({{"w", &w}}, o); });
  };
  EXPECT_NE(with([](auto& o) { o.lr = -1; }).find("lr = -1"), std::string::npos);
  EXPECT_NE(with([](auto& o) { o.beta1 = 1; }).find("beta1"), std::string::npos);
  EXPECT_NE(with([](auto& o) { o.beta2 = -0.1; }).find("beta2"), std::string::npos);
  EXPECT_NE(with([](auto& o) { o.eps = NAN; }).find("eps"), std::string::npos);
  EXPECT_NE(with([](auto& o) { o.weight_decay = -1; }).find("weight_decay"), std::string::npos);

  nn::Parameter<double> v = parameter<double>(row<double>({3, 4}));
  nn::Adam<double> adam({{"w", &w}, {"v", &v}}, nn::Adam<double>::Options{});
  EXPECT_THROW(adam.set_lr(-0.1), std::invalid_argument);
  EXPECT_EQ(adam.lr(), 1e-3);
  w.grad(0, 0) = 1;
  v.grad(0, 1) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_NE(message([&] { adam.step(); }).find("gradient of 'v' is not finite"), std::string::npos);
  EXPECT_EQ(w.value, row<double>({1, 2})) << "a failed step must move no parameter";
  EXPECT_EQ(adam.step_count(), 0);
  v.grad = Tensor<double>::Zero(2, 1);
  EXPECT_NE(message([&] { adam.step(); }).find("'v' has shape [2, 1]"), std::string::npos);
  EXPECT_THROW(adam.set_step_count(-1), std::invalid_argument);
}

// Steps in binary fractions, so that every number is exact and the comparisons are ==.
TEST(SGD, PlainStepIsThetaMinusLrTimesGradient) {
  nn::Parameter<double> theta = parameter<double>(row<double>({1, -2}));
  nn::SGD<double>::Options o;
  o.lr = 0.5;
  nn::SGD<double> sgd({{"theta", &theta}}, o);
  theta.grad = row<double>({0.25, 1});
  sgd.step();
  EXPECT_EQ(theta.value, row<double>({0.875, -2.5}));
  EXPECT_TRUE(sgd.state().empty()) << "no momentum, no state";
  EXPECT_EQ(sgd.step_count(), 1);
}

// b₁ = g₁, θ₁ = θ₀ − lr·b₁;  b₂ = μb₁ + g₂, θ₂ = θ₁ − lr·b₂.
TEST(SGD, MomentumStartsFromTheFirstGradient) {
  nn::Parameter<double> theta = parameter<double>(row<double>({1, -2}));
  nn::SGD<double>::Options o;
  o.lr = 0.5;
  o.momentum = 0.5;
  nn::SGD<double> sgd({{"theta", &theta}}, o);
  theta.grad = row<double>({0.25, 1});
  sgd.step();
  EXPECT_EQ(theta.value, row<double>({0.875, -2.5}));
  theta.grad = row<double>({0.5, -1});
  sgd.step();
  EXPECT_EQ(*sgd.state()[0].second, row<double>({0.625, -0.5}));  // b₂ = 0.5·(0.25, 1) + (0.5, −1)
  EXPECT_EQ(theta.value, row<double>({0.5625, -2.25}));
}

// g = ∇ + λθ: with λ = 0.25, θ₀ = (1, −2) and ∇ = (0.25, 1), g = (0.5, 0.5).
TEST(SGD, WeightDecayIsAddedToTheGradient) {
  nn::Parameter<double> theta = parameter<double>(row<double>({1, -2}));
  nn::SGD<double>::Options o;
  o.lr = 0.5;
  o.weight_decay = 0.25;
  nn::SGD<double> sgd({{"theta", &theta}}, o);
  theta.grad = row<double>({0.25, 1});
  sgd.step();
  EXPECT_EQ(theta.value, row<double>({0.75, -2.25}));
  EXPECT_EQ(theta.grad, row<double>({0.25, 1})) << "step() must not write the gradient";
}

TEST(SGD, StateIsNamedAndRestoresExactly) {
  nn::Parameter<float> w = parameter<float>(filled<float>(2, 2, 0.1, 1));
  nn::SGD<float>::Options o;
  o.lr = 0.05;
  o.momentum = 0.9;
  nn::SGD<float> sgd({{"fc.weight", &w}}, o);
  ASSERT_EQ(sgd.state().size(), 1u);
  EXPECT_EQ(sgd.state()[0].first, "momentum_buffer.fc.weight");
  for (int t = 1; t <= 3; ++t) {
    w.grad = filled<float>(2, 2, 0.2 * t, 1);
    sgd.step();
  }
  nn::Parameter<float> w2 = w;
  nn::SGD<float> resumed({{"fc.weight", &w2}}, o);
  *resumed.state()[0].second = *sgd.state()[0].second;
  resumed.set_step_count(sgd.step_count());
  w.grad = w2.grad = filled<float>(2, 2, 0.9, 1);
  sgd.step();
  resumed.step();
  EXPECT_EQ(w.value, w2.value);
  EXPECT_EQ(resumed.step_count(), 4);
}

TEST(SGD, BadOptionsAndGradientsThrow) {
  nn::Parameter<double> w = parameter<double>(row<double>({1}));
  nn::SGD<double>::Options o;
  o.lr = -1;
  EXPECT_THROW(nn::SGD<double>({{"w", &w}}, o), std::invalid_argument);
  o.lr = 0.1;
  o.momentum = -0.5;
  EXPECT_THROW(nn::SGD<double>({{"w", &w}}, o), std::invalid_argument);
  o.momentum = 0;
  nn::SGD<double> sgd({{"w", &w}}, o);
  w.grad(0, 0) = std::numeric_limits<double>::infinity();
  EXPECT_THROW(sgd.step(), std::runtime_error);
  EXPECT_EQ(w.value(0, 0), 1);
}

// ‖(3, 4, 12)‖ = 13: clipping at 6.5 scales every gradient by 6.5/(13 + 10⁻⁶).
TEST(ClipGradNorm, ScalesAllGradientsByOneFactor) {
  nn::Parameter<double> a = parameter<double>(row<double>({0, 0})), b = parameter<double>(row<double>({0}));
  a.grad = row<double>({3, 4});
  b.grad = row<double>({12});
  nn::NamedParameters<double> ps = {{"a", &a}, {"b", &b}};
  EXPECT_EQ(nn::clip_grad_norm(ps, 6.5), 13.0);
  const double c = 6.5 / (13 + 1e-6);
  EXPECT_EQ(a.grad, row<double>({3 * c, 4 * c}));
  EXPECT_EQ(b.grad, row<double>({12 * c}));
  EXPECT_NEAR(nn::clip_grad_norm(ps, 100.0), 6.5, 1e-6);  // returns the norm it found
}

TEST(ClipGradNorm, LeavesSmallGradientsAlone) {
  nn::Parameter<float> a = parameter<float>(row<float>({0, 0}));
  a.grad = row<float>({3, 4});
  nn::NamedParameters<float> ps = {{"a", &a}};
  EXPECT_EQ(nn::clip_grad_norm(ps, 5.1), 5.0);
  EXPECT_EQ(a.grad, row<float>({3, 4}));
  // At ‖g‖ = c exactly, torch's factor c/(‖g‖ + 10⁻⁶) is just below 1, and it scales.
  EXPECT_EQ(nn::clip_grad_norm(ps, 5.0), 5.0);
  const float c = float(5 / (5 + 1e-6));
  EXPECT_EQ(a.grad, row<float>({3, 4}) * c);
  EXPECT_LT(a.grad(0, 1), 4.0f);
}

// A gradient of several chunks (2¹⁶ entries each, shared among the threads): the norm is the
// direct sum's, every entry scaled, and one thread and two give the same bits.
TEST(ClipGradNorm, ManyChunksOnOneThreadAndTwo) {
  const Index n = 3 * (Index(1) << 16) + 5;
  Tensor<float> g(1, n);
  double direct = 0;
  for (Index i = 0; i < n; ++i) {
    g(0, i) = float(std::sin(0.001 * double(i)));
    direct += double(g(0, i)) * double(g(0, i));
  }
  direct = std::sqrt(direct);
  std::vector<Tensor<float>> clipped;
  std::vector<double> norms;
  for (int threads : {1, 2}) {
    EigenThreads guard(threads);
    nn::Parameter<float> a = parameter<float>(Tensor<float>::Zero(1, n));
    a.grad = g;
    nn::NamedParameters<float> ps = {{"a", &a}};
    norms.push_back(nn::clip_grad_norm(ps, 1.0));
    clipped.push_back(a.grad);
  }
  EXPECT_NEAR(norms[0], direct, 1e-12 * direct);
  EXPECT_EQ(norms[0], norms[1]);
  EXPECT_TRUE(clipped[0] == clipped[1]);
  const float c = float(1.0 / (norms[0] + 1e-6));
  for (Index i : {Index(0), Index(1) << 16, n - 1}) EXPECT_EQ(clipped[0](0, i), g(0, i) * c) << "entry " << i;
}

TEST(ClipGradNorm, NonFiniteGradientsAndBadLimitsThrow) {
  nn::Parameter<double> a = parameter<double>(row<double>({0})), b = parameter<double>(row<double>({0, 0}));
  a.grad = row<double>({1});
  b.grad = row<double>({2, std::numeric_limits<double>::quiet_NaN()});
  nn::NamedParameters<double> ps = {{"decoder.bias", &a}, {"decoder.weight", &b}};
  try {
    nn::clip_grad_norm(ps, 1.0);
    ADD_FAILURE() << "a NaN gradient did not throw";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("'decoder.weight'"), std::string::npos) << e.what();
  }
  EXPECT_EQ(a.grad(0, 0), 1) << "nothing is scaled when the norm is not finite";
  b.grad(0, 1) = 0;
  EXPECT_THROW(nn::clip_grad_norm(ps, 0.0), std::invalid_argument);
  EXPECT_THROW(nn::clip_grad_norm(ps, -1.0), std::invalid_argument);
  EXPECT_THROW(nn::clip_grad_norm(ps, NAN), std::invalid_argument);
}

// The trainer clips inside the step: step(clip_factor(grad_norm)) must move θ and the moments
// exactly as clip_grad_norm then step() do, with L2 decay (which is added after the scaling) and
// with AdamW's, and for SGD with momentum.
template <typename Optimizer>
void expect_folded_clip_is_clip_then_step(typename Optimizer::Options o) {
  // 37 entries: the vectorized loop and its remainder both (whether s·g is rounded alone before
  // + λθ depends on which product the compiler fuses; this is what checks it).
  Tensor<float> start(1, 37), g(1, 37);
  for (Index i = 0; i < 37; ++i)
    start(0, i) = float(std::sin(0.7 * double(i))), g(0, i) = float(3 * std::cos(1.3 * double(i)));
  nn::Parameter<float> a = parameter<float>(start), b = parameter<float>(start);
  nn::NamedParameters<float> pa = {{"w", &a}}, pb = {{"w", &b}};
  Optimizer clipped(pa, o), folded(pb, o);
  for (int step = 0; step < 3; ++step) {
    a.grad = g * float(step + 1);
    b.grad = a.grad;
    const double norm = nn::clip_grad_norm(pa, 2.0);
    clipped.step();
    EXPECT_EQ(nn::grad_norm(pb), norm);
    folded.step(nn::clip_factor(norm, 2.0));
    EXPECT_TRUE(a.value == b.value) << "step " << step << ": " << a.value << " against " << b.value;
    const auto sa = clipped.state(), sb = folded.state();
    for (std::size_t k = 0; k < sa.size(); ++k) EXPECT_TRUE(*sa[k].second == *sb[k].second) << sa[k].first;
  }
  EXPECT_NE(a.value, start) << "the steps moved nothing";
  EXPECT_THROW(folded.step(-1), std::invalid_argument);
  EXPECT_THROW(folded.step(1.5), std::invalid_argument);
  EXPECT_THROW(folded.step(NAN), std::invalid_argument);
}

TEST(ClipGradNorm, FoldedIntoTheStepIsTheSameBits) {
  nn::Adam<float>::Options adam;
  adam.weight_decay = 0.1;
  expect_folded_clip_is_clip_then_step<nn::Adam<float>>(adam);
  expect_folded_clip_is_clip_then_step<nn::Adam<float>>(nn::Adam<float>::Options::adamw());
  nn::SGD<float>::Options sgd;
  sgd.lr = 0.1, sgd.momentum = 0.9, sgd.weight_decay = 0.1;
  expect_folded_clip_is_clip_then_step<nn::SGD<float>>(sgd);
  EXPECT_EQ(nn::clip_factor(1.0, 2.0), 1.0);
  EXPECT_EQ(nn::clip_factor(4.0, 2.0), 2.0 / (4.0 + 1e-6));
  EXPECT_THROW(nn::clip_factor(1.0, 0.0), std::invalid_argument);
}

TEST(ExponentialDecay, IsLr0TimesGammaToTheK) {
  const nn::ExponentialDecay half(1e-3, 0.5);
  EXPECT_EQ(half.lr(0), 1e-3);
  EXPECT_EQ(half.lr(1), 1e-3 * 0.5);
  EXPECT_EQ(half.lr(3), 1e-3 * 0.125);  // powers of 1/2 are exact
  // torch's ExponentialLR multiplies by γ once per step(); the closed form agrees to rounding.
  const nn::ExponentialDecay decay(1e-3, 0.999);
  for (const auto& [k, lr] : kExponentialLR) EXPECT_NEAR(decay.lr(k) / lr, 1.0, 1e-12) << "k = " << k;
  EXPECT_THROW(decay.lr(-1), std::invalid_argument);
  EXPECT_THROW(nn::ExponentialDecay(1e-3, 0), std::invalid_argument);
  EXPECT_THROW(nn::ExponentialDecay(-1, 0.9), std::invalid_argument);
}

}  // namespace
