// motion-wae evaluate: the evaluation protocol (wae/evaluation/evaluation.hpp) on a checkpoint and
// the held-out subjects; prints its tables (evaluation_report.hpp) and writes the same as JSON.

#include <filesystem>
#include <optional>

#include <fmt/format.h>
#include <fmt/ranges.h>
#include <nlohmann/json.hpp>

#include "apps/commands.hpp"
#include "nn/io/atomic_file.hpp"
#include "wae/evaluation/action_evaluation.hpp"
#include "wae/evaluation/evaluation.hpp"
#include "wae/evaluation/evaluation_report.hpp"
#include "wae/model/trained_model.hpp"
#include "wae/recognition/trained_recognizer.hpp"

namespace app {

void add_evaluate_options(CLI::App& cmd, EvaluateArgs& a) {
  cmd.add_option("--checkpoint", a.checkpoint, "a trained model")->required()->check(CLI::ExistingFile);
  add_data_options(cmd, a.data);
  cmd.add_option("--out", a.out, "output folder")->capture_default_str();
  cmd.add_option("--seed", a.seed, "random seed (prior samples, C2ST folds)")->capture_default_str();
  cmd.add_option("--samples", a.samples, "prior samples for diversity and realism")
      ->check(CLI::Range(2L, 100000L))
      ->capture_default_str();
  cmd.add_option("--nearest-stride", a.nearest_stride,
                 "nearest-clip search: score every start on this grid, then refine the best (1: exhaustive)")
      ->check(CLI::Range(1, 1000))
      ->capture_default_str();
  cmd.add_option("--max-clips", a.max_clips, "score at most this many held-out clips, evenly spread (0: all)")
      ->capture_default_str();
  cmd.add_option("--recognizer", a.recognizer,
                 "an action recognizer (recognizer train): also score each action's samples by ACTOR's measures")
      ->check(CLI::ExistingFile);
  cmd.add_option("--repetitions", a.repetitions, "repetitions of the recognizer's measures")
      ->check(CLI::Range(1, 1000))
      ->capture_default_str();
  cmd.add_option("--temperature", a.temperature,
                 "the spread of every draw of codes (prior samples, fitted codes, each action's samples), as sample's")
      ->check(more_than(0))
      ->capture_default_str();
  cmd.add_flag("--fitted-codes", a.fitted_codes,
               "a conditional model's samples of each action: decode draws of a Gaussian fitted to the action's "
               "training codes, not of the prior");
  cmd.add_flag("--json", a.json, "print the results as one JSON object on the last line");
}

int run_evaluate(const EvaluateArgs& a) {
  const wae::TrainedModel m = wae::load_trained_model(a.checkpoint);
  const wae::MotionData data =
      load_data_with_stats(a.data, m.stats, m.actions, DataParts::test_and_training, m.mirrored);
  print_data_notes(data);
  const std::string actions = a.data.actions.empty() ? fmt::format("{}", fmt::join(data.actions, ",")) : a.data.actions;
  wae::EvaluationOptions o;
  o.seed = a.seed, o.samples = a.samples, o.nearest_stride = a.nearest_stride, o.max_clips = a.max_clips;
  o.temperature = a.temperature;
  // The recognizer is read first, so that a wrong file stops the command before the long part.
  std::optional<wae::TrainedRecognizer> recognizer;
  if (!a.recognizer.empty()) recognizer = wae::load_recognizer(a.recognizer);
  const wae::Evaluation e = wae::evaluate(m, data, o);
  std::optional<wae::ActionEvaluation> by_action;
  wae::ActionEvaluationOptions ao;
  ao.seed = a.seed, ao.repetitions = a.repetitions, ao.temperature = a.temperature;
  ao.fitted_codes = a.fitted_codes;
  if (recognizer) by_action = wae::evaluate_actions(m, *recognizer, data, ao);

  nlohmann::json j = wae::to_json(e);
  j.update({{"checkpoint", a.checkpoint},
            {"data", a.data.data.empty() ? "synthetic" : a.data.data},
            {"test_subjects", a.data.test},
            {"actions", actions},
            {"nearest_stride", a.nearest_stride},
            {"samples", a.samples},
            {"temperature", a.temperature}});
  if (by_action) {
    j["recognized"] = wae::to_json(*by_action);
    j["recognized"]["recognizer"] = a.recognizer;
    j["recognized"]["repetitions"] = a.repetitions;
  }
  std::filesystem::create_directories(a.out);
  const std::string path = (std::filesystem::path(a.out) / "evaluation.json").string();
  io::write_file_atomically(path, j.dump(2) + "\n");

  wae::print_evaluation(stdout, e, o, a.data.test, m.config.dims, m.config.frames);
  if (by_action) wae::print_action_evaluation(stdout, *by_action, ao, a.recognizer, a.data.test);
  fmt::print("{} of {} held-out clips of {} ({}); results in {}\n", e.clips, e.clips_available, a.data.test, actions,
             path);
  if (a.json) fmt::print("{}\n", j.dump());
  return 0;
}

}  // namespace app
