// Splits and training clips: which sequences hold clips, uniform seeded draws, the time-major
// reversed batch layout, shape errors; and the whole pipeline on the real data.
#include "wae/motion/clips.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <map>

#include "tests/expect_error.hpp"

namespace {

// Sequence `id` of n frames, D = 3: value (t, d) = 100·id + t + d/10, so every entry names itself.
wae::Sequence numbered(int id, int n) {
  wae::Frames f(n, 3);
  for (int t = 0; t < n; ++t) {
    for (int d = 0; d < 3; ++d) f(t, d) = 100.0 * id + t + d / 10.0;
  }
  return {1, "walking", id, "mem", f};
}

TEST(Split, MartinezAndChecks) {
  const wae::Split m = wae::martinez_split();
  EXPECT_EQ(m.train, (std::vector<int>{1, 6, 7, 8, 9}));
  EXPECT_TRUE(m.validation.empty());
  EXPECT_EQ(m.test, (std::vector<int>{5}));
  EXPECT_NO_THROW(wae::check_split(m));
  expect_error([] { wae::check_split({{}, {1}, {5}}); }, "no subject");
  expect_error([] { wae::check_split({{1, 6}, {6}, {5}}); }, "S6 is in train and in validation");
  expect_error([] { wae::check_split({{1, 1}, {}, {5}}); }, "S1 is in train and in train");
}

TEST(ClipSampler, KeepsLongEnoughSequencesAndReportsTheOthers) {
  const wae::ClipSampler s({numbered(1, 10), numbered(2, 3), numbered(3, 4)}, 4, 1);
  ASSERT_EQ(s.sequences().size(), 2u);
  EXPECT_EQ(s.sequences()[1].index, 3);
  ASSERT_EQ(s.too_short().size(), 1u);
  EXPECT_EQ(s.too_short()[0], "S1/walking_2: 3 frames, fewer than T = 4");
  EXPECT_EQ(s.clip_count(), 7 + 1);  // starts 0..6 of the first, 0 of the exactly-T one
  EXPECT_EQ(s.dims(), 3);
  EXPECT_EQ(s.frames(), 4);
  expect_error([] { wae::ClipSampler({numbered(1, 3)}, 4); }, "none of the 1 sequences has T = 4 frames");
  expect_error([] { wae::ClipSampler({}, 4); }, "no sequences");
  expect_error([] { wae::ClipSampler({numbered(1, 5)}, 0); }, "clips of 0 frames");
  auto wide = numbered(2, 5);
  wide.frames = wae::Frames::Zero(5, 4);
  expect_error([&] { wae::ClipSampler({numbered(1, 5), wide}, 4); }, "S1/walking_2 has 4 dims");
}

TEST(ClipSampler, DrawsEveryStartUniformlyAndReproducibly) {
  wae::ClipSampler s({numbered(1, 8), numbered(2, 5)}, 4, 42);  // 5 + 2 = 7 starts
  std::map<std::pair<int, int>, int> count;
  const int n = 70000;
  std::vector<wae::Clip> first;
  for (int i = 0; i < n; ++i) {
    const wae::Clip c = s.draw();
    ASSERT_GE(c.start, 0);
    ASSERT_LE(c.start + 4, s.sequences()[static_cast<std::size_t>(c.sequence)].frames.rows());
    ++count[{c.sequence, c.start}];
    if (i < 20) first.push_back(c);
  }
  ASSERT_EQ(count.size(), 7u);
  // Each start has probability 1/7: its count is binomial(n, 1/7), sd = √(n·(1/7)·(6/7)) ≈ 92.6.
  const double expect = n / 7.0, sd = std::sqrt(n * (1.0 / 7) * (6.0 / 7));
  for (const auto& [clip, k] : count) EXPECT_LT(std::abs(k - expect), 5 * sd) << clip.first << "," << clip.second;
  // The same seed gives the same clips; another seed others.
  wae::ClipSampler again({numbered(1, 8), numbered(2, 5)}, 4, 42), other({numbered(1, 8), numbered(2, 5)}, 4, 43);
  int same = 0, differ = 0;
  for (const wae::Clip& c : first) {
    const wae::Clip a = again.draw(), o = other.draw();
    same += a.sequence == c.sequence && a.start == c.start;
    differ += o.sequence != c.sequence || o.start != c.start;
  }
  EXPECT_EQ(same, 20);
  EXPECT_GT(differ, 0);
}

TEST(ClipSampler, GridEnumeratesStartsByStride) {
  const wae::ClipSampler s({numbered(1, 10), numbered(2, 5)}, 4);
  const auto g = s.grid(3);  // starts 0, 3, 6 of the first, 0 of the second
  ASSERT_EQ(g.size(), 4u);
  EXPECT_EQ(g[2].start, 6);
  EXPECT_EQ(g[3].sequence, 1);
  EXPECT_EQ(s.grid(1).size(), static_cast<std::size_t>(s.clip_count()));
  expect_error([&] { s.grid(0); }, "stride 0");
}

TEST(ClipSampler, FillsTimeMajorWithTheReversedTarget) {
  const wae::ClipSampler s({numbered(1, 10), numbered(2, 6)}, 4);
  const std::vector<wae::Clip> clips = {{0, 5}, {1, 0}, {0, 2}};
  const Eigen::Index T = 4, B = 3;
  ad::Tensor<float> x(T * B, 3), y(T * B, 3);
  s.fill(clips, x, y);
  const int id[] = {1, 2, 1};
  for (Eigen::Index t = 0; t < T; ++t) {
    for (Eigen::Index b = 0; b < B; ++b) {
      const int start = clips[static_cast<std::size_t>(b)].start;
      for (int d = 0; d < 3; ++d) {
        EXPECT_EQ(x(t * B + b, d), static_cast<float>(100.0 * id[b] + start + t + d / 10.0)) << t << "," << b;
        EXPECT_EQ(y(t * B + b, d), static_cast<float>(100.0 * id[b] + start + (T - 1 - t) + d / 10.0)) << t << "," << b;
      }
    }
  }
  // The drawing overload fills B = rows / T clips and says which.
  wae::ClipSampler r({numbered(1, 10), numbered(2, 6)}, 4, 9);
  ad::Tensor<float> x2(T * 2, 3), y2(T * 2, 3);
  const auto drawn = r.fill(x2, y2);
  ASSERT_EQ(drawn.size(), 2u);
  EXPECT_EQ(x2.row(2 * 3 + 1), s.frames_of(drawn[1]).row(3).cast<float>());
  EXPECT_EQ(y2.row(0), s.frames_of(drawn[0]).row(3).cast<float>());

  ad::Tensor<float> bad(T * B + 1, 3), wrong_d(T * B, 2);
  expect_error([&] { s.fill(clips, bad, y); }, "must both be [T·B, D] = [12, 3]");
  expect_error([&] { s.fill(clips, x, wrong_d); }, "targets [12, 2]");
  expect_error([&] { r.fill(bad, y); }, "must have T·B rows");
  ad::Tensor<float> x1(T, 3), y1(T, 3);
  expect_error([&] { s.fill({{0, 7}}, x1, y1); }, "start 7");
  expect_error([&] { s.fill({{2, 0}}, x1, y1); }, "sequence 2");
}

TEST(ClipSampler, PlaysAClipAtAnotherSpeed) {
  // One sequence of 20 frames whose value at (t, d) is 100 + t + d/10: linear in time, so
  // interpolated frames are known exactly.
  const wae::ClipSampler s({numbered(1, 20)}, 4, 1);
  EXPECT_TRUE(s.frames_at_speed({0, 3}, 1.0) == s.frames_of({0, 3}));
  auto expect_times = [](const wae::Frames& f, std::vector<double> times) {
    ASSERT_EQ(f.rows(), static_cast<Eigen::Index>(times.size()));
    for (std::size_t t = 0; t < times.size(); ++t) {
      for (int d = 0; d < 3; ++d) EXPECT_NEAR(f(long(t), d), 100 + times[t] + d / 10.0, 1e-12) << t << " " << d;
    }
  };
  expect_times(s.frames_at_speed({0, 2}, 1.5), {2, 3.5, 5, 6.5});
  expect_times(s.frames_at_speed({0, 2}, 0.8), {2, 2.8, 3.6, 4.4});
  expect_times(s.frames_at_speed({0, 15}, 2.0), {13, 15, 17, 19});             // would pass the end: earlier
  expect_times(s.frames_at_speed({0, 0}, 10.0), {0, 19.0 / 3, 38.0 / 3, 19});  // the fastest that fits
  expect_error([&] { s.frames_at_speed({0, 0}, 0.0); }, "speed 0");
  // fill plays each clip at its own speed.
  ad::Tensor<float> x(4 * 2, 3), y(4 * 2, 3);
  s.fill({{0, 2}, {0, 2}}, x, y, {1.0, 1.5});
  EXPECT_FLOAT_EQ(x(2 * 2 + 0, 0), 104.0f);  // frame 2 of clip 0: time 4
  EXPECT_FLOAT_EQ(x(2 * 2 + 1, 0), 105.0f);  // frame 2 of clip 1: time 5
  EXPECT_FLOAT_EQ(y(0 * 2 + 1, 0), 106.5f);  // the target is the played clip reversed
  expect_error([&] { s.fill({{0, 2}, {0, 2}}, x, y, {1.0}); }, "1 speeds for 2 clips");
}

// The pipeline on the real data: Martinez's split, statistics, 25 Hz normalized sequences, a batch.
TEST(ClipsReal, LoadsTheSplitAndFillsABatch) {
  const char* dir = std::getenv("H36M_DIR");
  if (dir == nullptr) GTEST_SKIP() << "H36M_DIR is not set";
  const wae::MotionData data = wae::load_motion_data(dir, wae::martinez_split(), {"walking", "waiting", "walkingdog"});
  EXPECT_EQ(data.missing, (std::vector<std::string>{"S7/waiting", "S5/waiting"}));
  EXPECT_EQ(data.train.size(), 28u);
  EXPECT_TRUE(data.validation.empty());
  ASSERT_EQ(data.test.size(), 4u);
  EXPECT_EQ(data.stats.dims(), 54);
  // The statistics are those of the raw 50 Hz training frames, not of the 25 Hz ones.
  std::vector<std::string> ignore;
  const auto raw = wae::load_h36m(dir, {1, 6, 7, 8, 9}, {"walking", "waiting", "walkingdog"}, &ignore);
  const auto at50 = wae::Normalization::fit(raw);
  EXPECT_EQ(data.stats.mean, at50.mean);
  EXPECT_EQ(data.stats.std, at50.std);
  auto at25 = raw;  // the 25 Hz frames give other statistics, so the check above can tell
  for (auto& s : at25) s.frames = wae::downsample(s.frames);
  EXPECT_GT((wae::Normalization::fit(at25).mean - at50.mean).cwiseAbs().maxCoeff(), 1e-6);
  EXPECT_EQ(wae::sequence_name(data.test[1]), "S5/walking_2");
  EXPECT_EQ(data.test[1].frames.rows(), 1261);  // ⌈2521 / 2⌉
  EXPECT_EQ(data.test[1].frames.cols(), 54);

  wae::ClipSampler sampler(data.train, 50, 7);
  EXPECT_TRUE(sampler.too_short().empty());
  ad::Tensor<float> x(50 * 8, 54), y(50 * 8, 54);
  const auto clips = sampler.fill(x, y);
  for (std::size_t b = 0; b < clips.size(); ++b) {
    const wae::Frames f = sampler.frames_of(clips[b]);
    const auto row0 = static_cast<Eigen::Index>(b);
    EXPECT_EQ(x.row(row0), f.row(0).cast<float>());
    EXPECT_EQ(y.row(row0), f.row(49).cast<float>());
    EXPECT_EQ(x.row(49 * 8 + row0), y.row(row0));
  }
  EXPECT_TRUE(x.allFinite());
  // Normalized data: within a few std of 0.
  EXPECT_LT(x.cwiseAbs().maxCoeff(), 20.0f);
}

TEST(ClipsReal, MirrorAddsTheTrainingSequencesMirrorImages) {
  const char* dir = std::getenv("H36M_DIR");
  if (dir == nullptr) GTEST_SKIP() << "H36M_DIR is not set";
  const wae::Split split{{1}, {6}, {5}};
  const wae::MotionData plain = wae::load_motion_data(dir, split, {"walking"});
  const wae::MotionData both = wae::load_motion_data(dir, split, {"walking"}, true);
  ASSERT_EQ(both.train.size(), 2 * plain.train.size());
  EXPECT_EQ(wae::sequence_name(both.train[2]), "S1/walking_1 mirrored");
  EXPECT_EQ(both.validation.size(), plain.validation.size());  // held-out parts are never mirrored
  EXPECT_FALSE(both.validation[0].mirrored || both.test[0].mirrored);
  // The statistics are fitted on both: the mean root x-translation of a motion and its mirror is 0.
  EXPECT_NEAR(both.stats.mean(0), 0.0, 1e-12);
  EXPECT_GT(std::abs(plain.stats.mean(0)), 1e-6);
}

// A trained model's reader: the parts asked for, normalized with the statistics it is given.
TEST(ClipsReal, TrainedStatisticsNormalizeThePartsAskedFor) {
  const char* dir = std::getenv("H36M_DIR");
  if (dir == nullptr) GTEST_SKIP() << "H36M_DIR is not set";
  const wae::Split split{{1}, {6}, {5}};
  const wae::Normalization other = wae::load_motion_data(dir, {{7}, {}, {}}, {"walking"}).stats;
  std::vector<std::string> ignore;
  const auto s5 = wae::preprocess(wae::load_h36m(dir, {5}, {"walking"}, &ignore), other);
  const wae::MotionData test = wae::load_motion_data(dir, split, {"walking"}, other, wae::DataParts::test);
  ASSERT_EQ(test.test.size(), 2u);
  EXPECT_EQ(test.test[1].frames, s5[1].frames);  // S7's statistics, not refitted on S1
  EXPECT_EQ(test.stats.mean, other.mean);
  EXPECT_TRUE(test.train.empty() && test.validation.empty());
  const wae::MotionData both =
      wae::load_motion_data(dir, split, {"walking"}, other, wae::DataParts::test_and_training, true);
  EXPECT_EQ(both.test.size(), 2u);
  ASSERT_EQ(both.train.size(), 4u);  // S1's two and their mirror images
  EXPECT_EQ(wae::sequence_name(both.train[2]), "S1/walking_1 mirrored");
  // S5 has no waiting: the training part alone does without it, the test part cannot.
  const wae::MotionData waiting = wae::load_motion_data(dir, split, {"waiting"}, other, wae::DataParts::training);
  EXPECT_EQ(waiting.missing, std::vector<std::string>{"S5/waiting"});
  EXPECT_TRUE(waiting.test.empty());
  EXPECT_EQ(waiting.train.size(), 2u);
  expect_error([&] { wae::load_motion_data(dir, split, {"waiting"}, other, wae::DataParts::test); },
               "no H3.6M file for the subjects and actions requested");
}

}  // namespace
