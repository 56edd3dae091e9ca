// Prediction's protocol (wae/evaluation/prediction.hpp): the anchored reading against numbers
// written out, the worst window, and the whole protocol on a small untrained model, where α = 0
// must give zero-velocity's errors exactly and the model reading the decoder's own frames.

#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <random>

#include "tests/wae/evaluation/untrained_model.hpp"
#include "wae/evaluation/prediction.hpp"

namespace {

TEST(Prediction, AnchoredReadingIsTheLastSeenFramePlusScaledMotion) {
  wae::Frames y(4, 2), last(1, 2);
  y << 1, 2,  //
      3, 5,   // y_{K−1}, K = 2
      4, 9,   //
      7, 1;
  last << 10, 20;
  wae::Frames expected(2, 2);
  expected << 10 + 0.5 * 1, 20 + 0.5 * 4,  //
      10 + 0.5 * 4, 20 + 0.5 * -4;
  EXPECT_EQ(wae::anchored_reading(y, last, 2, 0.5), expected);
  EXPECT_THROW(wae::anchored_reading(y, last, 4, 0.5), std::invalid_argument);
}

TEST(Prediction, TheWorstWindowIsTheLargestLastFrameError) {
  wae::PredictedCase c;
  c.last_frame.zero_velocity = Eigen::Vector3d(0.5, 0.6, 0.7);
  c.last_frame.model = Eigen::Vector3d(1, 3, 2);
  c.last_frame.anchored = Eigen::Vector3d(0.4, 0.3, 0.9);
  const wae::WorstWindow m = c.worst("model"), a = c.worst("anchored");
  EXPECT_EQ(m.index, 1);
  EXPECT_EQ(m.error, 3);
  EXPECT_EQ(m.zero_velocity, 0.6);
  EXPECT_EQ(a.index, 2);
  EXPECT_EQ(a.zero_velocity, 0.7);
  EXPECT_THROW(c.worst("nearest"), std::invalid_argument);
}

// Windows of a raw sequence whose first twelve dims swing: what the model predicts is untrained
// noise, but α = 0 holds the last seen frame, which is zero-velocity to the bit.
TEST(Prediction, ZeroMotionScaleIsZeroVelocity) {
  const long T = 8, K = 5, F = T - K;
  const std::vector<wae::Sequence> train = wae_test::swinging_sequences(60);
  const wae::TrainedModel m = wae_test::untrained_model(train, T);
  std::vector<wae::TestWindow> windows(3);
  for (int k = 0; k < 3; ++k) {
    windows[size_t(k)].observed = train[0].frames.middleRows(10 * k, 50).topRows(K + 2);
    windows[size_t(k)].future = train[0].frames.middleRows(10 * k + K + 2, F);
  }
  wae::PredictionOptions o;
  o.observed = K, o.starts = 2, o.fit.iterations = 5, o.motion_scale = 0;
  const wae::PredictionResult r = wae::predict_windows(m, {{"walking", windows}}, o);
  ASSERT_EQ(r.cases.size(), 1u);
  const wae::PredictedCase& c = r.cases[0];
  EXPECT_EQ(r.predicted, F);
  for (int k = 0; k < 3; ++k) {
    const wae::Frames held = windows[size_t(k)].observed.bottomRows(1).replicate(F, 1);
    EXPECT_LT((c.anchored[size_t(k)] - held).cwiseAbs().maxCoeff(), 1e-9) << "window " << k;
  }
  EXPECT_LT((c.error.anchored - c.error.zero_velocity).cwiseAbs().maxCoeff(), 1e-9);
  EXPECT_GT((c.error.model - c.error.zero_velocity).cwiseAbs().maxCoeff(), 1e-6);
  EXPECT_EQ(r.mean.anchored, c.error.anchored);  // one case: its mean is the mean
  EXPECT_EQ(c.worst("zero_velocity").error, c.last_frame.zero_velocity.maxCoeff());
  o.observed = T;
  EXPECT_THROW(wae::predict_windows(m, {{"walking", windows}}, o), std::invalid_argument);
}

}  // namespace
