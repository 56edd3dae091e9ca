#include "wae/model/trainer.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include <fmt/format.h>
#include <fmt/ranges.h>
#include <nlohmann/json.hpp>

#include "autodiff/random.hpp"
#include "nn/checkpoint.hpp"
#include "nn/clip.hpp"
#include "nn/schedule.hpp"
#include "wae/model/action_condition.hpp"

namespace wae {

namespace {

// At most this many held-out clips are scored by validate(), evenly spread over the held-out frames.
constexpr std::size_t kValidationClips = 256;

// The fixed units of the samples' terms (config.sample_units_from_training) are those of this many
// training clips' features, evenly spread over every clip start (mirrored copies included when the
// run trains on them), at the recorded speed (the samples should move like the recordings, whatever
// the augmentation): a std from n clips has a relative standard error of about 1/√(2n), 1.1 % at
// 4,096 (more, as neighbouring clips overlap), the same at every step.
constexpr std::size_t kUnitClips = 4096;

FeatureUnits<float> training_units(const ClipSampler& sampler) {
  const std::vector<Clip> all = spread(sampler.grid(1), kUnitClips);
  if (all.size() < 2)
    throw std::invalid_argument(
        fmt::format("ModelConfig::sample_units_from_training = true: the training data holds {} clip of {} frames; the "
                    "units' std needs 2 or more",
                    all.size(), sampler.frames()));
  const ad::Index T = sampler.frames(), D = sampler.dims();
  constexpr std::size_t kChunk = 256;
  ad::Tensor<float> features(ad::Index(all.size()), 4 * D), inputs, targets;
  ad::Tape<float> tape;
  const ad::NoGrad<float> no_grad(tape);
  for (std::size_t begin = 0; begin < all.size(); begin += kChunk) {
    const std::vector<Clip> clips(all.begin() + long(begin), all.begin() + long(std::min(all.size(), begin + kChunk)));
    const ad::Index B = ad::Index(clips.size());
    inputs.resize(T * B, D), targets.resize(T * B, D);
    sampler.fill(clips, inputs, targets);
    tape.clear();
    features.middleRows(ad::Index(begin), B) = clip_moments(tape.constant(targets), B).value();
  }
  return units_of(features);
}

nlohmann::json options_json(const TrainOptions& o) {
  return {{"batch", o.batch},
          {"lr", o.lr},
          {"lr_decay", o.lr_decay},
          {"clip", o.clip},
          {"optimizer", o.optimizer},
          {"momentum", o.momentum},
          {"seed", o.seed},
          {"lr_decay_every", o.lr_decay_every},
          {"warmup", o.warmup},
          {"weight_decay", o.weight_decay},
          {"speed_min", o.speed_min},
          {"speed_max", o.speed_max},
          {"input_noise", o.input_noise},
          {"scheduled_sampling", o.scheduled_sampling}};
}

void check_options(const ModelConfig& c, const TrainOptions& o) {
  if (o.batch < 2)
    throw std::invalid_argument(
        fmt::format("TrainOptions::batch = {}: the MMD needs at least 2 clips a batch", o.batch));
  if (!(o.lr > 0) || !std::isfinite(o.lr))
    throw std::invalid_argument(fmt::format("TrainOptions::lr = {}: must be > 0", o.lr));
  if (!(o.lr_decay > 0 && o.lr_decay <= 1))
    throw std::invalid_argument(fmt::format("TrainOptions::lr_decay = {}: must be in (0, 1]", o.lr_decay));
  if (!(o.clip >= 0) || !std::isfinite(o.clip))
    throw std::invalid_argument(fmt::format("TrainOptions::clip = {}: must be ≥ 0 (0 disables clipping)", o.clip));
  if (o.optimizer != "adam" && o.optimizer != "sgd")
    throw std::invalid_argument(fmt::format("TrainOptions::optimizer = {}: expected adam or sgd", o.optimizer));
  for (const auto& [key, weight] : loss_weights(c))
    if (!(weight >= 0) || !std::isfinite(weight))
      throw std::invalid_argument(fmt::format("ModelConfig::{} = {}: must be finite and ≥ 0", key, weight));
  if (c.adversarial_weight > 0 && c.frames < Critic<float>::kMinFrames)
    throw std::invalid_argument(fmt::format("ModelConfig::frames = {}: the critic needs clips of {} frames or more",
                                            c.frames, Critic<float>::kMinFrames));
  if ((c.sample_moments > 0 || c.sample_mmd > 0 || c.sample_covariance > 0) && c.frames < 3)
    throw std::invalid_argument(
        fmt::format("ModelConfig::frames = {}: the samples' moment terms need clips of 3 frames or more", c.frames));
  if (c.sample_units_from_training && !(c.sample_moments > 0 || c.sample_mmd > 0 || c.sample_covariance > 0))
    throw std::invalid_argument(
        "ModelConfig::sample_units_from_training = true: sets the units of the samples' terms, but none of "
        "ModelConfig::sample_moments, ModelConfig::sample_mmd, ModelConfig::sample_covariance is > 0");
  // The moment term's target is then the training set's mean: a conditional model's samples, decoded
  // with the batch's actions, would be pulled to the mean of all actions.
  if (c.sample_units_from_training && c.actions > 0)
    throw std::invalid_argument(
        "ModelConfig::sample_units_from_training = true: the training set's units are those of all actions, "
        "and the model is conditioned on them (ModelConfig::actions > 0): use the batch's units");
  if (c.adversarial_samples && !(c.adversarial_weight > 0))
    throw std::invalid_argument(
        "ModelConfig::adversarial_samples = true: needs a critic, ModelConfig::adversarial_weight > 0");
  if (c.condition_every_step && c.actions == 0)
    throw std::invalid_argument(
        "ModelConfig::condition_every_step = true: needs a model conditioned on the action, "
        "and ModelConfig::actions = 0");
  if (c.conditional_mmd > 0 && c.actions == 0)
    throw std::invalid_argument(
        fmt::format("ModelConfig::conditional_mmd = {}: needs a model conditioned on the action, "
                    "and ModelConfig::actions = 0",
                    c.conditional_mmd));
  if (!(c.dropout >= 0 && c.dropout < 1))
    throw std::invalid_argument(fmt::format("ModelConfig::dropout = {}: must be in [0, 1)", c.dropout));
  if (!(o.weight_decay >= 0) || !std::isfinite(o.weight_decay))
    throw std::invalid_argument(fmt::format("TrainOptions::weight_decay = {}: must be finite and ≥ 0", o.weight_decay));
  if (o.lr_decay_every < 0)
    throw std::invalid_argument(
        fmt::format("TrainOptions::lr_decay_every = {}: must be ≥ 0 (0: once an epoch)", o.lr_decay_every));
  if (o.warmup < 0) throw std::invalid_argument(fmt::format("TrainOptions::warmup = {}: must be ≥ 0", o.warmup));
  if (!(o.speed_min > 0 && o.speed_min <= o.speed_max && std::isfinite(o.speed_max)))
    throw std::invalid_argument(fmt::format(
        "TrainOptions::speed_min = {}, TrainOptions::speed_max = {}: need 0 < min ≤ max (1 and 1 play the clips "
        "as recorded)",
        o.speed_min, o.speed_max));
  if (o.scheduled_sampling < 0)
    throw std::invalid_argument(
        fmt::format("TrainOptions::scheduled_sampling = {}: must be ≥ 0 (0: none)", o.scheduled_sampling));
  if (!(o.input_noise >= 0) || !std::isfinite(o.input_noise))
    throw std::invalid_argument(fmt::format("TrainOptions::input_noise = {}: must be ≥ 0", o.input_noise));
}

constexpr const char* kCriticPrefix = "training.critic.";

// The model and its critic as one module, for a checkpoint: the critic's parameters under
// kCriticPrefix. Both are the trainer's own (not const), which loading writes through.
class WithCritic : public nn::Module<float> {
 public:
  WithCritic(const nn::Module<float>& model, const nn::Module<float>& critic) : model_(model), critic_(critic) {}
  void collect(const std::string& prefix, nn::ConstNamedParameters<float>& out) const override {
    model_.collect(prefix, out);
    critic_.collect(prefix + kCriticPrefix, out);
  }

 private:
  const nn::Module<float>& model_;
  const nn::Module<float>& critic_;
};

// The model's optimizer and the critic's as one, for a checkpoint: their states side by side (the
// critic's named after its parameters' checkpoint names), and one step count, which both share.
template <typename Optimizer>
class WithCriticOptimizer {
 public:
  WithCriticOptimizer(const Optimizer& model, const nn::Adam<float>& critic) : model_(model), critic_(critic) {}
  std::vector<std::pair<std::string, const ad::Tensor<float>*>> state() const {
    auto all = model_.state();
    for (const auto& entry : critic_.state()) all.push_back(entry);
    return all;
  }
  std::vector<std::pair<std::string, ad::Tensor<float>*>> state() {
    std::vector<std::pair<std::string, ad::Tensor<float>*>> out;
    for (const auto& [name, t] : std::as_const(*this).state())
      out.emplace_back(name, const_cast<ad::Tensor<float>*>(t));
    return out;
  }
  long step_count() const { return model_.step_count(); }
  void set_step_count(long t) {
    const_cast<Optimizer&>(model_).set_step_count(t);
    const_cast<nn::Adam<float>&>(critic_).set_step_count(t);
  }

 private:
  const Optimizer& model_;
  const nn::Adam<float>& critic_;
};

}  // namespace

Trainer::Optimizer Trainer::make_optimizer(SequentialWAE<float>& model, const TrainOptions& o) {
  if (o.optimizer == "sgd") {
    typename nn::SGD<float>::Options s;
    s.lr = o.lr;
    s.momentum = o.momentum;
    s.weight_decay = o.weight_decay;
    return Optimizer(std::in_place_type<nn::SGD<float>>, model.parameters(), s);
  }
  typename nn::Adam<float>::Options a;
  a.lr = o.lr;
  a.weight_decay = o.weight_decay;
  a.decoupled = true;  // AdamW: with weight_decay 0 the same bits as Adam
  return Optimizer(std::in_place_type<nn::Adam<float>>, model.parameters(), a);
}

Trainer::Trainer(const ModelConfig& config, const TrainOptions& options, const MotionData& data,
                 nn::Communicator& ranks)
    : config_((check_options(config, options), config)),
      options_(options),
      stats_(data.stats),
      actions_(data.actions),
      mirrored_(std::any_of(data.train.begin(), data.train.end(), [](const Sequence& s) { return s.mirrored; })),
      rng_(options.seed),
      model_(config, rng_),
      optimizer_(make_optimizer(model_, options)),
      sampler_(data.train, static_cast<int>(config.frames), options.seed),
      ranks_(ranks) {
  if (options.batch < ranks.size())
    throw std::invalid_argument(
        fmt::format("TrainOptions::batch = {}: the batch is split over {} processes, and each needs a clip or more",
                    options.batch, ranks.size()));
  shard_ = nn::BatchShard::of(options.batch, ranks.rank(), ranks.size());
  if (sampler_.dims() != config.dims)
    throw std::invalid_argument(fmt::format("model has {} dims but the data has {}", config.dims, sampler_.dims()));
  if (config.actions > 0 && config.actions != long(actions_.size()))
    throw std::invalid_argument(
        fmt::format("ModelConfig::actions = {}: the model is conditioned on the data's actions, "
                    "of which there are {} ({})",
                    config.actions, actions_.size(), fmt::join(actions_, ", ")));
  long frames = 0;
  for (const Sequence& s : sampler_.sequences()) frames += static_cast<long>(s.frames.rows());
  epoch_steps_ = std::max(1L, frames / (options.batch * config.frames));
  try {
    if (!data.validation.empty())
      held_out_ = std::make_unique<ClipSampler>(data.validation, static_cast<int>(config.frames), 0);
  } catch (const std::invalid_argument&) {
    held_out_.reset();  // no held-out sequence is long enough: validate() reports NaN
  }
  if (held_out_) validation_clips_ = spread(held_out_->grid(static_cast<int>(config.frames)), kValidationClips);
  if (config.position_weight > 0)
    positions_ = std::make_unique<PositionLoss<float>>(data.stats, position_std(data.train, data.stats));
  if (config.sample_units_from_training)
    sample_units_ = std::make_unique<FeatureUnits<float>>(training_units(sampler_));
  if (config.adversarial_weight > 0) {
    critic_ = std::make_unique<Critic<float>>(config.dims, rng_);
    typename nn::Adam<float>::Options a;
    a.lr = options.lr;
    critic_optimizer_ = std::make_unique<nn::Adam<float>>(critic_parameters(), a);
  }
  X_.resize(config.frames * options.batch, config.dims);
  target_.resize(config.frames * options.batch, config.dims);
  prior_.resize(options.batch, config.latent);
}

long Trainer::step_count() const {
  return std::visit([](const auto& o) { return o.step_count(); }, optimizer_);
}

double Trainer::lr() const {
  const long every = options_.lr_decay_every > 0 ? options_.lr_decay_every : epoch_steps_;
  return nn::StepDecay(options_.lr, options_.lr_decay, every, options_.warmup).lr(step_count());
}

double Trainer::teacher_probability(long steps_taken) const {
  if (options_.scheduled_sampling == 0) return 0;
  return std::max(0.0, 1.0 - double(steps_taken) / double(options_.scheduled_sampling));
}

std::mt19937_64 Trainer::dropout_generator(std::uint64_t seed, long steps_taken) {
  const auto step = static_cast<std::uint64_t>(steps_taken);
  // seed_seq's mixing is specified by the standard: the same masks with any library.
  std::seed_seq seq{std::uint32_t(seed), std::uint32_t(seed >> 32), std::uint32_t(step), std::uint32_t(step >> 32),
                    std::uint32_t(0xd20u)};
  return std::mt19937_64(seq);
}

void Trainer::draw_prior(ad::Tensor<float>& prior, std::mt19937_64& rng) const {
  for (ad::Index k = 0; k < prior.size(); ++k) prior.data()[k] = float(ad::standard_normal(rng));
}

ad::Tensor<float> Trainer::labels_of(const ClipSampler& sampler, const std::vector<Clip>& clips) const {
  if (config_.actions == 0) return ad::Tensor<float>(ad::Index(clips.size()), 0);
  return one_hot_actions(actions_of(sampler, clips), actions_);
}

StepLosses Trainer::run(const ad::Tensor<float>& X, const ad::Tensor<float>& target, const ad::Tensor<float>& prior,
                        const ad::Tensor<float>& labels, bool train) {
  using Clock = std::chrono::steady_clock;
  const auto seconds_since = [](Clock::time_point t) {
    return std::chrono::duration<double>(Clock::now() - t).count();
  };
  auto phase_start = Clock::now();
  tape_.clear();
  const ad::NoGrad<float> no_grad(tape_, /*active=*/!train);  // validation records no gradients
  model_.place_on(tape_);
  std::mt19937_64 masks = dropout_generator(options_.seed, step_count());
  const nn::BatchShard shard = train ? shard_ : nn::BatchShard{};  // validate() splits its batches, not the clips
  const ForwardMode mode =
      train ? ForwardMode::train(masks, teacher_probability(step_count()), shard) : ForwardMode::evaluation();
  GatherCodes<float> gather;
  if (!shard.whole()) {
    gather = [&](const ad::Tensor<float>& mine) {
      std::vector<int> counts;
      for (const ad::Index c : nn::BatchShard::counts(shard.total, ranks_.size()))
        counts.push_back(int(c * mine.cols()));
      gathered_.resize(shard.total, mine.cols());
      ranks_.gather(mine.data(), gathered_.data(), counts);
      return gathered_;
    };
  }
  if (critic_) critic_->place_on(tape_, /*requires_grad=*/false);  // this loss trains the decoders, not it
  const ad::Index clips = X.rows() / config_.frames;
  LossContext<float> context{positions_.get(), critic_.get(), {}, {}, sample_units_.get()};
  if (config_.actions > 0) context.labels = tape_.constant(labels);
  // The conditional MMD's labels of every rank's codes: the step's whole batch's.
  if (config_.conditional_mmd > 0 && !shard.whole()) context.batch_labels = tape_.constant(labels_);
  const Losses<float> l =
      wae_loss(model_, tape_.constant(X), tape_.constant(target), tape_.constant(prior), clips, mode, gather, context);
  const double forward_seconds = seconds_since(phase_start);
  // The batch's means: each rank's loss holds its part of the distances and the whole MMD.
  const auto value_of = [](ad::Var<float> term) { return term.is_live() ? term.value()(0, 0) : 0.0f; };
  constexpr std::size_t kParts = 10;
  float parts[kParts] = {l.reconstruction.value()(0, 0),
                         value_of(l.velocity),
                         value_of(l.position),
                         value_of(l.consistency),
                         value_of(l.adversarial),
                         value_of(l.second_reconstruction),
                         value_of(l.second),
                         value_of(l.adversarial_samples),
                         value_of(l.speed_match),
                         value_of(l.accel_match)};
  StepLosses out;
  out.forward_seconds = forward_seconds;
  out.mmd = l.mmd.value()(0, 0);
  out.action_mmd = value_of(l.action_mmd);
  out.sample_moments = value_of(l.sample_moments);  // like the MMD, the whole batch's on every rank
  out.sample_mmd = value_of(l.sample_mmd);          // likewise
  out.sample_covariance = value_of(l.sample_covariance);
  out.lr = lr();
  const auto finish = [&] {
    out.reconstruction = parts[0];
    out.position = parts[2], out.consistency = parts[3], out.adversarial = parts[4];
    out.second_reconstruction = parts[5], out.adversarial_samples = parts[7], out.speed_match = parts[8];
    out.accel_match = parts[9];
    out.total = out.reconstruction + config_.mmd_weight * out.mmd + config_.velocity_weight * double(parts[1]) +
                config_.speed_match_weight * out.speed_match + config_.accel_match_weight * out.accel_match +
                config_.sample_moments * out.sample_moments + config_.sample_mmd * out.sample_mmd +
                config_.sample_covariance * out.sample_covariance + config_.position_weight * out.position +
                config_.latent_consistency * out.consistency +
                config_.adversarial_weight * (out.adversarial + out.adversarial_samples) + double(parts[6]) +
                config_.conditional_mmd * out.action_mmd;
    out.exchange_seconds = ranks_.take_seconds();
  };
  if (!train) {
    finish();
    return out;
  }
  // The backward runs even when the loss is not finite: only the sum over the ranks tells every rank.
  phase_start = Clock::now();
  tape_.backward(l.total);
  out.backward_seconds = seconds_since(phase_start);
  phase_start = Clock::now();
  model_.replace_grads();
  nn::NamedParameters<float> params = model_.parameters();
  sum_over_ranks(params, parts, kParts);
  finish();
  if (!std::isfinite(out.total))
    throw std::runtime_error(fmt::format("step {}: the loss is not finite (total {}: reconstruction {}, mmd {})",
                                         step_count() + 1, out.total, out.reconstruction, out.mmd));
  try {
    out.grad_norm = nn::grad_norm(params);  // throws, naming the parameter, on a non-finite gradient
  } catch (const std::runtime_error& e) {
    throw std::runtime_error(fmt::format("step {}: {}", step_count() + 1, e.what()));
  }
  // Clipping's factor goes into the optimizer's step, which scales each gradient as it reads it.
  const double clip_scale = options_.clip > 0 ? nn::clip_factor(out.grad_norm, options_.clip) : 1.0;
  // The critic steps before the model, at the same rate: its step reads only this step's decoded
  // clips, and a failure in it (a non-finite gradient) then leaves both unchanged.
  if (critic_) out.critic = critic_step(l, target, clips, masks, out.lr);
  std::visit(
      [&](auto& o) {
        o.set_lr(out.lr);
        o.step(clip_scale);
      },
      optimizer_);
  out.update_seconds = seconds_since(phase_start);
  return out;
}

nn::NamedParameters<float> Trainer::critic_parameters() {
  nn::NamedParameters<float> named;
  for (auto& [name, p] : critic_->parameters()) named.emplace_back(kCriticPrefix + name, p);
  return named;
}

double Trainer::critic_step(const Losses<float>& l, const ad::Tensor<float>& real, ad::Index clips,
                            std::mt19937_64& masks, double lr) {
  critic_tape_.clear();
  critic_->place_on(critic_tape_);
  const ad::Var<float> target = critic_tape_.constant(real);
  // One L_C for each kind of fake (the decoders', the prior draws'), each against the real clips,
  // as the anchor sums one for each of its two decoders.
  ad::Var<float> loss = critic_loss(*critic_, critic_tape_.constant(l.decoded.value()), target, clips, &masks, shard_);
  // The prior draws are decoded for the samples' moment term too; the critic learns on them only
  // when it judges them (config.adversarial_samples).
  for (const ad::Var<float>& fake : {l.second_decoded, config_.adversarial_samples ? l.sampled : ad::Var<float>{}})
    if (fake.is_live())
      loss = loss + critic_loss(*critic_, critic_tape_.constant(fake.value()), target, clips, &masks, shard_);
  if (!shard_.whole()) loss = ad::scale(loss, double(shard_.count) / double(shard_.total));  // this rank's part
  critic_tape_.backward(loss);
  critic_->replace_grads();
  nn::NamedParameters<float> params = critic_parameters();
  float value = loss.value()(0, 0);
  sum_over_ranks(params, &value, 1);
  critic_optimizer_->set_lr(lr);
  critic_optimizer_->step();
  return value;
}

void Trainer::sum_over_ranks(nn::NamedParameters<float>& params, float* losses, std::size_t count) {
  if (ranks_.size() == 1) return;
  flat_.clear();
  for (auto& [name, p] : params) flat_.insert(flat_.end(), p->grad.data(), p->grad.data() + p->grad.size());
  flat_.insert(flat_.end(), losses, losses + count);
  ranks_.sum(flat_.data(), flat_.size());
  const float* next = flat_.data();
  for (auto& [name, p] : params) {
    std::copy(next, next + p->grad.size(), p->grad.data());
    next += p->grad.size();
  }
  std::copy(next, next + count, losses);
}

StepLosses Trainer::step() {
  std::vector<Clip> clips;
  for (long b = 0; b < options_.batch; ++b) clips.push_back(sampler_.draw(rng_));
  std::vector<double> speeds;
  if (options_.speed_min != 1 || options_.speed_max != 1) {
    for (long b = 0; b < options_.batch; ++b)
      speeds.push_back(ad::uniform_real(rng_, options_.speed_min, options_.speed_max));
  }
  sampler_.fill(clips, X_, target_, speeds);
  if (options_.input_noise > 0) {
    for (ad::Index k = 0; k < X_.size(); ++k) X_.data()[k] += float(options_.input_noise * ad::standard_normal(rng_));
  }
  draw_prior(prior_, rng_);
  labels_ = labels_of(sampler_, clips);
  if (shard_.whole()) return run(X_, target_, prior_, labels_, true);
  // Every rank draws the whole batch, as one process would, and runs its clips of it.
  X_mine_ = shard_.rows_of(X_);
  target_mine_ = shard_.rows_of(target_);
  labels_mine_ = shard_.rows_of(labels_);
  return run(X_mine_, target_mine_, prior_, labels_mine_, true);
}

StepLosses Trainer::validate() {
  StepLosses mean;
  if (validation_clips_.size() < 2) {
    mean.reconstruction = mean.mmd = mean.total = std::nan("");
    return mean;
  }
  std::mt19937_64 rng(options_.seed ^ 0x5eed);  // the same prior samples at every validation
  // Each rank scores every N-th batch (each batch's MMD is its own), and the sums are summed.
  double sums[4] = {0, 0, 0, 0};  // weighted reconstruction, mmd, total; the weight
  long k = 0;
  for (std::size_t begin = 0; begin + 1 < validation_clips_.size(); begin += std::size_t(options_.batch), ++k) {
    const std::size_t end = std::min(validation_clips_.size(), begin + std::size_t(options_.batch));
    const std::vector<Clip> clips(validation_clips_.begin() + long(begin), validation_clips_.begin() + long(end));
    const ad::Index B = ad::Index(clips.size());
    if (B < 2) break;
    ad::Tensor<float> prior(B, config_.latent);
    draw_prior(prior, rng);  // on every rank: the generator passes every batch's samples
    if (k % ranks_.size() != ranks_.rank()) continue;
    ad::Tensor<float> X(config_.frames * B, config_.dims), target(config_.frames * B, config_.dims);
    held_out_->fill(clips, X, target);
    const StepLosses l = run(X, target, prior, labels_of(*held_out_, clips), false);
    sums[0] += double(B) * l.reconstruction;
    sums[1] += double(B) * l.mmd;
    sums[2] += double(B) * l.total;
    sums[3] += double(B);
  }
  ranks_.sum(sums, 4);
  mean.reconstruction = sums[0] / sums[3];
  mean.mmd = sums[1] / sums[3];
  mean.total = sums[2] / sums[3];
  mean.lr = lr();
  mean.exchange_seconds = ranks_.take_seconds();
  return mean;
}

std::map<std::string, std::string> Trainer::metadata() const {
  return {{"format", "motion-wae checkpoint 1"},        {"config", to_json(config_).dump()},
          {"normalization", stats_.to_json()},          {"train_options", options_json(options_).dump()},
          {"actions", nlohmann::json(actions_).dump()}, {"mirrored", nlohmann::json(mirrored_).dump()}};
}

void Trainer::save(const std::string& path, const std::map<std::string, std::string>& extra) const {
  std::map<std::string, std::string> meta = metadata();
  meta.insert(extra.begin(), extra.end());
  std::visit(
      [&](const auto& o) {
        if (!critic_) return nn::save_checkpoint(path, model_, o, rng_, meta);
        nn::save_checkpoint(path, WithCritic(model_, *critic_), WithCriticOptimizer(o, *critic_optimizer_), rng_, meta);
      },
      optimizer_);
}

std::vector<std::string> Trainer::resume(const std::string& path) {
  const nn::SafetensorsFile file = nn::read_safetensors(path);
  const auto meta = file.metadata();
  auto field = [&](const char* key) {
    auto it = meta.find(key);
    if (it == meta.end())
      throw std::runtime_error(fmt::format("{}: not a motion-wae training checkpoint (no '{}')", path, key));
    return it->second;
  };
  auto parse = [&](const char* key) {
    try {
      return nlohmann::json::parse(field(key));
    } catch (const nlohmann::json::exception& e) {
      throw std::runtime_error(fmt::format("{}: malformed metadata '{}': {}", path, key, e.what()));
    }
  };
  // The field and its value, in the library's words ("ModelConfig::hidden = 12"): the program says
  // them in its flags (apps/flag_names.hpp).
  auto given = [](const char* owner, const std::string& key, const nlohmann::json& value) {
    return fmt::format("{}::{} = {}", owner, key, value.is_string() ? value.get<std::string>() : value.dump());
  };
  // Each key whose value differs, and its text: "ModelConfig::hidden = 12 (this run: ModelConfig::hidden = 8)".
  auto differing = [&](const char* owner, const nlohmann::json& saved, const nlohmann::json& now) {
    std::vector<std::pair<std::string, std::string>> found;
    for (const auto& [key, value] : saved.items()) {
      if (!now.contains(key) || now.at(key) == value) continue;
      found.emplace_back(key,
                         fmt::format("{} (this run: {})", given(owner, key, value), given(owner, key, now.at(key))));
    }
    return found;
  };
  const nlohmann::json config_metadata = parse("config");
  nlohmann::json saved_config;
  try {
    saved_config = to_json(config_from_json(config_metadata));
  } catch (const std::runtime_error& e) {
    throw std::runtime_error(fmt::format("{}: {}", path, e.what()));
  }
  std::vector<std::string> other_model;
  for (const auto& [key, text] : differing("ModelConfig", saved_config, to_json(config_))) other_model.push_back(text);
  if (!other_model.empty())
    throw std::runtime_error(
        fmt::format("{}: it holds another model: {}; give the same model options and data to continue it", path,
                    fmt::join(other_model, ", ")));
  // An exact continuation needs the same options (the seed drives the dropout masks and the
  // validation draws; the augmentation and the schedule shape every step) and the same data (the
  // statistics are refitted from the data, so they tell its folder, subjects, actions and mirror
  // images apart). An option a checkpoint predates was at its default then. The learning-rate
  // schedule alone may change on purpose (a lower rate to fine-tune): it is reported, not refused.
  nlohmann::json saved_options = options_json(TrainOptions{}), saved = parse("train_options");
  if (!saved.is_object())
    throw std::runtime_error(fmt::format("{}: malformed metadata 'train_options': not an object", path));
  saved_options.update(saved);
  const std::vector<std::string> schedule = {"lr", "lr_decay", "lr_decay_every", "warmup"};
  std::vector<std::string> differences, changed;
  for (const auto& [key, text] : differing("TrainOptions", saved_options, options_json(options_))) {
    const bool in_schedule = std::find(schedule.begin(), schedule.end(), key) != schedule.end();
    (in_schedule ? changed : differences).push_back(text);
  }
  if (!differences.empty())
    throw std::runtime_error(fmt::format("{}: it was trained with {}; give the same options to continue it exactly",
                                         path, fmt::join(differences, ", ")));
  if (field("normalization") != stats_.to_json() || field("actions") != nlohmann::json(actions_).dump())
    throw std::runtime_error(fmt::format(
        "{}: it was trained on other data (actions {}; its statistics differ from this run's): give the same "
        "data (its folder, subjects, actions and mirror images) to continue it",
        path, field("actions")));
  std::visit(
      [&](auto& o) {
        if (!critic_) return void(nn::load_checkpoint(path, model_, o, rng_));
        WithCritic both(model_, *critic_);
        WithCriticOptimizer optimizers(o, *critic_optimizer_);
        nn::load_checkpoint(path, both, optimizers, rng_);
      },
      optimizer_);
  return changed;
}

void Trainer::init_weights(const std::string& path) { nn::load_parameters(path, model_); }

void Trainer::check_ranks_agree() {
  // FNV-1a over the bytes of what must be equal on every rank.
  std::uint64_t hash = 1469598103934665603ULL;
  const auto mix = [&](const void* bytes, std::size_t n) {
    for (std::size_t k = 0; k < n; ++k) hash = (hash ^ static_cast<const unsigned char*>(bytes)[k]) * 1099511628211ULL;
  };
  for (const auto& [name, p] : model_.parameters()) mix(p->value.data(), sizeof(float) * std::size_t(p->value.size()));
  if (critic_)
    for (const auto& [name, p] : critic_->parameters())
      mix(p->value.data(), sizeof(float) * std::size_t(p->value.size()));
  if (sample_units_)
    for (const ad::Tensor<float>* t : {&sample_units_->mean, &sample_units_->inverse})
      mix(t->data(), sizeof(float) * std::size_t(t->size()));
  std::ostringstream generator;
  generator << rng_;
  const std::string text =
      fmt::format("{} {} {} {}", step_count(), generator.str(), stats_.to_json(), nlohmann::json(actions_).dump());
  mix(text.data(), text.size());
  const std::vector<int> differing = ranks_.differing_from_root(hash);
  if (!differing.empty())
    throw std::runtime_error(fmt::format(
        "rank {} of {} holds other weights, data or options than rank 0: give every rank the same options, the same "
        "data files and the same checkpoint",
        fmt::join(differing, ", "), ranks_.size()));
}

}  // namespace wae
