// The joint-position term: its value against the skeleton's own forward kinematics, computed here
// joint by joint, and the coordinates it leaves out.

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "tests/expect_error.hpp"
#include "wae/model/position_loss.hpp"
#include "wae/motion/synthetic.hpp"

namespace {

// Statistics of a made-up training set: every dim of the 99 used except the root's translation and
// a few that stay 0, as in the data.
wae::Normalization some_stats(std::mt19937_64& rng) {
  std::normal_distribution<double> normal;
  wae::Sequence s;
  s.frames = wae::Frames::Zero(40, wae::kFrameDims);
  for (int t = 0; t < 40; ++t)
    for (int d = 3; d < 60; ++d) s.frames(t, d) = 0.3 * normal(rng) + 0.1 * (d % 5);
  return wae::Normalization::fit({s});
}

TEST(PositionLoss, IsTheMeanJointDistanceOverEachCoordinatesStd) {
  std::mt19937_64 rng(2);
  const wae::Normalization stats = some_stats(rng);
  const int D = stats.dims(), N = 5;
  std::normal_distribution<double> normal;
  wae::Sequence training;
  training.frames = wae::Frames::NullaryExpr(30, D, [&] { return normal(rng); });
  const Eigen::RowVectorXd s = wae::position_std({training}, stats);
  const wae::PositionLoss<double> loss(stats, s);

  const wae::Frames y = wae::Frames::NullaryExpr(N, D, [&] { return normal(rng); }),
                    x = wae::Frames::NullaryExpr(N, D, [&] { return normal(rng); });
  double expected = 0;
  long terms = 0;
  for (int r = 0; r < N; ++r) {
    Eigen::RowVectorXd a = stats.unnormalize(y.row(r)), b = stats.unnormalize(x.row(r));
    a.head(3).setZero(), b.head(3).setZero();
    const wae::Pose pa = wae::forward_kinematics(a), pb = wae::forward_kinematics(b);
    for (int j = 0; j < wae::kNumJoints; ++j) {
      const Eigen::RowVector3d sj = s.segment(3 * j, 3);
      if (sj.maxCoeff() < 1.0) continue;  // a joint that moves by less than 1 mm is left out
      expected += ((pa.row(j) - pb.row(j)).array() / sj.array().max(1e-3 * sj.maxCoeff())).matrix().norm();
      ++terms;
    }
  }
  expected /= double(terms);
  ad::Tape<double> tape;
  const double got = loss(tape.constant(y), tape.constant(x)).value()(0, 0);
  EXPECT_NEAR(got, expected, 1e-9 * expected);
  EXPECT_EQ(loss.joints() * N, terms);
  // The hips sit at the origin and the spine 0.1 mm from them: neither counts.
  EXPECT_LT(s.segment(0, 3).maxCoeff(), 1e-9);
  EXPECT_LT(s.segment(3 * 11, 3).maxCoeff(), 1.0);
  EXPECT_LT(loss.joints(), wae::kNumJoints - 1);
  EXPECT_NEAR(loss(tape.constant(x), tape.constant(x)).value()(0, 0), 0.0, 1e-12);
}

TEST(PositionLoss, ErrorsSayWhatIsWrong) {
  std::mt19937_64 rng(2);
  const wae::Normalization stats = some_stats(rng);
  expect_error([&] { wae::PositionLoss<double>(stats, Eigen::RowVectorXd::Ones(10)); }, "10 position stds, not 96");
  expect_error([&] { wae::PositionLoss<double>(stats, Eigen::RowVectorXd::Zero(96)); }, "no joint moves");
}

}  // namespace
