// The tape's own behaviour: accumulation, reuse, gradient switches, long recurrences, errors.

#include <gtest/gtest.h>

#include <cstdint>
#include <new>

#include <cmath>
#include <limits>
#include <type_traits>
#include <utility>

#include "autodiff/autodiff.hpp"

namespace {

using ad::Tensor;
using M = Tensor<double>;

M matrix(ad::Index rows, ad::Index cols, std::initializer_list<double> values) {
  M m(rows, cols);
  std::copy(values.begin(), values.end(), m.data());
  return m;
}

TEST(Tape, ValueUsedTwiceReceivesBothContributions) {
  ad::Tape<double> tape;
  auto x = tape.leaf(matrix(1, 2, {3, -2}));
  auto y = ad::sum(ad::mul(x, x) + ad::scale(x, 5));  // Σ x² + 5x
  tape.backward(y);
  EXPECT_DOUBLE_EQ(x.grad()(0, 0), 2 * 3 + 5);
  EXPECT_DOUBLE_EQ(x.grad()(0, 1), 2 * -2 + 5);
}

TEST(Tape, BackwardTwiceGivesTheSameGradientsNotTheirSum) {
  ad::Tape<double> tape;
  auto x = tape.leaf(matrix(1, 1, {2}));
  auto y = ad::square(x);
  tape.backward(y);
  tape.backward(y);
  EXPECT_DOUBLE_EQ(x.grad()(0, 0), 4);
}

TEST(Tape, ClearReusesMemoryForTheSameShapes) {
  ad::Tape<float> tape;
  const Tensor<float> W = Tensor<float>::Random(8, 8);
  const float* first_value = nullptr;
  const float* first_grad = nullptr;
  for (int step = 0; step < 3; ++step) {
    tape.clear();
    auto w = tape.leaf(W);
    auto loss = ad::sum(ad::tanh(ad::matmul(w, w)));
    tape.backward(loss);
    EXPECT_EQ(tape.size(), 4);
    if (step == 0) {
      first_value = tape.value(2).data();
      first_grad = tape.node(2).grad.data();
    } else {
      EXPECT_EQ(tape.value(2).data(), first_value) << "the value buffer was reallocated";
      EXPECT_EQ(tape.node(2).grad.data(), first_grad) << "the gradient buffer was reallocated";
    }
  }
}

TEST(Tape, ConstantsAndDetachedValuesGetNoGradient) {
  ad::Tape<double> tape;
  auto x = tape.leaf(matrix(1, 1, {3}));
  auto c = tape.constant(matrix(1, 1, {4}));
  auto d = tape.detach(ad::square(x));     // 9, cut from x
  auto y = ad::mul(x, c) + ad::mul(d, x);  // dy/dx = c + d = 13 (not 13 + 2·x·x)
  tape.backward(y);
  EXPECT_DOUBLE_EQ(x.grad()(0, 0), 13);
  EXPECT_FALSE(c.requires_grad());
  EXPECT_FALSE(d.requires_grad());
  EXPECT_THROW(c.grad(), std::logic_error);
}

TEST(Tape, NoGradScopeRecordsNoGradientPath) {
  ad::Tape<double> tape;
  auto x = tape.leaf(matrix(1, 1, {3}));
  ad::Var<double> y;
  {
    ad::NoGrad<double> guard(tape);
    y = ad::square(x);
    EXPECT_FALSE(tape.grad_enabled());
  }
  EXPECT_TRUE(tape.grad_enabled());
  EXPECT_DOUBLE_EQ(y.value()(0, 0), 9);
  EXPECT_FALSE(y.requires_grad());
  EXPECT_THROW(tape.backward(y), std::invalid_argument);
}

// NoGrad is the one switch: the tape has no setter of its own, and an inactive scope changes nothing.
template <typename Tape, typename = void>
struct HasGradSetter : std::false_type {};
template <typename Tape>
struct HasGradSetter<Tape, std::void_t<decltype(std::declval<Tape&>().set_grad_enabled(false))>> : std::true_type {};

TEST(Tape, NoGradIsTheOneWayToSwitchGradientsOff) {
  static_assert(!HasGradSetter<ad::Tape<double>>::value, "a second switch besides NoGrad");
  ad::Tape<double> tape;
  auto x = tape.leaf(matrix(1, 1, {3}));
  for (const bool train : {true, false}) {
    const ad::NoGrad<double> no_grad(tape, /*active=*/!train);
    EXPECT_EQ(tape.grad_enabled(), train);
    EXPECT_EQ(ad::square(x).requires_grad(), train);
    {
      const ad::NoGrad<double> inner(tape);
      EXPECT_FALSE(tape.grad_enabled());
    }
    EXPECT_EQ(tape.grad_enabled(), train) << "the inner scope did not restore the outer setting";
  }
  EXPECT_TRUE(tape.grad_enabled());
}

// h ← tanh(w·h + x) for 1000 steps: the sweep is a loop, so the stack does not grow with T.
// d h_T / d h_0 = Π (1 − h_t²)·w, computed here independently.
TEST(Tape, ThousandStepRecurrenceDoesNotOverflowAndIsExact) {
  ad::Tape<double> tape;
  const double w0 = 0.9, x0 = 0.05;
  auto w = tape.constant(matrix(1, 1, {w0}));
  auto x = tape.constant(matrix(1, 1, {x0}));
  auto h0 = tape.leaf(matrix(1, 1, {0.3}));
  auto h = h0;
  double expected = 1, hv = 0.3;
  for (int t = 0; t < 1000; ++t) {
    h = ad::tanh(ad::mul(w, h) + x);
    hv = std::tanh(w0 * hv + x0);
    expected *= (1 - hv * hv) * w0;
  }
  tape.backward(h);
  EXPECT_NEAR(h0.grad()(0, 0), expected, 1e-12 * std::abs(expected) + 1e-300);
  EXPECT_GT(std::abs(expected), 0);
}

TEST(Tape, ShapeMismatchNamesTheOpAndBothShapes) {
  ad::Tape<double> tape;
  auto a = tape.leaf(M::Zero(2, 3));
  auto b = tape.leaf(M::Zero(4, 5));
  try {
    ad::matmul(a, b);
    FAIL() << "matmul of [2, 3] and [4, 5] did not throw";
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "matmul: shapes [2, 3] and [4, 5] do not multiply");
  }
  try {
    ad::add(a, b);
    FAIL() << "add of [2, 3] and [4, 5] did not throw";
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "add: shapes [2, 3] and [4, 5] do not broadcast");
  }
  EXPECT_THROW(ad::slice_cols(a, 2, 2), std::invalid_argument);
  EXPECT_THROW(ad::groupwise_norm(a, 2), std::invalid_argument);
  EXPECT_THROW(ad::concat_cols(std::vector{a, b}), std::invalid_argument);
  try {
    ad::rowwise_matmul(a, b, 1, 3, 2);  // b's rows hold 5 numbers, not a 3×2 matrix
    FAIL() << "rowwise_matmul of [2, 3] and [4, 5] did not throw";
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "rowwise_matmul: shapes [2, 3] and [4, 5] are not N rows of 1×3 and 3×2 matrices");
  }
  EXPECT_THROW(ad::rowwise_matmul(a, tape.leaf(M::Zero(3, 6)), 1, 3, 2), std::invalid_argument);  // 2 rows and 3
  EXPECT_THROW(ad::expmap_to_rotation(b), std::invalid_argument);  // 5 columns are no 3-vectors
}

TEST(Tape, BackwardFromNonScalarNeedsAnUpstreamGradient) {
  ad::Tape<double> tape;
  auto x = tape.leaf(M::Ones(2, 2));
  auto y = ad::square(x);
  EXPECT_THROW(tape.backward(y), std::invalid_argument);
  EXPECT_THROW(tape.backward(y, M::Ones(3, 2)), std::invalid_argument);
  tape.backward(y, M::Ones(2, 2));
  EXPECT_DOUBLE_EQ(x.grad()(1, 1), 2);
}

TEST(Tape, InputsFromAnotherTapeAreRejected) {
  ad::Tape<double> one, two;
  auto a = one.leaf(M::Ones(1, 1));
  auto b = two.leaf(M::Ones(1, 1));
  EXPECT_THROW(ad::add(a, b), std::invalid_argument);
}

// A tape built where a destroyed one was (the next loop iteration's stack tape) is a new tape to
// the handles of the old one: every tape and every clear() get a generation of their own.
TEST(Tape, ATapeBuiltWhereAnotherWasRefusesItsHandles) {
  alignas(ad::Tape<double>) unsigned char place[sizeof(ad::Tape<double>)];
  auto* first = new (place) ad::Tape<double>;
  const auto kept = first->leaf(matrix(1, 1, {3}));
  const std::uint64_t first_generation = first->generation();
  first->~Tape();
  auto* second = new (place) ad::Tape<double>;
  ASSERT_EQ(static_cast<void*>(second), static_cast<void*>(first));
  second->leaf(matrix(1, 1, {5}));  // node 0 again, at the same address
  EXPECT_NE(second->generation(), first_generation);
  EXPECT_THROW(kept.value(), std::logic_error);
  second->~Tape();
}

// clear() reuses node ids: a handle kept from before it would address the new node 0 silently.
TEST(Tape, AVarFromBeforeClearIsRefusedEverywhereItIsUsed) {
  ad::Tape<double> tape;
  auto old = tape.leaf(matrix(1, 1, {3}));
  auto old_loss = ad::square(old);
  tape.backward(old_loss);
  tape.clear();
  auto fresh = tape.leaf(matrix(1, 1, {5}));
  auto fresh_square = ad::square(fresh);  // node 1, as old_loss was
  ASSERT_EQ(old.id(), fresh.id());
  auto expect_stale = [](auto&& use, const char* what) {
    try {
      use();
      ADD_FAILURE() << what << ": a Var from before clear() was accepted";
    } catch (const std::logic_error& e) {
      EXPECT_NE(std::string(e.what()).find("earlier generation of the tape"), std::string::npos) << e.what();
    }
  };
  expect_stale([&] { old.value(); }, "value");
  expect_stale([&] { old.grad(); }, "grad");
  expect_stale([&] { old.requires_grad(); }, "requires_grad");
  expect_stale([&] { ad::square(old); }, "an op's input");
  expect_stale([&] { tape.backward(old_loss); }, "backward");
  expect_stale([&] { tape.backward(old_loss, M::Ones(1, 1)); }, "backward with an upstream gradient");
  try {  // an op that records before reading its input's value is named
    tape.record("my_op", {fresh, old}, nullptr);
    ADD_FAILURE() << "record accepted a Var from before clear()";
  } catch (const std::logic_error& e) {
    EXPECT_NE(std::string(e.what()).find("my_op"), std::string::npos) << e.what();
  }
  EXPECT_TRUE(fresh.is_live_on(tape));
  EXPECT_FALSE(old.is_live_on(tape));
  EXPECT_DOUBLE_EQ(fresh_square.value()(0, 0), 25);
}

TEST(Tape, AnEmptyVarIsRefusedNotDereferenced) {
  ad::Tape<double> tape;
  EXPECT_THROW(tape.backward(ad::Var<double>{}), std::invalid_argument);
  EXPECT_THROW(tape.backward(ad::Var<double>{}, M::Ones(1, 1)), std::invalid_argument);
  try {
    ad::Var<double>{}.value();
    ADD_FAILURE() << "value() of Var{} did not throw";
  } catch (const std::logic_error& e) {
    EXPECT_NE(std::string(e.what()).find("empty Var"), std::string::npos) << e.what();
  }
  EXPECT_THROW(ad::square(ad::Var<double>{}), std::logic_error);
}

// An op whose backward hands its [2, 3] input a [3, 2] gradient: that is neither the input's shape
// nor a broadcast of it, and used to be summed into entry (0, 0) as if the input were a scalar.
TEST(Tape, AccumulateReducedRefusesAGradientThatIsNoBroadcastOfItsInput) {
  ad::Tape<double> tape;
  auto x = tape.leaf(M::Ones(2, 3));
  ad::Node<double>& n = tape.record("transposed_by_mistake", {x}, [](ad::Tape<double>& t, const ad::Node<double>& y) {
    t.accumulate_reduced(y.a(), M::Ones(3, 2));
  });
  n.value = M::Ones(2, 3);
  auto y = tape.finish(n);
  try {
    tape.backward(ad::sum(y));
    ADD_FAILURE() << "a [3, 2] gradient was accumulated into a [2, 3] input";
  } catch (const std::logic_error& e) {
    EXPECT_NE(std::string(e.what()).find("[2, 3]"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("[3, 2]"), std::string::npos) << e.what();
  }
  // The broadcasts it does accept: same shape, row, column and a true [1, 1] scalar.
  for (const auto& [rows, cols] : {std::pair<ad::Index, ad::Index>{2, 3}, {1, 3}, {2, 1}, {1, 1}}) {
    tape.clear();
    auto a = tape.leaf(M::Ones(rows, cols));
    tape.backward(ad::sum(ad::add(a, tape.constant(M::Ones(2, 3)))));
    EXPECT_EQ(a.grad(), M::Constant(rows, cols, 6.0 / double(rows * cols))) << rows << "x" << cols;
  }
}

TEST(Tape, AnomalyModeNamesTheFirstNonFiniteOp) {
  ad::Tape<double> tape;
  tape.set_anomaly_detection(true);
  auto x = tape.leaf(matrix(1, 2, {-1, 2}));
  auto s = ad::square(x);
  try {
    ad::log(ad::neg(s));  // log of −1 and −4
    FAIL() << "no anomaly reported";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("op 'log'"), std::string::npos) << e.what();
  }
}

TEST(Tape, AnomalyModeNamesTheOpWhoseBackwardIsNotFinite) {
  ad::Tape<double> tape;
  tape.set_anomaly_detection(true);
  auto x = tape.leaf(matrix(1, 1, {0}));
  auto y = ad::sqrt(x);  // √0 = 0 is finite; its derivative 1/(2·0) is not
  try {
    tape.backward(y);
    FAIL() << "no anomaly reported";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("op 'sqrt'"), std::string::npos) << e.what();
  }
}

TEST(Tape, WithoutAnomalyModeNonFiniteValuesPassThrough) {
  ad::Tape<double> tape;
  auto x = tape.leaf(matrix(1, 1, {-1}));
  auto y = ad::log(x);
  EXPECT_TRUE(std::isnan(y.value()(0, 0)));
}

}  // namespace
