#pragma once
// One training run of the sequential WAE: the model, its optimizer, the data and the random
// generator, stepped one batch at a time, checkpointed and resumed exactly.
//
// Shapes: B batch, T frames, D dims, Z latent; clips are time-major [T·B, D] (wae/motion/clips.hpp).
//
//   wae::Trainer trainer(config, options, data);
//   for (long s = 0; s < 1000; ++s) {
//     wae::StepLosses l = trainer.step();        // forward, backward, clipping, Adam
//     if (s % 100 == 0) fmt::print("{} {}\n", l.reconstruction, l.mmd);
//   }
//   trainer.save("run/last.safetensors");       // weights, optimizer, step, generator, config, statistics
//
// With config.adversarial_weight > 0 the trainer also holds the critic (critic.hpp) and its own Adam,
// stepped alternately with the model: the model's step sees the critic as it is, then the critic
// steps on that step's decoded clips. Both travel in the checkpoint (the critic's tensors under
// "training.critic.", which loading the weights alone skips).
//
// Every random draw of a run (clips and prior samples) comes from one generator that the checkpoint
// stores, so a run resumed from a checkpoint continues exactly as if it had not stopped. The dropout
// masks of step s come from a generator seeded by (seed, s) alone, so they need no stored state.
//
// Data-parallel (docs/distributed.md): given a communicator of N ranks, every rank holds the whole
// model and draws the whole batch with the same generator, then runs its part of the clips
// (nn::BatchShard); the gradients are summed over the ranks in one buffer, and each rank takes the
// same optimizer step. So the run is one run whatever N: the same draws, the same masks, the same
// checkpoint, which a run of any N resumes; only the rounding of the sums' order differs.

#include <cstdint>
#include <map>
#include <memory>
#include <random>
#include <string>
#include <variant>
#include <vector>

#include "autodiff/autodiff.hpp"
#include "nn/adam.hpp"
#include "nn/distributed/batch_shard.hpp"
#include "nn/distributed/communicator.hpp"
#include "nn/sgd.hpp"
#include "wae/model/config.hpp"
#include "wae/model/model.hpp"
#include "wae/motion/clips.hpp"

namespace wae {

struct TrainOptions {
  long batch = 32;
  double lr = 1e-3;
  double lr_decay = 0.999;         // multiplied into the learning rate once per epoch (or per lr_decay_every steps)
  long lr_decay_every = 0;         // steps between decays; 0: one epoch (nn/schedule.hpp's StepDecay either way)
  long warmup = 0;                 // steps of linear warmup from lr / warmup to lr; 0: none
  double weight_decay = 0;         // adam: AdamW's decoupled decay; sgd: L2 (the same without momentum)
  double clip = 5;                 // global gradient-norm bound (Martinez et al.); 0 disables clipping
  std::string optimizer = "adam";  // or "sgd"
  double momentum = 0.9;           // for sgd
  std::uint64_t seed = 1;
  // Augmentation of the training clips (validation clips are never changed): each clip plays at a
  // speed drawn uniformly from [speed_min, speed_max] (1, 1: as recorded), and the encoder sees it
  // with Gaussian noise of this standard deviation added (in normalized units; the target is clean).
  double speed_min = 1, speed_max = 1;
  double input_noise = 0;
  // Scheduled sampling (model.hpp ForwardMode::teacher): ε falls linearly from 1 at the first step
  // to 0 at this step, then the decoder feeds on its own outputs alone; 0: never the target.
  long scheduled_sampling = 0;
};

struct StepLosses {
  double reconstruction = 0, mmd = 0, total = 0;
  double action_mmd = 0;           // the MMD within each action, unweighted (0 when config.conditional_mmd is 0)
  double speed_match = 0;          // the speed-matching term, unweighted (0 when config.speed_match_weight is 0)
  double accel_match = 0;          // the acceleration-matching term, unweighted (0 when config.accel_match_weight is 0)
  double sample_moments = 0;       // the prior samples' moment term, unweighted (0 when config.sample_moments is 0)
  double sample_mmd = 0;           // the prior samples' feature MMD, unweighted (0 when config.sample_mmd is 0)
  double sample_covariance = 0;    // their second-moment term, unweighted (0 when config.sample_covariance is 0)
  double position = 0;             // the joint-position term, unweighted (0 when config.position_weight is 0)
  double consistency = 0;          // |E(D(z)) − z|₁, unweighted (0 when config.latent_consistency is 0)
  double adversarial = 0;          // the decoder's LSGAN term, unweighted (0 without a critic)
  double adversarial_samples = 0;  // the same of the prior draws' decodings (config.adversarial_samples)
  double critic = 0;               // the critic's own loss at this step, before its update (0 without a critic)
  double second_reconstruction = 0;  // the second decoder's (0 without config.dual_decoder)
  double grad_norm = 0;              // before clipping (0 when not training)
  double lr = 0;
  double exchange_seconds = 0;  // spent in the ranks' messages, waiting included (0 for one process)
  // Where the step's time went (seconds): placing the weights on the tape and the forward pass; the
  // backward sweep; the update (taking the gradients, their sum over the ranks, clipping, the
  // optimizer). `motion-wae bench` reports their medians.
  double forward_seconds = 0, backward_seconds = 0, update_seconds = 0;
};

class Trainer {
 public:
  // Builds a fresh model from `seed`. data.train must hold clips of config.frames frames.
  // With `ranks`, this trainer is one rank of a data-parallel run: each rank makes its Trainer with
  // the same arguments, and calls the same methods in the same order (nn/distributed/communicator.hpp).
  Trainer(const ModelConfig& config, const TrainOptions& options, const MotionData& data,
          nn::Communicator& ranks = nn::Communicator::single());

  // One step on a fresh batch: forward, backward, clipping, optimizer update. Throws
  // std::runtime_error when a loss or gradient is not finite; the model is then left unchanged.
  StepLosses step();
  // Mean losses over the validation subjects' clips, without gradients; fresh prior samples from a
  // generator of its own, so evaluating does not disturb training's random stream. NaN when the
  // split has no validation subject: the test subjects never inform a choice made in training.
  StepLosses validate();
  // validate() needs two clips or more: the MMD's unbiased estimate divides by n(n − 1).
  bool has_validation() const { return validation_clips_.size() >= 2; }
  std::size_t validation_clip_count() const { return validation_clips_.size(); }

  long step_count() const;
  // ε of scheduled sampling at the step after `steps_taken` steps (TrainOptions::scheduled_sampling).
  double teacher_probability(long steps_taken) const;
  // Steps in one epoch: as many clips as fit in the training frames, over the batch.
  long epoch_steps() const { return epoch_steps_; }
  double lr() const;
  // The generator of the dropout masks of the step after `steps_taken`: a function of the seed and
  // the step alone, so that a resumed run draws the masks it would have drawn.
  static std::mt19937_64 dropout_generator(std::uint64_t seed, long steps_taken);

  // Weights, optimizer state, step, generator, and as metadata the model configuration
  // ("config"), the normalization ("normalization"), the options ("train_options") and "actions",
  // with `extra` metadata beside them.
  void save(const std::string& path, const std::map<std::string, std::string>& extra = {}) const;
  // Continues the run saved at `path`. Its configuration, options and data must equal this
  // trainer's (throws naming what differs), except the learning-rate schedule (--lr, --lr-decay,
  // --lr-decay-every, --warmup), which may change on purpose: the changed ones are returned, as
  // "--lr 0.001 (this run: 0.0001)", for the caller to report.
  std::vector<std::string> resume(const std::string& path);
  // Starts from the weights of `path` (a checkpoint or a weights file), nothing else.
  void init_weights(const std::string& path);
  // Throws, naming the ranks, unless every rank holds root's weights, step, generator and data:
  // after init_weights or resume, which each rank reads on its own.
  void check_ranks_agree();

  // The record of the last step or validation: its forward pass and, after a step, its gradients
  // (autodiff/tape_graph.hpp draws it).
  const ad::Tape<float>& tape() const { return tape_; }
  SequentialWAE<float>& model() { return model_; }
  const ModelConfig& config() const { return config_; }
  // The units of the samples' terms, the training set's, with config.sample_units_from_training
  // (else null): a function of the data alone, so every rank and every resumed run has the same.
  const FeatureUnits<float>* sample_units() const { return sample_units_.get(); }
  const TrainOptions& options() const { return options_; }

 private:
  using Optimizer = std::variant<nn::Adam<float>, nn::SGD<float>>;
  static Optimizer make_optimizer(SequentialWAE<float>& model, const TrainOptions& o);
  std::map<std::string, std::string> metadata() const;
  // labels [B, A]: the clips' actions, for a conditional model (else [B, 0], unread)
  StepLosses run(const ad::Tensor<float>& X, const ad::Tensor<float>& target, const ad::Tensor<float>& prior,
                 const ad::Tensor<float>& labels, bool train);
  ad::Tensor<float> labels_of(const ClipSampler& sampler, const std::vector<Clip>& clips) const;
  void draw_prior(ad::Tensor<float>& prior, std::mt19937_64& rng) const;
  // Sums the ranks' gradients and their parts of the losses, in one message.
  void sum_over_ranks(nn::NamedParameters<float>& params, float* losses, std::size_t count);
  // One Adam step of the critic on this step's decoded clips (constants) against the real ones;
  // returns its loss.
  double critic_step(const Losses<float>& l, const ad::Tensor<float>& real, ad::Index clips, std::mt19937_64& masks,
                     double lr);
  // The critic's parameters under their checkpoint names, "training.critic.conv1.weight", …
  nn::NamedParameters<float> critic_parameters();

  ModelConfig config_;
  TrainOptions options_;
  // Of the data, what the checkpoints record (the sequences themselves are the samplers').
  Normalization stats_;
  std::vector<std::string> actions_;
  bool mirrored_ = false;
  std::mt19937_64 rng_;
  SequentialWAE<float> model_;
  Optimizer optimizer_;
  ClipSampler sampler_;
  std::vector<Clip> validation_clips_;
  std::unique_ptr<ClipSampler> held_out_;
  std::unique_ptr<PositionLoss<float>> positions_;     // when config.position_weight > 0
  std::unique_ptr<FeatureUnits<float>> sample_units_;  // with config.sample_units_from_training
  std::unique_ptr<Critic<float>> critic_;              // when config.adversarial_weight > 0, with:
  std::unique_ptr<nn::Adam<float>> critic_optimizer_;
  ad::Tape<float> critic_tape_;
  long epoch_steps_ = 1;
  ad::Tape<float> tape_;
  ad::Tensor<float> X_, target_, prior_, labels_;  // the batch buffers, reused every step
  nn::Communicator& ranks_;
  nn::BatchShard shard_;  // this rank's clips of each batch
  ad::Tensor<float> X_mine_, target_mine_, labels_mine_, gathered_;
  std::vector<float> flat_;  // the gradients and losses, summed over the ranks
};

}  // namespace wae
