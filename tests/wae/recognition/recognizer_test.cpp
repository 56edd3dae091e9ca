// The action recognizer: its gradient against Jets, the labelled clips and the confusion matrix by
// hand, a recognizer that learns two synthetic actions apart, and its file round trip and errors.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>
#include <stdexcept>
#include <string>

#include "autodiff/gradcheck.hpp"
#include "nn/checkpoint.hpp"
#include "tests/temp_folder.hpp"
#include "wae/recognition/confusion.hpp"
#include "wae/recognition/recognizer_training.hpp"

namespace {

using M = ad::Tensor<double>;

wae::Sequence sequence(const std::string& action, int index, const wae::Frames& frames) {
  wae::Sequence s;
  s.subject = 1;
  s.action = action;
  s.index = index;
  s.path = "S1/" + action + "_" + std::to_string(index) + ".txt";
  s.frames = frames;
  return s;
}

// Statistics that keep the first D of the 99 values as they are.
wae::Normalization identity_stats(int D) {
  wae::Normalization n;
  n.mean = Eigen::RowVectorXd::Zero(wae::kFrameDims);
  n.std = Eigen::RowVectorXd::Ones(wae::kFrameDims);
  for (int d = 0; d < wae::kFrameDims; ++d) (d < D ? n.used : n.ignored).push_back(d);
  return n;
}

// The whole classifier's training loss (dropout included) as a function of the clips and every
// weight, checked with Jets.
TEST(Recognizer, GradientAgreesWithJets) {
  std::mt19937_64 rng(3);
  const ad::Index T = 6, B = 3, D = 4;
  wae::ActionRecognizer<double> reference(D, 5, 3, 4, rng);
  std::normal_distribution<double> normal;
  M X(T * B, D);
  for (ad::Index i = 0; i < X.size(); ++i) X.data()[i] = normal(rng);
  std::vector<M> inputs = {X};
  for (auto& [name, p] : reference.parameters()) inputs.push_back(p->value);
  auto f = [&](auto& tape, const auto& x) {
    using S = typename std::decay_t<decltype(tape)>::Scalar;
    std::mt19937_64 unused(0);
    wae::ActionRecognizer<S> model(D, 5, 3, 4, unused);
    std::size_t k = 1;
    for (auto& [name, p] : model.parameters()) p->place_as(x[k++]);
    std::mt19937_64 masks(17);  // the same dropout masks in the double and the Jet runs
    return ad::mean(ad::softmax_cross_entropy(model.forward(x[0], B, &masks, 0.3).logits, {2, 0, 3}));
  };
  ad::GradcheckOptions options;
  options.jacobian_max_entries = 0;
  const ad::GradcheckReport r = ad::gradcheck(f, inputs, options);
  EXPECT_TRUE(r.ok()) << r.summary();
}

TEST(Recognizer, ConfusionCountsByHand) {
  const wae::Confusion c = wae::confusion({0, 0, 1, 2, 2}, {0, 1, 1, 1, 1}, {"a", "b", "c"});
  EXPECT_EQ(c.counts(0, 0), 1);
  EXPECT_EQ(c.counts(0, 1), 1);
  EXPECT_EQ(c.counts(1, 1), 1);
  EXPECT_EQ(c.counts(2, 1), 2);
  EXPECT_EQ(c.total(), 5);
  EXPECT_DOUBLE_EQ(c.accuracy(), 2.0 / 5);
  EXPECT_DOUBLE_EQ(c.recall(0), 0.5);
  EXPECT_DOUBLE_EQ(c.recall(2), 0);
  ASSERT_EQ(c.worst(5).size(), 2u);
  EXPECT_EQ(c.worst(5)[0], (std::pair<int, int>{2, 1}));  // two clips: the most confused first
  EXPECT_EQ(c.worst(5)[1], (std::pair<int, int>{0, 1}));
  EXPECT_TRUE(std::isnan(wae::confusion({}, {}, {"a", "b"}).accuracy()));
  EXPECT_THROW(wae::confusion({0, 3}, {0, 0}, {"a", "b", "c"}), std::invalid_argument);
  EXPECT_THROW(wae::confusion({0}, {0, 1}, {"a", "b"}), std::invalid_argument);
}

TEST(Recognizer, LabelledClipsStartAtEveryStrideThatFits) {
  const std::vector<wae::Sequence> seqs = {sequence("b", 1, wae::Frames::Zero(25, 2)),
                                           sequence("a", 1, wae::Frames::Zero(12, 2))};
  const wae::LabelledClips c = wae::labelled_clips(seqs, {"a", "b"}, 10, 5);
  // starts 0, 5, 10, 15 of the first (15 + 10 ≤ 25) and 0 of the second (5 + 10 > 12)
  ASSERT_EQ(c.clips.size(), 5u);
  EXPECT_EQ(c.labels, (std::vector<int>{1, 1, 1, 1, 0}));
  EXPECT_EQ(c.clips[0].rows(), 10);
  try {
    wae::labelled_clips(seqs, {"a", "c"}, 10, 5);
    FAIL() << "an action the recognizer does not know";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("S1/b_1.txt"), std::string::npos) << e.what();
  }
}

// Two actions a GRU tells apart at once: a slow swing of dims 6–8 against a fast one of 9–11 (the
// first six, the root's, are hidden from it).
wae::MotionData two_actions() {
  wae::MotionData data;
  data.actions = {"slow", "fast"};
  data.stats = identity_stats(12);
  std::mt19937_64 rng(5);
  std::normal_distribution<double> noise(0, 0.1);
  std::uniform_real_distribution<double> phase(0, 6.3);
  auto make = [&](int label, int index) {
    wae::Frames f(120, 12);
    const double p = phase(rng);
    for (int t = 0; t < f.rows(); ++t)
      for (int d = 0; d < 12; ++d) {
        const bool moving = d >= 6 && (label == 0 ? d < 9 : d >= 9);
        f(t, d) = noise(rng) + (moving ? std::sin((label == 0 ? 0.2 : 1.1) * t + p + d) : 0.0);
      }
    return sequence(data.actions[label], index, f);
  };
  for (int k = 0; k < 4; ++k) data.train.push_back(make(k % 2, k));
  for (int k = 0; k < 4; ++k) data.validation.push_back(make(k % 2, 10 + k));
  return data;
}

// A recognizer small enough to learn two_actions() in a fraction of a second, on 20-frame clips.
wae::RecognizerConfig two_actions_config() {
  wae::RecognizerConfig config;
  config.dims = 12, config.hidden = 16, config.features = 8, config.frames = 20;
  return config;
}

class RecognizerFile : public TempFolder {};

TEST_F(RecognizerFile, LearnsTwoActionsApartAndRoundTrips) {
  const wae::MotionData data = two_actions();
  const wae::RecognizerConfig config = two_actions_config();
  wae::RecognizerOptions options;
  options.steps = 150, options.batch = 16, options.lr = 3e-3, options.validate_every = 50;
  std::vector<double> accuracies;
  const wae::TrainedRecognizer r = wae::train_recognizer(data, config, options, [&](const wae::RecognizerStep& s) {
    if (!std::isnan(s.accuracy)) accuracies.push_back(s.accuracy);
  });
  ASSERT_EQ(accuracies.size(), 3u);  // steps 50, 100, 150
  const wae::LabelledClips clips = wae::labelled_clips(data.validation, r.actions, 20, 10);
  const double accuracy = wae::confusion(clips.labels, r.classify(clips.clips), r.actions).accuracy();
  EXPECT_GE(accuracy, 0.95);

  const std::string file = path("recognizer.safetensors");
  wae::save_recognizer(file, r);
  const wae::TrainedRecognizer back = wae::load_recognizer(file);
  EXPECT_EQ(back.actions, r.actions);
  EXPECT_EQ(back.config.hidden, 16);
  EXPECT_EQ(back.stats.to_json(), r.stats.to_json());
  EXPECT_EQ(back.features(clips.clips), r.features(clips.clips));
  EXPECT_EQ(back.label_of("fast"), 1);
  try {
    back.label_of("walking");
    FAIL() << "an unknown action";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("slow, fast"), std::string::npos) << e.what();
  }
}

// Clips played at other speeds, and AdamW's decay: another run (its losses differ from step 1) that
// still tells the two actions apart; speeds out of order and a negative decay are refused, named.
TEST(Recognizer, SpeedsAndDecayChangeTheRunAndAreChecked) {
  const wae::MotionData data = two_actions();
  const wae::RecognizerConfig config = two_actions_config();
  wae::RecognizerOptions options;
  options.steps = 150, options.batch = 16, options.lr = 3e-3, options.validate_every = 50;
  const auto first_losses = [&](const wae::RecognizerOptions& o) {
    std::vector<double> losses;
    const wae::TrainedRecognizer r =
        wae::train_recognizer(data, config, o, [&](const wae::RecognizerStep& s) { losses.push_back(s.loss); });
    const wae::LabelledClips clips = wae::labelled_clips(data.validation, r.actions, 20, 10);
    EXPECT_GE(wae::confusion(clips.labels, r.classify(clips.clips), r.actions).accuracy(), 0.9);
    return losses;
  };
  const std::vector<double> plain = first_losses(options);
  wae::RecognizerOptions sped = options;
  sped.speed_min = 0.7, sped.speed_max = 1.3;
  EXPECT_NE(first_losses(sped).front(), plain.front());
  wae::RecognizerOptions decayed = options;
  decayed.weight_decay = 0.5;
  const std::vector<double> decayed_losses = first_losses(decayed);
  EXPECT_EQ(decayed_losses.front(), plain.front());  // the decay acts from the first step's update on
  EXPECT_NE(decayed_losses.back(), plain.back());
  for (const auto& [bad, what] : std::vector<std::pair<wae::RecognizerOptions, std::string>>{{[&] {
                                                                                                auto o = options;
                                                                                                o.speed_min = 1.2,
                                                                                                o.speed_max = 0.8;
                                                                                                return o;
                                                                                              }(),
                                                                                              "speeds [1.2, 0.8]"},
                                                                                             {[&] {
                                                                                                auto o = options;
                                                                                                o.weight_decay = -1;
                                                                                                return o;
                                                                                              }(),
                                                                                              "weight decay = -1"}}) {
    try {
      wae::train_recognizer(data, config, bad, {});
      ADD_FAILURE() << what << " was accepted";
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(what), std::string::npos) << e.what();
    }
  }
}

// With the validation clips labelled the other way round, the better the recognizer learns the
// training clips the worse it validates: what it returns must be its first, best state, not its last.
TEST(Recognizer, KeepsTheWeightsOfTheBestValidation) {
  wae::MotionData data = two_actions();
  for (wae::Sequence& s : data.validation) s.action = s.action == "slow" ? "fast" : "slow";
  const wae::RecognizerConfig config = two_actions_config();
  wae::RecognizerOptions options;
  options.steps = 100, options.batch = 16, options.lr = 3e-3, options.validate_every = 1;
  std::vector<double> accuracies;
  const wae::TrainedRecognizer r = wae::train_recognizer(
      data, config, options, [&](const wae::RecognizerStep& s) { accuracies.push_back(s.accuracy); });
  ASSERT_EQ(accuracies.size(), 100u);
  EXPECT_LT(accuracies.back(), 0.05);
  const wae::LabelledClips clips = wae::labelled_clips(data.validation, r.actions, 20, options.stride);
  const double accuracy = wae::confusion(clips.labels, r.classify(clips.clips), r.actions).accuracy();
  EXPECT_DOUBLE_EQ(accuracy, *std::max_element(accuracies.begin(), accuracies.end()));
  EXPECT_GT(accuracy, 0.2);
}

// Without config.root the recognizer does not see the first six raw values (the root's position and
// orientation): changing them changes nothing; with it, they count.
TEST(Recognizer, HidesTheRootUnlessAsked) {
  std::mt19937_64 rng(2);
  wae::RecognizerConfig config;
  config.dims = 8, config.hidden = 4, config.features = 3, config.frames = 5;
  config.root = false;
  wae::TrainedRecognizer r = wae::make_recognizer(config, {"a", "b"}, identity_stats(8), rng);
  wae::Frames clip = wae::Frames::Constant(5, 8, 0.3), moved = clip;
  moved.leftCols(6).setConstant(2.0);  // raw values 0–5: the root
  EXPECT_EQ(r.features({clip}), r.features({moved}));
  moved(0, 6) = 1.0;  // a joint
  EXPECT_NE(r.features({clip}), r.features({moved}));
  r.config.root = true;
  moved(0, 6) = 0.3;
  EXPECT_NE(r.features({clip}), r.features({moved}));
}

TEST_F(RecognizerFile, RefusesFilesThatAreNotRecognizersOrDisagreeWithTheirMetadata) {
  std::mt19937_64 rng(1);
  wae::RecognizerConfig config;
  config.dims = 6, config.hidden = 4, config.features = 3;
  const wae::TrainedRecognizer r = wae::make_recognizer(config, {"a", "b"}, identity_stats(6), rng);
  const std::string plain = path("plain.safetensors");
  nn::save_parameters(plain, *r.model);  // the weights without the metadata
  EXPECT_THROW(
      {
        try {
          wae::load_recognizer(plain);
        } catch (const std::runtime_error& e) {
          EXPECT_NE(std::string(e.what()).find("plain.safetensors"), std::string::npos) << e.what();
          throw;
        }
      },
      std::runtime_error);
  // Metadata that claims 8 hidden units over tensors of 4.
  const std::string lying = path("lying.safetensors");
  wae::RecognizerConfig claimed = config;
  claimed.hidden = 8;
  nn::save_parameters(lying, *r.model,
                      {{"recognizer", wae::to_json(claimed).dump()},
                       {"actions", R"(["a","b"])"},
                       {"normalization", r.stats.to_json()}});
  EXPECT_THROW(wae::load_recognizer(lying), std::runtime_error);
  EXPECT_THROW(wae::make_recognizer(config, {"a"}, identity_stats(6), rng), std::invalid_argument);
  EXPECT_THROW(wae::make_recognizer(config, {"a", "b"}, identity_stats(5), rng), std::invalid_argument);
}

}  // namespace
