// motion-wae train: fits the sequential WAE, with a live progress line, a CSV log, the loss-curve
// PNG, rolling checkpoints, exact resume, a clean stop on Ctrl-C and on a non-finite loss.

#include <atomic>
#include <charconv>
#include <cmath>
#include <csignal>
#include <filesystem>
#include <limits>
#include <optional>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include <fmt/format.h>
#include <fmt/ranges.h>

#include "apps/commands.hpp"
#include "apps/flag_names.hpp"
#include "apps/progress.hpp"
#include "apps/train_log.hpp"
#include "nn/checkpoint.hpp"
#include "nn/distributed/communicator.hpp"
#include "nn/io/folder_lock.hpp"
#include "wae/model/recipe.hpp"
#include "wae/model/run_folder.hpp"
#include "wae/model/trainer.hpp"
#include "wae/pictures/line_plot.hpp"

namespace app {

namespace {

// "4", or "3 or 4" when the batch does not split evenly (nn::BatchShard).
std::string clips_each(long batch, int ranks) {
  const long fewest = batch / ranks;
  return batch % ranks == 0 ? std::to_string(fewest) : fmt::format("{} or {}", fewest, fewest + 1);
}

// The signal that asks the run to stop: SIGINT (Ctrl-C), or SIGTERM (a scheduler, and mpirun, which
// answers a Ctrl-C by sending its processes SIGTERM, then SIGKILL a second later).
std::atomic<int> g_interrupted{0};
extern "C" void on_stop_signal(int signal) { g_interrupted = signal; }

// The training terms a configuration adds to the log and the curves beyond the four every run has,
// each a column "train_<name>" and its value in a step's losses (unweighted): the second decoder's
// and the critic's. (The position and consistency terms predate the extra columns; a column for
// them would refuse to resume those runs' logs.)
struct ExtraTerm {
  std::string column;
  double wae::StepLosses::*value;
};
std::vector<ExtraTerm> extra_terms(const wae::ModelConfig& c) {
  std::vector<ExtraTerm> terms;
  if (c.speed_match_weight > 0) terms.push_back({"train_speed_match", &wae::StepLosses::speed_match});
  if (c.accel_match_weight > 0) terms.push_back({"train_accel_match", &wae::StepLosses::accel_match});
  if (c.sample_moments > 0) terms.push_back({"train_sample_moments", &wae::StepLosses::sample_moments});
  if (c.sample_mmd > 0) terms.push_back({"train_sample_mmd", &wae::StepLosses::sample_mmd});
  if (c.sample_covariance > 0) terms.push_back({"train_sample_covariance", &wae::StepLosses::sample_covariance});
  if (c.conditional_mmd > 0) terms.push_back({"train_mmd_within_actions", &wae::StepLosses::action_mmd});
  if (c.dual_decoder) terms.push_back({"train_second_reconstruction", &wae::StepLosses::second_reconstruction});
  if (c.adversarial_weight > 0) {
    terms.push_back({"train_adversarial", &wae::StepLosses::adversarial});
    terms.push_back({"train_critic", &wae::StepLosses::critic});
    if (c.adversarial_samples) terms.push_back({"train_adversarial_samples", &wae::StepLosses::adversarial_samples});
  }
  return terms;
}

// The curves of loss.png, kept as they are logged; on --resume they start with the rows the log
// kept from the earlier run.
class LossCurves {
 public:
  LossCurves(const TrainLog& log, std::vector<ExtraTerm> extra) : extra_(std::move(extra)) {
    const std::vector<double> steps = log.kept_column("step");
    for (const char* name : {"train_reconstruction", "val_reconstruction", "train_mmd", "val_mmd"})
      series_.push_back(wae::Series{name, steps, log.kept_column(name)});
    for (const ExtraTerm& term : extra_)
      series_.push_back(wae::Series{term.column, steps, log.kept_column(term.column)});
  }
  // Without validation its values are NaN: gaps in the validation curves. Each value is drawn as
  // the log writes it (6 significant digits), so that a resumed run, which reads the earlier rows
  // back from the log, draws the same picture to the pixel.
  void add(long step, const wae::StepLosses& train, const wae::StepLosses& validation) {
    std::vector<double> values = {train.reconstruction, validation.reconstruction, train.mmd, validation.mmd};
    for (const ExtraTerm& term : extra_) values.push_back(train.*term.value);
    for (std::size_t k = 0; k < series_.size(); ++k) {
      series_[k].x.push_back(double(step));
      series_[k].y.push_back(std::isfinite(values[k]) ? std::stod(fmt::format("{:.6g}", values[k]))
                                                      : std::numeric_limits<double>::quiet_NaN());
    }
  }
  // Draws them on a log y axis; nothing when no step was logged (--steps 0).
  void write_png(const std::string& path) const {
    if (series_[0].x.empty()) return;
    wae::PlotOptions plot;
    plot.title = extra_.empty() ? "reconstruction and MMD, training and validation"
                                : "reconstruction and MMD, training and validation; the other training terms";
    plot.y_label = "loss";
    plot.log_y = true;
    wae::write_line_plot(path, series_, plot);
  }

 private:
  std::vector<ExtraTerm> extra_;
  std::vector<wae::Series> series_;
};

}  // namespace

void add_model_options(CLI::App& cmd, wae::ModelConfig& c) {
  cmd.add_option("--hidden", c.hidden, "GRU units H")->check(at_least(1))->capture_default_str();
  cmd.add_option("--latent", c.latent, "latent dims Z")->check(at_least(1))->capture_default_str();
  cmd.add_option("--frames", c.frames, "frames T a clip (25 Hz)")->check(at_least(1))->capture_default_str();
  cmd.add_option("--mmd-weight", c.mmd_weight, "λ, the weight of the MMD penalty")
      ->check(at_least(0))
      ->capture_default_str();
  cmd.add_option("--velocity-weight", c.velocity_weight,
                 "β, the weight of the velocity term (the reconstruction distance of frame-to-frame differences)")
      ->check(at_least(0))
      ->capture_default_str();
  cmd.add_option("--speed-match", c.speed_match_weight,
                 "the weight of the speed-matching term (each clip's mean speed of each joint against its target's, "
                 "whatever the phase)")
      ->check(at_least(0))
      ->capture_default_str();
  cmd.add_option("--accel-match", c.accel_match_weight,
                 "the weight of the acceleration-matching term (the same of each joint's mean acceleration: "
                 "a wiggle no longer pays for speed)")
      ->check(at_least(0))
      ->capture_default_str();
  cmd.add_option("--sample-moments", c.sample_moments,
                 "the weight of the prior samples' moment term (the batch's mean pose, spread, speed and acceleration "
                 "of each dim, decoded from prior draws, against the real clips', in their stds: see --sample-units)")
      ->check(at_least(0))
      ->capture_default_str();
  cmd.add_option("--sample-mmd", c.sample_mmd,
                 "the weight of the prior samples' feature MMD (the same features of the batch's decoded prior draws "
                 "against the real clips', as distributions: their covariances and spread too)")
      ->check(at_least(0))
      ->capture_default_str();
  cmd.add_option("--sample-covariance", c.sample_covariance,
                 "the weight of the prior samples' second-moment term (the covariances of the same features, "
                 "samples against real clips)")
      ->check(at_least(0))
      ->capture_default_str();
  cmd.add_option_function<std::string>(
         "--sample-units", [&c](const std::string& units) { c.sample_units_from_training = units == "training"; },
         "the units (a mean and std per feature) the samples' terms compare features in: each batch's real "
         "clips' (batch), or the training set's, fixed for the run (training; the moment term's target is then "
         "the training set's mean; unconditional models only)")
      ->check(CLI::IsMember({"batch", "training"}))
      ->default_str("batch");
  cmd.add_option("--position-weight", c.position_weight,
                 "the weight of the joint-position term (the mean distance of the joints through forward kinematics, "
                 "each coordinate over its training std; Jang & Lee's: 5)")
      ->check(at_least(0))
      ->capture_default_str();
  cmd.add_option("--latent-consistency", c.latent_consistency,
                 "the weight of |E(D(z)) - z|_1, the decoded clip encoded again (Jang & Lee's: 0.001)")
      ->check(at_least(0))
      ->capture_default_str();
  cmd.add_flag("--residual,!--no-residual", c.residual,
               "decoder outputs y_t = Linear(h_t) + y_{t-1} (--no-residual: y_t = Linear(h_t))")
      ->capture_default_str();
  cmd.add_flag("--dual-decoder,!--no-dual-decoder", c.dual_decoder,
               "train a second decoder of the other form (residual or not) from the same code, with the same terms; "
               "the commands decode with the first (Jang & Lee's: both)")
      ->capture_default_str();
  cmd.add_flag("--linear-encoder,!--no-linear-encoder", c.linear_encoder,
               "add a linear map of the whole clip to the encoder's code (with --linear-decoder the model holds PCA "
               "with the same Z as a special case)")
      ->capture_default_str();
  cmd.add_flag("--linear-decoder,!--no-linear-decoder", c.linear_decoder,
               "add a linear map of the code to each decoder's whole clip")
      ->capture_default_str();
  cmd.add_option("--adversarial-weight", c.adversarial_weight,
                 "the weight of a critic's LSGAN term (a 1-D convolution over time trained alternately with its own "
                 "Adam; Jang & Lee's: 0.001)")
      ->check(at_least(0))
      ->capture_default_str();
  cmd.add_flag("--adversarial-samples,!--no-adversarial-samples", c.adversarial_samples,
               "the critic also judges the decodings of prior draws, which the decoder learns to pass as real "
               "(Jang & Lee's: reconstructions only)")
      ->capture_default_str();
  cmd.add_option("--fused", c.fused, "fused GRU ops (1) or the composed reference (0)")->capture_default_str();
  cmd.add_option("--dropout", c.dropout,
                 "dropout p in training, on the encoder's input and the decoder's h_0, in [0, 1)")
      ->check(CLI::Range(0.0, 1.0))
      ->capture_default_str();
}

TrainArgs::TrainArgs() {
  const wae::Recipe recipe = wae::recipe();
  data.actions = recipe.actions == wae::h36m_actions() ? "all" : fmt::format("{}", fmt::join(recipe.actions, ","));
  data.mirror = recipe.mirror;
  config = recipe.config;
  steps = recipe.steps;
}

void add_train_options(CLI::App& cmd, TrainArgs& a) {
  add_data_options(cmd, a.data);
  add_model_options(cmd, a.config);
  cmd.add_option("--out", a.out, "output folder")->capture_default_str();
  cmd.add_option("--seed", a.options.seed, "random seed")->capture_default_str();
  cmd.add_option("--steps", a.steps,
                 "training steps in all (a resumed run continues to this count; 0 saves the initial weights)")
      ->check(at_least(0))
      ->capture_default_str();
  cmd.add_option("--batch", a.options.batch, "clips a batch")->check(CLI::Range(2L, 1L << 20))->capture_default_str();
  cmd.add_option("--lr", a.options.lr, "learning rate")->check(more_than(0))->capture_default_str();
  cmd.add_option("--lr-decay", a.options.lr_decay, "learning-rate factor per epoch (or per --lr-decay-every steps)")
      ->check(CLI::Range(1e-9, 1.0))
      ->capture_default_str();
  cmd.add_option("--lr-decay-every", a.options.lr_decay_every, "steps between learning-rate decays (0: once an epoch)")
      ->check(at_least(0))
      ->capture_default_str();
  cmd.add_option("--warmup", a.options.warmup, "steps of linear learning-rate warmup (0: none)")
      ->check(at_least(0))
      ->capture_default_str();
  cmd.add_option("--weight-decay", a.options.weight_decay, "decoupled weight decay λ (AdamW; L2 with sgd)")
      ->check(at_least(0))
      ->capture_default_str();
  cmd.add_option("--clip", a.options.clip, "gradient-norm bound (0 disables clipping)")
      ->check(at_least(0))
      ->capture_default_str();
  cmd.add_option("--optimizer", a.options.optimizer, "adam or sgd")
      ->check(CLI::IsMember({"adam", "sgd"}))
      ->capture_default_str();
  cmd.add_option("--init", a.init, "start from the weights of this checkpoint")->check(CLI::ExistingFile);
  cmd.add_option("--resume", a.resume, "continue the run saved in this checkpoint exactly")->check(CLI::ExistingFile);
  cmd.add_option("--checkpoint-every", a.checkpoint_every, "steps between checkpoints")
      ->check(at_least(1))
      ->capture_default_str();
  cmd.add_option("--log-every", a.log_every, "steps between log lines (and validations)")
      ->check(at_least(1))
      ->capture_default_str();
  cmd.add_flag("--mirror,!--no-mirror", a.data.mirror, "train also on each sequence's left/right mirror image")
      ->capture_default_str();
  cmd.add_option("--speed-min", a.options.speed_min, "slowest speed a training clip plays at")
      ->check(more_than(0))
      ->capture_default_str();
  cmd.add_option("--speed-max", a.options.speed_max, "fastest speed a training clip plays at")
      ->check(more_than(0))
      ->capture_default_str();
  cmd.add_option("--scheduled-sampling", a.options.scheduled_sampling,
                 "scheduled sampling: the decoder's input is the true previous frame with a chance falling from 1 to 0 "
                 "over this many steps, then its own output (0: always its own)")
      ->check(at_least(0))
      ->capture_default_str();
  cmd.add_option("--input-noise", a.options.input_noise,
                 "std of Gaussian noise on the encoder's input (normalized units)")
      ->check(at_least(0))
      ->capture_default_str();
  cmd.add_option("--patience", a.patience,
                 "stop after this many validations without a better reconstruction (0: never)")
      ->check(at_least(0))
      ->capture_default_str();
  cmd.add_flag("--conditional,!--no-conditional", a.conditional,
               "condition the model on each clip's action (a one-hot of --actions into the encoder's every frame and "
               "the decoder's initial state); sample --action then asks for it")
      ->capture_default_str();
  cmd.add_option("--conditional-mmd", a.config.conditional_mmd,
                 "with --conditional: the weight of the MMD within each action (pairs of one action only), so that "
                 "each action's codes fill the prior alone and the decoder must read the action from c "
                 "(0: the MMD of all the codes alone; with --conditional the default is 1)")
      ->check(at_least(0))
      ->capture_default_str();
  cmd.add_flag("--condition-every-step,!--no-condition-every-step", a.config.condition_every_step,
               "with --conditional: the decoder reads the action's one-hot at every frame, beside its last output, "
               "not only in its initial state (on by default with --conditional)")
      ->capture_default_str();
  cmd.add_option("--threads", a.threads, "threads for the matrix products (0: all cores)")
      ->check(at_least(0))
      ->capture_default_str();
  // The critic judges samples by default; --adversarial-weight 0 alone turns the whole critic off.
  cmd.parse_complete_callback([&a, &cmd] {
    if (a.config.adversarial_weight == 0 && cmd.count("--adversarial-samples") == 0)
      a.config.adversarial_samples = false;
    // The condition's two parts of the recipe come with it; asked for without it, the trainer refuses them.
    const wae::Recipe recipe = wae::recipe();
    if (a.conditional && cmd.count("--condition-every-step") == 0)
      a.config.condition_every_step = recipe.condition_every_step;
    if (a.conditional && cmd.count("--conditional-mmd") == 0) a.config.conditional_mmd = recipe.conditional_mmd;
  });
}

int run_train(const TrainArgs& a) {
  // One rank of a data-parallel run under mpirun (docs/distributed.md), else the only one. Every rank
  // trains; rank 0 alone writes: the folder's lock, the log, the curves, the checkpoints, the lines
  // on the terminal. Every branch of the loop below is taken on values all ranks share.
  nn::Communicator& ranks = nn::Communicator::world();
  const bool root = ranks.is_root();
  set_threads(a.threads);
  if (!a.init.empty() && !a.resume.empty())
    throw CLI::ValidationError("--init and --resume", "give one of them, not both");
  std::optional<io::FolderLock> lock;
  if (root) {
    std::error_code cannot;
    std::filesystem::create_directories(a.out, cannot);
    if (cannot)
      throw std::runtime_error(fmt::format("--out {}: cannot create the folder: {}", a.out, cannot.message()));
    // Before anything else: a second run into this folder, or a folder we cannot write, stops here.
    lock.emplace(a.out, "motion-wae train");
    for (const std::string& name : io::remove_abandoned_temporary_files(
             a.out, {"last.safetensors", "previous.safetensors", "best.safetensors", "final.safetensors",
                     "diverged.safetensors", "train_log.csv", "loss.png"}))
      fmt::print(stderr, "note: removed {}, left by a run that was stopped while writing\n", name);
  }
  wae::MotionData data = load_data(a.data);
  if (root) print_data_notes(data);
  wae::ModelConfig config = a.config;
  config.dims = data.stats.dims();
  if (a.conditional) {
    // The condition holds the actions the model can learn: those with training clips.
    std::vector<std::string> trained;
    for (const std::string& action : data.actions)
      if (std::any_of(data.train.begin(), data.train.end(), [&](const wae::Sequence& s) { return s.action == action; }))
        trained.push_back(action);
    if (trained.size() < 2)
      throw CLI::ValidationError(
          "--conditional",
          fmt::format("a condition needs two actions or more with training "
                      "clips; --actions '{}' has {}",
                      a.data.actions,
                      trained.empty() ? std::string("none") : fmt::format("{}", fmt::join(trained, ", "))));
    if (root && trained.size() < data.actions.size())
      fmt::print(stderr, "note: --conditional: conditioned on the {} actions with training clips: {}\n", trained.size(),
                 fmt::join(trained, ", "));
    data.actions = trained;
    config.actions = long(trained.size());
  }
  wae::Trainer trainer(config, a.options, data, ranks);
  if (!a.init.empty()) trainer.init_weights(a.init);
  if (!a.resume.empty()) {
    for (const std::string& c : trainer.resume(a.resume))
      if (root)
        fmt::print(stderr, "note: {}: the run continues with the new schedule, not as it would have\n", with_flags(c));
  }
  trainer.check_ranks_agree();  // each rank read the data and the checkpoint on its own

  const wae::RunFolder folder(a.out);
  const std::string csv = (std::filesystem::path(a.out) / "train_log.csv").string();
  const std::string png = (std::filesystem::path(a.out) / "loss.png").string();
  std::optional<TrainLog> log;
  std::optional<LossCurves> curves;
  const std::vector<ExtraTerm> extra = extra_terms(config);
  if (root) {
    std::string header = "step,epoch,lr,train_reconstruction,train_mmd,val_reconstruction,val_mmd,grad_norm,seconds";
    for (const ExtraTerm& term : extra) header += "," + term.column;
    log.emplace(csv, header, a.resume.empty() ? std::nullopt : std::optional<long>(trainer.step_count()));
    curves.emplace(*log, extra);
    fmt::print(
        "training on {} ({} training sequences, {} dims); model H {} Z {} T {}{}, {} parameters; {} steps an epoch{}\n",
        a.data.data.empty() ? "the synthetic default" : a.data.data, data.train.size(), config.dims, config.hidden,
        config.latent, config.frames,
        config.actions > 0 ? fmt::format(", conditioned on the action (of {})", config.actions) : std::string(),
        trainer.model().parameter_count(), trainer.epoch_steps(),
        ranks.size() > 1
            ? fmt::format("; {} processes, {} clips each", ranks.size(), clips_each(a.options.batch, ranks.size()))
            : std::string());
  }
  g_interrupted = 0;
  std::signal(SIGINT, on_stop_signal);
  std::signal(SIGTERM, on_stop_signal);
  const auto restore_signals = [] {
    std::signal(SIGINT, SIG_DFL);
    std::signal(SIGTERM, SIG_DFL);
  };
  // The best validation so far, and its step: from best.safetensors when resuming. Rank 0 reads it
  // and tells the others: --patience stops every rank at the same step.
  const wae::BestValidation resumed = root && !a.resume.empty() ? folder.resumed_best(trainer.step_count())
                                                                : wae::BestValidation{INFINITY, trainer.step_count()};
  double best_and_step[2] = {resumed.value, double(resumed.step)};
  ranks.broadcast(best_and_step, 2);
  wae::Patience patience({best_and_step[0], long(best_and_step[1])}, a.patience, a.log_every);
  if (root && !trainer.has_validation())
    fmt::print(stderr,
               "note: no validation clips (--validation-subjects '{}': {} clips of {} frames; validation needs 2, "
               "the MMD of one code is undefined): no best.safetensors, no --patience\n",
               a.data.validation, trainer.validation_clip_count(), config.frames);
  Progress progress(trainer.step_count(), a.steps, a.log_every);
  auto save_last = [&] {
    if (root) folder.save_last(trainer);
  };
  while (trainer.step_count() < a.steps) {
    wae::StepLosses l;
    try {
      l = trainer.step();
    } catch (const std::runtime_error& e) {  // a non-finite loss or gradient: the same on every rank
      restore_signals();
      if (!root) return 3;
      progress.interrupt();
      const std::string kept = folder.recover(trainer.step_count());
      fmt::print(stderr, "error: {}; stopped. {}\n", e.what(), kept);
      return 3;
    }
    const long s = trainer.step_count();
    if (root)
      progress.update(
          s, fmt::format("rec {:.4f}  mmd {:.4f}{}", l.reconstruction, l.mmd,
                         config.conditional_mmd > 0 ? fmt::format("  within actions {:.4f}", l.action_mmd) : ""));
    if (s % a.log_every == 0 || s == a.steps) {
      const wae::StepLosses v = trainer.validate();
      if (root) {
        // Without validation subjects the validation cells stay empty.
        auto cell = [](double x) { return std::isfinite(x) ? fmt::format("{:.6g}", x) : std::string(); };
        std::string row = fmt::format("{},{:.4f},{:.6g},{:.6g},{:.6g},{},{},{:.6g},{:.2f}", s,
                                      double(s) / double(trainer.epoch_steps()), l.lr, l.reconstruction, l.mmd,
                                      cell(v.reconstruction), cell(v.mmd), l.grad_norm, progress.seconds());
        for (const ExtraTerm& term : extra) row += fmt::format(",{:.6g}", l.*term.value);
        log->append(row);
        curves->add(s, l, v);
      }
      if (patience.improves(v.reconstruction, s) && root) folder.save_best(trainer, v.reconstruction);
      if (trainer.has_validation() && patience.exhausted(s)) {
        if (root) {
          progress.interrupt();
          fmt::print(
              "no better validation reconstruction in {} validations (best {:.4f} at step {}): stopping at step {}\n",
              a.patience, patience.best().value, patience.best().step, s);
        }
        break;
      }
    }
    if (s % a.checkpoint_every == 0) save_last();
    // Every rank stops at the same step, when any was asked to (mpirun signals each on its own).
    if (ranks.any(g_interrupted != 0)) {
      restore_signals();
      if (root) progress.interrupt();
      if (s % a.checkpoint_every != 0) save_last();  // else saved just above
      if (root)
        fmt::print(stderr, "interrupted at step {}{}: saved {}; continue with --resume {}\n", s,
                   ranks.size() > 1 ? fmt::format(" (all {} processes)", ranks.size()) : std::string(), folder.last(),
                   folder.last());
      return 130;
    }
  }
  restore_signals();
  trainer.check_ranks_agree();  // the same sums gave every rank the same steps
  if (!root) return 0;
  folder.save_final(trainer);
  curves->write_png(png);
  fmt::print("checkpoint  {}\nlog         {}\ncurves      {}\n", folder.final_checkpoint(), csv, png);
  if (std::isfinite(patience.best().value))
    fmt::print("best        {} (validation reconstruction {:.4f} at step {})\n", folder.best(), patience.best().value,
               patience.best().step);
  return 0;
}

}  // namespace app
