// Forward kinematics on the tape: its rotations are wae::expmap_to_matrix's, its positions
// wae::forward_kinematics's (root at the origin), and its gradient agrees with Jets.

#include "wae/model/forward_kinematics.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <type_traits>
#include <vector>

#include "autodiff/gradcheck.hpp"
#include "tests/expect_error.hpp"
#include "wae/motion/pi.hpp"
#include "wae/motion/rotation.hpp"

namespace {

using M = ad::Tensor<double>;
using wae::kFrameDims;
using wae::kNumJoints;

// N random frames: translations of a few hundred mm, exponential maps of norm up to 3.1 rad, and
// every fourth joint exactly 0, as the joints the data never moves are.
M random_frames(int N, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> angle(-1.8, 1.8), mm(-300.0, 300.0);
  M f(N, kFrameDims);
  for (int t = 0; t < N; ++t) {
    for (int d = 0; d < 3; ++d) f(t, d) = mm(rng);
    for (int j = 0; j < kNumJoints; ++j)
      for (int d = 0; d < 3; ++d) f(t, wae::expmap_dim(j) + d) = j % 4 == 3 ? 0.0 : angle(rng);
  }
  return f;
}

TEST(TapeForwardKinematics, RotationsAreWaesExpmap) {
  // Both sides of the series' threshold (θ = 0.1), zero, tiny, θ > π and several turns.
  std::vector<Eigen::Vector3d> rs = {Eigen::Vector3d::Zero()};
  const Eigen::Vector3d axis = Eigen::Vector3d(0.3, -0.5, 0.8).normalized();
  for (double theta : {1e-12, 1e-5, 0.05, 0.0999999, 0.1000001, 0.5, 1.5, wae::kPi, wae::kPi + 0.5, 6.0, 20.0})
    rs.push_back(theta * axis);
  std::mt19937_64 rng(7);
  std::normal_distribution<double> normal;
  for (int k = 0; k < 8; ++k) rs.push_back(Eigen::Vector3d(normal(rng), normal(rng), normal(rng)));
  M x(1, 3 * ad::Index(rs.size()));
  for (size_t k = 0; k < rs.size(); ++k) x.row(0).segment<3>(3 * k) = rs[k].transpose();
  ad::Tape<double> tape;
  const M R = ad::expmap_to_rotation(tape.constant(x)).value();
  for (size_t k = 0; k < rs.size(); ++k) {
    const Eigen::Matrix3d want = wae::expmap_to_matrix(rs[k]);
    for (int e = 0; e < 9; ++e)
      EXPECT_NEAR(R(0, 9 * k + e), want(e / 3, e % 3), 1e-14) << "r = " << rs[k].transpose() << ", entry " << e;
  }
}

TEST(TapeForwardKinematics, PositionsAreWaesWithTheRootAtTheOrigin) {
  std::mt19937_64 rng(8);
  const M frames = random_frames(16, rng);
  ad::Tape<double> tape;
  const M p = wae::forward_kinematics(tape.constant(frames)).value();
  ASSERT_EQ(p.rows(), 16);
  ASSERT_EQ(p.cols(), 3 * kNumJoints);
  for (int t = 0; t < frames.rows(); ++t) {
    Eigen::RowVectorXd frame = frames.row(t);
    frame.head<3>().setZero();
    const wae::Pose want = wae::forward_kinematics(frame);
    Eigen::Index joint = 0;
    const double worst = (p.row(t).reshaped<Eigen::RowMajor>(kNumJoints, 3) - want).rowwise().norm().maxCoeff(&joint);
    EXPECT_LE(worst, 1e-6) << "frame " << t << ": joint " << joint << " is off by " << worst << " mm";
  }
}

TEST(TapeForwardKinematics, RunsInFloat) {
  std::mt19937_64 rng(9);
  const M frames = random_frames(4, rng);
  ad::Tape<double> dtape;
  ad::Tape<float> ftape;
  const M want = wae::forward_kinematics(dtape.constant(frames)).value();
  const ad::Tensor<float> got = wae::forward_kinematics(ftape.constant(frames.cast<float>())).value();
  EXPECT_LT((got.cast<double>() - want).cwiseAbs().maxCoeff(), 0.01);  // mm, over chains of up to 8 bones
}

TEST(TapeForwardKinematics, GradientOfAWeightedSumAgreesWithJets) {
  std::mt19937_64 rng(10);
  const M frames = random_frames(3, rng);
  std::normal_distribution<double> normal;
  M weights(3, 3 * kNumJoints);
  for (ad::Index k = 0; k < weights.size(); ++k) weights.data()[k] = normal(rng);
  auto f = [&weights](auto& tape, const auto& x) {
    using S = typename std::decay_t<decltype(tape)>::Scalar;
    return ad::sum(ad::mul(wae::forward_kinematics(x[0]), tape.constant(weights.cast<S>())));
  };
  const ad::GradcheckReport r = ad::gradcheck(f, {frames});
  EXPECT_TRUE(r.ok()) << r.summary();
  EXPECT_GE(r.inputs.at(0).jacobian_error, 0) << "the full gradient (1 × 297) should be compared entry by entry";
  EXPECT_TRUE(r.ops.count("expmap_to_rotation") && r.ops.count("rowwise_matmul"));
}

TEST(TapeForwardKinematics, RejectsFramesOfAnotherWidth) {
  ad::Tape<double> tape;
  expect_error([&] { wae::forward_kinematics(tape.constant(M::Zero(2, 98))); }, {"forward_kinematics", "[2, 98]"});
}

}  // namespace
