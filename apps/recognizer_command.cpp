// recognizer train: the action recognizer that judges samples (issue 29), trained on the training
// subjects, chosen on the validation subjects, and (--score-test, once for the recognizer kept)
// scored on the test subjects' real clips, whose accuracy is the ceiling a generator's samples are
// held to.

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "apps/commands.hpp"
#include "nn/io/atomic_file.hpp"
#include "wae/pictures/confusion_picture.hpp"
#include "wae/recognition/confusion.hpp"
#include "wae/recognition/recognizer_training.hpp"

namespace app {

void add_recognizer_options(CLI::App& cmd, RecognizerArgs& a) {
  CLI::App* train = cmd.add_subcommand("train",
                                       "train the recognizer and choose it on the validation subjects "
                                       "(with --score-test, score it on the test subjects too)");
  cmd.require_subcommand(1);
  add_data_options(*train, a.data);
  train->add_option("--out", a.out, "folder for recognizer.safetensors, recognizer.json and the confusion matrices")
      ->capture_default_str();
  train->add_option("--hidden", a.config.hidden, "GRU units")->check(at_least(1))->capture_default_str();
  train->add_option("--features", a.config.features, "units of the feature layer (what FID is measured on)")
      ->check(at_least(1))
      ->capture_default_str();
  train->add_option("--frames", a.config.frames, "frames a clip (25 Hz)")->check(at_least(1))->capture_default_str();
  train
      ->add_flag("--root,!--no-root", a.config.root,
                 "show it the root's position and orientation (--no-root: the body's motion alone)")
      ->capture_default_str();
  train->add_option("--steps", a.options.steps, "training steps")->check(at_least(1))->capture_default_str();
  train->add_option("--batch", a.options.batch, "clips a step")->check(at_least(1))->capture_default_str();
  train->add_option("--lr", a.options.lr, "Adam's learning rate")->check(at_least(1e-12))->capture_default_str();
  train->add_option("--dropout", a.options.dropout, "dropout on the clip and on the features, in training, in [0, 1)")
      ->check(CLI::Range(0.0, 0.99))
      ->capture_default_str();
  train->add_option("--seed", a.options.seed, "seed of the weights and the clips drawn")->capture_default_str();
  train->add_option("--speed-min", a.options.speed_min, "slowest speed a training clip plays at")
      ->check(more_than(0))
      ->capture_default_str();
  train->add_option("--speed-max", a.options.speed_max, "fastest speed a training clip plays at")
      ->check(more_than(0))
      ->capture_default_str();
  train->add_option("--weight-decay", a.options.weight_decay, "decoupled weight decay (AdamW)")
      ->check(at_least(0))
      ->capture_default_str();
  train
      ->add_option("--person-offsets", a.options.person_offsets,
                   "share of training clips moved to another training person's average pose of their action")
      ->check(CLI::Range(0.0, 1.0))
      ->capture_default_str();
  train->add_flag("--mirror,!--no-mirror", a.data.mirror, "train also on each sequence's left/right mirror image")
      ->capture_default_str();
  train->add_option("--validate-every", a.options.validate_every, "steps between validations")
      ->check(at_least(1))
      ->capture_default_str();
  train->add_option("--stride", a.options.stride, "held-out clips start every this many frames")
      ->check(at_least(1))
      ->capture_default_str();
  train->add_flag("--score-test", a.score_test,
                  "score the test subjects' clips too (their accuracy is the ceiling for samples); off while "
                  "choosing settings, which the validation subjects alone must do");
  train->add_option("--threads", a.threads, "threads for the matrix products (0: all cores)")
      ->check(at_least(0))
      ->capture_default_str();
}

namespace {

nlohmann::json confusion_json(const wae::Confusion& c) {
  nlohmann::json recall = nlohmann::json::object();
  for (int k = 0; k < int(c.actions.size()); ++k) {
    const double r = c.recall(k);
    recall[c.actions[k]] = std::isnan(r) ? nlohmann::json(nullptr) : nlohmann::json(r);
  }
  std::vector<std::vector<int>> counts(c.counts.rows());
  for (int i = 0; i < c.counts.rows(); ++i)
    for (int j = 0; j < c.counts.cols(); ++j) counts[i].push_back(c.counts(i, j));
  return {{"clips", c.total()}, {"accuracy", c.accuracy()}, {"recall", recall}, {"counts", counts}};
}

void print_confusion(const std::string& part, const std::string& subjects, const wae::Confusion& c) {
  fmt::print("{} ({}): {} clips, accuracy {:.3f}\n", part, subjects, c.total(), c.accuracy());
  for (int k = 0; k < int(c.actions.size()); ++k)
    if (c.counts.row(k).sum() > 0)
      fmt::print("  {:<16} {:.3f} of {}\n", c.actions[k], c.recall(k), c.counts.row(k).sum());
  for (const auto& [i, j] : c.worst(5))
    fmt::print("  confused: {} labelled {} ({} clips)\n", c.actions[i], c.actions[j], c.counts(i, j));
}

}  // namespace

int run_recognizer(const RecognizerArgs& a) {
  set_threads(a.threads);
  std::error_code cannot;
  std::filesystem::create_directories(a.out, cannot);
  if (cannot) throw std::runtime_error(fmt::format("--out {}: cannot create the folder: {}", a.out, cannot.message()));
  const wae::MotionData data = load_data(a.data);
  print_data_notes(data);
  if (data.validation.empty())
    throw std::runtime_error("recognizer: --validation-subjects is empty; the recognizer is chosen on them");
  wae::RecognizerConfig config = a.config;
  config.dims = data.stats.dims();
  const auto start = std::chrono::steady_clock::now();
  double loss = 0;
  const wae::TrainedRecognizer r = wae::train_recognizer(data, config, a.options, [&](const wae::RecognizerStep& s) {
    loss = 0.98 * loss + 0.02 * s.loss;
    if (!std::isnan(s.accuracy))
      fmt::print("step {}/{}  loss {:.4f}  validation accuracy {:.3f}\n", s.step, a.options.steps,
                 loss / (1 - std::pow(0.98, double(s.step))), s.accuracy);
    std::fflush(stdout);  // progress reaches a log file as it happens
  });
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();

  nlohmann::json report = {
      {"actions", r.actions}, {"config", wae::to_json(config)}, {"steps", a.options.steps}, {"seconds", seconds}};
  const std::vector<std::pair<std::string, const std::vector<wae::Sequence>*>> parts = {
      {"validation", &data.validation}, {"test", &data.test}};
  for (const auto& [part, sequences] : parts) {
    const std::string& subjects = part == "validation" ? a.data.validation : a.data.test;
    if (sequences->empty() || (part == "test" && !a.score_test)) continue;
    const wae::LabelledClips clips = wae::labelled_clips(*sequences, r.actions, int(config.frames), a.options.stride);
    const wae::Confusion c = wae::confusion(clips.labels, r.classify(clips.clips), r.actions);
    print_confusion(part, subjects, c);
    report[part] = confusion_json(c);
    report[part]["subjects"] = subjects;
    wae::write_confusion_picture((std::filesystem::path(a.out) / ("confusion_" + part + ".png")).string(), c.counts,
                                 r.actions, fmt::format("{} ({}): accuracy {:.3f}", part, subjects, c.accuracy()));
  }
  const std::string weights = (std::filesystem::path(a.out) / "recognizer.safetensors").string();
  wae::save_recognizer(weights, r);
  io::write_file_atomically((std::filesystem::path(a.out) / "recognizer.json").string(), report.dump(1) + "\n");
  fmt::print("wrote {} ({:.0f} s of training)\n", weights, seconds);
  return 0;
}

}  // namespace app
