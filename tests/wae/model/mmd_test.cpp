// The MMD penalty: its value against a direct double-loop evaluation of the estimator, its gradient
// against Jets, and its statistical behaviour (near zero for prior samples, large for shifted codes).

#include <gtest/gtest.h>

#include <random>

#include "autodiff/gradcheck.hpp"
#include "wae/model/mmd.hpp"

namespace {

using M = ad::Tensor<double>;

M gaussian(ad::Index n, ad::Index z, std::mt19937_64& rng, double shift = 0) {
  std::normal_distribution<double> normal;
  M m(n, z);
  for (ad::Index k = 0; k < m.size(); ++k) m.data()[k] = normal(rng) + shift;
  return m;
}

// The estimator written out term by term, straight from the formula.
double mmd_by_loops(const M& z, const M& p) {
  const ad::Index n = z.rows(), Z = z.cols();
  auto k = [&](const auto& a, const auto& b) {
    double s = 0;
    for (double scale : wae::mmd_scales()) {
      const double C = 2.0 * Z * scale;
      s += C / (C + (a - b).squaredNorm());
    }
    return s;
  };
  double zz = 0, pp = 0, zp = 0;
  for (ad::Index i = 0; i < n; ++i)
    for (ad::Index j = 0; j < n; ++j) {
      if (i != j) zz += k(z.row(i), z.row(j)), pp += k(p.row(i), p.row(j));
      zp += k(z.row(i), p.row(j));
    }
  return zz / (n * (n - 1.0)) + pp / (n * (n - 1.0)) - 2.0 * zp / (n * double(n));
}

TEST(Mmd, MatchesTheEstimatorWrittenOut) {
  std::mt19937_64 rng(3);
  const M z = gaussian(7, 5, rng, 0.3), p = gaussian(7, 5, rng);
  ad::Tape<double> tape;
  const double ours = wae::mmd(tape.leaf(z), tape.constant(p)).value()(0, 0);
  EXPECT_NEAR(ours, mmd_by_loops(z, p), 1e-13);
}

TEST(Mmd, GradientAgreesWithJets) {
  std::mt19937_64 rng(4);
  auto f = [](auto&, const auto& x) { return wae::mmd(x[0], x[1]); };
  const ad::GradcheckReport r = ad::gradcheck(f, {gaussian(6, 4, rng, 0.5), gaussian(6, 4, rng)});
  EXPECT_TRUE(r.ok()) << r.summary();
}

TEST(Mmd, SmallForPriorSamplesLargeForShiftedCodes) {
  std::mt19937_64 rng(5);
  const int n = 64, Z = 8;
  ad::Tape<double> tape;
  const double same = wae::mmd(tape.constant(gaussian(n, Z, rng)), tape.constant(gaussian(n, Z, rng))).value()(0, 0);
  const double shifted =
      wae::mmd(tape.constant(gaussian(n, Z, rng, 1.0)), tape.constant(gaussian(n, Z, rng))).value()(0, 0);
  EXPECT_LT(std::abs(same), 0.05);
  EXPECT_GT(shifted, 10 * std::abs(same));
}

TEST(Mmd, RejectsMismatchedShapes) {
  ad::Tape<double> tape;
  EXPECT_THROW(wae::mmd(tape.constant(M::Zero(4, 3)), tape.constant(M::Zero(4, 2))), std::invalid_argument);
  EXPECT_THROW(wae::mmd(tape.constant(M::Zero(1, 3)), tape.constant(M::Zero(1, 3))), std::invalid_argument);
}

}  // namespace
