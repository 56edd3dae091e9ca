// The Euler-angle metric by hand on synthetic frames, numpy's randint reproducing Martinez et al.'s
// test starts, and on the real data the published zero-velocity errors of docs/data.md §5.
#include "wae/evaluation/euler_error.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <random>

#include "wae/motion/rotation.hpp"

#include "tests/expect_error.hpp"

namespace {

// F frames of 99 values: every triple a random rotation of up to ~1 rad, except dims listed as
// fixed, which stay 0 in every frame (as the 45 unused H3.6M dims).
wae::Frames random_frames(int F, std::uint64_t seed, const std::vector<int>& fixed = {}) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-0.6, 0.6);
  wae::Frames f(F, 99);
  for (int i = 0; i < f.size(); ++i) f.data()[i] = u(rng);
  for (int d : fixed) f.col(d).setZero();
  return f;
}

TEST(EulerError, ConvertsEveryJointTriple) {
  const wae::Frames x = random_frames(3, 1);
  const wae::Frames e = wae::expmap_frames_to_euler(x);
  EXPECT_EQ(e.leftCols(3), x.leftCols(3));  // translation copied
  // To rounding: expmap_to_euler is inline, compiled here at the tests' -O1 and in the library at
  // -O3, where GCC fuses a·b + c into one FMA (tests/CMakeLists.txt).
  for (int t = 0; t < 3; ++t) {
    for (int d = 3; d < 99; d += 3) {
      const Eigen::Vector3d want = wae::expmap_to_euler(x.row(t).segment<3>(d).transpose());
      EXPECT_LT((e.row(t).segment<3>(d) - want.transpose()).cwiseAbs().maxCoeff(), 1e-14)
          << "frame " << t << " dim " << d;
    }
  }
  EXPECT_EQ(wae::expmap_frames_to_euler(wae::Frames::Zero(2, 99)), wae::Frames::Zero(2, 99));
  expect_error([] { wae::expmap_frames_to_euler(wae::Frames::Zero(2, 54)); }, "54 values, expected 99");
}

TEST(EulerError, IsTheNormOverVaryingNonRootDims) {
  // Dims 9..11 (joint 2) never move in the ground truth: they must not count.
  const wae::Frames truth = random_frames(6, 2, {9, 10, 11});
  wae::Frames pred = random_frames(6, 3);
  const wae::Frames et = wae::expmap_frames_to_euler(truth), ep = wae::expmap_frames_to_euler(pred);
  const Eigen::VectorXd err = wae::euler_error(pred, truth);
  ASSERT_EQ(err.size(), 6);
  for (int t = 0; t < 6; ++t) {
    double sum = 0.0;
    for (int d = 6; d < 99; ++d) {
      if (d >= 9 && d <= 11) continue;
      sum += std::pow(ep(t, d) - et(t, d), 2);
    }
    EXPECT_NEAR(err(t), std::sqrt(sum), 1e-12) << "frame " << t;
  }
  std::vector<int> expect_dims;
  for (int d = 6; d < 99; ++d) {
    if (d < 9 || d > 11) expect_dims.push_back(d);
  }
  wae::Frames zeroed = et;
  zeroed.leftCols(6).setZero();
  EXPECT_EQ(wae::varying_dims(zeroed), expect_dims);
  // The root (translation and rotation, dims 0–5) is ignored altogether.
  pred.leftCols(6).setConstant(3.0);
  EXPECT_LT((wae::euler_error(pred, truth) - err).cwiseAbs().maxCoeff(), 1e-15);
  // Explicit dims: only joint 5 (dims 18..20).
  const Eigen::VectorXd one = wae::euler_error(pred, truth, {18, 19, 20});
  EXPECT_NEAR(one(4), (ep.row(4).segment<3>(18) - et.row(4).segment<3>(18)).norm(), 1e-15);
  EXPECT_EQ(wae::euler_error(truth, truth), Eigen::VectorXd::Zero(6));
  expect_error([&] { wae::euler_error(pred.topRows(5), truth); }, "prediction [5, 99] and ground truth [6, 99]");
  expect_error([&] { wae::euler_error(pred, truth, {3}); }, "dim 3 is not in [6, 99)");
}

TEST(EulerError, NumpyRandintReproducesMartinezStarts) {
  // The 25 Hz lengths of S5's sub-sequences 1 and 2 (the data README: ⌈3000/2⌉, ⌈2521/2⌉ for
  // walking, ⌈1937/2⌉, ⌈2135/2⌉ for walking dog); the starts are docs/data.md §5's.
  EXPECT_EQ(wae::martinez_test_starts(1500, 1261), (std::vector<int>{1087, 955, 1145, 332, 660, 304, 201, 54}));
  EXPECT_EQ(wae::martinez_test_starts(969, 1068), (std::vector<int>{402, 374, 63, 156, 305, 121, 332, 414}));
  expect_error([] { wae::martinez_test_starts(166, 1000); }, "166 frames");
  wae::NumpyRandint r(5);
  for (int i = 0; i < 1000; ++i) {
    const long v = r(-3, 4);
    EXPECT_GE(v, -3);
    EXPECT_LT(v, 4);
  }
  EXPECT_EQ(r(7, 8), 7);
  expect_error([&] { r(3, 3); }, "empty range");
}

TEST(EulerError, WindowsFollowMartinezIndexing) {
  // Sub-sequence n of 400 frames at 50 Hz (200 at 25 Hz): value (t, d) = 1000·n + t.
  std::vector<wae::Sequence> raw;
  for (int n : {1, 2}) {
    wae::Frames f(400 + n, 99);
    for (int t = 0; t < f.rows(); ++t) f.row(t).setConstant(1000.0 * n + t);
    raw.push_back({5, "walking", n, "mem", f});
  }
  const auto windows = wae::martinez_test_windows(raw, 12);
  const auto starts = wae::martinez_test_starts(201, 201);
  ASSERT_EQ(windows.size(), 8u);
  for (int k = 0; k < 8; ++k) {
    const auto& w = windows[static_cast<std::size_t>(k)];
    EXPECT_EQ(w.subsequence, k % 2 + 1);
    EXPECT_EQ(w.start, starts[static_cast<std::size_t>(k)]);
    ASSERT_EQ(w.observed.rows(), 50);
    ASSERT_EQ(w.future.rows(), 12);
    const int c = w.start + 50;  // 25 Hz frame c is 50 Hz frame 2c
    EXPECT_EQ(w.observed(0, 0), 1000.0 * w.subsequence + 2 * (c - 50));
    EXPECT_EQ(w.observed(49, 98), 1000.0 * w.subsequence + 2 * (c - 1));
    EXPECT_EQ(w.future(0, 5), 1000.0 * w.subsequence + 2 * c);
    EXPECT_EQ(w.future(11, 0), 1000.0 * w.subsequence + 2 * (c + 11));
  }
  const auto zv = wae::zero_velocity(windows);
  EXPECT_EQ(zv[3].rows(), 12);
  EXPECT_EQ(zv[3].row(11), windows[3].observed.row(49));
  expect_error([&] { wae::martinez_test_windows(raw, 101); }, "1 to 100");
  expect_error([&] { wae::martinez_test_windows({raw[0]}, 10); }, "needs sub-sequences 1 and 2");
  auto three = raw;
  three.push_back(raw[0]);
  expect_error([&] { wae::martinez_test_windows(three, 10); }, "S5/walking_1 among 3");
  expect_error([&] { wae::mean_euler_error(windows, {zv[0]}); }, "1 predictions for 8 windows");
}

// Zero velocity on S5 (every future frame = frame c − 1): docs/data.md §5 to the 3 decimals given.
TEST(EulerErrorReal, ZeroVelocityBaselineMatchesMartinez) {
  const char* dir = std::getenv("H36M_DIR");
  if (dir == nullptr) GTEST_SKIP() << "H36M_DIR is not set";
  std::vector<std::string> missing;
  const auto stats =
      wae::Normalization::fit(wae::load_h36m(dir, {1, 6, 7, 8, 9}, {"walking", "waiting", "walkingdog"}, &missing));
  const std::vector<int> train_dims = wae::metric_dims(stats);
  EXPECT_EQ(train_dims.size(), 48u);
  const std::vector<std::pair<std::string, std::vector<double>>> published = {
      {"walking", {0.394, 0.678, 0.986, 1.152}}, {"walkingdog", {0.603, 0.980, 1.356, 1.496}}};
  for (const auto& [action, want] : published) {
    const auto windows = wae::martinez_test_windows(wae::load_h36m(dir, {5}, {action}), 10);
    const auto zv = wae::zero_velocity(windows);
    const Eigen::VectorXd e = wae::mean_euler_error(windows, zv);
    const int at[] = {1, 3, 7, 9};  // 80, 160, 320, 400 ms
    for (int i = 0; i < 4; ++i) EXPECT_NEAR(e(at[i]), want[static_cast<std::size_t>(i)], 5e-4) << action << " " << i;
    // The training set's dims pick the same 48 dims on every window, so the same errors.
    Eigen::VectorXd e_train = Eigen::VectorXd::Zero(10);
    for (std::size_t k = 0; k < windows.size(); ++k) {
      wae::Frames truth = wae::expmap_frames_to_euler(windows[k].future);
      truth.leftCols(6).setZero();
      EXPECT_EQ(wae::varying_dims(truth), train_dims) << action << " window " << k;
      e_train += wae::euler_error(zv[k], windows[k].future, train_dims);
    }
    EXPECT_LT((e_train / 8.0 - e).cwiseAbs().maxCoeff(), 1e-12);
  }
}

}  // namespace
