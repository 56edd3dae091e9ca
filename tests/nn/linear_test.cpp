// Linear against torch.nn.Linear (layout, names, initialization, forward, gradients), and its
// gradients against forward mode through ad::gradcheck; also nn::uniform, its initializer.

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "autodiff/autodiff.hpp"
#include "autodiff/gradcheck.hpp"
#include "nn/linear.hpp"
#include "tests/nn/torch_reference.hpp"

namespace {

using nn::Index;
using nn::Tensor;

using torch_reference::expect_close;
using torch_reference::filled;
using torch_reference::reference;

// Printed by tests/nn/make_torch_reference.py: torch.nn.Linear(3, 4) with weight = filled(4, 3, 0.1, 0.5),
// bias = filled(1, 4, 0.2, 0.3), x = filled(2, 3, 0.3, 1), upstream gradient filled(2, 4, 0.4, 1).
const std::vector<double> kLinearY = {0.8707597017406883,  0.23570629363259565,  -0.5120019065576833,
                                      1.0427461829091669,  -0.19693082082937136, 0.6484067344467509,
                                      0.13898819618903654, -0.027253892914472444};
const std::vector<double> kLinearGradWeight = {0.07565140441522664, 0.325257000452024,   0.4218891468954091,
                                               -0.2011909341343941, 0.7213273624408718,  1.3045941294092487,
                                               -0.3834100326655453, 0.7781461948228308,  1.5737281080163363,
                                               -0.3853054018870715, 0.46899071290991945, 1.1027131672433401};
const std::vector<double> kLinearGradBias = {0.3310441988810709, 0.20344120087746165, -0.01984337275526915,
                                             -0.23379529811994437};
const std::vector<double> kLinearGradX = {-0.031519832594717606, -0.002503042897192387, 0.027690966986006482,
                                          0.12575079200897377,   0.06987729341643578,   -0.01886058813268021};

// In double, only rounding separates us from torch's float64; in float, the inputs' own rounding
// (6e-8 relative) carried through a 3-term dot product of O(1) values.
template <typename T>
double tolerance();
template <>
double tolerance<double>() {
  return 1e-14;
}
template <>
double tolerance<float>() {
  return 1e-6;
}

template <typename T>
class LinearTyped : public ::testing::Test {};
using Scalars = ::testing::Types<float, double>;
TYPED_TEST_SUITE(LinearTyped, Scalars);

TYPED_TEST(LinearTyped, ForwardAndGradientsMatchTorch) {
  using T = TypeParam;
  std::mt19937_64 rng(7);
  nn::Linear<T> lin(3, 4, rng);
  lin.weight.value = filled<T>(4, 3, 0.1, 0.5);
  lin.bias.value = filled<T>(1, 4, 0.2, 0.3);

  ad::Tape<T> tape;
  lin.place_on(tape);
  auto x = tape.leaf(filled<T>(2, 3, 0.3, 1.0));
  auto y = lin.forward(x);
  tape.backward(y, filled<T>(2, 4, 0.4, 1.0));
  lin.take_grads();

  const double tol = tolerance<T>();
  expect_close(y.value(), reference(2, 4, kLinearY), tol, "y");
  expect_close(lin.weight.grad, reference(4, 3, kLinearGradWeight), tol, "d weight");
  expect_close(lin.bias.grad, reference(1, 4, kLinearGradBias), tol, "d bias");
  expect_close(x.grad(), reference(2, 3, kLinearGradX), tol, "d x");
}

// take_grads() adds this step's gradient to what the parameters hold (torch's accumulation);
// replace_grads() is zero_grad() then take_grads() in one pass, and a frozen layer's is zero.
TEST(Linear, ReplaceGradsIsZeroThenTake) {
  std::mt19937_64 rng(3);
  nn::Linear<double> lin(3, 2, rng);
  ad::Tape<double> tape;
  lin.place_on(tape);
  tape.backward(lin.forward(tape.constant(filled<double>(4, 3, 0.3, 1.0))), filled<double>(4, 2, 0.4, 1.0));
  lin.take_grads();
  const Tensor<double> once = lin.weight.grad;
  ASSERT_NE(once, Tensor<double>::Zero(2, 3));
  lin.take_grads();
  EXPECT_EQ(lin.weight.grad, 2 * once);
  lin.replace_grads();
  EXPECT_EQ(lin.weight.grad, once);
  EXPECT_EQ(lin.bias.grad.cols(), 2);
  tape.clear();
  EXPECT_THROW(lin.replace_grads(), std::logic_error);
  lin.place_on(tape, /*requires_grad=*/false);
  lin.forward(tape.constant(filled<double>(4, 3, 0.3, 1.0)));
  lin.replace_grads();
  EXPECT_EQ(lin.weight.grad, Tensor<double>::Zero(2, 3));
}

TEST(Linear, ParametersHaveTorchsNamesShapesAndLayout) {
  std::mt19937_64 rng(1);
  nn::Linear<float> lin(3, 5, rng);
  EXPECT_EQ(lin.weight.value.rows(), 5);
  EXPECT_EQ(lin.weight.value.cols(), 3);
  EXPECT_EQ(lin.bias.value.rows(), 1);
  EXPECT_EQ(lin.bias.value.cols(), 5);
  EXPECT_EQ(lin.weight.shape, (std::vector<std::int64_t>{5, 3}));
  EXPECT_EQ(lin.bias.shape, (std::vector<std::int64_t>{5}));
  EXPECT_EQ(lin.in_features(), 3);
  EXPECT_EQ(lin.out_features(), 5);
  EXPECT_EQ(lin.parameter_count(), 5 * 3 + 5);

  const nn::NamedParameters<float> ps = lin.parameters();
  ASSERT_EQ(ps.size(), 2u);
  EXPECT_EQ(ps[0].first, "weight");
  EXPECT_EQ(ps[0].second, &lin.weight);
  EXPECT_EQ(ps[1].first, "bias");
  EXPECT_EQ(ps[1].second, &lin.bias);

  nn::ConstNamedParameters<float> prefixed;
  lin.collect("decoder.readout.", prefixed);
  EXPECT_EQ(prefixed[0].first, "decoder.readout.weight");
  EXPECT_EQ(prefixed[1].first, "decoder.readout.bias");
}

// y_bj = Σ_i x_bi W_ji + b_j, entry by entry: W is [out, in] and is applied transposed.
TEST(Linear, ComputesXTimesWeightTransposedPlusBias) {
  std::mt19937_64 rng(2);
  nn::Linear<double> lin(2, 3, rng);
  lin.weight.value << 1, 2,  //
      3, 4,                  //
      5, 6;
  lin.bias.value << 0.5, -1, 2;
  Tensor<double> x(2, 2);
  x << 1, -1,  //
      2, 0.5;
  ad::Tape<double> tape;
  lin.place_on(tape);
  const Tensor<double> y = lin.forward(tape.constant(x)).value();
  Tensor<double> expected(2, 3);
  expected << 1 - 2 + 0.5, 3 - 4 - 1, 5 - 6 + 2,  //
      2 + 1 + 0.5, 6 + 2 - 1, 10 + 3 + 2;
  EXPECT_EQ(y, expected);
}

TEST(Linear, InitializationIsUniformWithinOneOverSqrtIn) {
  std::mt19937_64 rng(3);
  nn::Linear<double> lin(400, 300, rng);
  const double k = 1.0 / 20;  // 1/√400
  const auto& W = lin.weight.value;
  EXPECT_LE(W.cwiseAbs().maxCoeff(), k);
  EXPECT_GT(W.maxCoeff(), 0.999 * k);
  EXPECT_LT(W.minCoeff(), -0.999 * k);
  // 120 000 draws: the mean's standard error is k/√(3·120000) ≈ 0.0017 k, the variance's ≈ 0.26 %.
  EXPECT_NEAR(W.mean(), 0.0, 0.01 * k);
  EXPECT_NEAR((W.array() - W.mean()).square().mean() / (k * k / 3), 1.0, 0.015);
  EXPECT_LE(lin.bias.value.cwiseAbs().maxCoeff(), k);
  EXPECT_GT(lin.bias.value.cwiseAbs().maxCoeff(), 0.9 * k);
  EXPECT_NE(lin.bias.value(0, 0), lin.bias.value(0, 1));
}

TEST(Linear, SameSeedGivesTheSameWeightsInFloatAndDouble) {
  std::mt19937_64 rng_a(11), rng_b(11), rng_c(12);
  nn::Linear<double> a(6, 4, rng_a);
  nn::Linear<float> b(6, 4, rng_b);
  nn::Linear<double> c(6, 4, rng_c);
  EXPECT_EQ(a.weight.value.cast<float>(), b.weight.value);
  EXPECT_EQ(a.bias.value.cast<float>(), b.bias.value);
  EXPECT_NE(a.weight.value, c.weight.value);
}

// The gradients of y = x Wᵀ + b with respect to x, W and b, against Jets, in double.
TEST(Linear, GradcheckInDouble) {
  auto f = [](auto& tape, const auto& p) {
    using S = typename std::decay_t<decltype(tape)>::Scalar;
    std::mt19937_64 rng(0);
    nn::Linear<S> lin(4, 3, rng);
    lin.weight.place_as(p[1]);  // the checked leaves stand in for place_on()
    lin.bias.place_as(p[2]);
    return lin.forward(p[0]);
  };
  const ad::GradcheckReport r = ad::gradcheck(
      f, {filled<double>(5, 4, 0.1, 1.0), filled<double>(3, 4, 0.2, 0.7), filled<double>(1, 3, 0.3, 0.5)});
  EXPECT_TRUE(r.ok()) << r.summary();
  EXPECT_LE(r.worst_jet(), 1e-10);
  EXPECT_GE(r.worst_jacobian(), 0) << "the full Jacobian was not built";
  EXPECT_TRUE(r.ops.count("matmul_nt") && r.ops.count("add"));
}

// A layer's parameters are bound to the tape they were placed on, until its next clear().
TEST(Linear, AParameterUsedOffItsTapeThrowsNamingIt) {
  std::mt19937_64 rng(4);
  nn::Linear<float> lin(3, 2, rng);
  ad::Tape<float> tape, other;
  auto message = [&](ad::Var<float> x) -> std::string {
    try {
      lin.forward(x);
    } catch (const std::logic_error& e) {
      return e.what();
    }
    return "forward did not throw";
  };
  const Tensor<float> X = Tensor<float>::Ones(4, 3);
  EXPECT_NE(message(tape.constant(X)).find("parameter 'weight' is not on a tape"), std::string::npos)
      << message(tape.constant(X));
  lin.place_on(tape);
  EXPECT_EQ(lin.forward(tape.constant(X)).rows(), 4);
  const std::string off = message(other.constant(X));
  EXPECT_NE(off.find("parameter 'weight' is placed on another tape"), std::string::npos) << off;
  tape.clear();  // the parameters' leaves went with it, and node 0 is now X's
  const std::string stale = message(tape.constant(X));
  EXPECT_NE(stale.find("parameter 'weight' was placed on the tape before its last clear()"), std::string::npos)
      << stale;
  EXPECT_THROW(lin.take_grads(), std::logic_error);
  lin.place_on(tape);
  EXPECT_EQ(lin.forward(tape.constant(X)).rows(), 4);
  EXPECT_EQ(lin.weight.name, "weight");
}

TEST(Linear, BadInputsThrowNamingTheLayer) {
  std::mt19937_64 rng(4);
  nn::Linear<float> lin(3, 2, rng);
  ad::Tape<float> tape;
  auto x = tape.constant(Tensor<float>::Zero(4, 3));
  try {
    lin.forward(x);
    ADD_FAILURE() << "forward before place_on did not throw";
  } catch (const std::logic_error& e) {
    EXPECT_NE(std::string(e.what()).find("place_on"), std::string::npos) << e.what();
  }
  lin.place_on(tape);
  try {
    lin.forward(tape.constant(Tensor<float>::Zero(4, 5)));
    ADD_FAILURE() << "a [4, 5] input to Linear(3 → 2) did not throw";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("Linear(3 → 2)"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("[4, 5]"), std::string::npos) << e.what();
  }
  EXPECT_EQ(lin.forward(x).rows(), 4);
  EXPECT_THROW(nn::Linear<float>(0, 2, rng), std::invalid_argument);
  EXPECT_THROW(nn::Linear<float>(3, -1, rng), std::invalid_argument);
}

TEST(Uniform, DrawsWithinTheBoundInRowMajorOrder) {
  std::mt19937_64 rng(5), same(5);
  const Tensor<float> t = nn::uniform<float>(3, 7, 0.25, rng);
  EXPECT_EQ(t.rows(), 3);
  EXPECT_EQ(t.cols(), 7);
  EXPECT_LE(t.cwiseAbs().maxCoeff(), 0.25f);
  std::uniform_real_distribution<double> u(-0.25, 0.25);
  EXPECT_EQ(t(0, 0), float(u(same)));
  EXPECT_EQ(t(0, 1), float(u(same)));  // the second draw fills the next column, not the next row
  EXPECT_TRUE(nn::uniform<double>(0, 4, 1.0, rng).size() == 0);
  EXPECT_THROW(nn::uniform<double>(2, 2, -1.0, rng), std::invalid_argument);
  EXPECT_THROW(nn::uniform<double>(2, 2, NAN, rng), std::invalid_argument);
  EXPECT_THROW(nn::uniform<double>(-1, 2, 1.0, rng), std::invalid_argument);
}

}  // namespace
