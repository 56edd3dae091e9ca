// The nearest-training-clip baseline: it finds a clip planted in the training data (error 0), at a
// start on its grid and off it, and agrees with a brute-force search of joint_distance.

#include <gtest/gtest.h>

#include <random>

#include "tests/expect_error.hpp"
#include "wae/evaluation/motion_metrics.hpp"
#include "wae/evaluation/nearest_clip.hpp"

namespace {

// A random walk with steps of N(0, 0.1²) a dim: smooth as motion is, so that a start one frame off
// the best is nearly as good (what the grid search relies on), and no two clips are alike.
wae::Sequence random_sequence(Eigen::Index frames, Eigen::Index dims, std::mt19937_64& rng) {
  std::normal_distribution<double> normal(0, 0.1);
  wae::Sequence s;
  s.subject = 1;
  s.action = "walking";
  s.frames.resize(frames, dims);
  for (Eigen::Index t = 0; t < frames; ++t)
    for (Eigen::Index d = 0; d < dims; ++d) s.frames(t, d) = (t > 0 ? s.frames(t - 1, d) : 0.0) + normal(rng);
  return s;
}

TEST(NearestClip, FindsAClipPlantedInTheTrainingData) {
  std::mt19937_64 rng(1);
  std::vector<wae::Sequence> train;
  for (Eigen::Index n : {40, 90, 60}) train.push_back(random_sequence(n, 9, rng));
  // Query 0 is frames 37..46 of sequence 1 (37 is on no grid of stride 2, 3 or 4); query 1 is a
  // clip of none; query 2 is the last clip of sequence 2 (frames 50..59).
  const std::vector<wae::Frames> queries = {train[1].frames.middleRows(37, 10), random_sequence(10, 9, rng).frames,
                                            train[2].frames.middleRows(50, 10)};
  for (int stride : {1, 2, 3, 4}) {
    const std::vector<wae::NearestClip> best = wae::nearest_clips(queries, train, stride);
    ASSERT_EQ(best.size(), 3u);
    EXPECT_EQ(best[2].error, 0.0) << "stride " << stride;
    EXPECT_EQ(best[2].start, 50) << "stride " << stride;
    EXPECT_EQ(best[0].error, 0.0) << "stride " << stride;
    EXPECT_EQ(best[0].sequence, 1) << "stride " << stride;
    EXPECT_EQ(best[0].start, 37) << "stride " << stride;
    // The noise query's best clip is the exhaustive minimum (stride 1), and a real clip's distance.
    double brute = 1e300;
    for (size_t i = 0; i < train.size(); ++i)
      for (Eigen::Index s = 0; s + 10 <= train[i].frames.rows(); ++s)
        brute = std::min(brute, wae::joint_distance(queries[1], train[i].frames.middleRows(s, 10)));
    const wae::NearestClip& b = best[1];
    EXPECT_DOUBLE_EQ(b.error,
                     wae::joint_distance(queries[1], train[size_t(b.sequence)].frames.middleRows(b.start, 10)));
    if (stride == 1) {
      EXPECT_DOUBLE_EQ(b.error, brute);
    }
    EXPECT_GE(b.error, brute);
  }
}

TEST(NearestClip, PassesOverShortSequencesAndRefusesBadInput) {
  std::mt19937_64 rng(2);
  std::vector<wae::Sequence> train = {random_sequence(5, 6, rng), random_sequence(30, 6, rng)};
  const std::vector<wae::Frames> query = {train[1].frames.middleRows(12, 8)};
  const wae::NearestClip best = wae::nearest_clips(query, train, 3).at(0);
  EXPECT_EQ(best.sequence, 1);
  EXPECT_EQ(best.start, 12);
  expect_error([&] { wae::nearest_clips(query, {train[0]}); }, "no sequence has the queries' 8 frames");
  std::vector<wae::Sequence> wide = {random_sequence(30, 9, rng)};
  expect_error([&] { wae::nearest_clips(query, wide); }, {"S1/walking", "9 dims", "the queries 6"});
  expect_error([&] { wae::nearest_clips(query, train, 0); }, "stride 0");
  expect_error([&] { wae::nearest_clips({}, train); }, "no query");
}

}  // namespace
