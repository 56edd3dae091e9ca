// The bandwidth probe's own checks: its arguments, and that it reads what it says it reads (the
// probe compares its sum with the array's contents and throws when they differ).
#include "nn/read_bandwidth.hpp"

#include <cmath>
#include <stdexcept>

#include <gtest/gtest.h>

TEST(ReadBandwidth, ReadsEveryEntryOnOneThreadAndTwo) {
  // An odd size: each thread's share ends in a part shorter than a vector stride.
  for (int threads : {1, 2}) {
    const nn::ReadBandwidth r = nn::measure_read_bandwidth(threads, 1 << 20 | 12, 0.01, 1);
    EXPECT_EQ(r.threads, threads);
    EXPECT_EQ(r.bytes, std::size_t(1 << 20 | 12));
    EXPECT_TRUE(std::isfinite(r.gbps));
    EXPECT_GT(r.gbps, 0);
  }
}

TEST(ReadBandwidth, RejectsNoThreadsAndTinyArrays) {
  EXPECT_THROW(nn::measure_read_bandwidth(0, 1 << 20), std::invalid_argument);
  EXPECT_THROW(nn::measure_read_bandwidth(1, 100), std::invalid_argument);
}
