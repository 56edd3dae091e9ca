// Operations along time on a time-major batch (nn/sequence.hpp), by hand: which rows are
// differenced and averaged is the whole of what they do.

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

#include "nn/sequence.hpp"

namespace {

// 3 frames of 2 sequences, 1 channel: sequence 0 is 1, 4, 9; sequence 1 is 2, 2, 5.
ad::Tensor<double> clips() {
  ad::Tensor<double> x(6, 1);
  x << 1, 2, 4, 2, 9, 5;
  return x;
}

TEST(Sequence, TimeDifferencesTakeEachSequencesOwnFrames) {
  ad::Tape<double> tape;
  const ad::Tensor<double> first = nn::time_differences(tape.constant(clips()), 2, 1).value();
  ASSERT_EQ(first.rows(), 4);
  EXPECT_EQ(first(0, 0), 3);  // 4 − 1
  EXPECT_EQ(first(1, 0), 0);  // 2 − 2
  EXPECT_EQ(first(2, 0), 5);  // 9 − 4
  EXPECT_EQ(first(3, 0), 3);  // 5 − 2
  const ad::Tensor<double> second = nn::time_differences(tape.constant(clips()), 2, 2).value();
  ASSERT_EQ(second.rows(), 2);
  EXPECT_EQ(second(0, 0), 2);
  EXPECT_EQ(second(1, 0), 3);
  EXPECT_EQ(nn::time_differences(tape.constant(clips()), 2, 0).value(), clips());
  EXPECT_THROW(nn::time_differences(tape.constant(clips()), 2, 3), std::invalid_argument);  // 3 frames
  EXPECT_THROW(nn::time_differences(tape.constant(clips()), 4, 1), std::invalid_argument);  // not whole frames
}

TEST(Sequence, MeanOverTimeAveragesEachSequence) {
  ad::Tape<double> tape;
  const ad::Tensor<double> mean = nn::mean_over_time(tape.constant(clips()), 2).value();
  ASSERT_EQ(mean.rows(), 2);
  EXPECT_DOUBLE_EQ(mean(0, 0), 14.0 / 3);
  EXPECT_DOUBLE_EQ(mean(1, 0), 3.0);
  EXPECT_THROW(nn::mean_over_time(tape.constant(clips()), 4), std::invalid_argument);
  EXPECT_THROW(nn::mean_over_time(tape.constant(clips()), 0), std::invalid_argument);
}

// Sequence 0 (1, 4, 9) has mean 14/3 and variance (11² + 2² + 13²)/27 = 294/27; sequence 1
// (2, 2, 5) mean 3 and variance 6/3 = 2. A channel held still gives √ε, not 0 or NaN.
TEST(Sequence, StdOverTimeIsEachSequencesOwnSpread) {
  ad::Tape<double> tape;
  const ad::Tensor<double> spread = nn::std_over_time(tape.constant(clips()), 2, 1e-6).value();
  ASSERT_EQ(spread.rows(), 2);
  EXPECT_NEAR(spread(0, 0), std::sqrt(294.0 / 27 + 1e-6), 1e-14);
  EXPECT_NEAR(spread(1, 0), std::sqrt(2.0 + 1e-6), 1e-14);
  EXPECT_DOUBLE_EQ(nn::std_over_time(tape.constant(ad::Tensor<double>::Ones(6, 1)), 2, 1e-6).value()(1, 0), 1e-3);
  EXPECT_THROW(nn::std_over_time(tape.constant(clips()), 2, 0.0), std::invalid_argument);
}

// 2 frames of 3 sequences, 2 channels: entry (t·3 + b, c) = 100·b + 10·t + c, so each number says
// where it must land: row b, column t·2 + c.
TEST(Sequence, SequencesAsRowsAndBack) {
  ad::Tensor<double> x(6, 2);
  for (int t = 0; t < 2; ++t)
    for (int b = 0; b < 3; ++b)
      for (int c = 0; c < 2; ++c) x(t * 3 + b, c) = 100 * b + 10 * t + c;
  ad::Tape<double> tape;
  const ad::Var<double> rows = nn::sequences_as_rows(tape.constant(x), 3);
  ASSERT_EQ(rows.rows(), 3);
  ASSERT_EQ(rows.cols(), 4);
  for (int b = 0; b < 3; ++b)
    for (int t = 0; t < 2; ++t)
      for (int c = 0; c < 2; ++c) EXPECT_EQ(rows.value()(b, t * 2 + c), 100 * b + 10 * t + c);
  EXPECT_EQ(nn::rows_as_sequences(rows, 2).value(), x);
  EXPECT_THROW(nn::sequences_as_rows(tape.constant(x), 4), std::invalid_argument);
  EXPECT_THROW(nn::rows_as_sequences(rows, 3), std::invalid_argument);
}

}  // namespace
