#include "wae/evaluation/evaluation_report.hpp"

#include <cmath>
#include <tuple>
#include <utility>
#include <vector>

#include <fmt/format.h>

namespace wae {

namespace {

std::string cell(double x, int decimals) { return std::isfinite(x) ? fmt::format("{:.{}f}", x, decimals) : "n/a"; }

std::string parts_cell(const FrechetParts& p) {
  return std::isfinite(p.total()) ? fmt::format("{:.1f}+{:.1f}+{:.1f}", p.mean, p.spread, p.shape) : "n/a";
}

void print_reconstruction(std::FILE* out, const Evaluation& e, const EvaluationOptions& o,
                          const std::string& test_subjects, long dims, long frames) {
  fmt::print(
      out,
      "Reconstruction of {} of the {} held-out clips of {} (the training loss's units: mean over frames and {} "
      "joints\nof the Euclidean distance in normalized joint-angle space); Euler: the field's Euler-angle error\n",
      e.clips, e.clips_available, test_subjects, dims / 3);
  fmt::print(out, "{:<16} {:>6} {:>8} {:>10} {:>9} {:>8} {:>8} {:>9} {:>11} {:>14} {:>12} {:>10} {:>8} {:>16}\n",
             "action", "clips", "model", "mean pose", "nearest", "still", "PCA", "PCA 2x", "model/mean",
             "model/nearest", "model/still", "model/PCA", "Euler", "Euler mean pose");
  auto row = [out](const std::string& name, const Reconstruction& r) {
    const double c = double(r.clips);
    fmt::print(
        out,
        "{:<16} {:>6} {:>8.4f} {:>10.4f} {:>9.4f} {:>8.4f} {:>8.4f} {:>9.4f} {:>11.3f} {:>14.3f} {:>12.3f} {:>10.3f} "
        "{:>8.4f} {:>16.4f}\n",
        name, r.clips, r.model / c, r.mean_pose / c, r.nearest / c, r.still / c, r.pca / c, r.pca_double / c,
        r.model / r.mean_pose, r.model / r.nearest, r.model / r.still, r.model / r.pca, r.euler / c,
        r.euler_mean_pose / c);
  };
  for (const auto& [action, r] : e.per_action) row(action, r);
  if (e.per_action.size() > 1) row("all", e.all);
  fmt::print(out, "\nJoint positions (MPJPE: mean per-joint distance in mm, the root at the origin)\n");
  fmt::print(out, "{:<16} {:>8} {:>10} {:>8} {:>8} {:>12} {:>10}\n", "action", "model", "mean pose", "still", "PCA",
             "model/still", "model/PCA");
  auto mm_row = [out](const std::string& name, const Reconstruction& r) {
    const double c = double(r.clips);
    fmt::print(out, "{:<16} {:>8.1f} {:>10.1f} {:>8.1f} {:>8.1f} {:>12.3f} {:>10.3f}\n", name, r.model_mm / c,
               r.mean_pose_mm / c, r.still_mm / c, r.pca_mm / c, r.model_mm / r.still_mm, r.model_mm / r.pca_mm);
  };
  for (const auto& [action, r] : e.per_action) mm_row(action, r);
  if (e.per_action.size() > 1) mm_row("all", e.all);
  fmt::print(out,
             "nearest: the closest clip at any start (grid stride {}) of the training sequences{}, {:.2f} s\n"
             "still: each clip's own average pose, held for its {} frames (knows the pose, not the motion)\n"
             "PCA, PCA 2x: the best linear fit of a clip with {} and {} numbers (fitted on {} training clips)\n\n",
             o.nearest_stride, e.mirrored_training ? " and their mirror images" : "", e.nearest_seconds, frames,
             e.pca_components, e.pca_double_components, e.pca_clips);
}

void print_realism(std::FILE* out, const Evaluation& e, const EvaluationOptions& o) {
  const std::vector<const GeneratedSet*> sets = {&e.samples, &e.fitted, &e.pca_samples, &e.reconstructions};
  fmt::print(out, "{:<44}", "generated clips against real clips");
  for (const GeneratedSet* s : sets) fmt::print(out, " {:>16}", s->name);
  fmt::print(out, " {:>14}\n", "real reference");
  auto line = [&](const char* label, auto value, const std::string& reference) {
    fmt::print(out, "{:<44}", label);
    for (const GeneratedSet* s : sets) fmt::print(out, " {:>16}", value(*s));
    fmt::print(out, " {:>14}\n", reference);
  };
  using Set = const GeneratedSet&;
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
      "  of it: means + total spread + shape", [](Set s) { return parts_cell(s.training.frechet_parts); },
      parts_cell(e.reference.frechet_parts) + " h");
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
  // What gives each set away, feature by feature: the samples against the people they were
  // learned from, the reconstructions against the clips they reconstruct.
  for (const auto& [set, offsets, against] : {std::tuple{&e.samples, &e.samples.offsets_training, "the training clips"},
                                              {&e.reconstructions, &e.reconstructions.offsets, "the held-out clips"}}) {
    if (offsets->empty()) continue;
    fmt::print(out, "{} against {}, the features furthest off (shift: in the real clips' std; spread: std ratio)\n",
               set->name, against);
    for (const FeatureOffset& f : *offsets)
      fmt::print(out, "  {:<52} shift {:>+7.2f}  spread {:>5.2f}\n", f.feature, f.shift, f.spread);
  }
  fmt::print(out, "{:<44} {:>16.4f} {:>16}\n", "MMD(codes of held-out clips, prior)", e.code_mmd,
             cell(e.fitted_code_mmd, 4));
  fmt::print(
      out,
      "C2ST and Frechet: {} clips a side; real reference: t, the real training clips against the held-out ones;\n"
      "h, two halves of the training clips (take 1 against take 2); r, the held-out clips themselves.\n"
      "Diversity of {} samples; fitted codes: draws of a Gaussian fitted to the codes of {} training clips;\n"
      "PCA samples: a Gaussian over the codes of the {}-number PCA\n",
      e.realism_clips, o.samples, e.fitted_clips, e.pca_components);
}

}  // namespace

void print_evaluation(std::FILE* out, const Evaluation& e, const EvaluationOptions& o, const std::string& test_subjects,
                      long dims, long frames) {
  print_reconstruction(out, e, o, test_subjects, dims, frames);
  print_realism(out, e, o);
}

void print_action_evaluation(std::FILE* out, const ActionEvaluation& e, const ActionEvaluationOptions& o,
                             const std::string& recognizer, const std::string& test_subjects) {
  fmt::print(out,
             "\nSamples of each action judged by the recognizer {} (ACTOR's measures on its features; {} repetitions "
             "of {} clips an action, mean ± 95 % interval; FID against {} real training clips)\n",
             recognizer, o.repetitions, o.per_action, e.training_clips);
  const auto both = [](const Interval& i, int decimals) {
    return std::isfinite(i.mean) ? fmt::format("{:.{}f} ± {:.{}f}", i.mean, decimals, i.half_width, decimals) : "n/a";
  };
  fmt::print(out, "{:<40} {:>16} {:>18} {:>16} {:>16}\n", "set", "accuracy", "FID", "diversity", "multimodality");
  const std::pair<std::string, const ActionScores*> rows[] = {
      {fmt::format("real held-out clips ({})", test_subjects), &e.real},
      {"real training clips", &e.training},
      {!e.conditional   ? "samples of each action (fitted codes)"
       : e.fitted_codes ? "samples (the condition, fitted codes)"
                        : "samples of each action (the condition)",
       &e.samples},
      {e.conditional ? "prior samples (other draws, same labels)" : "prior samples (no action asked)", &e.prior}};
  for (const auto& [name, s] : rows)
    fmt::print(out, "{:<40} {:>16} {:>18} {:>16} {:>16}\n", name, both(s->accuracy, 3), both(s->fid, 2),
               both(s->diversity, 2), both(s->multimodality, 2));
  fmt::print(out, "accuracy by action (real / samples):");
  for (std::size_t k = 0; k < e.actions.size(); ++k)
    fmt::print(out, "{} {}: {} / {}", k == 0 ? "" : ",", e.actions[k], cell(e.real.accuracy_by_action[k], 2),
               cell(e.samples.accuracy_by_action[k], 2));
  fmt::print(out, "\n");
}

}  // namespace wae
