// The action as a condition (config.actions > 0), from the clips to a checkpoint and back: the
// one-hots of the clips' actions, a conditional run that trains and resumes exactly, and a trained
// model that takes each clip's label, refuses to go without, and names the actions it knows.

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <functional>
#include <set>
#include <string>
#include <vector>

#include "tests/wae/model/small_run.hpp"
#include "wae/model/action_condition.hpp"
#include "wae/model/code_fit.hpp"
#include "wae/model/trained_model.hpp"
#include "wae/model/trainer.hpp"

namespace {

namespace fs = std::filesystem;

class Conditional : public testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = small_run::write_folder("conditional", {"walking", "greeting"}, 8);
    data_ = new wae::MotionData(small_run::load(dir_, {"walking", "greeting"}));
  }
  static void TearDownTestSuite() {
    delete data_;
    fs::remove_all(dir_);
  }
  static wae::ModelConfig config(long actions) {
    wae::ModelConfig c;
    c.dims = data_->stats.dims(), c.hidden = 8, c.latent = 3, c.frames = 10, c.actions = actions;
    return c;
  }
  static wae::TrainOptions options() { return small_run::options(); }
  static std::vector<double> losses(wae::Trainer& t, int steps) { return small_run::losses(t, steps); }
  static std::string dir_;
  static wae::MotionData* data_;
};
std::string Conditional::dir_;
wae::MotionData* Conditional::data_ = nullptr;

TEST(ActionCondition, OneHotsFollowTheModelsOrderAndNameAnUnknownAction) {
  const ad::Tensor<float> c = wae::one_hot_actions({"eating", "walking", "eating"}, {"walking", "eating"});
  ad::Tensor<float> expected(3, 2);
  expected << 0, 1, 1, 0, 0, 1;
  EXPECT_EQ(c, expected);
  try {
    wae::one_hot_actions({"walking", "jumping"}, {"walking", "eating"});
    ADD_FAILURE() << "jumping was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "'jumping' is not one of the model's actions: walking, eating");
  }
}

TEST(ActionCondition, InTurnCyclesThroughTheNames) {
  EXPECT_EQ(wae::in_turn({"a", "b", "c"}, 7), (std::vector<std::string>{"a", "b", "c", "a", "b", "c", "a"}));
  EXPECT_EQ(wae::in_turn({"a", "b"}, 1), std::vector<std::string>{"a"});
  EXPECT_TRUE(wae::in_turn({"a"}, 0).empty());
  EXPECT_TRUE(wae::in_turn({}, 3).empty());
}

TEST_F(Conditional, ClipsAreLabelledWithTheirSequencesAction) {
  const wae::ClipSampler sampler(data_->train, 10, 0);
  const std::vector<wae::Clip> clips = sampler.grid(10);
  const std::vector<std::string> names = wae::actions_of(sampler, clips);
  ASSERT_EQ(names.size(), clips.size());
  std::set<std::string> seen;
  for (size_t k = 0; k < clips.size(); ++k) {
    EXPECT_EQ(names[k], sampler.sequences()[size_t(clips[k].sequence)].action);
    seen.insert(names[k]);
  }
  EXPECT_EQ(seen, (std::set<std::string>{"walking", "greeting"}));
}

TEST_F(Conditional, TheConditionMustCoverTheDatasActions) {
  try {
    wae::Trainer t(config(3), options(), *data_);
    ADD_FAILURE() << "3 actions for data of 2 were accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("ModelConfig::actions = 3"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("of which there are 2 (walking, greeting)"), std::string::npos) << e.what();
  }
}

// A conditional run is a run like another: finite losses, and a resumed run continues exactly.
TEST_F(Conditional, AConditionalRunTrainsAndResumesExactly) {
  const std::string path = dir_ + "/conditional.safetensors";
  wae::Trainer straight(config(2), options(), *data_);
  const std::vector<double> all = losses(straight, 6);
  for (double v : all) EXPECT_TRUE(std::isfinite(v));
  EXPECT_TRUE(std::isfinite(straight.validate().reconstruction));
  wae::Trainer first(config(2), options(), *data_);
  losses(first, 3);
  first.save(path);
  wae::Trainer second(config(2), options(), *data_);
  second.resume(path);
  EXPECT_EQ(losses(second, 3), std::vector<double>(all.begin() + 3 * 4, all.end()));  // 4 numbers a step
  // The unconditional model of the same run is another model.
  wae::Trainer plain(config(0), options(), *data_);
  EXPECT_THROW(plain.resume(path), std::runtime_error);
}

// Validation scores each held-out clip under its own label: its reconstruction is the trained
// model's, recomputed here from the clips and their sequences' actions.
TEST_F(Conditional, ValidationLabelsEachClipWithItsAction) {
  const std::string path = dir_ + "/validated.safetensors";
  wae::TrainOptions o = options();
  o.batch = 64;  // every validation clip in one batch
  wae::Trainer t(config(2), o, *data_);
  losses(t, 2);
  t.save(path);
  const wae::TrainedModel m = wae::load_trained_model(path);
  const wae::ClipSampler held_out(data_->validation, 10, 0);
  const std::vector<wae::Clip> grid = held_out.grid(10);
  ASSERT_LE(grid.size(), 64u);
  std::vector<wae::Frames> clips;
  for (const wae::Clip& c : grid) clips.push_back(held_out.frames_of(c));
  const ad::Tensor<float> labels = m.labels(wae::actions_of(held_out, grid));
  const std::vector<wae::Frames> decoded = m.decode_normalized(m.encode(clips, labels), labels);
  double sum = 0;
  long count = 0;
  for (size_t k = 0; k < clips.size(); ++k)
    for (long t = 0; t < clips[k].rows(); ++t)
      for (long g = 0; g < clips[k].cols() / 3; ++g, ++count)
        sum += (decoded[k].row(t).segment(3 * g, 3) - clips[k].row(t).segment(3 * g, 3)).norm();
  EXPECT_NEAR(t.validate().reconstruction, sum / double(count), 1e-5);
}

// The checkpoint carries the condition: the trained model takes each clip's label, decodes one
// code to different motions under different labels, and without labels says what it needs.
TEST_F(Conditional, ATrainedModelTakesEachClipsLabel) {
  const std::string path = dir_ + "/trained.safetensors";
  wae::Trainer t(config(2), options(), *data_);
  losses(t, 2);
  t.save(path);
  const wae::TrainedModel m = wae::load_trained_model(path);
  ASSERT_TRUE(m.conditional());
  EXPECT_EQ(m.actions, (std::vector<std::string>{"walking", "greeting"}));
  const wae::ClipSampler sampler(data_->train, 10, 0);
  const std::vector<wae::Frames> clips = {sampler.frames_of(sampler.grid(10).front()),
                                          sampler.frames_of(sampler.grid(10).back())};
  const ad::Tensor<float> walking = m.labels({"walking", "walking"}), greeting = m.labels({"greeting", "greeting"});
  const ad::Tensor<float> z = m.encode(clips, walking);
  EXPECT_EQ(z.cols(), 3);
  EXPECT_GT((z - m.encode(clips, greeting)).cwiseAbs().maxCoeff(), 1e-5);
  const std::vector<wae::Frames> as_walking = m.decode_normalized(z, walking),
                                 as_greeting = m.decode_normalized(z, greeting);
  EXPECT_GT((as_walking[0] - as_greeting[0]).cwiseAbs().maxCoeff(), 1e-5);
  for (const auto& call : std::vector<std::function<void()>>{[&] { m.encode(clips); }, [&] { m.decode(z); },
                                                             [&] { m.decode(z, m.labels({"walking"})); }}) {
    try {
      call();
      ADD_FAILURE() << "ran without a label a clip";
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find("conditioned on the action (walking, greeting)"), std::string::npos)
          << e.what();
    }
  }
  EXPECT_THROW(m.labels({"sittingdown"}), std::invalid_argument);
  // Fitting codes holds each clip's label fixed through the decoder.
  std::mt19937_64 rng(3);
  const std::vector<wae::Frames> seen(2, wae::Frames::Ones(10, m.config.dims));
  wae::CodeFitOptions o;
  o.iterations = 3;
  const wae::CodeFit fit =
      wae::fit_codes(m, clips, seen, wae::encoder_and_prior_starts(m, clips, 2, rng, walking), o, walking);
  EXPECT_EQ(fit.z.rows(), 2);
  EXPECT_THROW(wae::fit_codes(m, clips, seen, fit.z, o), std::invalid_argument);
}

// An unconditional model's labels are [N, 0]: callers pass them whatever the model is.
TEST_F(Conditional, AnUnconditionalModelTakesEmptyLabels) {
  const std::string path = dir_ + "/plain.safetensors";
  wae::Trainer t(config(0), options(), *data_);
  t.save(path);
  const wae::TrainedModel m = wae::load_trained_model(path);
  EXPECT_FALSE(m.conditional());
  const ad::Tensor<float> none = m.labels({"walking", "anything"});
  EXPECT_EQ(none.rows(), 2);
  EXPECT_EQ(none.cols(), 0);
  const wae::ClipSampler sampler(data_->train, 10, 0);
  const std::vector<wae::Frames> clips = {sampler.frames_of(sampler.grid(10).front())};
  EXPECT_EQ(m.encode(clips, m.labels({"walking"})), m.encode(clips));
  EXPECT_THROW(m.encode(clips, wae::one_hot_actions({"walking"}, {"walking", "greeting"})), std::invalid_argument);
}

}  // namespace
