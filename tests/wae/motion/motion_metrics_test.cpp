// Metrics of generated motion: known values on hand-made clips and Gaussians.

#include <gtest/gtest.h>

#include <random>

#include "wae/motion/motion_metrics.hpp"

namespace {

TEST(MotionMetrics, JointDistanceIsTheMeanPerJointEuclideanDistance) {
  wae::Frames a = wae::Frames::Zero(2, 6), b = wae::Frames::Zero(2, 6);
  b.row(0).segment(0, 3) << 3, 4, 0;  // frame 0, joint 0: distance 5
  b(1, 5) = 2;                         // frame 1, joint 1: distance 2
  EXPECT_DOUBLE_EQ(wae::joint_distance(a, b), (5.0 + 2.0) / 4.0);
  EXPECT_THROW(wae::joint_distance(a, wae::Frames::Zero(2, 5)), std::invalid_argument);
}

TEST(MotionMetrics, DiversityIsZeroForIdenticalClips) {
  std::vector<wae::Frames> same(4, wae::Frames::Constant(3, 6, 0.5));
  EXPECT_DOUBLE_EQ(wae::diversity(same), 0.0);
  same[1](0, 0) = 3.5;  // one clip differs from the three others by 3 in one joint of one frame
  EXPECT_DOUBLE_EQ(wae::diversity(same), 3 * (3.0 / 6.0) / 6.0);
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

}  // namespace
