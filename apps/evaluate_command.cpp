// motion-wae evaluate: the evaluation protocol (wae/evaluation/evaluation.hpp) on a checkpoint and
// the held-out subjects; prints its tables and writes the same as JSON.

#include <filesystem>
#include <optional>
#include <utility>

#include <fmt/format.h>
#include <fmt/ranges.h>
#include <nlohmann/json.hpp>

#include "apps/commands.hpp"
#include "nn/io/atomic_file.hpp"
#include "wae/evaluation/action_evaluation.hpp"
#include "wae/evaluation/evaluation.hpp"
#include "wae/model/trained_model.hpp"
#include "wae/recognition/trained_recognizer.hpp"

namespace app {

namespace {

std::string cell(double x, int decimals) { return std::isfinite(x) ? fmt::format("{:.{}f}", x, decimals) : "n/a"; }

void print_reconstruction(const wae::Evaluation& e, const EvaluateArgs& a, long dims, long frames) {
  fmt::print(
      "Reconstruction of {} of the {} held-out clips of {} (the training loss's units: mean over frames and {} "
      "joints\nof the Euclidean distance in normalized joint-angle space); Euler: the field's Euler-angle error\n",
      e.clips, e.clips_available, a.data.test, dims / 3);
  fmt::print("{:<16} {:>6} {:>8} {:>10} {:>9} {:>8} {:>8} {:>9} {:>11} {:>14} {:>12} {:>10} {:>8} {:>16}\n", "action",
             "clips", "model", "mean pose", "nearest", "still", "PCA", "PCA 2x", "model/mean", "model/nearest",
             "model/still", "model/PCA", "Euler", "Euler mean pose");
  auto row = [](const std::string& name, const wae::Reconstruction& r) {
    const double c = double(r.clips);
    fmt::print(
        "{:<16} {:>6} {:>8.4f} {:>10.4f} {:>9.4f} {:>8.4f} {:>8.4f} {:>9.4f} {:>11.3f} {:>14.3f} {:>12.3f} {:>10.3f} "
        "{:>8.4f} {:>16.4f}\n",
        name, r.clips, r.model / c, r.mean_pose / c, r.nearest / c, r.still / c, r.pca / c, r.pca_double / c,
        r.model / r.mean_pose, r.model / r.nearest, r.model / r.still, r.model / r.pca, r.euler / c,
        r.euler_mean_pose / c);
  };
  for (const auto& [action, r] : e.per_action) row(action, r);
  if (e.per_action.size() > 1) row("all", e.all);
  fmt::print("\nJoint positions (MPJPE: mean per-joint distance in mm, the root at the origin)\n");
  fmt::print("{:<16} {:>8} {:>10} {:>8} {:>8} {:>12} {:>10}\n", "action", "model", "mean pose", "still", "PCA",
             "model/still", "model/PCA");
  auto mm_row = [](const std::string& name, const wae::Reconstruction& r) {
    const double c = double(r.clips);
    fmt::print("{:<16} {:>8.1f} {:>10.1f} {:>8.1f} {:>8.1f} {:>12.3f} {:>10.3f}\n", name, r.model_mm / c,
               r.mean_pose_mm / c, r.still_mm / c, r.pca_mm / c, r.model_mm / r.still_mm, r.model_mm / r.pca_mm);
  };
  for (const auto& [action, r] : e.per_action) mm_row(action, r);
  if (e.per_action.size() > 1) mm_row("all", e.all);
  fmt::print(
      "nearest: the closest clip at any start (grid stride {}) of the training sequences{}, {:.2f} s\n"
      "still: each clip's own average pose, held for its {} frames (knows the pose, not the motion)\n"
      "PCA, PCA 2x: the best linear fit of a clip with {} and {} numbers (fitted on {} training clips)\n\n",
      a.nearest_stride, e.mirrored_training ? " and their mirror images" : "", e.nearest_seconds, frames,
      e.pca_components, e.pca_double_components, e.pca_clips);
}

void print_realism(const wae::Evaluation& e, const EvaluateArgs& a) {
  const std::vector<const wae::GeneratedSet*> sets = {&e.samples, &e.fitted, &e.pca_samples, &e.reconstructions};
  fmt::print("{:<44}", "generated clips against real clips");
  for (const wae::GeneratedSet* s : sets) fmt::print(" {:>16}", s->name);
  fmt::print(" {:>14}\n", "real reference");
  auto line = [&](const char* label, auto value, const std::string& reference) {
    fmt::print("{:<44}", label);
    for (const wae::GeneratedSet* s : sets) fmt::print(" {:>16}", value(*s));
    fmt::print(" {:>14}\n", reference);
  };
  using Set = const wae::GeneratedSet&;
  line(
      "C2ST against held-out (0.5: indistinguishable)", [](Set s) { return cell(s.held_out.c2st, 3); },
      cell(e.new_person.c2st, 3) + " t");
  line(
      "Frechet against held-out", [](Set s) { return cell(s.held_out.frechet, 2); },
      cell(e.new_person.frechet, 2) + " t");
  line(
      "C2ST against training clips", [](Set s) { return cell(s.training.c2st, 3); }, cell(e.reference.c2st, 3) + " h");
  line(
      "Frechet against training clips", [](Set s) { return cell(s.training.frechet, 2); },
      cell(e.reference.frechet, 2) + " h");
  line(
      "diversity (mean pairwise distance)", [](Set s) { return cell(s.diversity, 4); },
      cell(e.real_diversity, 4) + " r");
  line(
      "power-spectrum KL from held-out", [](Set s) { return cell(s.spectrum_kl, 4); },
      cell(e.spectrum_kl_new_person, 4) + " t");
  line(
      "power-spectrum KL from training clips", [](Set s) { return cell(s.spectrum_kl_training, 4); },
      cell(e.spectrum_kl_reference, 4) + " h");
  line(
      "memorization (nearest training / held-out's)", [](Set s) { return cell(s.memorization, 3); }, "1 r");
  for (size_t g = 0; g < e.samples.groups.size(); ++g) {
    const std::string name = e.samples.groups[g].name;
    line(
        fmt::format("C2ST on {}", name).c_str(),
        [&](Set s) { return s.groups.empty() ? "n/a" : cell(s.groups[g].c2st, 3); }, "");
    if (g > 0)
      line(
          fmt::format("  generated/real, {}", name).c_str(),
          [&](Set s) { return s.groups.empty() ? "n/a" : cell(s.groups[g].ratio, 3); }, "1");
  }
  fmt::print("{:<44} {:>16.4f} {:>16}\n", "MMD(codes of held-out clips, prior)", e.code_mmd,
             cell(e.fitted_code_mmd, 4));
  fmt::print(
      "C2ST and Frechet: {} clips a side; real reference: t, the real training clips against the held-out ones;\n"
      "h, two halves of the training clips (take 1 against take 2); r, the held-out clips themselves.\n"
      "Diversity of {} samples; fitted codes: draws of a Gaussian fitted to the codes of {} training clips;\n"
      "PCA samples: a Gaussian over the codes of the {}-number PCA\n",
      e.realism_clips, a.samples, e.fitted_clips, e.pca_components);
}

void print_actions(const wae::ActionEvaluation& e, const EvaluateArgs& a) {
  fmt::print(
      "\nSamples of each action judged by the recognizer {} (ACTOR's measures on its features; {} repetitions "
      "of {} clips an action, mean ± 95 % interval; FID against {} real training clips)\n",
      a.recognizer, a.repetitions, wae::ActionEvaluationOptions{}.per_action, e.training_clips);
  const auto both = [](const wae::Interval& i, int decimals) {
    return std::isfinite(i.mean) ? fmt::format("{:.{}f} ± {:.{}f}", i.mean, decimals, i.half_width, decimals) : "n/a";
  };
  fmt::print("{:<40} {:>16} {:>18} {:>16} {:>16}\n", "set", "accuracy", "FID", "diversity", "multimodality");
  const std::pair<std::string, const wae::ActionScores*> rows[] = {
      {fmt::format("real held-out clips ({})", a.data.test), &e.real},
      {e.conditional ? "samples of each action (the condition)" : "samples of each action (fitted codes)", &e.samples},
      {e.conditional ? "prior samples (other draws, same labels)" : "prior samples (no action asked)", &e.prior}};
  for (const auto& [name, s] : rows)
    fmt::print("{:<40} {:>16} {:>18} {:>16} {:>16}\n", name, both(s->accuracy, 3), both(s->fid, 2),
               both(s->diversity, 2), both(s->multimodality, 2));
  fmt::print("accuracy by action (real / samples):");
  for (std::size_t k = 0; k < e.actions.size(); ++k)
    fmt::print("{} {}: {} / {}", k == 0 ? "" : ",", e.actions[k], cell(e.real.accuracy_by_action[k], 2),
               cell(e.samples.accuracy_by_action[k], 2));
  fmt::print("\n");
}

}  // namespace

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
  if (recognizer) {
    wae::ActionEvaluationOptions ao;
    ao.seed = a.seed, ao.repetitions = a.repetitions, ao.temperature = a.temperature;
    by_action = wae::evaluate_actions(m, *recognizer, data, ao);
  }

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

  print_reconstruction(e, a, m.config.dims, m.config.frames);
  print_realism(e, a);
  if (by_action) print_actions(*by_action, a);
  fmt::print("{} of {} held-out clips of {} ({}); results in {}\n", e.clips, e.clips_available, a.data.test, actions,
             path);
  if (a.json) fmt::print("{}\n", j.dump());
  return 0;
}

}  // namespace app
