// The evaluation protocol on small data whose answers are known: the baselines against sums written
// out here, PCA exact on clips that lie in a plane, and the memorization check on copies.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "wae/evaluation/evaluation.hpp"
#include "wae/evaluation/motion_metrics.hpp"
#include "wae/motion/normalization.hpp"
#include "wae/motion/pi.hpp"
#include "wae/motion/skeleton.hpp"

namespace {

constexpr int kT = 8;  // frames a clip

// A raw 50 Hz sequence whose dims 6–11 (joints 1 and 2) swing at one frequency, each with its own
// amplitude and phase, and whose phase and size vary by sequence: every window of every such
// sequence is a·W1 + b·W2 for two fixed [T, 6] matrices, so PCA with two numbers holds it exactly.
wae::Sequence swinging(int subject, int index, double phase, double size, int frames = 120) {
  wae::Sequence s;
  s.subject = subject, s.action = "walking", s.index = index;
  s.frames = wae::Frames::Zero(frames, wae::kFrameDims);
  for (int t = 0; t < frames; ++t)
    for (int d = 0; d < 6; ++d) s.frames(t, 6 + d) = size * (0.3 + 0.1 * d) * std::sin(0.21 * t + phase + 0.7 * d);
  return s;
}

struct Fixture {
  wae::TrainedModel model;
  wae::MotionData data;
};

Fixture small_world() {
  std::vector<wae::Sequence> train = {swinging(1, 1, 0, 1), swinging(1, 2, 1, 1.2), swinging(7, 1, 2, 0.9),
                                      swinging(7, 2, 3, 1.1)};
  std::vector<wae::Sequence> test = {swinging(5, 1, 0.5, 1.05), swinging(5, 2, 2.5, 0.95)};
  Fixture f;
  f.model.stats = wae::Normalization::fit(train);
  f.model.config.dims = f.model.stats.dims();
  f.model.config.hidden = 8, f.model.config.latent = 2, f.model.config.frames = kT;
  std::mt19937_64 rng(1);
  f.model.model = std::make_unique<wae::SequentialWAE<float>>(f.model.config, rng);
  f.data.train = wae::preprocess(train, f.model.stats);
  f.data.test = wae::preprocess(test, f.model.stats);
  return f;
}

TEST(Evaluation, BaselinesMatchSumsWrittenOut) {
  const Fixture f = small_world();
  ASSERT_EQ(f.model.config.dims, 6);
  wae::EvaluationOptions o;
  o.samples = 16, o.pca_stride = 1;
  const wae::Evaluation e = wae::evaluate(f.model, f.data, o);

  // Every held-out clip on the T-frame grid, as the loops below enumerate them.
  double mean_pose = 0, still = 0, nearest = 0;
  long clips = 0;
  auto distance = [](const wae::Frames& a, const wae::Frames& b) {  // mean over frames and the 2 joints
    double sum = 0;
    for (int t = 0; t < kT; ++t)
      for (int g = 0; g < 6; g += 3) sum += (a.row(t).segment(g, 3) - b.row(t).segment(g, 3)).norm();
    return sum / (2 * kT);
  };
  for (const wae::Sequence& s : f.data.test)
    for (long start = 0; start + kT <= s.frames.rows(); start += kT, ++clips) {
      const wae::Frames x = s.frames.middleRows(start, kT);
      mean_pose += distance(wae::Frames::Zero(kT, 6), x);
      const Eigen::RowVectorXd average = x.colwise().mean();
      still += distance(average.replicate(kT, 1), x);
      double best = INFINITY;
      for (const wae::Sequence& r : f.data.train)
        for (long b = 0; b + kT <= r.frames.rows(); ++b) best = std::min(best, distance(r.frames.middleRows(b, kT), x));
      nearest += best;
    }
  ASSERT_EQ(e.all.clips, clips);
  EXPECT_EQ(e.clips, size_t(clips));
  EXPECT_NEAR(e.all.mean_pose / double(clips), mean_pose / double(clips), 1e-12);
  EXPECT_NEAR(e.all.still / double(clips), still / double(clips), 1e-12);
  EXPECT_NEAR(e.all.nearest / double(clips), nearest / double(clips), 1e-9);
  // The held-out clips are windows of the same swing at other phases and sizes: in the plane that
  // PCA with Z = 2 numbers finds, so it reconstructs them exactly, where the still pose cannot.
  EXPECT_EQ(e.pca_components, 2);
  EXPECT_EQ(e.pca_double_components, 4);
  EXPECT_NEAR(e.all.pca / double(clips), 0.0, 1e-9);
  EXPECT_NEAR(e.all.pca_double / double(clips), 0.0, 1e-9);
  EXPECT_GT(still / double(clips), 0.1);
  EXPECT_FALSE(e.mirrored_training);
  // In positions too PCA is exact here, and the mean pose is not.
  EXPECT_NEAR(e.all.pca_mm / double(clips), 0.0, 1e-6);
  EXPECT_GT(e.all.mean_pose_mm / double(clips), 1.0);
}

TEST(Evaluation, PositionErrorIsTheMeanJointDistanceInMm) {
  // The rest pose against the same with the right hip turned a quarter about z: the right leg's
  // joints below the hip (1 is its own centre; 2-5 move) swing on a 90° arc about joint 1.
  wae::Frames rest = wae::Frames::Zero(1, wae::kFrameDims), turned = rest;
  turned(0, wae::expmap_dim(1) + 2) = wae::kPi / 2;
  double sum = 0;
  const wae::Pose a = wae::forward_kinematics(rest.row(0)), b = wae::forward_kinematics(turned.row(0));
  for (int j = 0; j < wae::kNumJoints; ++j) sum += (a.row(j) - b.row(j)).norm();
  EXPECT_GT(sum, 0);
  EXPECT_NEAR(wae::position_error(rest, turned), sum / wae::kNumJoints, 1e-9);
  // The root's translation is left out: a clip moved across the room is still the same pose.
  wae::Frames moved = rest;
  moved(0, 0) = 1000;
  EXPECT_NEAR(wae::position_error(rest, moved), 0.0, 1e-12);
  // The knee 442.9 mm below the hip swings 90°: √2 · 442.9 mm (the leg's other joints farther).
  EXPECT_NEAR((a.row(2) - b.row(2)).norm(), std::sqrt(2.0) * 442.894612, 1e-6);
}

TEST(Evaluation, MemorizationIsZeroForCopiesAndTheRatioOfMedianNearestDistances) {
  const Fixture f = small_world();
  std::vector<wae::Frames> copies, held_out, shifted;
  for (long start = 0; start + kT <= f.data.train[0].frames.rows(); start += 5)
    copies.push_back(f.data.train[0].frames.middleRows(start, kT));
  for (long start = 0; start + kT <= f.data.test[0].frames.rows(); start += kT) {
    held_out.push_back(f.data.test[0].frames.middleRows(start, kT));
    shifted.push_back(held_out.back().array() + 0.3 * double(start % 3));
  }
  EXPECT_NEAR(wae::memorization(copies, held_out, f.data.train, 1), 0.0, 1e-12);
  // The same ratio by brute force: every start of every training sequence.
  auto median_nearest = [&](const std::vector<wae::Frames>& clips) {
    std::vector<double> d;
    for (const wae::Frames& c : clips) {
      double best = INFINITY;
      for (const wae::Sequence& s : f.data.train)
        for (long b = 0; b + kT <= s.frames.rows(); ++b)
          best = std::min(best, wae::joint_distance(s.frames.middleRows(b, kT), c));
      d.push_back(best);
    }
    std::sort(d.begin(), d.end());
    return d.size() % 2 ? d[d.size() / 2] : 0.5 * (d[d.size() / 2 - 1] + d[d.size() / 2]);
  };
  const double expected = median_nearest(shifted) / median_nearest(held_out);
  EXPECT_GT(expected, 1.0);
  EXPECT_NEAR(wae::memorization(shifted, held_out, f.data.train, 1), expected, 1e-9);
  // Held-out clips that are training clips give no scale: NaN, not a division by 0.
  EXPECT_TRUE(std::isnan(wae::memorization(held_out, copies, f.data.train, 1)));
}

}  // namespace
