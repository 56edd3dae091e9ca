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

// Each coordinate's std over the frames, computed here in two passes from the skeleton's positions.
TEST(PositionLoss, PositionStdIsEachCoordinatesSampleStd) {
  std::mt19937_64 rng(4);
  const wae::Normalization stats = some_stats(rng);
  std::normal_distribution<double> normal;
  wae::Sequence a, b;
  a.frames = wae::Frames::NullaryExpr(7, stats.dims(), [&] { return normal(rng); });
  b.frames = wae::Frames::NullaryExpr(5, stats.dims(), [&] { return normal(rng); });
  std::vector<Eigen::RowVectorXd> positions;
  for (const wae::Sequence* s : {&a, &b}) {
    const wae::Frames raw = stats.unnormalize(s->frames);
    for (long t = 0; t < raw.rows(); ++t) {
      Eigen::RowVectorXd frame = raw.row(t);
      frame.head(3).setZero();
      const wae::Pose p = wae::forward_kinematics(frame);
      positions.push_back(Eigen::Map<const Eigen::RowVectorXd>(p.data(), p.size()));
    }
  }
  Eigen::RowVectorXd mean = Eigen::RowVectorXd::Zero(96), var = mean;
  for (const auto& p : positions) mean += p / double(positions.size());
  for (const auto& p : positions) var += (p - mean).cwiseAbs2() / double(positions.size() - 1);
  const Eigen::RowVectorXd got = wae::position_std({a, b}, stats);
  for (int c = 0; c < 96; ++c) EXPECT_NEAR(got(c), std::sqrt(var(c)), 1e-6 * (1 + std::sqrt(var(c)))) << c;
}

TEST(PositionLoss, ErrorsSayWhatIsWrong) {
  std::mt19937_64 rng(2);
  const wae::Normalization stats = some_stats(rng);
  expect_error([&] { wae::PositionLoss<double>(stats, Eigen::RowVectorXd::Ones(10)); }, "10 position stds, not 96");
  expect_error([&] { wae::PositionLoss<double>(stats, Eigen::RowVectorXd::Zero(96)); }, "no joint moves");
}

}  // namespace
