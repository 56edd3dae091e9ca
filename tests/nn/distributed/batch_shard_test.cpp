// How a batch is split over the ranks, and the one-process communicator, which changes nothing.

#include <gtest/gtest.h>

#include <stdexcept>

#include "nn/distributed/batch_shard.hpp"
#include "nn/distributed/communicator.hpp"

namespace {

TEST(BatchShard, PartsAreContiguousInRankOrderAndAsEqualAsCanBe) {
  for (int ranks = 1; ranks <= 7; ++ranks) {
    ad::Index next = 0;
    for (int r = 0; r < ranks; ++r) {
      const nn::BatchShard s = nn::BatchShard::of(7, r, ranks);
      EXPECT_EQ(s.begin, next) << r << " of " << ranks;
      EXPECT_EQ(s.total, 7);
      EXPECT_TRUE(s.count == 7 / ranks || s.count == 7 / ranks + 1);
      EXPECT_EQ(s.count == 7 / ranks + 1, r < 7 % ranks) << "the first total mod N ranks hold one clip more";
      next += s.count;
    }
    EXPECT_EQ(next, 7);
  }
  EXPECT_TRUE(nn::BatchShard::of(7, 0, 1).whole());
  EXPECT_TRUE(nn::BatchShard{}.whole());
  EXPECT_EQ(nn::BatchShard::counts(7, 3), (std::vector<ad::Index>{3, 2, 2}));
}

TEST(BatchShard, RowsOfATimeMajorTensorAreEachFramesRowsOfTheShard) {
  ad::Tensor<float> all(3 * 5, 2);  // 3 frames of 5 clips; entry (t·5 + b, c) = 100t + 10b + c
  for (ad::Index t = 0; t < 3; ++t)
    for (ad::Index b = 0; b < 5; ++b)
      for (ad::Index c = 0; c < 2; ++c) all(t * 5 + b, c) = float(100 * t + 10 * b + c);
  const nn::BatchShard s = nn::BatchShard::of(5, 1, 2);  // clips 3 and 4
  const ad::Tensor<float> mine = s.rows_of(all);
  ASSERT_EQ(mine.rows(), 3 * 2);
  for (ad::Index t = 0; t < 3; ++t)
    for (ad::Index j = 0; j < 2; ++j) EXPECT_EQ(mine(t * 2 + j, 1), float(100 * t + 10 * (3 + j) + 1));
  EXPECT_EQ(nn::BatchShard{}.rows_of(all), all);
}

TEST(BatchShard, RefusesMoreRanksThanClipsAndRowsNotWholeFrames) {
  try {
    nn::BatchShard::of(2, 0, 3);
    FAIL() << "a 2-clip batch was split over 3 ranks";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("a batch of 2 clips cannot be split over 3 processes"), std::string::npos)
        << e.what();
  }
  EXPECT_THROW(nn::BatchShard::of(4, 2, 2), std::invalid_argument);
  EXPECT_THROW(nn::BatchShard::of(5, 0, 2).rows_of(ad::Tensor<float>(7, 1)), std::invalid_argument);
}

TEST(Communicator, OneProcessChangesNothing) {
  nn::Communicator& one = nn::Communicator::single();
  EXPECT_EQ(one.rank(), 0);
  EXPECT_EQ(one.size(), 1);
  EXPECT_EQ(one.name(), "");
  float values[3] = {1, 2, 3};
  one.sum(values, 3);
  EXPECT_EQ(values[2], 3.0f);
  float all[2] = {0, 0};
  one.gather(values, all, {2});
  EXPECT_EQ(all[1], 2.0f);
  EXPECT_THROW(one.gather(values, all, {1, 1}), std::invalid_argument);
  EXPECT_TRUE(one.any(true));
  EXPECT_FALSE(one.any(false));
  EXPECT_TRUE(one.differing_from_root(42).empty());
  EXPECT_EQ(one.take_seconds(), 0.0);
}

}  // namespace
