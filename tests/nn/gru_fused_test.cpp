// The fused GRU ops against the GRU composed from autodiff primitives (nn/gru.hpp): the same
// states and the same gradients for every input, in double and in float; a repeated training
// step reuses its memory; inputs that need no gradient get none and change nothing else; bad
// shapes throw naming the op. (The Jet checks of the ops are in gru_fused_cases.cpp.)
// Over 400 lines: one fixture runs each comparison for the sequence and the decoder op alike.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <new>
#include <random>
#include <string>
#include <vector>

#include "autodiff/autodiff.hpp"
#include "autodiff/gradcheck.hpp"
#include "nn/gru.hpp"
#include "nn/gru_decoder.hpp"
#include "nn/gru_fused.hpp"
#include "tests/eigen_threads.hpp"

namespace {

using ad::Index;
using ad::Tensor;

template <typename S>
Tensor<S> normal(Index rows, Index cols, std::mt19937_64& rng) {
  std::normal_distribution<double> n;
  Tensor<S> t(rows, cols);
  for (Index e = 0; e < t.size(); ++e) t.data()[e] = S(n(rng));
  return t;
}

// max |expected − actual| ≤ tolerance · max(1, max |expected|), printing both sides when not.
template <typename S>
void expect_close(const Tensor<S>& expected, const Tensor<S>& actual, double tolerance, const std::string& what) {
  ASSERT_EQ(expected.rows(), actual.rows()) << what;
  ASSERT_EQ(expected.cols(), actual.cols()) << what;
  const double scale = std::max(1.0, double(expected.cwiseAbs().maxCoeff()));
  Index worst = 0;
  double diff = 0;
  for (Index e = 0; e < expected.size(); ++e) {
    const double d = std::abs(double(expected.data()[e]) - double(actual.data()[e]));
    if (d > diff) diff = d, worst = e;
  }
  EXPECT_LE(diff, tolerance * scale) << what << ": entry " << worst << " expected " << double(expected.data()[worst])
                                     << ", actual " << double(actual.data()[worst]) << ", difference " << diff
                                     << " (scale " << scale << ")";
}

// The fused and the composed GRU differ only in the order of their roundings (and, in float,
// Eigen's vectorized σ and tanh, exact to a couple of units of the last place): the worst seen
// over these tests is 3 ε of the tensor's scale, through 50 steps. 32 ε leaves room for other
// compilers and vector widths (float 3.8e-6, double 7.1e-15); a wrong term is off by O(1).
template <typename S>
double rounding_tolerance() {
  return 32 * std::numeric_limits<S>::epsilon();
}

struct Sizes {
  Index B = 3, I = 5, H = 8;
};

// The states and every input's gradient, for one seeded upstream gradient V.
template <typename S>
struct Result {
  Tensor<S> states, dX, dh0, dW_ih, dW_hh, db_ih, db_hh;
};

template <typename S>
void expect_same(const Result<S>& composed, const Result<S>& fused, const std::string& what) {
  const double tol = rounding_tolerance<S>();
  expect_close(composed.states, fused.states, tol, what + " states");
  expect_close(composed.dX, fused.dX, tol, what + " dX");
  expect_close(composed.dh0, fused.dh0, tol, what + " dh0");
  expect_close(composed.dW_ih, fused.dW_ih, tol, what + " dW_ih");
  expect_close(composed.dW_hh, fused.dW_hh, tol, what + " dW_hh");
  expect_close(composed.db_ih, fused.db_ih, tol, what + " db_ih");
  expect_close(composed.db_hh, fused.db_hh, tol, what + " db_hh");
}

// A GRU layer with its data: X [T·B, I], h0 [B, H], the upstream gradient V [T·B, H].
template <typename S>
struct Problem {
  Problem(Index frames, Sizes s = {}) : sizes(s), rng(7), gru(s.I, s.H, rng) {
    X = normal<S>(frames * s.B, s.I, rng);
    h0 = normal<S>(s.B, s.H, rng);
    V = normal<S>(frames * s.B, s.H, rng);
  }
  Sizes sizes;
  std::mt19937_64 rng;
  nn::GRU<S> gru;
  Tensor<S> X, h0, V;

  Result<S> composed() {
    ad::Tape<S> tape;
    gru.place_on(tape);
    auto X_ = tape.leaf(X);
    auto h0_ = tape.leaf(h0);
    auto out = gru.forward(X_, h0_, sizes.B);
    tape.backward(out.states, V);
    auto grad = [&](const nn::Parameter<S>& p) { return p.var(tape).grad(); };
    return {out.states.value(),  X_.grad(),         h0_.grad(),       grad(gru.weight_ih),
            grad(gru.weight_hh), grad(gru.bias_ih), grad(gru.bias_hh)};
  }

  Result<S> fused() {
    ad::Tape<S> tape;
    auto X_ = tape.leaf(X);
    auto h0_ = tape.leaf(h0);
    auto w_ih = tape.leaf(gru.weight_ih.value), w_hh = tape.leaf(gru.weight_hh.value);
    auto b_ih = tape.leaf(gru.bias_ih.value), b_hh = tape.leaf(gru.bias_hh.value);
    auto states = nn::gru_sequence(X_, h0_, w_ih, w_hh, b_ih, b_hh, sizes.B);
    tape.backward(states, V);
    return {states.value(), X_.grad(), h0_.grad(), w_ih.grad(), w_hh.grad(), b_ih.grad(), b_hh.grad()};
  }

  // The decoder's way: one gru_cell per frame, each fed the state before it (composed: GRUCell).
  Result<S> cells(bool use_fused) {
    nn::GRUCell<S> cell(sizes.I, sizes.H, rng);
    cell.weight_ih.value = gru.weight_ih.value;
    cell.weight_hh.value = gru.weight_hh.value;
    cell.bias_ih.value = gru.bias_ih.value;
    cell.bias_hh.value = gru.bias_hh.value;
    ad::Tape<S> tape;
    cell.place_on(tape);
    auto X_ = tape.leaf(X);
    auto h = tape.leaf(h0);
    const auto h0_ = h;
    std::vector<ad::Var<S>> states;
    for (Index f = 0; f < X.rows() / sizes.B; ++f) {
      auto x = ad::slice_rows(X_, f * sizes.B, sizes.B);
      h = use_fused ? nn::gru_cell(cell, x, h) : cell.forward(x, h);
      states.push_back(h);
    }
    auto all = ad::concat_rows(states);
    tape.backward(all, V);
    auto grad = [&](const nn::Parameter<S>& p) { return p.var(tape).grad(); };
    return {all.value(),          X_.grad(),          h0_.grad(),        grad(cell.weight_ih),
            grad(cell.weight_hh), grad(cell.bias_ih), grad(cell.bias_hh)};
  }
};

template <typename S>
class GruFused : public testing::Test {};
using Scalars = testing::Types<double, float>;
TYPED_TEST_SUITE(GruFused, Scalars);

TYPED_TEST(GruFused, SequenceEqualsComposedGruForwardAndGradients) {
  for (Index frames : {1, 2, 50}) {
    Problem<TypeParam> p(frames);
    expect_same(p.composed(), p.fused(), "T = " + std::to_string(frames));
  }
}

TYPED_TEST(GruFused, CellEqualsComposedCellForwardAndGradients) {
  for (Index frames : {1, 2, 50}) {
    Problem<TypeParam> p(frames);
    expect_same(p.cells(false), p.cells(true), "cells, T = " + std::to_string(frames));
  }
}

// At the model's input size and a wider state, with a batch that is not a multiple of the
// vector width, so that blocks of every shape go through the products.
TYPED_TEST(GruFused, SequenceEqualsComposedGruAtModelInputSize) {
  Problem<TypeParam> p(6, Sizes{5, 54, 37});
  expect_same(p.composed(), p.fused(), "B 5, I 54, H 37");
}

// The states of a sequence are the states of its cells, and its last rows are h_T.
TEST(GruFusedSequence, IsItsCellsChained) {
  Problem<double> p(4);
  ad::Tape<double> tape;
  p.gru.place_on(tape);
  auto X = tape.constant(p.X);
  const auto W_ih = p.gru.weight_ih.var(tape), W_hh = p.gru.weight_hh.var(tape);
  const auto b_ih = p.gru.bias_ih.var(tape), b_hh = p.gru.bias_hh.var(tape);
  auto states = nn::gru_sequence(X, tape.constant(p.h0), W_ih, W_hh, b_ih, b_hh, p.sizes.B);
  auto h = tape.constant(p.h0);
  for (Index f = 0; f < 4; ++f) {
    h = nn::gru_cell(ad::slice_rows(X, f * p.sizes.B, p.sizes.B), h, W_ih, W_hh, b_ih, b_hh);
    expect_close<double>(h.value(), states.value().middleRows(f * p.sizes.B, p.sizes.B), 1e-14,
                         "frame " + std::to_string(f));
  }
}

// Inputs that need no gradient get none, and the others' gradients do not change.
TEST(GruFusedSequence, SkipsTheGradientsNobodyNeeds) {
  Problem<double> p(5);
  const Result<double> all = p.fused();
  ad::Tape<double> tape;
  auto X = tape.constant(p.X);
  auto h0 = tape.constant(p.h0);
  auto w_ih = tape.leaf(p.gru.weight_ih.value), w_hh = tape.leaf(p.gru.weight_hh.value);
  auto b_ih = tape.constant(p.gru.bias_ih.value), b_hh = tape.leaf(p.gru.bias_hh.value);
  auto states = nn::gru_sequence(X, h0, w_ih, w_hh, b_ih, b_hh, p.sizes.B);
  tape.backward(states, p.V);
  EXPECT_FALSE(X.requires_grad());
  EXPECT_THROW(X.grad(), std::logic_error);
  EXPECT_THROW(h0.grad(), std::logic_error);
  EXPECT_THROW(b_ih.grad(), std::logic_error);
  EXPECT_EQ(w_ih.grad(), all.dW_ih);
  EXPECT_EQ(w_hh.grad(), all.dW_hh);
  EXPECT_EQ(b_hh.grad(), all.db_hh);

  // Only the data's gradient: the weights are constants.
  ad::Tape<double> t2;
  auto X2 = t2.leaf(p.X);
  auto s2 =
      nn::gru_sequence(X2, t2.constant(p.h0), t2.constant(p.gru.weight_ih.value), t2.constant(p.gru.weight_hh.value),
                       t2.constant(p.gru.bias_ih.value), t2.constant(p.gru.bias_hh.value), p.sizes.B);
  t2.backward(s2, p.V);
  EXPECT_EQ(X2.grad(), all.dX);
}

TEST(GruFusedSequence, UnderNoGradRecordsNoGradientPath) {
  Problem<float> p(3);
  const Result<float> reference = p.fused();
  ad::Tape<float> tape;
  ad::NoGrad<float> no_grad(tape);
  auto states = nn::gru_sequence(tape.leaf(p.X), tape.leaf(p.h0), tape.leaf(p.gru.weight_ih.value),
                                 tape.leaf(p.gru.weight_hh.value), tape.leaf(p.gru.bias_ih.value),
                                 tape.leaf(p.gru.bias_hh.value), p.sizes.B);
  EXPECT_FALSE(states.requires_grad());
  EXPECT_EQ(states.value(), reference.states);
}

// The thread tests cut 72 hidden units in two parts, which a build without OpenMP cannot give.
// Parts are whole packets (8 or 16 floats, 4 or 8 doubles, by the vector width): 48 + 24, 40 + 32
// or 36 + 36, each part with a tail that Eigen's kernel sums apart.
constexpr Index kThreadTestUnits = 72;
// A batch of 20 is too small to cut (two threads of 16 rows), so the threads share the units; one
// of 40 gives each thread 20 rows and every unit (nn/thread_parts.hpp: frame_share).
constexpr Index kThreadTestBatches[] = {20, 40};

template <typename S>
bool two_parts_possible() {
  EigenThreads two(2);
#ifdef _OPENMP
  return nn::detail::recurrence_threads(kThreadTestUnits) == 2 &&
         nn::detail::Team{1, 2}.share_rows<S>(kThreadTestUnits).count > 0;
#else
  return false;
#endif
}

// Eigen's product on one thread: the blocking, and so the order of the sums, that the packed
// product copies (with more threads Eigen chooses other blocks of K).
template <typename S>
Tensor<S> eigen_product(const Tensor<S>& C0, const Tensor<S>& x, const Tensor<S>& A) {
  EigenThreads one(1);
  Tensor<S> C = C0;
  C.noalias() += x * A.transpose();
  return C;
}

// The recurrence's products with a weight packed once (one thread's whole weight: pack_weight_part,
// then add_packed_product) equal Eigen's own C += x Aᵀ, for A stored either way, on odd shapes and
// on the model's; and so do the products of a part of the rows (rows 4 … N − 1) against the weight
// packed for all N.
TYPED_TEST(GruFused, PackedWeightProductEqualsEigenProduct) {
  using S = TypeParam;
  namespace d = nn::detail;
  EigenThreads one(1);
  std::mt19937_64 rng(3);
  struct Shape {
    Index R, K, N;
  };
  for (const Shape& s : {Shape{111, 37, 5}, Shape{37, 111, 5}, Shape{768, 256, 32}, Shape{256, 768, 32}}) {
    const Tensor<S> A = normal<S>(s.R, s.K, rng), x = normal<S>(s.N, s.K, rng), C0 = normal<S>(s.N, s.R, rng);
    const Tensor<S> At = A.transpose();  // the same A, stored column by column
    const Tensor<S> expected = eigen_product(C0, x, A);
    const d::Team alone{0, 1};
    const d::WeightPart w = d::weight_part<S>(alone, true, s.R, s.K, s.N);
    const d::PanelBlocking& b = w.blocking;
    const auto product = [&](const Tensor<S>& packed, Index from, Tensor<S>& C) {
      const Index n = s.N - from;
      d::add_packed_product<S>(packed.data(), b, 0, d::PackedRows<S>::pack(b, x.bottomRows(n)), n, C.bottomRows(n));
    };
    Tensor<S> rows(w.total, 1), cols(w.total, 1), from_rows = C0, from_cols = C0, part = C0;
    d::pack_weight_part<S, Eigen::RowMajor>(A.data(), s.R, w, alone, rows);
    d::pack_weight_part<S, Eigen::ColMajor>(At.data(), s.R, w, alone, cols);
    product(rows, 0, from_rows);
    product(rows, 4, part);
    product(cols, 0, from_cols);
    const std::string shape = "R " + std::to_string(s.R) + ", K " + std::to_string(s.K) + ", N " + std::to_string(s.N);
    // Eigen's kernel, packed once, sums as Eigen's product does; ours (MWAE_KERNEL=tile) sums each
    // entry over k in order, within K·ε of any other order (tile_kernel_test holds it to a triple loop).
    const double tolerance = (b.tile ? double(s.K) : 4.0) * std::numeric_limits<S>::epsilon();
    expect_close(expected, from_rows, tolerance, "A row-major, " + shape);
    expect_close(expected, from_cols, tolerance, "A column-major, " + shape);
    // A part starting on a multiple of nr (4) meets the whole product's arithmetic exactly (ours: any part).
    EXPECT_TRUE(part.bottomRows(s.N - 4) == from_rows.bottomRows(s.N - 4)) << "rows 4 … N − 1, " << shape;
    EXPECT_TRUE(part.topRows(4) == C0.topRows(4)) << "rows outside the part changed, " << shape;
  }
}

// A buffer that in_parallel's prepare fails to grow (std::bad_alloc, which in_parallel rethrows to
// the caller) is left as it was, to be used again: Eigen's own resize would have freed it first and
// kept its size over the freed memory. (2⁶² floats overflow size_t's bytes, so Eigen throws before
// asking malloc, and a sanitizer build does not abort on the request.)
TEST(PackedProduct, AFailedGrowthKeepsTheBuffer) {
  Tensor<float> packed = Tensor<float>::Constant(100, 1, 2.0f);
  EXPECT_THROW(nn::detail::resize_or_keep(packed, Index(1) << 62), std::bad_alloc);
  ASSERT_EQ(packed.size(), 100);
  EXPECT_EQ(packed.sum(), 200.0f);
  nn::detail::resize_or_keep(packed, 300);
  EXPECT_EQ(packed.size(), 300);
}

// A team shares a weight by rows: each thread packs its rows of each group (a GRU's three
// thirds) into its own part of one buffer and multiplies them. For teams of 1 to 3 the parts tile
// each group's rows, start on whole packets, and together give Eigen's product of every third. A
// team that shares the whole weight packs it together, each thread its share of the panels.
// (A thread may get no rows, as the third of 3 at R = one packet + 1, and then multiplies nothing.)
TYPED_TEST(GruFused, WeightPartsOfATeamMakeTheWholeProduct) {
  using S = TypeParam;
  constexpr Index packet = Eigen::internal::packet_traits<S>::size;
  EigenThreads one(1);
  std::mt19937_64 rng(4);
  struct Shape {
    Index R, K, N;
  };
  for (const Shape& s : {Shape{5 * packet + 3, 37, 5}, Shape{packet + 1, 37, 5}, Shape{40, 111, 20},
                         Shape{256, 256, 32}, Shape{1024, 64, 8}})
    for (Index size = 1; size <= 3; ++size) {
      const Tensor<S> A = normal<S>(3 * s.R, s.K, rng), x = normal<S>(s.N, s.K, rng), C0 = normal<S>(s.N, 3 * s.R, rng);
      const std::string what = "R " + std::to_string(s.R) + ", K " + std::to_string(s.K) + ", N " +
                               std::to_string(s.N) + ", " + std::to_string(size) + " thread(s)";
      Tensor<S> packed, C = C0;
      Index next = 0, empty = 0;
      for (Index t = 0; t < size; ++t) {
        const nn::detail::Team team{t, size};
        const nn::detail::WeightPart w = nn::detail::weight_part<S>(team, true, s.R, s.K, s.N, 3);
        if (t == 0) packed.resize(w.total, 1);
        EXPECT_EQ(w.rows.begin, next) << what << ", thread " << t;
        if (w.rows.count > 0) {
          EXPECT_EQ(w.rows.begin % packet, 0) << what << ", thread " << t;
        }
        next = w.rows.begin + w.rows.count;
        empty += w.rows.count == 0;
        nn::detail::pack_weight_part<S, Eigen::RowMajor>(A.data(), s.R, w, team, packed);
      }
      // Every part is packed before any is read, as on threads that run at once: parts that
      // overlapped in the buffer would overwrite each other.
      for (Index t = 0; t < size; ++t) {
        const nn::detail::WeightPart w = nn::detail::weight_part<S>(nn::detail::Team{t, size}, true, s.R, s.K, s.N, 3);
        const S* xp = nn::detail::PackedRows<S>::pack(w.blocking, x);
        for (Index g = 0; g < 3; ++g)
          nn::detail::add_packed_product<S>(packed.data() + w.offset, w.blocking, g, xp, s.N,
                                            C.middleCols(g * s.R + w.rows.begin, w.rows.count));
      }
      EXPECT_EQ(next, s.R) << what;
      if (s.R == packet + 1 && size == 3) {
        EXPECT_EQ(empty, 1) << what;
      }
      // Shared whole (a team that cuts the batch), each thread packs its share of the panels: the
      // buffer is the one-thread packing of the whole weight.
      // (Both start from zeros: the packing leaves the gaps that align its panels as they were.)
      const nn::detail::Team alone{0, 1};
      const nn::detail::WeightPart one = nn::detail::weight_part<S>(alone, true, s.R, s.K, s.N, 3);
      Tensor<S> whole = Tensor<S>::Zero(one.total, 1), shared;
      nn::detail::pack_weight_part<S, Eigen::RowMajor>(A.data(), s.R, one, alone, whole);
      for (Index t = 0; t < size; ++t) {
        const nn::detail::Team team{t, size};
        const nn::detail::WeightPart w = nn::detail::weight_part<S>(team, false, s.R, s.K, s.N, 3);
        EXPECT_EQ(w.shared, size > 1);
        if (t == 0) shared.setZero(w.total, 1);
        nn::detail::pack_weight_part<S, Eigen::RowMajor>(A.data(), s.R, w, team, shared);
      }
      EXPECT_TRUE(shared == whole) << what << ": the shared packing differs from the whole one";
      // Cut otherwise than Eigen's one-thread product, a row's K products are summed in another
      // order: rounding that grows as √K (5.5 ε of the scale seen at K 256; a wrong term is O(1)).
      expect_close(eigen_product(C0, x, A), C, 4 * std::numeric_limits<S>::epsilon() * std::sqrt(double(s.K)), what);
    }
}

// With two threads the hidden units are cut in two parts, each run by its own thread through every
// frame, the threads meeting once a frame. A race (a thread reading a state its partner has not
// finished) is off by O(1); the cut itself changes only the rounding (nn/packed_product.hpp), so
// one and two threads agree to rounding, and both runs match the composed GRU.
TYPED_TEST(GruFused, SequenceDoesNotDependOnThreads) {
  using S = TypeParam;
  if (!two_parts_possible<S>()) GTEST_SKIP() << "one thread only (built without OpenMP)";
  for (const Index B : kThreadTestBatches) {
    Problem<S> p(6, Sizes{B, 5, kThreadTestUnits});
    std::vector<Result<S>> results;
    for (int n : {1, 2}) {
      EigenThreads threads(n);
      EXPECT_EQ(nn::detail::recurrence_threads(kThreadTestUnits), n);
      results.push_back(p.fused());
    }
    const std::string batch = "B " + std::to_string(B) + ", ";
    expect_same(results[0], results[1], batch + "1 against 2 threads:");
    EigenThreads two(2);
    expect_same(p.composed(), results[1], batch + "2 threads:");
  }
}

// The same for the decoder: its outputs and gradients agree to rounding on one and two threads. Its
// readout's 20 outputs are cut in two parts too, as its units are.
TYPED_TEST(GruFused, DecoderDoesNotDependOnThreads) {
  using S = TypeParam;
  if (!two_parts_possible<S>()) GTEST_SKIP() << "one thread only (built without OpenMP)";
  const Index D = 20, H = kThreadTestUnits, frames = 6;
  ASSERT_GT((nn::detail::Team{1, 2}.share_rows<S>(D).count), 0);
  for (const Index B : kThreadTestBatches) {
    std::mt19937_64 rng(8);
    const std::vector<Tensor<S>> inputs = {normal<S>(B, H, rng),     normal<S>(3 * H, D, rng), normal<S>(3 * H, H, rng),
                                           normal<S>(1, 3 * H, rng), normal<S>(1, 3 * H, rng), normal<S>(D, H, rng),
                                           normal<S>(1, D, rng)};
    const Tensor<S> V = normal<S>(frames * B, D, rng);
    std::vector<std::vector<Tensor<S>>> results;
    for (int n : {1, 2}) {
      EigenThreads threads(n);
      ad::Tape<S> tape;
      std::vector<ad::Var<S>> v;
      // Scaled by 1/√H, as PyTorch initializes a GRU: at 0.3 the gates saturate, and six frames of the
      // residual decoder amplify rounding to ~50 ε of dh0's scale in float (a race is off by O(1)).
      for (const Tensor<S>& x : inputs) v.push_back(tape.leaf(S(1 / std::sqrt(double(H))) * x));
      auto Y = nn::gru_decoder(v[0], v[1], v[2], v[3], v[4], v[5], v[6], frames, /*residual=*/true);
      tape.backward(Y, V);
      results.push_back({Y.value()});
      for (const auto& x : v) results.back().push_back(x.grad());
    }
    const std::string batch = "B " + std::to_string(B) + ", ";
    expect_close(results[0][0], results[1][0], rounding_tolerance<S>(), batch + "Y");
    for (size_t k = 1; k < results[0].size(); ++k)
      expect_close(results[0][k], results[1][k], rounding_tolerance<S>(),
                   batch + "input " + std::to_string(k - 1) + "'s gradient");
  }
}

// Without gradients the decoder keeps one frame of gates and two of states, not every frame's: the
// outputs must be the recording decoder's, bit for bit, on one thread and on two (two parts of the
// units, each with its columns of the kept frames).
TYPED_TEST(GruFused, DecoderWithoutGradientsGivesTheRecordingDecodersOutputs) {
  using S = TypeParam;
  const Index B = 20, D = 54, H = kThreadTestUnits, frames = 7;
  std::mt19937_64 rng(12);
  const std::vector<Tensor<S>> inputs = {normal<S>(B, H, rng),     normal<S>(3 * H, D, rng), normal<S>(3 * H, H, rng),
                                         normal<S>(1, 3 * H, rng), normal<S>(1, 3 * H, rng), normal<S>(D, H, rng),
                                         normal<S>(1, D, rng)};
  for (int n : {1, 2})
    for (bool residual : {false, true}) {
      EigenThreads threads(n);
      Tensor<S> outputs[2];
      for (int grad : {0, 1}) {
        ad::Tape<S> tape;
        const ad::NoGrad<S> no_grad(tape, /*active=*/grad == 0);
        std::vector<ad::Var<S>> v;
        for (const Tensor<S>& x : inputs) v.push_back(tape.leaf(S(0.3) * x));
        auto Y = nn::gru_decoder(v[0], v[1], v[2], v[3], v[4], v[5], v[6], frames, residual);
        EXPECT_EQ(Y.requires_grad(), grad == 1);
        outputs[grad] = Y.value();
      }
      EXPECT_TRUE(outputs[0] == outputs[1]) << n << " thread(s), residual " << residual << ": max difference "
                                            << (outputs[0] - outputs[1]).cwiseAbs().maxCoeff();
    }
}

// The same for the encoder's sequence, which then keeps one frame of g.
TYPED_TEST(GruFused, SequenceWithoutGradientsGivesTheRecordingSequencesStates) {
  using S = TypeParam;
  const Index B = 20, I = 5, H = kThreadTestUnits, frames = 7;
  std::mt19937_64 rng(13);
  const std::vector<Tensor<S>> inputs = {normal<S>(frames * B, I, rng), normal<S>(B, H, rng),
                                         normal<S>(3 * H, I, rng),      normal<S>(3 * H, H, rng),
                                         normal<S>(1, 3 * H, rng),      normal<S>(1, 3 * H, rng)};
  for (int n : {1, 2}) {
    EigenThreads threads(n);
    Tensor<S> states[2];
    for (int grad : {0, 1}) {
      ad::Tape<S> tape;
      const ad::NoGrad<S> no_grad(tape, /*active=*/grad == 0);
      std::vector<ad::Var<S>> v;
      for (const Tensor<S>& x : inputs) v.push_back(tape.leaf(S(0.3) * x));
      auto Y = nn::gru_sequence(v[0], v[1], v[2], v[3], v[4], v[5], B);
      EXPECT_EQ(Y.requires_grad(), grad == 1);
      states[grad] = Y.value();
    }
    EXPECT_TRUE(states[0] == states[1]) << n << " thread(s): max difference "
                                        << (states[0] - states[1]).cwiseAbs().maxCoeff();
  }
}

// A bias's gradient over all frames: each thread sums its own columns, every column in row
// order, so two threads give the one-thread numbers bit for bit; both are the column sums.
TYPED_TEST(GruFused, ColumnSumsDoNotDependOnThreads) {
  using S = TypeParam;
  std::mt19937_64 rng(9);
  const Tensor<S> M = normal<S>(300, 1000, rng), out0 = normal<S>(1, 1000, rng);
  std::vector<Tensor<S>> results;
  for (int n : {1, 2}) {
    EigenThreads threads(n);
    Tensor<S> out = out0;
    nn::detail::add_column_sums<S>(M, out);
    results.push_back(out);
  }
  EXPECT_TRUE(results[0] == results[1]) << "max difference " << (results[0] - results[1]).cwiseAbs().maxCoeff();
  const Tensor<double> expected = out0.template cast<double>() + M.template cast<double>().colwise().sum();
  expect_close(expected, Tensor<double>(results[1].template cast<double>()), 300 * std::numeric_limits<S>::epsilon(),
               "Σ rows");
}

// A training step repeated after tape.clear() writes into the same memory: values, gradients,
// and the op's saved tensors (forward's and backward's scratch) keep their data pointers.
// (A release build's allocator may hand a freed block straight back; under AddressSanitizer,
// which never does, a reallocation always shows as a new pointer.)
template <typename Op>
void expect_repeated_step_reuses_memory(Op op) {
  Problem<float> p(5);
  ad::Tape<float> tape;
  std::vector<ad::Var<float>> leaves;
  auto step = [&] {
    tape.clear();
    leaves = {tape.leaf(p.X),
              tape.leaf(p.h0),
              tape.leaf(p.gru.weight_ih.value),
              tape.leaf(p.gru.weight_hh.value),
              tape.leaf(p.gru.bias_ih.value),
              tape.leaf(p.gru.bias_hh.value)};
    ad::Var<float> y = op(leaves, p.sizes.B);
    tape.backward(y, Tensor<float>(p.V.topRows(y.rows())));
    std::vector<const float*> pointers = {y.value().data(), y.grad().data()};
    for (const Tensor<float>& s : tape.node(y.id()).saved) pointers.push_back(s.data());
    for (const Tensor<float>& s : tape.node(y.id()).scratch) pointers.push_back(s.data());
    for (const auto& v : leaves) pointers.push_back(v.grad().data());
    return std::make_pair(pointers, Tensor<float>(leaves[3].grad()));
  };
  const auto [first, dW_hh_first] = step();
  const auto [second, dW_hh_second] = step();
  EXPECT_EQ(first.size(), 2u + nn::detail::kGruSavedCount + nn::detail::kGruScratchCount + 6u);
  EXPECT_EQ(first, second);
  EXPECT_EQ(dW_hh_first, dW_hh_second);  // and the same numbers
}

TEST(GruFusedSequence, RepeatedStepAfterClearDoesNotReallocate) {
  expect_repeated_step_reuses_memory([](const std::vector<ad::Var<float>>& v, Index B) {
    return nn::gru_sequence(v[0], v[1], v[2], v[3], v[4], v[5], B);
  });
}

TEST(GruFusedCell, RepeatedStepAfterClearDoesNotReallocate) {
  expect_repeated_step_reuses_memory([](const std::vector<ad::Var<float>>& v, Index B) {
    return nn::gru_cell(ad::slice_rows(v[0], 0, B), v[1], v[2], v[3], v[4], v[5]);
  });
}

// The throw's message names the op, the tensor and the shapes.
template <typename F>
void expect_throw_naming(F f, const std::vector<std::string>& words) {
  try {
    f();
    ADD_FAILURE() << "no throw";
  } catch (const std::invalid_argument& e) {
    for (const std::string& w : words) EXPECT_NE(std::string(e.what()).find(w), std::string::npos) << e.what();
  }
}

TEST(GruFused, BadShapesThrowNamingTheOpAndShapes) {
  Problem<double> p(2);
  ad::Tape<double> tape;
  auto X = tape.constant(p.X);    // [6, 5]
  auto h0 = tape.constant(p.h0);  // [3, 8]
  auto w_ih = tape.constant(p.gru.weight_ih.value), w_hh = tape.constant(p.gru.weight_hh.value);
  auto b_ih = tape.constant(p.gru.bias_ih.value), b_hh = tape.constant(p.gru.bias_hh.value);
  expect_throw_naming([&] { nn::gru_sequence(X, h0, w_ih, w_hh, b_ih, b_hh, 4); }, {"gru_sequence", "[6, 5]", "B = 4"});
  expect_throw_naming([&] { nn::gru_sequence(X, h0, w_ih, w_hh, b_ih, b_hh, 0); }, {"gru_sequence", "[6, 5]"});
  expect_throw_naming([&] { nn::gru_sequence(X, h0, w_hh, w_hh, b_ih, b_hh, 3); },
                      {"gru_sequence", "weight_ih", "[24, 8]", "[24, 5]"});
  expect_throw_naming([&] { nn::gru_sequence(X, h0, w_ih, w_ih, b_ih, b_hh, 3); },
                      {"gru_sequence", "weight_hh", "[24, 5]", "[24, 8]"});
  expect_throw_naming([&] { nn::gru_sequence(X, h0, w_ih, w_hh, b_ih, tape.constant(Tensor<double>::Zero(24, 1)), 3); },
                      {"gru_sequence", "bias_hh", "[24, 1]", "[1, 24]"});
  expect_throw_naming(
      [&] { nn::gru_sequence(X, tape.constant(Tensor<double>::Zero(2, 8)), w_ih, w_hh, b_ih, b_hh, 3); },
      {"gru_sequence", "h", "[2, 8]", "[3, 8]"});
  expect_throw_naming([&] { nn::gru_cell(X, h0, w_ih, w_hh, b_ih, b_hh); }, {"gru_cell", "[6, 5]", "[3, 8]"});
  expect_throw_naming(
      [&] { nn::gru_cell(ad::slice_rows(X, 0, 3), h0, w_ih, w_hh, b_hh, tape.constant(Tensor<double>::Zero(1, 3))); },
      {"gru_cell", "bias_hh", "[1, 3]", "[1, 24]"});
}

// The fused ops on their threaded paths, against Jets. Their op cases (gru_fused_cases.cpp,
// gru_decoder_cases.cpp) run at H 4, where recurrence_threads gives one thread; here H is 72 on two
// threads, cut by units (B 20) and by rows (B 40), so the Jet check covers the code that each
// thread runs on its part and the meetings between them.
TEST(GruFusedThreads, ThreadedPathsAgreeWithJets) {
  if (!two_parts_possible<double>()) GTEST_SKIP() << "one thread only (built without OpenMP)";
  EigenThreads two(2);
  ASSERT_EQ(nn::detail::recurrence_threads(kThreadTestUnits), 2);
  const Index H = kThreadTestUnits, I = 5, D = 6, frames = 3;
  ad::GradcheckOptions o;
  o.rounds = 1;
  o.jacobian_max_entries = 0;  // directions only: the full Jacobian is for the tiny cases
  for (const Index B : kThreadTestBatches) {
    std::mt19937_64 rng(9);
    // Weights at 1/√H, as PyTorch initializes them, so that the gates stay off their flat tails.
    const auto w = [&](Index r, Index c) { return Tensor<double>(normal<double>(r, c, rng) / std::sqrt(double(H))); };
    const std::vector<Tensor<double>> sequence = {normal<double>(frames * B, I, rng),
                                                  normal<double>(B, H, rng),
                                                  w(3 * H, I),
                                                  w(3 * H, H),
                                                  w(1, 3 * H),
                                                  w(1, 3 * H)};
    const ad::GradcheckReport s = ad::gradcheck(
        [B](auto&, const auto& p) { return nn::gru_sequence(p[0], p[1], p[2], p[3], p[4], p[5], B); }, sequence, o);
    EXPECT_TRUE(s.ok()) << "gru_sequence, B " << B << ": " << s.summary();
    EXPECT_EQ(s.ops.count("gru_sequence"), 1u);
    // bias_ih shared [1, 3H], then each clip's own [B, 3H]: each thread reads its rows of it
    for (const Index bias_rows : {Index(1), B}) {
      const std::vector<Tensor<double>> decoder = {
          normal<double>(B, H, rng), w(3 * H, D), w(3 * H, H), w(bias_rows, 3 * H), w(1, 3 * H), w(D, H), w(1, D)};
      const ad::GradcheckReport d = ad::gradcheck(
          [frames](auto&, const auto& p) {
            return nn::gru_decoder(p[0], p[1], p[2], p[3], p[4], p[5], p[6], frames, /*residual=*/true);
          },
          decoder, o);
      EXPECT_TRUE(d.ok()) << "gru_decoder, B " << B << ", bias_ih rows " << bias_rows << ": " << d.summary();
      EXPECT_EQ(d.ops.count("gru_decoder"), 1u);
    }
  }
}

}  // namespace
