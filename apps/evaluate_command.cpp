// motion-wae evaluate: how well a trained model reconstructs held-out motion, beside what needs no
// model at all (the mean pose, the nearest training clip); how close its codes are to the prior; and
// whether its samples pass for real motion, beside the same tests on two halves of real motion, so
// that each number's scale is in view. Prints two tables, writes the same as JSON.

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <limits>
#include <map>
#include <random>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "apps/commands.hpp"
#include "nn/c2st.hpp"
#include "nn/io/atomic_file.hpp"
#include "wae/model/code_density.hpp"
#include "wae/model/mmd.hpp"
#include "wae/model/trained_model.hpp"
#include "wae/motion/euler_error.hpp"
#include "wae/motion/motion_metrics.hpp"
#include "wae/motion/nearest_clip.hpp"

namespace app {

namespace {

// At most this many held-out clips (evenly spread over the held-out frames) are scored.
constexpr size_t kMaxClips = 512;
// At most this many training clips (evenly spread) are encoded for the density fitted to their codes.
constexpr size_t kMaxFittedClips = 4096;

using wae::spread;

nlohmann::json number_or_null(double x) { return std::isfinite(x) ? nlohmann::json(x) : nlohmann::json(nullptr); }

// Reconstruction sums of one action (or of all): divided by `clips` when reported.
struct Reconstruction {
  long clips = 0;
  double model = 0, mean_pose = 0, nearest = 0, still = 0, euler = 0, euler_mean_pose = 0;

  void add(const Reconstruction& r) {
    clips += r.clips, model += r.model, mean_pose += r.mean_pose, nearest += r.nearest, still += r.still;
    euler += r.euler, euler_mean_pose += r.euler_mean_pose;
  }
  nlohmann::json json() const {
    const double n = double(clips);
    return {{"clips", clips},
            {"reconstruction_error", model / n},
            {"mean_pose_error", mean_pose / n},
            {"nearest_clip_error", nearest / n},
            {"ratio_to_mean_pose", model / mean_pose},
            {"ratio_to_nearest_clip", number_or_null(model / nearest)},
            {"still_pose_error", still / n},
            {"ratio_to_still_pose", number_or_null(model / still)},
            {"euler_error", euler / n},
            {"euler_error_mean_pose", euler_mean_pose / n}};
  }
};

// A two-sample comparison and its real-vs-real reference. NaN where there were too few clips.
struct Realism {
  long rows = 0;  // clips a side
  double c2st = std::numeric_limits<double>::quiet_NaN(), frechet = c2st;
};

// Clip features (wae::clip_features) of n of the clips, evenly spread; empty when n is too few for a
// C2ST's folds, and every comparison of it is then NaN.
Eigen::MatrixXd features(const std::vector<wae::Frames>& clips, size_t n) {
  if (n < size_t(nn::C2stOptions{}.folds)) return {};
  return wae::feature_matrix(spread(clips, n));
}

double c2st(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b, std::uint64_t seed) {
  nn::C2stOptions o;
  o.seed = seed;
  return nn::classifier_two_sample_test(a, b, o).accuracy;
}

// C2ST accuracy and Fréchet distance of two sets of clip features.
Realism compare(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b, std::uint64_t seed) {
  Realism r;
  r.rows = std::min(a.rows(), b.rows());
  if (a.size() == 0 || b.size() == 0) return r;
  r.c2st = c2st(a, b, seed);
  r.frechet = wae::frechet_distance(a, b);
  return r;
}

// The median of the finite values (NaN when there is none): a ratio over a dim whose real mean is 0
// is left out, not sorted as NaN.
double median_of_finite(const Eigen::ArrayXd& x) {
  std::vector<double> v;
  for (double e : x) if (std::isfinite(e)) v.push_back(e);
  if (v.empty()) return std::numeric_limits<double>::quiet_NaN();
  const size_t mid = v.size() / 2;
  std::nth_element(v.begin(), v.begin() + long(mid), v.end());
  if (v.size() % 2 == 1) return v[mid];
  return 0.5 * (v[mid] + *std::max_element(v.begin(), v.begin() + long(mid)));
}

// Which kind of feature gives generated clips away: for each of clip_features' four groups of D
// columns (the pose, its spread, its speed, its acceleration), the C2ST on that group alone and, for
// the last three (magnitudes), the generated mean over clips divided by the real clips', the median
// over dims (so that a few dims that barely move in the training data, normalized by a small std,
// do not outweigh the rest).
struct FeatureGroup {
  const char* name;
  double c2st = std::numeric_limits<double>::quiet_NaN(), ratio = c2st;
};

std::vector<FeatureGroup> by_feature_group(const Eigen::MatrixXd& generated, const Eigen::MatrixXd& real,
                                           std::uint64_t seed) {
  std::vector<FeatureGroup> groups = {{"pose (mean)"}, {"spread (std)"}, {"speed (mean |velocity|)"},
                                      {"acceleration (mean |acceleration|)"}};
  if (generated.size() == 0 || real.size() == 0) return groups;
  const Eigen::Index D = generated.cols() / 4;
  for (Eigen::Index g = 0; g < 4; ++g) {
    const Eigen::MatrixXd ga = generated.middleCols(g * D, D), gb = real.middleCols(g * D, D);
    groups[size_t(g)].c2st = c2st(ga, gb, seed);
    if (g > 0) groups[size_t(g)].ratio = median_of_finite(ga.colwise().mean().array() / gb.colwise().mean().array());
  }
  return groups;
}

std::string cell(double x, int decimals) { return std::isfinite(x) ? fmt::format("{:.{}f}", x, decimals) : "n/a"; }

}  // namespace

void add_evaluate_options(CLI::App& cmd, EvaluateArgs& a) {
  cmd.add_option("--checkpoint", a.checkpoint, "a trained model")->required()->check(CLI::ExistingFile);
  add_data_options(cmd, a.data);
  cmd.add_option("--out", a.out, "output folder")->capture_default_str();
  cmd.add_option("--seed", a.seed, "random seed (prior samples, C2ST folds)")->capture_default_str();
  cmd.add_option("--samples", a.samples, "prior samples for diversity and realism")->check(CLI::Range(2L, 100000L))->capture_default_str();
  cmd.add_option("--nearest-stride", a.nearest_stride,
                 "nearest-clip search: score every start on this grid, then refine the best (1: exhaustive)")
      ->check(CLI::Range(1, 1000))->capture_default_str();
  cmd.add_flag("--json", a.json, "print the results as one JSON object on the last line");
}

int run_evaluate(const EvaluateArgs& a) {
  const wae::TrainedModel m = wae::load_trained_model(a.checkpoint);
  const wae::MotionData data = load_data_with_stats(a.data, m.stats, m.actions, /*with_training=*/true);
  print_data_notes(data);
  const std::string actions = a.data.actions.empty() ? fmt::format("{}", fmt::join(data.actions, ",")) : a.data.actions;
  const int T = int(m.config.frames);
  const wae::ClipSampler test(data.test, T, 0);
  const std::vector<wae::Clip> clips = spread(test.grid(T), kMaxClips);
  if (clips.size() < 2) throw std::runtime_error("evaluate: fewer than 2 held-out clips");
  std::vector<wae::Frames> real;
  for (const wae::Clip& c : clips) real.push_back(test.frames_of(c));

  // Reconstruction, beside the mean pose (0 in normalized units: what an untrained decoder outputs)
  // and the nearest training clip, per action, in the training loss's units; and the Euler error.
  const ad::Tensor<float> z = m.encode(real);
  const std::vector<wae::Frames> recon = m.decode_normalized(z);
  const auto nearest_begin = std::chrono::steady_clock::now();
  const std::vector<wae::NearestClip> nearest = wae::nearest_clips(real, data.train, a.nearest_stride);
  const double nearest_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - nearest_begin).count();
  const std::vector<int> dims = wae::metric_dims(m.stats);
  const wae::Frames mean_pose = wae::Frames::Zero(T, m.config.dims);
  const wae::Frames mean_pose_raw = m.stats.unnormalize(mean_pose);
  std::map<std::string, Reconstruction> per_action;
  Reconstruction all;
  for (size_t k = 0; k < real.size(); ++k) {
    const wae::Frames truth = m.stats.unnormalize(real[k]);
    Reconstruction r;
    r.clips = 1;
    r.model = wae::joint_distance(recon[k], real[k]);
    r.mean_pose = wae::joint_distance(mean_pose, real[k]);
    r.nearest = nearest[k].error;
    r.still = wae::joint_distance(wae::Frames(real[k].colwise().mean().replicate(T, 1)), real[k]);
    r.euler = wae::euler_error(m.stats.unnormalize(recon[k]), truth, dims).mean();
    r.euler_mean_pose = wae::euler_error(mean_pose_raw, truth, dims).mean();
    per_action[test.sequences()[size_t(clips[k].sequence)].action].add(r);
    all.add(r);
  }

  // The codes against the prior.
  std::mt19937_64 rng(a.seed);
  double code_mmd = 0;
  {
    ad::Tape<double> tape;
    const ad::Tensor<double> prior = wae::prior_samples(long(clips.size()), m.config.latent, rng).cast<double>();
    code_mmd = wae::mmd(tape.constant(z.cast<double>()), tape.constant(prior)).value()(0, 0);
  }
  // Samples against the held-out clips, and two halves of the training clips against each other
  // (by take: every subject's <action>_1 against its <action>_2, so the halves share people but no
  // frame, whichever files are missing), each side thinned to the same n so that the two are comparable.
  const std::vector<wae::Frames> samples = m.decode_normalized(wae::prior_samples(a.samples, m.config.latent, rng));
  const double sample_diversity = wae::diversity(samples), real_diversity = wae::diversity(real);
  const wae::ClipSampler train(data.train, T, 0);
  const std::vector<wae::Clip> train_grid = train.grid(T);
  std::vector<wae::Frames> training_clips, halves[2];
  for (const wae::Clip& c : train_grid) {
    training_clips.push_back(train.frames_of(c));
    halves[train.sequences()[size_t(c.sequence)].index % 2].push_back(training_clips.back());
  }
  // Samples of a Gaussian fitted to the training clips' codes: where the codes are, rather than where
  // the prior says they should be. If these pass for real where the prior's do not, the prior hole
  // is to blame; if they fail as the prior's do, the decoder is.
  std::vector<wae::Frames> fitted;
  double fitted_code_mmd = std::numeric_limits<double>::quiet_NaN();
  {
    const std::vector<wae::Frames> fit_clips = spread(training_clips, kMaxFittedClips);
    if (long(fit_clips.size()) > m.config.latent) {
      const wae::CodeDensity density = wae::fit_code_density(m.encode(fit_clips));
      fitted = m.decode_normalized(density.sample(a.samples, rng));
      ad::Tape<double> tape;
      const ad::Tensor<double> draws = density.sample(long(clips.size()), rng).cast<double>();
      fitted_code_mmd = wae::mmd(tape.constant(z.cast<double>()), tape.constant(draws)).value()(0, 0);
    }
  }
  const size_t n = std::min({samples.size(), real.size(), halves[0].size(), halves[1].size()});
  const Eigen::MatrixXd real_f = features(real, n), samples_f = features(samples, n), recon_f = features(recon, n),
                        fitted_f = fitted.empty() ? Eigen::MatrixXd() : features(fitted, n);
  // A second reference: the real training clips against the held-out ones. A model that sampled the
  // training people perfectly would score this against a new person, not the halves' level.
  const Eigen::MatrixXd training_f = features(training_clips, n);
  const Realism generated = compare(samples_f, real_f, a.seed), from_fit = compare(fitted_f, real_f, a.seed),
                reference = compare(features(halves[0], n), features(halves[1], n), a.seed),
                new_person = compare(training_f, real_f, a.seed);
  // And the samples against the training clips: whether they pass for the people the model learned.
  const Realism against_training = compare(samples_f, training_f, a.seed);
  const double fitted_diversity = fitted.empty() ? std::numeric_limits<double>::quiet_NaN() : wae::diversity(fitted);
  // The decoder's outputs for the held-out clips' own codes: if these too are told from real motion,
  // the decoder is at fault whatever the code; if not, the prior's samples land where no code is.
  const Realism reconstructed = compare(recon_f, real_f, a.seed);
  const std::vector<FeatureGroup> groups = by_feature_group(samples_f, real_f, a.seed),
                                  recon_groups = by_feature_group(recon_f, real_f, a.seed),
                                  fitted_groups = by_feature_group(fitted_f, real_f, a.seed);

  nlohmann::json j = all.json();
  j.update({{"checkpoint", a.checkpoint},
            {"data", a.data.data.empty() ? "synthetic" : a.data.data},
            {"test_subjects", a.data.test},
            {"actions", actions},
            {"per_action", nlohmann::json::object()},
            {"nearest_stride", a.nearest_stride},
            {"nearest_clip_seconds", nearest_seconds},
            {"code_mmd", code_mmd},
            {"samples", a.samples},
            {"sample_diversity", sample_diversity},
            {"real_diversity", real_diversity},
            {"realism_clips", n},
            {"c2st_accuracy", number_or_null(generated.c2st)},
            {"c2st_reference", number_or_null(reference.c2st)},
            {"frechet_distance", number_or_null(generated.frechet)},
            {"frechet_reference", number_or_null(reference.frechet)},
            {"c2st_reconstructions", number_or_null(reconstructed.c2st)},
            {"frechet_reconstructions", number_or_null(reconstructed.frechet)},
            {"c2st_training_vs_held_out", number_or_null(new_person.c2st)},
            {"frechet_training_vs_held_out", number_or_null(new_person.frechet)},
            {"c2st_samples_vs_training", number_or_null(against_training.c2st)},
            {"frechet_samples_vs_training", number_or_null(against_training.frechet)},
            {"fitted_c2st_accuracy", number_or_null(from_fit.c2st)},
            {"fitted_frechet_distance", number_or_null(from_fit.frechet)},
            {"fitted_diversity", number_or_null(fitted_diversity)},
            {"fitted_code_mmd", number_or_null(fitted_code_mmd)},
            {"c2st_by_feature", nlohmann::json::object()},
            {"sample_to_real_by_feature", nlohmann::json::object()}});
  for (size_t g = 0; g < groups.size(); ++g) {
    j["c2st_by_feature"][groups[g].name] = number_or_null(groups[g].c2st);
    j["c2st_reconstructions_by_feature"][groups[g].name] = number_or_null(recon_groups[g].c2st);
    j["fitted_c2st_by_feature"][groups[g].name] = number_or_null(fitted_groups[g].c2st);
    if (g == 0) continue;  // the pose is not a magnitude
    j["sample_to_real_by_feature"][groups[g].name] = number_or_null(groups[g].ratio);
    j["fitted_to_real_by_feature"][groups[g].name] = number_or_null(fitted_groups[g].ratio);
    j["reconstruction_to_real_by_feature"][groups[g].name] = number_or_null(recon_groups[g].ratio);
  }
  for (const auto& [action, r] : per_action) j["per_action"][action] = r.json();
  std::filesystem::create_directories(a.out);
  const std::string path = (std::filesystem::path(a.out) / "evaluation.json").string();
  io::write_file_atomically(path, j.dump(2) + "\n");

  fmt::print("Reconstruction of {} held-out clips of {} (the training loss's units: mean over frames and {} joints\n"
             "of the Euclidean distance in normalized joint-angle space); Euler: the field's Euler-angle error\n",
             clips.size(), a.data.test, m.config.dims / 3);
  fmt::print("{:<16} {:>6} {:>8} {:>10} {:>9} {:>11} {:>14} {:>8} {:>16} {:>8} {:>12}\n", "action", "clips", "model",
             "mean pose", "nearest", "model/mean", "model/nearest", "Euler", "Euler mean pose", "still", "model/still");
  auto row = [](const std::string& name, const Reconstruction& r) {
    const double c = double(r.clips);
    fmt::print("{:<16} {:>6} {:>8.4f} {:>10.4f} {:>9.4f} {:>11.3f} {:>14.3f} {:>8.4f} {:>16.4f} {:>8.4f} {:>12.3f}\n", name,
               r.clips, r.model / c, r.mean_pose / c, r.nearest / c, r.model / r.mean_pose, r.model / r.nearest,
               r.euler / c, r.euler_mean_pose / c, r.still / c, r.model / r.still);
  };
  for (const auto& [action, r] : per_action) row(action, r);
  if (per_action.size() > 1) row("all", all);
  fmt::print("nearest: the closest clip at any start (grid stride {}) of the training sequences, {:.2f} s\n"
             "still: each clip's own average pose, held for its {} frames (knows the pose, not the motion)\n\n",
             a.nearest_stride, nearest_seconds, T);
  fmt::print("{:<44} {:>10} {:>14} {:>14}\n", "prior samples against real clips", "samples", "real vs real",
             "fitted codes");
  fmt::print("{:<44} {:>10} {:>14} {:>14}\n", "C2ST accuracy (0.5 = indistinguishable)", cell(generated.c2st, 3),
             cell(reference.c2st, 3), cell(from_fit.c2st, 3));
  fmt::print("{:<44} {:>10} {:>14} {:>14}\n", "Frechet distance of clip features", cell(generated.frechet, 2),
             cell(reference.frechet, 2), cell(from_fit.frechet, 2));
  fmt::print("{:<44} {:>10} {:>14}\n", "  real training clips against held-out: C2ST", "", cell(new_person.c2st, 3));
  fmt::print("{:<44} {:>10} {:>14}\n", "                                   Frechet", "", cell(new_person.frechet, 2));
  fmt::print("{:<44} {:>10} {:>14}\n", "samples against training clips: C2ST", cell(against_training.c2st, 3),
             cell(reference.c2st, 3));
  fmt::print("{:<44} {:>10} {:>14}\n", "                                   Frechet", cell(against_training.frechet, 2),
             cell(reference.frechet, 2));
  fmt::print("{:<44} {:>10.4f} {:>14.4f} {:>14}\n", "diversity (mean pairwise distance)", sample_diversity,
             real_diversity, cell(fitted_diversity, 4));
  fmt::print("{:<44} {:>10.4f} {:>14} {:>14}\n", "MMD(codes of held-out clips, prior)", code_mmd, "",
             cell(fitted_code_mmd, 4));
  fmt::print("{:<44} {:>10} {:>14}\n", "reconstructions against their clips: C2ST", cell(reconstructed.c2st, 3),
             cell(reference.c2st, 3));
  fmt::print("{:<44} {:>10} {:>14}\n", "                                   Frechet", cell(reconstructed.frechet, 2),
             cell(reference.frechet, 2));
  fmt::print("\none feature kind against real:                  samples C2ST  samples/real  reconstr. C2ST  reconstr./real"
             "  fitted C2ST  fitted/real\n");
  for (size_t g = 0; g < groups.size(); ++g)
    fmt::print("{:<44} {:>14} {:>13} {:>15} {:>15} {:>12} {:>12}\n", groups[g].name, cell(groups[g].c2st, 3),
               g == 0 ? "" : cell(groups[g].ratio, 3), cell(recon_groups[g].c2st, 3),
               g == 0 ? "" : cell(recon_groups[g].ratio, 3), cell(fitted_groups[g].c2st, 3),
               g == 0 ? "" : cell(fitted_groups[g].ratio, 3));
  fmt::print("C2ST and Frechet: {} clips a side; samples against the held-out clips, real vs real: two halves of\n"
             "the training clips (take 1 against take 2); diversity: {} samples against the held-out clips;\n"
             "fitted codes: draws of a Gaussian fitted to the codes of {} training clips, not of the prior\n",
             n, a.samples, std::min(train_grid.size(), kMaxFittedClips));
  fmt::print("{} held-out clips of {} ({}); results in {}\n", clips.size(), a.data.test, actions, path);
  if (a.json) fmt::print("{}\n", j.dump());
  return 0;
}

}  // namespace app
