// The PCA baseline: hand-computed fits, the fast eigensolver against the dense one, and its errors.

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include <Eigen/Dense>

#include "tests/expect_error.hpp"
#include "wae/evaluation/clip_pca.hpp"

namespace {

// Clips [2, 3] on the line μ + a·v: one component holds them exactly.
std::vector<wae::Frames> on_a_line(const std::vector<double>& a) {
  Eigen::RowVectorXd mu(6), v(6);
  mu << 1, 2, 3, 4, 5, 6;
  v << 1, 0, 2, 0, 0, 2;
  v /= 3;  // unit length
  std::vector<wae::Frames> clips;
  for (double ai : a) {
    const Eigen::RowVectorXd x = mu + ai * v;
    clips.push_back(Eigen::Map<const wae::Frames>(x.data(), 2, 3));
  }
  return clips;
}

TEST(ClipPca, OneComponentHoldsClipsOnALine) {
  const std::vector<wae::Frames> clips = on_a_line({-1, 0, 1, 2});
  const wae::ClipPca pca = wae::fit_clip_pca(clips, 1);
  // a = −1, 0, 1, 2: mean 0.5, squared deviations 2.25 + 0.25 + 0.25 + 2.25 = 5, over n − 1 = 3.
  EXPECT_NEAR(pca.variance(0), 5.0 / 3.0, 1e-12);
  Eigen::RowVectorXd v(6);
  v << 1, 0, 2, 0, 0, 2;
  EXPECT_NEAR(std::abs(pca.components.row(0).dot(v / 3)), 1.0, 1e-12);
  EXPECT_NEAR(pca.mean(0), 1 + 0.5 / 3, 1e-12);  // μ + 0.5·v
  // A clip of the line, unseen, comes back exactly; its code is its distance along v from the mean.
  const wae::Frames unseen = on_a_line({7})[0];
  EXPECT_NEAR((pca.reconstruct({unseen})[0] - unseen).norm(), 0.0, 1e-12);
  EXPECT_NEAR(std::abs(pca.encode({unseen})(0, 0)), 6.5, 1e-12);
  // Off the line, what is left is the part orthogonal to v.
  wae::Frames off = unseen;
  off(0, 1) += 2;  // e_1 is orthogonal to v
  EXPECT_NEAR((pca.reconstruct({off})[0] - unseen).norm(), 0.0, 1e-12);
}

TEST(ClipPca, SamplesHaveTheFittedVariances) {
  std::mt19937_64 rng(3);
  std::normal_distribution<double> normal;
  std::vector<wae::Frames> clips;
  for (int i = 0; i < 200; ++i) clips.push_back(wae::Frames::NullaryExpr(4, 3, [&] { return normal(rng); }));
  const wae::ClipPca pca = wae::fit_clip_pca(clips, 3);
  const Eigen::MatrixXd codes = pca.encode(pca.sample(20000, rng));
  for (long k = 0; k < 3; ++k) {
    const double var = codes.col(k).squaredNorm() / double(codes.rows());
    EXPECT_NEAR(var / pca.variance(k), 1.0, 0.05) << "component " << k;
  }
  // The first two of the same fit are PCA with two numbers.
  const wae::ClipPca two = pca.with_components(2);
  EXPECT_EQ(two.size(), 2);
  EXPECT_EQ(two.components, pca.components.topRows(2));
}

TEST(ClipPca, SubspaceIterationFindsKnownEigenpairs) {
  // A 600-dim covariance U·diag(λ)·Uᵀ of a decaying spectrum, built here: subspace iteration
  // (600 > 4 · 56, so not the dense solver) must find its λ and U.
  const long n = 600, k = 20;
  std::mt19937_64 rng(5);
  std::normal_distribution<double> normal;
  const Eigen::MatrixXd A = Eigen::MatrixXd::NullaryExpr(n, n, [&] { return normal(rng); });
  const Eigen::MatrixXd U = Eigen::HouseholderQR<Eigen::MatrixXd>(A).householderQ();
  Eigen::VectorXd lambda(n);
  for (long i = 0; i < n; ++i) lambda(i) = 1.0 / (1.0 + 0.2 * double(i));
  const Eigen::MatrixXd C = U * lambda.asDiagonal() * U.transpose();
  const wae::Eigenpairs fast = wae::top_eigenpairs(C, k);
  for (long i = 0; i < k; ++i) {
    EXPECT_NEAR(fast.values(i), lambda(i), 1e-10 * lambda(i)) << i;
    EXPECT_NEAR(std::abs(fast.vectors.col(i).dot(U.col(i))), 1.0, 1e-8) << i;
  }
}

TEST(ClipPca, ErrorsNameTheShapes) {
  std::vector<wae::Frames> clips = on_a_line({0, 1, 2});
  expect_error([&] { wae::fit_clip_pca(clips, 3); }, "3 components of 3 clips of 6 numbers (at most 2)");
  clips.push_back(wae::Frames::Zero(3, 3));
  expect_error([&] { wae::fit_clip_pca(clips, 1); }, "clip 3 is [3, 3], clip 0 [2, 3]");
  const wae::ClipPca pca = wae::fit_clip_pca(on_a_line({0, 1, 2}), 1);
  expect_error([&] { pca.encode({wae::Frames::Zero(3, 2)}); }, "clip 0 is [3, 2], the fit's [2, 3]");
  expect_error([&] { pca.decode(Eigen::MatrixXd::Zero(1, 2)); }, "codes of 2 numbers, the fit keeps 1");
}

}  // namespace
