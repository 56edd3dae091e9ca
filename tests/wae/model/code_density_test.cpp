// The Gaussian fitted to codes: it recovers a known mean and covariance from draws of them, its own
// draws have the moments it was fitted to, a temperature scales draws about their mean, and too few
// or non-finite codes are refused.

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "wae/model/code_density.hpp"
#include "wae/model/trained_model.hpp"

namespace {

// A known density: mean (1, −2, 0.5) and a covariance with correlated dims.
wae::CodeDensity known() {
  wae::CodeDensity d;
  d.mean = Eigen::RowVector3d(1.0, -2.0, 0.5);
  d.lower = Eigen::Matrix3d{{0.8, 0.0, 0.0}, {0.6, 0.5, 0.0}, {-0.3, 0.2, 1.5}};
  return d;
}

Eigen::MatrixXd covariance(const Eigen::MatrixXd& x) {
  const Eigen::MatrixXd c = x.rowwise() - x.colwise().mean();
  return c.transpose() * c / double(x.rows() - 1);
}

// N draws: the standard error of a mean is σ/√N and of a covariance entry about σ_i σ_j √2/√N, at
// most 1.6²·1.5/√20000 ≈ 0.03 here; the bounds are five of them.
constexpr long kN = 20000;

TEST(CodeDensity, RecoversAKnownMeanAndCovariance) {
  std::mt19937_64 rng(3);
  const wae::CodeDensity truth = known();
  const ad::Tensor<float> codes = truth.sample(kN, rng);
  const wae::CodeDensity fit = wae::fit_code_density(codes);
  const Eigen::Matrix3d sigma = truth.lower * truth.lower.transpose();
  EXPECT_LT((fit.mean - truth.mean).cwiseAbs().maxCoeff(), 5 * 1.6 / std::sqrt(double(kN)));
  EXPECT_LT((fit.lower * fit.lower.transpose() - sigma).cwiseAbs().maxCoeff(), 0.15);
  // And the fit's factor is lower-triangular, as its use assumes.
  EXPECT_EQ(Eigen::MatrixXd(fit.lower.triangularView<Eigen::StrictlyUpper>()).cwiseAbs().maxCoeff(), 0.0);
}

TEST(CodeDensity, DrawsHaveTheFittedMoments) {
  std::mt19937_64 rng(4);
  const wae::CodeDensity truth = known();
  const Eigen::MatrixXd z = truth.sample(kN, rng).cast<double>();
  EXPECT_LT((z.colwise().mean() - truth.mean).cwiseAbs().maxCoeff(), 5 * 1.6 / std::sqrt(double(kN)));
  EXPECT_LT((covariance(z) - truth.lower * truth.lower.transpose()).cwiseAbs().maxCoeff(), 0.15);
}

// At temperature t, the same rng's draws lie t times as far from the mean: the prior's from 0, the
// fitted density's from μ (covariance t² Σ); a temperature that is not a positive number is refused.
TEST(CodeDensity, ATemperatureScalesTheDrawsAboutTheirMean) {
  std::mt19937_64 a(7), b(7);
  const ad::Tensor<float> z = wae::prior_samples(50, 3, a), cooler = wae::prior_samples(50, 3, b, 0.25);
  EXPECT_LT((cooler - 0.25f * z).cwiseAbs().maxCoeff(), 1e-6f);
  const wae::CodeDensity d = known();
  std::mt19937_64 c(8), e(8);
  const Eigen::MatrixXd full = d.sample(50, c).cast<double>(), half = d.sample(50, e, 0.5).cast<double>();
  EXPECT_LT(((half.rowwise() - d.mean) - 0.5 * (full.rowwise() - d.mean)).cwiseAbs().maxCoeff(), 1e-5);
  for (double bad : {0.0, -1.0, std::nan(""), double(INFINITY)})
    EXPECT_THROW(wae::prior_samples(2, 3, a, bad), std::invalid_argument);
}

TEST(CodeDensity, AConstantDimStillFits) {
  std::mt19937_64 rng(5);
  ad::Tensor<float> codes = wae::prior_samples(100, 4, rng);
  codes.col(2).setConstant(0.25f);
  const wae::CodeDensity fit = wae::fit_code_density(codes);
  EXPECT_NEAR(fit.mean(2), 0.25, 1e-6);
  EXPECT_TRUE(fit.lower.allFinite());
  EXPECT_LT(std::abs(fit.lower(2, 2)), 1e-2);
}

TEST(CodeDensity, RefusesTooFewOrNonFiniteCodes) {
  std::mt19937_64 rng(6);
  EXPECT_THROW(wae::fit_code_density(wae::prior_samples(4, 4, rng)), std::invalid_argument);
  ad::Tensor<float> codes = wae::prior_samples(50, 4, rng);
  codes(7, 1) = std::nanf("");
  EXPECT_THROW(wae::fit_code_density(codes), std::invalid_argument);
}

}  // namespace
