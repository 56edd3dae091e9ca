// Metrics of generated motion: known values on hand-made clips and Gaussians.

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include <Eigen/LU>

#include "tests/expect_error.hpp"
#include "wae/evaluation/motion_metrics.hpp"

namespace {

TEST(MotionMetrics, JointDistanceIsTheMeanPerJointEuclideanDistance) {
  wae::Frames a = wae::Frames::Zero(2, 6), b = wae::Frames::Zero(2, 6);
  b.row(0).segment(0, 3) << 3, 4, 0;  // frame 0, joint 0: distance 5
  b(1, 5) = 2;                        // frame 1, joint 1: distance 2
  EXPECT_DOUBLE_EQ(wae::joint_distance(a, b), (5.0 + 2.0) / 4.0);
  EXPECT_THROW(wae::joint_distance(a, wae::Frames::Zero(2, 5)), std::invalid_argument);
}

TEST(MotionMetrics, DiversityIsZeroForIdenticalClips) {
  std::vector<wae::Frames> same(4, wae::Frames::Constant(3, 6, 0.5));
  EXPECT_DOUBLE_EQ(wae::diversity(same), 0.0);
  same[1](0, 0) = 3.5;  // one clip differs from the three others by 3 in one joint of one frame
  EXPECT_DOUBLE_EQ(wae::diversity(same), 3 * (3.0 / 6.0) / 6.0);
}

TEST(MotionMetrics, ClipFeaturesArePoseSpreadSpeedAndAcceleration) {
  // Dim 0 goes 0, 1, 4, 9 (velocity 1, 3, 5; acceleration 2, 2); dim 1 stands still at −2.
  wae::Frames clip(4, 2);
  clip << 0, -2, 1, -2, 4, -2, 9, -2;
  const Eigen::RowVectorXd f = wae::clip_features(clip);
  ASSERT_EQ(f.size(), 8);
  const double mean = 14.0 / 4, var = (0 + 1 + 16 + 81) / 4.0 - mean * mean;
  EXPECT_DOUBLE_EQ(f(0), mean);
  EXPECT_DOUBLE_EQ(f(1), -2);
  EXPECT_DOUBLE_EQ(f(2), std::sqrt(var));
  EXPECT_DOUBLE_EQ(f(3), 0);
  EXPECT_DOUBLE_EQ(f(4), 3);  // mean |velocity|
  EXPECT_DOUBLE_EQ(f(5), 0);
  EXPECT_DOUBLE_EQ(f(6), 2);  // mean |acceleration|
  EXPECT_DOUBLE_EQ(f(7), 0);
  EXPECT_THROW(wae::clip_features(wae::Frames::Zero(2, 3)), std::invalid_argument);  // no acceleration
}

// 10 clips give a 12-dim covariance of rank 9: the root of its zero eigenvalues' rounding (~1e-16)
// is ~1e-8, hence the tolerance 1e-6 here where full-rank sets meet 1e-9.
TEST(MotionMetrics, FrechetDistanceOfClipsToThemselvesIsZero) {
  std::vector<wae::Frames> clips;
  for (int k = 0; k < 10; ++k) clips.push_back(wae::Frames::Random(6, 3));
  EXPECT_NEAR(wae::frechet_distance(clips, clips), 0.0, 1e-6);
  std::vector<wae::Frames> moved = clips;
  for (wae::Frames& c : moved) c.col(0).array() += 2;  // every clip's dim-0 mean moves by 2, nothing else
  EXPECT_NEAR(wae::frechet_distance(clips, moved), 4.0, 1e-6);
}

TEST(MotionMetrics, FrechetDistanceOfGaussians) {
  std::mt19937_64 rng(1);
  std::normal_distribution<double> normal;
  const int n = 20000, d = 3;
  Eigen::MatrixXd a(n, d), b(n, d);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < d; ++j) a(i, j) = normal(rng), b(i, j) = 2.0 * normal(rng) + (j == 0 ? 1.5 : 0.0);
  // N(0, I) against N(μ, 4I) with ‖μ‖² = 2.25: 2.25 + tr(I + 4I − 2·2I) = 2.25 + 3
  EXPECT_NEAR(wae::frechet_distance(a, b), 5.25, 0.1);
  EXPECT_NEAR(wae::frechet_distance(a, a), 0.0, 1e-9);
}

// Four rows at (±2, ±1): mean 0, Σ = diag(16/3, 4/3), tr Σ = 20/3. Each change of them moves one
// part alone: a shift the means', a scaling the total spread's, a swap of the columns (the same
// total, another direction) the shape's: tr(Σ + Σ') − 2 tr(Σ Σ')^½ = 40/3 − 2 · 2 · 8/3 = 8/3.
TEST(MotionMetrics, FrechetPartsSayWhereTwoSetsDiffer) {
  Eigen::MatrixXd a(4, 2);
  a << 2, 1, -2, -1, 2, -1, -2, 1;
  auto expect_parts = [&](const Eigen::MatrixXd& b, double mean, double spread, double shape) {
    const wae::FrechetParts p = wae::frechet_parts(a, b);
    EXPECT_NEAR(p.mean, mean, 1e-9);
    EXPECT_NEAR(p.spread, spread, 1e-9);
    EXPECT_NEAR(p.shape, shape, 1e-9);
    EXPECT_NEAR(p.total(), wae::frechet_distance(a, b), 1e-12);
  };
  Eigen::MatrixXd shifted = a;
  shifted.col(0).array() += 1.5;
  expect_parts(shifted, 2.25, 0, 0);
  expect_parts(2 * a, 0, 20.0 / 3, 0);  // (√(4t) − √t)² = t
  const Eigen::MatrixXd swapped = a.rowwise().reverse();
  expect_parts(swapped, 0, 0, 8.0 / 3);
  expect_parts(a, 0, 0, 0);
  // Scaled, turned by 30° and shifted: all three parts at once, and covariances that do not commute.
  // For 2 × 2 PSD matrices tr (A^½ B A^½)^½ = √(tr AB + 2 √(det A det B)), which needs no root of a
  // matrix: the covariance term written out.
  const double c = std::cos(std::acos(-1.0) / 6), s = std::sin(std::acos(-1.0) / 6);
  Eigen::Matrix2d turn;
  turn << c, -s, s, c;
  Eigen::MatrixXd moved = 1.5 * a * turn.transpose();
  moved.col(0).array() += 1, moved.col(1).array() -= 2;
  const Eigen::Matrix2d A = Eigen::Vector2d(16.0 / 3, 4.0 / 3).asDiagonal();
  const Eigen::Matrix2d B = 2.25 * turn * A * turn.transpose();
  const double covariance =
      A.trace() + B.trace() - 2 * std::sqrt((A * B).trace() + 2 * std::sqrt(A.determinant() * B.determinant()));
  const double spread = 0.25 * 20.0 / 3;  // (1.5 − 1)² tr A
  expect_parts(moved, 5, spread, covariance - spread);
  EXPECT_GT(covariance - spread, 0.1);
}

// Clips of two widths cannot share one feature space: a clear error naming both widths (it used to
// write a wider feature row into a narrower matrix, an Eigen assert or worse in a Release build).
TEST(MotionMetrics, FrechetDistanceOfClipsOfMixedWidthsNamesBothWidths) {
  const std::vector<wae::Frames> narrow(3, wae::Frames::Random(5, 6)), wide(3, wae::Frames::Random(5, 9));
  std::vector<wae::Frames> mixed = narrow;
  mixed.push_back(wae::Frames::Random(5, 9));
  expect_error([&] { wae::frechet_distance(narrow, wide); }, {"6 dims", "9 dims"});
  expect_error([&] { wae::frechet_distance(mixed, narrow); }, {"clip 3 has 9 dims", "6 dims"});
}

// Real features 0, 1, 2 with stds 1, 2, 4 (two rows each at ±σ); the generated rows shifted by
// +0.5, −3 and +2 of those stds, spread 3, 1 and 0 times as far: sorted by |shift|, feature 2's
// constant column (no real spread) is left out.
TEST(MotionMetrics, FeatureOffsetsAreShiftsInTheRealStdLargestFirst) {
  Eigen::MatrixXd real(2, 4), generated(2, 4);
  const double s = std::sqrt(0.5);  // two rows at ±s have a sample std of 1
  real << -s, -2 * s, -4 * s, 7, s, 2 * s, 4 * s, 7;
  generated << 0.5 - 3 * s, -6 - 2 * s, 8, 7, 0.5 + 3 * s, -6 + 2 * s, 8, 7;
  const std::vector<wae::FeatureOffset> o = wae::feature_offsets(generated, real, {"a", "b", "c", "d"}, 5);
  ASSERT_EQ(o.size(), 3u);
  EXPECT_EQ(o[0].feature, "b");
  EXPECT_NEAR(o[0].shift, -3, 1e-12);
  EXPECT_NEAR(o[0].spread, 1, 1e-12);
  EXPECT_EQ(o[1].feature, "c");
  EXPECT_NEAR(o[1].shift, 2, 1e-12);
  EXPECT_NEAR(o[1].spread, 0, 1e-12);
  EXPECT_EQ(o[2].feature, "a");
  EXPECT_NEAR(o[2].shift, 0.5, 1e-12);
  EXPECT_NEAR(o[2].spread, 3, 1e-12);
  EXPECT_EQ(wae::feature_offsets(generated, real, {"a", "b", "c", "d"}, 1).size(), 1u);
  expect_error([&] { wae::feature_offsets(generated, real, {"a"}, 1); }, "for 1 names");
  expect_error([&] { wae::feature_offsets(generated.topRows(1), real, {"a", "b", "c", "d"}, 1); }, "1 generated");
}

TEST(MotionMetrics, ClipFeatureNamesNameTheJointAndAxisOfEachDim) {
  const std::vector<std::string> names = wae::clip_feature_names({0, 3, 8});
  ASSERT_EQ(names.size(), 12u);
  EXPECT_EQ(names[0], "pose of root position x (dim 0)");
  EXPECT_EQ(names[1], "pose of Hips x (dim 3)");
  EXPECT_EQ(names[2 + 3], "spread of RightUpLeg z (dim 8)");
  EXPECT_EQ(names[11], "acceleration of RightUpLeg z (dim 8)");
  expect_error([&] { wae::clip_feature_names({99}); }, "dim 99");
}

}  // namespace
