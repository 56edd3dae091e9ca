// Person offsets: the average poses by hand, draws that land on the other people only, and the
// option's wiring into the recognizer's training.

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

#include "wae/recognition/confusion.hpp"
#include "wae/recognition/person_offsets.hpp"
#include "wae/recognition/recognizer_training.hpp"

namespace {

wae::Sequence constant(int subject, bool mirrored, const std::string& action, int frames, double value) {
  wae::Sequence s;
  s.subject = subject;
  s.mirrored = mirrored;
  s.action = action;
  s.path = "S" + std::to_string(subject) + "/" + action + (mirrored ? " (mirrored)" : "");
  s.frames = wae::Frames::Constant(frames, 2, value);
  s.frames.col(1) *= -1;
  return s;
}

// Action 0 by three people: S1 (1), S1's mirror image (two sequences, 2 frames of 2 and 6 of 4:
// mean 3.5), S7 (10); action 1 by S1 alone.
TEST(PersonOffsets, MoveAClipToAnotherPersonsAveragePose) {
  const std::vector<wae::Sequence> sequences = {constant(1, false, "a", 5, 1), constant(1, true, "a", 2, 2),
                                                constant(1, true, "a", 6, 4), constant(7, false, "a", 3, 10),
                                                constant(1, false, "b", 4, -3)};
  const wae::PersonOffsets offsets(sequences, {0, 0, 0, 0, 1});
  std::mt19937_64 rng(3);
  std::multiset<double> seen;
  for (int k = 0; k < 200; ++k) {
    const Eigen::RowVectorXd o = offsets.draw(0, rng);
    ASSERT_EQ(o.size(), 2);
    EXPECT_EQ(o(1), -o(0));
    seen.insert(o(0));
  }
  // From S1: to the mirror image (3.5 − 1) or to S7 (10 − 1), never to itself (0), each about half.
  EXPECT_EQ(seen.count(2.5) + seen.count(9.0), 200u);
  EXPECT_GT(seen.count(2.5), 70u);
  EXPECT_GT(seen.count(9.0), 70u);
  // Both of the mirror image's sequences share its average pose.
  for (int k = 0; k < 50; ++k) {
    const double o = offsets.draw(1 + k % 2, rng)(0);
    EXPECT_TRUE(o == 1 - 3.5 || o == 10 - 3.5) << o;
  }
  const double from_s7 = offsets.draw(3, rng)(0);
  EXPECT_TRUE(from_s7 == 1 - 10.0 || from_s7 == 3.5 - 10) << from_s7;
  // Nobody else does action 1: no offset, and the generator is not drawn from.
  std::mt19937_64 before = rng;
  EXPECT_EQ(offsets.draw(4, rng), Eigen::RowVectorXd::Zero(2));
  EXPECT_EQ(rng(), before());

  EXPECT_THROW(wae::PersonOffsets(sequences, {0, 1}), std::invalid_argument);
}

// Two actions a GRU tells apart, by two people: subject 1 holds its dims near 0, subject 7 near 2.
wae::MotionData two_people() {
  wae::MotionData data;
  data.actions = {"slow", "fast"};
  data.stats.mean = Eigen::RowVectorXd::Zero(wae::kFrameDims);
  data.stats.std = Eigen::RowVectorXd::Ones(wae::kFrameDims);
  for (int d = 0; d < wae::kFrameDims; ++d) (d < 8 ? data.stats.used : data.stats.ignored).push_back(d);
  std::mt19937_64 rng(5);
  std::normal_distribution<double> noise(0, 0.1);
  for (int k = 0; k < 8; ++k) {
    const int label = k % 2, subject = k < 4 ? 1 : 7;
    wae::Sequence s = constant(subject, false, data.actions[label], 60, 0);
    s.frames.resize(60, 8);
    for (int t = 0; t < 60; ++t)
      for (int d = 0; d < 8; ++d)
        s.frames(t, d) = (subject == 1 ? 0 : 2) + noise(rng) + (d >= 6 ? std::sin((label ? 1.1 : 0.2) * t) : 0.0);
    (k % 4 == 3 ? data.validation : data.train).push_back(s);
  }
  return data;
}

// The offsets reach the batches (the first step's loss changes, the clips drawn before them do
// not), still learn the actions, and a share outside [0, 1] is refused, named.
TEST(PersonOffsets, ReachTheRecognizersBatches) {
  const wae::MotionData data = two_people();
  wae::RecognizerConfig config;
  config.dims = 8, config.hidden = 16, config.features = 8, config.frames = 20;
  wae::RecognizerOptions options;
  options.steps = 150, options.batch = 16, options.lr = 3e-3, options.validate_every = 50;
  const auto losses = [&](const wae::RecognizerOptions& o) {
    std::vector<double> out;
    const wae::TrainedRecognizer r =
        wae::train_recognizer(data, config, o, [&](const wae::RecognizerStep& s) { out.push_back(s.loss); });
    const wae::LabelledClips clips = wae::labelled_clips(data.validation, r.actions, 20, 10);
    EXPECT_GE(wae::confusion(clips.labels, r.classify(clips.clips), r.actions).accuracy(), 0.9);
    return out;
  };
  const std::vector<double> plain = losses(options);
  wae::RecognizerOptions moved = options;
  moved.person_offsets = 1;
  EXPECT_NE(losses(moved).front(), plain.front());
  moved.person_offsets = 1.5;
  try {
    wae::train_recognizer(data, config, moved, {});
    ADD_FAILURE() << "a share of 1.5 was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("person offsets = 1.5"), std::string::npos) << e.what();
  }
}

}  // namespace
