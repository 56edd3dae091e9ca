// The all-frames products (nn/frames_product.hpp), C += Aᵀ B: against a plain triple loop in
// double on shapes with remainders in every dimension, on blocks of larger tensors as the GRU's
// backward passes them, and bit for bit the same on one thread and on two with our kernel.

#include <gtest/gtest.h>

#include <cfloat>
#include <cmath>
#include <random>
#include <string>

#include "nn/frames_product.hpp"
#include "tests/eigen_threads.hpp"

namespace {

using ad::Index;
using ad::Tensor;
namespace d = nn::detail;

class FramesProduct : public ::testing::TestWithParam<d::Kernel> {
 protected:
  void SetUp() override {
    if (GetParam() == d::Kernel::tile && !d::tile::kAvailable) GTEST_SKIP() << "built without AVX-512";
    ASSERT_EQ(d::set_product_kernel(GetParam()), GetParam());
  }
  void TearDown() override { d::set_product_kernel(before_); }
  const d::Kernel before_ = d::product_kernel();
};

Tensor<float> random(Index rows, Index cols, std::mt19937& rng) {
  std::uniform_real_distribution<float> u(-1, 1);
  Tensor<float> t(rows, cols);
  for (Index i = 0; i < t.size(); ++i) t.data()[i] = u(rng);
  return t;
}

// C0 + Aᵀ B in double, each entry held to (K + 1)·ε·(|C0| + Σ|a·b|): K sums and C0's add each
// round once.
void expect_product(const Tensor<float>& C, const Tensor<float>& C0, const Eigen::Ref<const Tensor<float>>& A,
                    const Eigen::Ref<const Tensor<float>>& B, const std::string& what) {
  const Index K = A.rows();
  for (Index r = 0; r < C.rows(); ++r)
    for (Index c = 0; c < C.cols(); ++c) {
      double s = C0(r, c), m = std::abs(C0(r, c));
      for (Index k = 0; k < K; ++k) {
        s += double(A(k, r)) * double(B(k, c));
        m += std::abs(double(A(k, r)) * double(B(k, c)));
      }
      ASSERT_LE(std::abs(double(C(r, c)) - s), double(K + 1) * FLT_EPSILON * m + 1e-30)
          << what << ": entry (" << r << ", " << c << ")";
    }
}

struct Shape {
  Index K, R, N;
};

TEST_P(FramesProduct, EqualsATripleLoopOnAwkwardShapes) {
  std::mt19937 rng(5);
  // Remainders of the tile (48 × 8), of a chunk (128) and of the threads' shares.
  for (const Shape& s : {Shape{1, 1, 1}, Shape{3, 7, 17}, Shape{50, 1, 50}, Shape{50, 137, 1}, Shape{101, 133, 49},
                         Shape{1601, 20, 33}, Shape{64, 300, 97}}) {
    const Tensor<float> A = random(s.K, s.R, rng), B = random(s.K, s.N, rng), C0 = random(s.R, s.N, rng);
    for (int threads : {1, 2}) {
      EigenThreads use(threads);
      Tensor<float> C = C0;
      d::add_frames_product<float>(A, B, C);
      expect_product(C, C0, A, B,
                     "K " + std::to_string(s.K) + ", R " + std::to_string(s.R) + ", N " + std::to_string(s.N) + ", " +
                         std::to_string(threads) + " threads");
    }
  }
}

// As the GRU's backward calls it: A a block of columns, B a block of rows, C a block of rows.
TEST_P(FramesProduct, TakesBlocksOfLargerTensors) {
  std::mt19937 rng(6);
  const Tensor<float> G = random(90, 3 * 40, rng), S = random(100, 40, rng);
  Tensor<float> W = random(3 * 40, 40, rng);
  const Tensor<float> W0 = W;
  d::add_frames_product<float>(G.bottomRows(80).leftCols(2 * 40), S.middleRows(5, 80), W.topRows(2 * 40));
  expect_product(W.topRows(2 * 40), W0.topRows(2 * 40), G.bottomRows(80).leftCols(2 * 40), S.middleRows(5, 80),
                 "blocks");
  EXPECT_TRUE(W.bottomRows(40) == W0.bottomRows(40)) << "rows outside C changed";
}

// Our kernel sums every entry over k in order, whatever the cut of C's rows among threads.
TEST_P(FramesProduct, TheSameOnOneThreadAndTwo) {
  if (GetParam() != d::Kernel::tile) GTEST_SKIP() << "Eigen's sums depend on its blocking";
  std::mt19937 rng(7);
  const Tensor<float> A = random(1568, 3 * 64, rng), B = random(1568, 64, rng), C0 = random(3 * 64, 64, rng);
  Tensor<float> one = C0, two = C0;
  {
    EigenThreads use(1);
    d::add_frames_product<float>(A, B, one);
  }
  {
    EigenThreads use(2);
    d::add_frames_product<float>(A, B, two);
  }
  EXPECT_TRUE(one == two);
}

INSTANTIATE_TEST_SUITE_P(Kernels, FramesProduct, ::testing::Values(d::Kernel::eigen, d::Kernel::tile),
                         [](const auto& info) { return info.param == d::Kernel::tile ? "tile" : "eigen"; });

}  // namespace
