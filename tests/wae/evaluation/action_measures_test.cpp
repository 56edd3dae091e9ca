// ACTOR's measures on recognizer features, by hand on small inputs.

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <stdexcept>

#include "wae/evaluation/action_measures.hpp"

namespace {

TEST(ActionMeasures, DiversityIsTheMeanDistanceOfTheDrawnPairs) {
  Eigen::MatrixXd f(2, 2);
  f << 0, 0, 3, 4;  // 5 apart
  std::mt19937_64 rng(3), replay(3);
  const double d = wae::feature_diversity(f, 40, rng);
  // The same draws by hand: a pair of distinct rows counts 5, a row with itself 0.
  std::uniform_int_distribution<std::size_t> pick(0, 1);
  double expected = 0;
  for (int p = 0; p < 40; ++p) expected += pick(replay) != pick(replay) ? 5.0 : 0.0;
  EXPECT_DOUBLE_EQ(d, expected / 40);
  EXPECT_GT(d, 0);
  EXPECT_DOUBLE_EQ(wae::feature_diversity(Eigen::MatrixXd::Ones(5, 3), 10, rng), 0);
  EXPECT_THROW(wae::feature_diversity(Eigen::MatrixXd::Ones(1, 3), 10, rng), std::invalid_argument);
}

// Two actions whose clips are alike within each but far apart across: no multimodality, and the
// diversity of the whole set is not zero.
TEST(ActionMeasures, MultimodalityMeasuresWithinEachAction) {
  Eigen::MatrixXd f(4, 1);
  f << 1, 1, 9, 9;
  const std::vector<int> labels = {0, 0, 1, 1};
  std::mt19937_64 rng(1);
  EXPECT_DOUBLE_EQ(wae::feature_multimodality(f, labels, 20, rng), 0);
  EXPECT_GT(wae::feature_diversity(f, 200, rng), 0);
  // Action 1's clips 2 apart: the mean over actions of the within-action means.
  f << 1, 1, 8, 10;
  std::mt19937_64 a(2), replay(2);
  const double m = wae::feature_multimodality(f, labels, 30, a);
  std::uniform_int_distribution<std::size_t> pick(0, 1);
  for (int p = 0; p < 30; ++p) pick(replay), pick(replay);  // action 0's draws, all distance 0
  double within = 0;
  for (int p = 0; p < 30; ++p) within += pick(replay) != pick(replay) ? 2.0 : 0.0;
  EXPECT_DOUBLE_EQ(m, (0 + within / 30) / 2);
  EXPECT_THROW(wae::feature_multimodality(f, {0, 1, 2, 3}, 20, rng), std::invalid_argument);  // no action has 2
  EXPECT_THROW(wae::feature_multimodality(f, {0, 0}, 20, rng), std::invalid_argument);
}

TEST(ActionMeasures, AccuracyAndIntervalByHand) {
  EXPECT_DOUBLE_EQ(wae::label_accuracy({0, 1, 1, 2}, {0, 1, 2, 2}), 0.75);
  EXPECT_THROW(wae::label_accuracy({}, {}), std::invalid_argument);
  EXPECT_THROW(wae::label_accuracy({0}, {0, 1}), std::invalid_argument);
  const wae::Interval i = wae::mean_interval({1, 2, 3});
  EXPECT_DOUBLE_EQ(i.mean, 2);
  EXPECT_DOUBLE_EQ(i.half_width, 1.96 * std::sqrt(2.0 / 3.0) / std::sqrt(3.0));  // np.std: σ over R
  EXPECT_DOUBLE_EQ(wae::mean_interval({4}).half_width, 0);
  EXPECT_THROW(wae::mean_interval({}), std::invalid_argument);
}

}  // namespace
