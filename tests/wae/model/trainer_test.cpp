// The trainer's regularization and schedule options: without them a run keeps its numbers; with
// dropout it changes and still resumes exactly; the learning rate follows the step schedule; AdamW's
// decay, the position term and bad options reach the optimizer and the user.

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "nn/checkpoint.hpp"
#include "nn/schedule.hpp"
#include "tests/wae/model/small_run.hpp"
#include "wae/model/trainer.hpp"

namespace {

namespace fs = std::filesystem;

class TrainerOptions : public testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = small_run::write_folder("trainer", {"walking"}, 20);
    data_ = new wae::MotionData(small_run::load(dir_, {"walking"}));
  }
  static void TearDownTestSuite() {
    delete data_;
    fs::remove_all(dir_);
  }
  static wae::ModelConfig config(double dropout = 0) {
    wae::ModelConfig c;
    c.dims = data_->stats.dims(), c.hidden = 8, c.latent = 3, c.frames = 10, c.dropout = dropout;
    return c;
  }
  static wae::TrainOptions options() { return small_run::options(); }
  static std::vector<double> losses(wae::Trainer& t, int steps) { return small_run::losses(t, steps); }
  static std::vector<float> weights(wae::Trainer& t) {
    std::vector<float> out;
    for (auto& [name, p] : t.model().parameters()) out.insert(out.end(), p->value.data(), p->value.data() + p->size());
    return out;
  }
  static std::string dir_;
  static wae::MotionData* data_;
};
std::string TrainerOptions::dir_;
wae::MotionData* TrainerOptions::data_ = nullptr;

// With p > 0 the training losses and weights differ from p = 0 (the model's own tests show that
// p = 0 is the plain loss to the bit), and validation, an evaluation pass, is deterministic.
TEST_F(TrainerOptions, DropoutChangesTheTrainingLossOnly) {
  wae::Trainer a(config(0), options(), *data_), d(config(0.3), options(), *data_);
  const std::vector<double> la = losses(a, 4), ld = losses(d, 4);
  EXPECT_NE(ld[0], la[0]) << "the first reconstruction";
  EXPECT_NE(weights(d), weights(a));
  for (double v : ld) EXPECT_TRUE(std::isfinite(v));
  // Validation is an evaluation pass: no dropout, the same number twice.
  ASSERT_TRUE(d.has_validation());
  EXPECT_EQ(d.validate().reconstruction, d.validate().reconstruction);
}

// The masks of step s come from (seed, s): a run resumed from step 3 continues as the straight run.
TEST_F(TrainerOptions, ADropoutRunResumesExactly) {
  const std::string path = dir_ + "/dropout.safetensors";
  wae::Trainer straight(config(0.3), options(), *data_);
  const std::vector<double> all = losses(straight, 6);
  wae::Trainer first(config(0.3), options(), *data_);
  losses(first, 3);
  first.save(path);
  wae::Trainer second(config(0.3), options(), *data_);
  second.resume(path);
  const std::vector<double> rest = losses(second, 3);
  EXPECT_EQ(rest, std::vector<double>(all.begin() + 12, all.end()));
  EXPECT_EQ(weights(second), weights(straight));
  // A checkpoint with another dropout is another configuration: refused, naming both.
  wae::Trainer other(config(0.1), options(), *data_);
  EXPECT_THROW(other.resume(path), std::runtime_error);
}

// A checkpoint written before an option existed resumes as if it had the option's default: it
// continues with the default and refuses another value, naming the option.
TEST_F(TrainerOptions, AnOptionACheckpointPredatesIsItsDefault) {
  const std::string path = dir_ + "/predates.safetensors";
  wae::Trainer first(config(), options(), *data_);
  losses(first, 2);
  first.save(path);
  // Blank the option out of the header's train_options (same length: the inner JSON stays valid).
  std::string bytes;
  {
    std::ifstream in(path, std::ios::binary);
    bytes.assign(std::istreambuf_iterator<char>(in), {});
  }
  const std::string option = R"(,\"scheduled_sampling\":0)";
  const std::size_t at = bytes.find(option);
  ASSERT_NE(at, std::string::npos) << "the header spells the option otherwise";
  bytes.replace(at, option.size(), std::string(option.size(), ' '));
  std::ofstream(path, std::ios::binary | std::ios::trunc) << bytes;
  wae::Trainer same(config(), options(), *data_);
  EXPECT_NO_THROW(same.resume(path));
  wae::TrainOptions o = options();
  o.scheduled_sampling = 5;
  wae::Trainer other(config(), o, *data_);
  try {
    other.resume(path);
    ADD_FAILURE() << "resumed with another --scheduled-sampling";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(
                  "TrainOptions::scheduled_sampling = 0 (this run: TrainOptions::scheduled_sampling = 5)"),
              std::string::npos)
        << e.what();
  }
}

TEST_F(TrainerOptions, DropoutGeneratorIsAFunctionOfSeedAndStep) {
  EXPECT_EQ(wae::Trainer::dropout_generator(1, 5)(), wae::Trainer::dropout_generator(1, 5)());
  EXPECT_NE(wae::Trainer::dropout_generator(1, 5)(), wae::Trainer::dropout_generator(1, 6)());
  EXPECT_NE(wae::Trainer::dropout_generator(1, 5)(), wae::Trainer::dropout_generator(2, 5)());
  EXPECT_NE(wae::Trainer::dropout_generator(1, 0)(), wae::Trainer::dropout_generator(1ull << 32, 0)());
}

// The learning rate a step uses: per epoch by default (the formula before StepDecay existed), or
// every k steps after a warmup.
TEST_F(TrainerOptions, LearningRateFollowsTheStepSchedule) {
  wae::TrainOptions o = options();
  o.lr_decay = 0.5;
  wae::Trainer per_epoch(config(), o, *data_);
  const long epoch = per_epoch.epoch_steps();
  ASSERT_LE(epoch, 20) << "the loop below must cross an epoch's end to see a decay";
  for (long s = 0; s < epoch + 2; ++s) {
    const double expected = o.lr * std::pow(0.5, double(s / epoch));
    EXPECT_EQ(per_epoch.step().lr, expected) << "step " << s;
  }
  o.lr_decay_every = 2;
  o.warmup = 3;
  wae::Trainer scheduled(config(), o, *data_);
  const nn::StepDecay d(o.lr, 0.5, 2, 3);
  const double expected[] = {o.lr / 3, o.lr * 2 / 3, o.lr * 0.5, o.lr * 0.5, o.lr * 0.25};
  for (long s = 0; s < 5; ++s) {
    const double lr = scheduled.step().lr;
    EXPECT_EQ(lr, d.lr(s)) << "step " << s;
    EXPECT_DOUBLE_EQ(lr, expected[s]) << "step " << s;
  }
}

// --scheduled-sampling N: ε falls linearly from 1 to 0 over N steps and reaches the training pass
// (the losses differ from ε = 0), while validation, an evaluation pass, never feeds the target.
TEST_F(TrainerOptions, ScheduledSamplingFallsFromOneToZero) {
  wae::TrainOptions o = options();
  wae::Trainer plain(config(), o, *data_);
  EXPECT_EQ(plain.teacher_probability(0), 0.0);
  o.scheduled_sampling = 4;
  wae::Trainer scheduled(config(), o, *data_);
  const double expected[] = {1, 0.75, 0.5, 0.25, 0, 0};
  for (long s = 0; s < 6; ++s) EXPECT_DOUBLE_EQ(scheduled.teacher_probability(s), expected[s]) << "step " << s;
  EXPECT_EQ(plain.validate().reconstruction, scheduled.validate().reconstruction);
  EXPECT_NE(plain.step().reconstruction, scheduled.step().reconstruction);
  o.scheduled_sampling = -1;
  EXPECT_THROW(wae::Trainer(config(), o, *data_), std::invalid_argument);
}

// --weight-decay reaches the optimizer: a strong decay shrinks the weights within a few steps.
// (λ = 0 is Adam to the bit: tests/nn/adamw_test.cpp.)
TEST_F(TrainerOptions, WeightDecayShrinksTheWeights) {
  wae::TrainOptions o = options();
  wae::Trainer plain(config(), o, *data_);
  o.weight_decay = 5;  // lr·λ = 0.05 a step: visible in a few steps
  wae::Trainer decayed(config(), o, *data_);
  losses(plain, 5), losses(decayed, 5);
  double norm_plain = 0, norm_decayed = 0;
  for (float w : weights(plain)) norm_plain += double(w) * w;
  for (float w : weights(decayed)) norm_decayed += double(w) * w;
  EXPECT_LT(norm_decayed, 0.8 * norm_plain);
}

TEST_F(TrainerOptions, BadOptionsNameTheOption) {
  auto message = [&](const wae::ModelConfig& c, const wae::TrainOptions& o) {
    try {
      wae::Trainer t(c, o, *data_);
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  wae::TrainOptions o = options();
  EXPECT_NE(message(config(1.0), o).find("ModelConfig::dropout = 1"), std::string::npos);
  EXPECT_NE(message(config(-0.1), o).find("ModelConfig::dropout = -0.1"), std::string::npos);
  o.weight_decay = -1;
  EXPECT_NE(message(config(), o).find("TrainOptions::weight_decay = -1"), std::string::npos);
  o = options();
  o.lr_decay_every = -2;
  EXPECT_NE(message(config(), o).find("TrainOptions::lr_decay_every = -2"), std::string::npos);
  o = options();
  o.warmup = -3;
  EXPECT_NE(message(config(), o).find("TrainOptions::warmup = -3"), std::string::npos);
  wae::ModelConfig c = config();
  c.accel_match_weight = -1;
  EXPECT_NE(message(c, options()).find("ModelConfig::accel_match_weight = -1: must be finite and ≥ 0"),
            std::string::npos);
  c = config();
  c.mmd_weight = INFINITY;
  EXPECT_NE(message(c, options()).find("ModelConfig::mmd_weight = inf: must be finite"), std::string::npos);
  c = config();
  c.sample_moments = 1, c.frames = 2;
  EXPECT_NE(message(c, options()).find("ModelConfig::frames = 2: the samples' moment terms need clips of 3 frames"),
            std::string::npos)
      << message(c, options());
  c.sample_moments = 0, c.sample_mmd = 1;
  EXPECT_NE(message(c, options()).find("ModelConfig::frames = 2: the samples' moment terms need clips of 3 frames"),
            std::string::npos)
      << message(c, options());
  c.sample_mmd = 0, c.sample_covariance = 1;
  EXPECT_NE(message(c, options()).find("ModelConfig::frames = 2: the samples' moment terms need clips of 3 frames"),
            std::string::npos)
      << message(c, options());
}

// With config.sample_units_from_training the samples' terms take their units from the training
// set: every clip's features (fewer clips than the trainer spreads its 4,096 over), a function of
// the data alone (two seeds, the same units; tests/apps/distributed_test.cpp runs them over two
// ranks). A step then scores the same batch and prior draws with other values of those terms than
// a run in the batch's own units. Without any samples' term, or with a conditional model, the
// option is an error.
TEST_F(TrainerOptions, TheSamplesTermsCanTakeTheTrainingSetsUnits) {
  wae::ModelConfig c = config();
  c.sample_moments = 1, c.sample_covariance = 1;
  wae::Trainer batch_units(c, options(), *data_);
  EXPECT_EQ(batch_units.sample_units(), nullptr);
  c.sample_units_from_training = true;
  wae::TrainOptions other = options();
  other.seed = 9;
  wae::Trainer fixed(c, options(), *data_), fixed_other(c, other, *data_);
  ASSERT_NE(fixed.sample_units(), nullptr);
  ASSERT_NE(fixed_other.sample_units(), nullptr);
  EXPECT_EQ(fixed.sample_units()->mean, fixed_other.sample_units()->mean);
  EXPECT_EQ(fixed.sample_units()->inverse, fixed_other.sample_units()->inverse);

  const wae::ClipSampler sampler(data_->train, int(c.frames));
  const std::vector<wae::Clip> all = sampler.grid(1);
  ASSERT_GT(all.size(), 256u) << "the trainer's features are taken 256 clips at a time: cover two chunks";
  ASSERT_LT(all.size(), 4096u);
  const ad::Index B = ad::Index(all.size());
  ad::Tensor<float> X(c.frames * B, c.dims), target(c.frames * B, c.dims);
  sampler.fill(all, X, target);
  ad::Tape<float> tape;
  const wae::FeatureUnits<float> expected = wae::units_of(wae::clip_moments(tape.constant(target), B).value());
  ASSERT_EQ(fixed.sample_units()->mean.cols(), 4 * c.dims);
  EXPECT_LT((fixed.sample_units()->mean - expected.mean).cwiseAbs().maxCoeff(), 1e-5);
  EXPECT_LT(((fixed.sample_units()->inverse - expected.inverse).array() / expected.inverse.array()).abs().maxCoeff(),
            1e-4);

  const wae::StepLosses a = batch_units.step(), b = fixed.step();
  EXPECT_EQ(a.reconstruction, b.reconstruction) << "the same batch, weights and draws";
  EXPECT_NE(a.sample_covariance, b.sample_covariance);
  EXPECT_NE(a.sample_moments, b.sample_moments);
  EXPECT_TRUE(std::isfinite(b.sample_covariance) && std::isfinite(b.sample_moments));

  c.sample_moments = c.sample_covariance = 0;
  try {
    wae::Trainer none(c, options(), *data_);
    ADD_FAILURE() << "sample_units_from_training without a samples' term was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("ModelConfig::sample_units_from_training"), std::string::npos) << e.what();
  }
  c.sample_covariance = 1, c.actions = 1;
  try {
    wae::Trainer conditional(c, options(), *data_);
    ADD_FAILURE() << "sample_units_from_training with a conditional model was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("conditioned"), std::string::npos) << e.what();
  }
}

// A step's phases (what `motion-wae bench` reports) each take time, and together no more than the
// step.
TEST_F(TrainerOptions, StepPhasesAddUpToAtMostTheStep) {
  wae::Trainer t(config(), options(), *data_);
  for (int s = 0; s < 3; ++s) {
    const auto t0 = std::chrono::steady_clock::now();
    const wae::StepLosses l = t.step();
    const double step = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    EXPECT_GT(l.forward_seconds, 0);
    EXPECT_GT(l.backward_seconds, 0);
    EXPECT_GT(l.update_seconds, 0);
    EXPECT_LE(l.forward_seconds + l.backward_seconds + l.update_seconds, step);
  }
}

}  // namespace

// With a position weight the joint-position term joins the step's loss (weighted), and the
// gradient it adds changes the update; without one the term is 0 and the run is the plain one.
TEST_F(TrainerOptions, ThePositionTermJoinsTheLoss) {
  wae::ModelConfig c = config();
  c.position_weight = 5;
  wae::Trainer with(c, options(), *data_), plain(config(), options(), *data_);
  const wae::StepLosses l = with.step(), p = plain.step();
  EXPECT_GT(l.position, 0);
  EXPECT_EQ(p.position, 0);
  EXPECT_EQ(l.reconstruction, p.reconstruction);  // the same weights and batch before the first update
  EXPECT_NEAR(l.total, l.reconstruction + c.mmd_weight * l.mmd + 5 * l.position, 1e-6 * l.total);
  EXPECT_NE(weights(with), weights(plain));
}

// With a critic, a step reports both players' losses (total holds the decoder's, weighted), and
// a run resumed from step 3 continues as the straight run: the critic's weights and its Adam's
// moments travel in the checkpoint. Its weights alone load into the model without the critic.
TEST_F(TrainerOptions, ACriticRunResumesExactly) {
  wae::ModelConfig c = config(0.2);  // dropout: the critic's masks come from the step's generator
  c.adversarial_weight = 0.5;
  c.dual_decoder = true;
  const std::string path = dir_ + "/critic.safetensors";
  wae::Trainer straight(c, options(), *data_);
  const wae::StepLosses l = straight.step();
  EXPECT_GT(l.adversarial, 0);
  EXPECT_GT(l.critic, 0);
  EXPECT_GT(l.second_reconstruction, 0);
  EXPECT_GT(l.total, l.reconstruction + c.mmd_weight * l.mmd + 0.5 * l.adversarial + l.second_reconstruction);
  const std::vector<double> all = losses(straight, 5);
  wae::Trainer first(c, options(), *data_);
  losses(first, 3);
  first.save(path);
  wae::Trainer second(c, options(), *data_);
  second.resume(path);
  const std::vector<double> rest = losses(second, 3);
  EXPECT_EQ(rest, std::vector<double>(all.begin() + 8, all.end()));
  EXPECT_EQ(weights(second), weights(straight));
  // Had the critic not been restored, the decoders' gradients (through its term) would differ above.
  const nn::SafetensorsFile file = nn::read_safetensors(path);
  EXPECT_NE(file.find("training.critic.conv1.weight"), nullptr);
  EXPECT_NE(file.find("optimizer.exp_avg.training.critic.score.bias"), nullptr);
  std::mt19937_64 unused(0);
  wae::SequentialWAE<float> model(c, unused);
  nn::load_parameters(path, model);
  EXPECT_EQ(model.encoder.weight_ih.value, first.model().encoder.weight_ih.value);
}
