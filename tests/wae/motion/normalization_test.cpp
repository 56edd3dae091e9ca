// Martinez et al.'s preprocessing: statistics by hand on tiny sequences, the 50 → 25 Hz even frames,
// normalize/unnormalize, the JSON form, and on the real data the 54 used dims of docs/data.md §2.
#include "wae/motion/normalization.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <nlohmann/json.hpp>
#include <random>

#include "tests/expect_error.hpp"

namespace {

wae::Sequence seq(const wae::Frames& f, int index = 1) { return {1, "walking", index, "mem", f}; }

// Two sequences, 4 values a frame: dim 0 varies, dim 1 is constant, dim 2 varies by 5e-5 (below
// the 1e-4 threshold), dim 3 varies by 2e-4 (above it).
std::vector<wae::Sequence> tiny() {
  wae::Frames a(2, 4), b(3, 4);
  a << 1, 7, 5e-5, 2e-4,  //
      2, 7, -5e-5, -2e-4;
  b << 3, 7, 5e-5, 2e-4,   //
      4, 7, -5e-5, -2e-4,  //
      5, 7, 0, 0;
  return {seq(a, 1), seq(b, 2)};
}

TEST(Normalization, FitsMeanAndPopulationStdOverAllFrames) {
  const auto stats = wae::Normalization::fit(tiny());
  ASSERT_EQ(stats.values(), 4);
  // dim 0 over the five frames 1..5: mean 3, population variance (4+1+0+1+4)/5 = 2.
  EXPECT_DOUBLE_EQ(stats.mean(0), 3.0);
  EXPECT_DOUBLE_EQ(stats.std(0), std::sqrt(2.0));
  EXPECT_DOUBLE_EQ(stats.mean(1), 7.0);
  EXPECT_EQ(stats.std(1), 1.0);            // ignored: std set to 1
  EXPECT_NEAR(stats.mean(2), 0.0, 1e-20);  // std 5e-5·√0.8 < 1e-4
  EXPECT_EQ(stats.std(2), 1.0);
  // dim 3: values ±2e-4 (×2) and 0, mean 0, variance 4·(2e-4)²/5.
  EXPECT_NEAR(stats.std(3), 2e-4 * std::sqrt(0.8), 1e-18);
  EXPECT_EQ(stats.used, (std::vector<int>{0, 3}));
  EXPECT_EQ(stats.ignored, (std::vector<int>{1, 2}));
  EXPECT_EQ(stats.dims(), 2);
}

TEST(Normalization, DownsampleKeepsEvenFrames) {
  wae::Frames f(5, 2);
  f << 0, 10, 1, 11, 2, 12, 3, 13, 4, 14;
  const wae::Frames d = wae::downsample(f);
  ASSERT_EQ(d.rows(), 3);
  EXPECT_EQ(d(0, 1), 10);
  EXPECT_EQ(d(1, 0), 2);
  EXPECT_EQ(d(2, 0), 4);
  EXPECT_EQ(wae::downsample(f.topRows(4)).rows(), 2);
  EXPECT_EQ(wae::downsample(f.topRows(1)).rows(), 1);
}

TEST(Normalization, NormalizeThenUnnormalize) {
  const auto stats = wae::Normalization::fit(tiny());
  const wae::Frames raw = tiny()[1].frames;
  const wae::Frames x = stats.normalize(raw);
  ASSERT_EQ(x.cols(), 2);
  EXPECT_DOUBLE_EQ(x(0, 0), (3 - 3) / std::sqrt(2.0));
  EXPECT_DOUBLE_EQ(x(1, 0), (4 - 3) / std::sqrt(2.0));
  EXPECT_DOUBLE_EQ(x(1, 1), -2e-4 / stats.std(3));
  const wae::Frames back = stats.unnormalize(x);
  ASSERT_EQ(back.cols(), 4);
  for (int t = 0; t < 3; ++t) {
    EXPECT_NEAR(back(t, 0), raw(t, 0), 1e-14);
    EXPECT_NEAR(back(t, 3), raw(t, 3), 1e-18);
    EXPECT_EQ(back(t, 1), stats.mean(1));  // ignored dims come back as their mean
    EXPECT_EQ(back(t, 2), stats.mean(2));
  }
  expect_error([&] { stats.normalize(x); }, "frames have 2 values, the statistics 4");
  expect_error([&] { stats.unnormalize(raw); }, "frames have 4 dims, the statistics use 2");
}

TEST(Normalization, PreprocessDownsamplesThenNormalizes) {
  const auto stats = wae::Normalization::fit(tiny());
  const auto pre = wae::preprocess(tiny(), stats);
  ASSERT_EQ(pre.size(), 2u);
  EXPECT_EQ(pre[1].index, 2);
  ASSERT_EQ(pre[1].frames.rows(), 2);  // frames 0 and 2 of three
  EXPECT_DOUBLE_EQ(pre[1].frames(1, 0), (5 - 3) / std::sqrt(2.0));
}

TEST(Normalization, FitErrors) {
  expect_error([] { wae::Normalization::fit({}); }, "no frames");
  auto two = tiny();
  two[1].frames = wae::Frames::Zero(2, 5);
  expect_error([&] { wae::Normalization::fit(two); }, "has 5 values a frame");
}

TEST(Normalization, JsonRoundTripIsExact) {
  std::mt19937_64 rng(3);
  std::normal_distribution<double> n(0.0, 1.0);
  wae::Frames f(20, 6);
  for (int i = 0; i < f.size(); ++i) f.data()[i] = n(rng) / 3.0;
  f.col(4).setConstant(0.1);
  const auto stats = wae::Normalization::fit({seq(f)});
  const auto back = wae::Normalization::from_json(stats.to_json());
  EXPECT_EQ(back.mean, stats.mean);
  EXPECT_EQ(back.std, stats.std);
  EXPECT_EQ(back.used, stats.used);
  EXPECT_EQ(back.ignored, (std::vector<int>{4}));
}

TEST(Normalization, JsonErrorsNameTheField) {
  const auto good = nlohmann::json::parse(wae::Normalization::fit(tiny()).to_json());
  auto with = [&](const char* key, nlohmann::json value) {
    auto j = good;
    j[key] = std::move(value);
    return j.dump();
  };
  expect_error([] { wae::Normalization::from_json("{"); }, "does not parse");
  // nlohmann reports a number beyond double's range as out_of_range, not as a parse_error (found by fuzzing)
  expect_error([] { wae::Normalization::from_json(R"({"mean": [1e400]})"); }, "does not parse");
  expect_error([] { wae::Normalization::from_json("[1]"); }, "expected an object");
  auto missing = good;
  missing.erase("std");
  expect_error([&] { wae::Normalization::from_json(missing.dump()); }, "'std' is missing");
  expect_error([&] { wae::Normalization::from_json(with("mean", "x")); }, "'mean' is not a list of numbers");
  // an index beyond int's range (found by fuzzing: nlohmann's cast to int was undefined behaviour)
  expect_error(
      [&] {
        wae::Normalization::from_json(with("used", {0, 7.3e22}));
      },
      "used[1] = 7.3e+22 is not a dimension index");
  expect_error([&] { wae::Normalization::from_json(with("ignored", {-1})); },
               "ignored[0] = -1 is not a dimension index");
  expect_error([&] { wae::Normalization::from_json(with("mean", {1, 2, 3})); }, "sizes disagree");
  expect_error([&] { wae::Normalization::from_json(with("std", {1, 1, 0, 1})); }, "std[2] = 0");
  expect_error([&] { wae::Normalization::from_json(with("used", {3, 0})); }, "'used' must be ascending");
  expect_error([&] { wae::Normalization::from_json(with("used", {0, 4})); }, "entry 1 is 4");
  expect_error([&] { wae::Normalization::from_json(with("used", {0, 1})); }, "dim 1 appears 2 times");
  expect_error([&] { wae::Normalization::from_json(with("std", {1.5, 2, 1, 3})); }, "ignored dim 1 has std 2");
}

// Martinez et al.'s training subjects, every action of this copy: exactly docs/data.md §2's 54 dims.
TEST(NormalizationReal, TrainingSetUsesTheFiftyFourDims) {
  const char* dir = std::getenv("H36M_DIR");
  if (dir == nullptr) GTEST_SKIP() << "H36M_DIR is not set";
  std::vector<std::string> missing;
  const auto train = wae::load_h36m(dir, {1, 6, 7, 8, 9}, {"walking", "waiting", "walkingdog"}, &missing);
  ASSERT_EQ(train.size(), 28u);
  EXPECT_EQ(missing, (std::vector<std::string>{"S7/waiting"}));  // not in this copy (data README)
  const auto stats = wae::Normalization::fit(train);
  std::vector<int> expected;
  for (auto [lo, hi] : std::vector<std::pair<int, int>>{
           {0, 9}, {12, 15}, {21, 24}, {27, 30}, {36, 47}, {51, 57}, {60, 62}, {75, 81}, {84, 86}}) {
    for (int d = lo; d <= hi; ++d) expected.push_back(d);
  }
  ASSERT_EQ(expected.size(), 54u);
  EXPECT_EQ(stats.used, expected);
  EXPECT_EQ(stats.dims(), 54);
  // The ignored dims are 0.0 in every frame: mean 0, and unnormalize gives them back exactly.
  for (int d : stats.ignored) EXPECT_EQ(stats.mean(d), 0.0) << "dim " << d;
  // Over the 50 Hz training frames the normalized dims have mean 0 and population std 1.
  Eigen::RowVectorXd sum = Eigen::RowVectorXd::Zero(54), sq = Eigen::RowVectorXd::Zero(54);
  Eigen::Index n = 0;
  for (const auto& s : train) {
    const wae::Frames x = stats.normalize(s.frames);
    sum += x.colwise().sum();
    sq += x.array().square().matrix().colwise().sum();
    n += x.rows();
    EXPECT_LT((stats.unnormalize(x) - s.frames).cwiseAbs().maxCoeff(), 1e-12) << wae::sequence_name(s);
  }
  EXPECT_LT((sum / n).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_LT(((sq / n).array() - 1.0).abs().maxCoeff(), 1e-12);
  // 25 Hz: ⌈N/2⌉ frames, the even ones.
  const auto pre = wae::preprocess(train, stats);
  EXPECT_EQ(pre[0].frames.rows(), (train[0].frames.rows() + 1) / 2);
  EXPECT_EQ(pre[0].frames.row(3), stats.normalize(train[0].frames.row(6)));
}

}  // namespace
