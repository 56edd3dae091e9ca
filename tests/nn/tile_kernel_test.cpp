// Our AVX-512 kernel (nn/tile_kernel.hpp) through packed_product.hpp's interface: against a plain
// triple loop in double on shapes with remainders in every dimension, bit for bit the same for any
// cut of the weight's rows among threads, and the same from a weight stored either way.

#include <gtest/gtest.h>

#include <cfloat>
#include <cmath>
#include <random>
#include <vector>

#include "nn/packed_product.hpp"

namespace {

using ad::Index;
using ad::Tensor;
namespace d = nn::detail;

// The tile kernel for the test's life (whatever MWAE_KERNEL says), the one before after.
class TileKernel : public ::testing::Test {
 protected:
  void SetUp() override {
    if (!nn::detail::tile::kAvailable) GTEST_SKIP() << "built without AVX-512";
    ASSERT_EQ(d::set_product_kernel(d::Kernel::tile), d::Kernel::tile);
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

// C0 + x · A_gᵀ for group g of A [groups·R, K], summed in double, and the bound of float rounding
// for each entry: K·ε·Σ|a·x| (each of the K sums rounds once) plus C0's own.
void reference(const Tensor<float>& A, Index R, Index g, const Tensor<float>& x, const Tensor<float>& C0,
               Eigen::MatrixXd& value, Eigen::MatrixXd& bound) {
  const Index n = x.rows(), K = x.cols();
  value.resize(n, R);
  bound.resize(n, R);
  for (Index b = 0; b < n; ++b)
    for (Index r = 0; r < R; ++r) {
      double s = C0(b, r), m = std::abs(C0(b, r));
      for (Index k = 0; k < K; ++k) {
        s += double(A(g * R + r, k)) * double(x(b, k));
        m += std::abs(double(A(g * R + r, k)) * double(x(b, k)));
      }
      value(b, r) = s;
      bound(b, r) = double(K + 1) * FLT_EPSILON * m;
    }
}

struct Shape {
  Index n, K, R;
};

TEST_F(TileKernel, EqualsTheTripleLoopOnAwkwardShapes) {
  std::mt19937 rng(7);
  const std::vector<Shape> shapes = {{1, 1, 1},    {1, 5, 16},   {7, 3, 17},    {8, 64, 48},   {9, 64, 49},
                                     {32, 54, 96}, {3, 257, 47}, {33, 100, 54}, {16, 31, 150}, {2, 1, 200}};
  for (const Shape& s : shapes)
    for (const Index groups : {1, 3}) {
      const Tensor<float> A = random(groups * s.R, s.K, rng), At = A.transpose(), x = random(s.n, s.K, rng);
      // C is a block of a wider matrix, so that its rows are strided and what lies beside it must stay.
      const Tensor<float> wide0 = random(s.n, s.R + 5, rng);
      for (const bool from_transpose : {false, true}) {
        Tensor<float> packed;
        const d::PanelBlocking b = d::panel_blocking<float>(s.R, s.K, s.n, groups);
        ASSERT_TRUE(b.tile);
        packed.resize(b.size<float>(), 1);
        if (from_transpose)
          d::pack_rows<float, Eigen::ColMajor>(At.data(), s.R, 0, b, packed.data());
        else
          d::pack_rows<float, Eigen::RowMajor>(A.data(), s.R, 0, b, packed.data());
        const float* xp = d::PackedRows<float>::pack(b, x);
        for (Index g = 0; g < groups; ++g) {
          Tensor<float> wide = wide0;
          d::add_packed_product<float>(packed.data(), b, g, xp, s.n, wide.middleCols(2, s.R));
          Eigen::MatrixXd value, bound;
          reference(A, s.R, g, x, wide0.middleCols(2, s.R), value, bound);
          for (Index i = 0; i < s.n; ++i)
            for (Index r = 0; r < s.R; ++r)
              ASSERT_LE(std::abs(double(wide(i, 2 + r)) - value(i, r)), bound(i, r))
                  << "n " << s.n << " K " << s.K << " R " << s.R << " group " << g << " of " << groups << " at (" << i
                  << ", " << r << ")" << (from_transpose ? ", from Aᵀ" : "");
          EXPECT_EQ(wide.leftCols(2), wide0.leftCols(2));
          EXPECT_EQ(wide.rightCols(3), wide0.rightCols(3));
        }
      }
    }
}

// A team's threads each pack and multiply their own rows (nn/thread_parts.hpp); the kernel sums every
// entry over k in order in one lane, so any cut gives the same bits as the whole weight on one thread.
// A weight shared by the batch's rows (packed together, panel by panel) gives them too.
TEST_F(TileKernel, AnyCutAmongThreadsGivesTheSameBits) {
  std::mt19937 rng(8);
  const Index N = 32, K = 300, R = 200, groups = 3;
  const Tensor<float> A = random(groups * R, K, rng), x = random(N, K, rng), C0 = random(N, groups * R, rng);
  auto product = [&](Index threads, bool by_units) {
    Tensor<float> C = C0, packed;
    std::vector<d::WeightPart> parts;
    for (Index t = 0; t < threads; ++t)
      parts.push_back(d::weight_part<float>(d::Team{t, threads}, by_units, R, K, N, groups));
    packed.resize(parts[0].total, 1);
    for (Index t = 0; t < threads; ++t)
      d::pack_weight_part<float, Eigen::RowMajor>(A.data(), R, parts[std::size_t(t)], d::Team{t, threads}, packed);
    for (Index t = 0; t < (by_units ? threads : 1); ++t) {
      const d::WeightPart& w = parts[std::size_t(t)];
      const float* xp = d::PackedRows<float>::pack(w.blocking, x);
      for (Index g = 0; g < groups; ++g)
        d::add_packed_product<float>(packed.data() + w.offset, w.blocking, g, xp, N,
                                     C.middleCols(g * R + w.rows.begin, w.rows.count));
    }
    return C;
  };
  const Tensor<float> one = product(1, true);
  for (const Index threads : {2, 3, 5}) {
    EXPECT_EQ(product(threads, true), one) << threads << " parts by units";
    EXPECT_EQ(product(threads, false), one) << threads << " threads packing the shared weight";
  }
  EXPECT_EQ(product(1, true), one);  // and again, the same
}

TEST_F(TileKernel, OnlyFloatTakesIt) {
  EXPECT_TRUE(d::panel_blocking<float>(64, 64, 32).tile);
  EXPECT_FALSE(d::panel_blocking<double>(64, 64, 32).tile);
  d::set_product_kernel(d::Kernel::eigen);
  EXPECT_FALSE(d::panel_blocking<float>(64, 64, 32).tile);
}

}  // namespace
