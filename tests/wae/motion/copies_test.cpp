// Sequences that copy a held-out one are left out of training and validation, and said so.
#include "wae/motion/copies.hpp"

#include <gtest/gtest.h>

#include <cstdlib>

#include "wae/motion/clips.hpp"

namespace {

wae::Sequence sequence(int subject, int index, int n, double offset) {
  wae::Frames f(n, 3);
  for (int t = 0; t < n; ++t)
    for (int d = 0; d < 3; ++d) f(t, d) = offset + t + d / 10.0;
  return {subject, "smoking", index, "mem", f};
}

TEST(DropCopies, RemovesExactCopiesOnlyAndNamesThem) {
  std::vector<wae::Sequence> train = {sequence(8, 1, 5, 0), sequence(8, 2, 5, 1), sequence(1, 1, 4, 0),
                                      sequence(1, 2, 5, 0)};
  train[3].frames(4, 2) += 1e-12;  // one value apart: not a copy
  const std::vector<wae::Sequence> test = {sequence(5, 1, 5, 0), sequence(5, 2, 6, 1)};
  const std::vector<std::string> dropped = wae::drop_copies(train, test);
  ASSERT_EQ(dropped.size(), 1u);
  EXPECT_EQ(dropped[0], "S8/smoking_1 (the frames of S5/smoking_1)");
  ASSERT_EQ(train.size(), 3u);  // the rest, in order: another offset, another length, another value
  EXPECT_EQ(train[0].subject * 10 + train[0].index, 82);
  EXPECT_EQ(train[1].subject * 10 + train[1].index, 11);
  EXPECT_EQ(train[2].subject * 10 + train[2].index, 12);
  EXPECT_TRUE(wae::drop_copies(train, {}).empty());
  EXPECT_EQ(train.size(), 3u);
}

// The copy of the data this project is measured on: S8's smoking and S6's posing are S5's.
TEST(DropCopiesReal, TheLoaderLeavesOutS5sFilesUnderOtherSubjects) {
  const char* dir = std::getenv("H36M_DIR");
  if (dir == nullptr) GTEST_SKIP() << "H36M_DIR is not set";
  const wae::MotionData d = wae::load_motion_data(dir, {{1, 8}, {6}, {5}}, {"smoking", "posing"});
  EXPECT_EQ(d.dropped, (std::vector<std::string>{"training: S8/smoking_1 (the frames of S5/smoking_1)",
                                                 "training: S8/smoking_2 (the frames of S5/smoking_2)",
                                                 "validation: S6/posing_1 (the frames of S5/posing_1)",
                                                 "validation: S6/posing_2 (the frames of S5/posing_2)"}));
  for (const wae::Sequence& s : d.train) EXPECT_FALSE(s.subject == 8 && s.action == "smoking") << wae::sequence_name(s);
  for (const wae::Sequence& s : d.validation) EXPECT_NE(s.action, "posing") << wae::sequence_name(s);
  EXPECT_EQ(d.validation.size(), 2u);  // S6 smoking_1, smoking_2
  EXPECT_EQ(d.test.size(), 4u);
}

}  // namespace
