// motion-wae complete | denoise: held-out clips with a part missing or under noise, repaired
// through the manifold and scored beside a baseline (the protocol: wae/evaluation/completion.hpp).
// This file reads the options, prints the scores and writes the examples.

#include <cmath>
#include <filesystem>
#include <random>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "apps/commands.hpp"
#include "apps/motion_files.hpp"
#include "nn/io/atomic_file.hpp"
#include "wae/evaluation/completion.hpp"
#include "wae/model/action_condition.hpp"
#include "wae/motion/bvh.hpp"
#include "wae/motion/skeleton.hpp"
#include "wae/motion/synthetic.hpp"
#include "wae/pictures/filmstrip.hpp"

namespace app {

namespace {

namespace fs = std::filesystem;

// The held-out clips (normalized [T, D]), at most `count`, evenly spread over the test frames, and
// their labels for the model (TrainedModel::labels).
struct HeldOut {
  std::vector<wae::Frames> clips;
  ad::Tensor<float> labels;
};

HeldOut held_out_clips(const RepairArgs& a, const wae::TrainedModel& m) {
  const wae::MotionData data = load_data_with_stats(a.data, m.stats, m.actions);
  print_data_notes(data);
  const wae::ClipSampler test(data.test, int(m.config.frames), 0);
  const std::vector<wae::Clip> picked = wae::spread(test.grid(int(m.config.frames)), size_t(a.count));
  HeldOut out;
  for (const wae::Clip& c : picked) out.clips.push_back(test.frames_of(c));
  out.labels = m.labels(wae::actions_of(test, picked));
  return out;
}

// Writes the first `shown` clips' truth, baseline and fit as BVH and text, and one filmstrip.
void write_examples(const RepairArgs& a, const wae::TrainedModel& m, const std::vector<wae::Frames>& truth,
                    const std::vector<wae::Frames>& baseline, const std::vector<wae::Frames>& repaired,
                    const char* baseline_name, const std::string& strip_name) {
  fs::create_directories(a.out);
  std::vector<wae::FilmstripRow> rows;
  wae::ViewerLayout layout{fmt::format("held-out clips: the truth, the {} and the fit", baseline_name), {}};
  for (size_t k = 0; k < std::min<size_t>(truth.size(), 4); ++k) {
    layout.rows.push_back({fmt::format("clip {}", k), {}});
    for (const auto& [kind, clip] : {std::pair<const char*, const wae::Frames*>{"truth", &truth[k]},
                                     {baseline_name, &baseline[k]},
                                     {"fit", &repaired[k]}}) {
      const wae::Frames motion = m.stats.unnormalize(*clip);
      const std::string name = fmt::format("clip{:02}_{}", k, kind);
      rows.push_back(write_motion(a.out, name, motion));
      layout.rows.back().clips.push_back({name + ".bvh", kind});
    }
  }
  wae::FilmstripOptions o;
  o.every = int(a.every);
  wae::write_filmstrip((fs::path(a.out) / strip_name).string(), rows, o);
  write_views(a.out, layout, a.view);
}

void finish(const RepairArgs& a, nlohmann::json& j, const char* file) {
  const std::string path = (fs::path(a.out) / file).string();
  io::write_file_atomically(path, j.dump(2) + "\n");
  fmt::print("results     {}; the first clips as clip<k>_{{truth,<baseline>,fit}}.bvh, .txt and a filmstrip\n", path);
  if (a.json) fmt::print("{}\n", j.dump());
}

}  // namespace

void add_repair_options(CLI::App& cmd, RepairArgs& a) {
  cmd.add_option("--checkpoint", a.checkpoint, "a trained model")->required()->check(CLI::ExistingFile);
  add_data_options(cmd, a.data);
  cmd.add_option("--out", a.out, "output folder")->capture_default_str();
  cmd.add_option("--seed", a.seed, "random seed (the prior's starts, the noise)")->capture_default_str();
  cmd.add_option("--count", a.count, "held-out clips, evenly spread over the test frames")
      ->check(CLI::Range(1L, 4096L))
      ->capture_default_str();
  add_code_fit_options(cmd, a.fit, a.starts, "codes fitted a clip: the encoder's, then prior draws");
  cmd.add_option("--every", a.every, "filmstrip: one figure every N frames")->check(at_least(1))->capture_default_str();
  cmd.add_flag("--json", a.json, "print the results as one JSON object on the last line");
  add_view_flag(cmd, a.view);
}

int run_complete(const RepairArgs& a) {
  const wae::TrainedModel m = wae::load_trained_model(a.checkpoint);
  const long T = m.config.frames, D = m.config.dims;
  if (a.joints.empty() == a.gap.empty())
    throw CLI::ValidationError("--joints/--gap",
                               "give one of them: --joints legs (or arms, or joint names) or --gap START,LENGTH");
  wae::Hidden hidden;
  if (!a.joints.empty()) {
    try {
      hidden = wae::hide_joints(m.stats, T, parse_list(a.joints));
    } catch (const std::invalid_argument& e) {
      throw CLI::ValidationError("--joints", e.what());
    }
  } else {
    const std::vector<std::string> parts = parse_list(a.gap);
    long start = 0, length = 0;
    try {
      if (parts.size() != 2) throw std::invalid_argument(a.gap);
      size_t used_start = 0, used_length = 0;
      start = std::stol(parts[0], &used_start);
      length = std::stol(parts[1], &used_length);
      if (used_start != parts[0].size() || used_length != parts[1].size()) throw std::invalid_argument(a.gap);
    } catch (const std::exception&) {
      throw CLI::ValidationError("--gap", fmt::format("'{}' is not START,LENGTH", a.gap));
    }
    try {
      hidden = wae::hide_gap(T, D, start, length);
    } catch (const std::invalid_argument& e) {
      throw CLI::ValidationError("--gap", e.what());
    }
  }

  const HeldOut held_out = held_out_clips(a, m);
  const std::vector<wae::Frames>& truth = held_out.clips;
  const wae::CompletionScores s =
      wae::complete_clips(m, truth, hidden, {a.rounds, a.starts, a.fit, a.seed}, held_out.labels);
  const char* baseline_name = hidden.gap() ? "linear_interpolation" : "mean_pose";
  const std::string what =
      hidden.gap() ? hidden.describe() : fmt::format("joints {} ({})", a.joints, hidden.describe());
  const std::string fill_name = fmt::format("autoencoder x{}", a.rounds);
  fmt::print(
      "completing {} held-out clips of {} with {} missing; error on the missing part (the training loss's units)\n",
      truth.size(), a.data.test, what);
  const auto row = [](const std::string& method, double error) { fmt::print("{:<22} {:>8.4f}\n", method, error); };
  fmt::print("{:<22} {:>8}\n", "method", "error");
  row(baseline_name, s.baseline);
  row("encoder", s.encoder);
  if (a.rounds > 0) row(fill_name, s.autoencoder);
  row("fit", s.fit);
  if (hidden.gap()) row("anchored", s.anchored);
  fmt::print(
      "encoder: the decoding of the encoder's code of the clip as given{}; fit: {} starts a clip, {} Adam steps "
      "(lr {}, prior weight {})\n",
      a.rounds > 0
          ? fmt::format("; {}: {} rounds of it, the seen part kept, then the fit from there", fill_name, a.rounds)
          : "",
      a.starts, a.fit.iterations, a.fit.lr, a.fit.prior_weight);
  if (hidden.gap())
    fmt::print("anchored: the interpolation plus what the fit's decoding adds to its own interpolation over the gap\n");
  nlohmann::json j = {{"checkpoint", a.checkpoint},
                      {"test_subjects", a.data.test},
                      {"clips", truth.size()},
                      {"missing", what},
                      {"baseline", baseline_name},
                      {"baseline_error", s.baseline},
                      {"encoder_error", s.encoder},
                      {"autoencoder_error", s.autoencoder},
                      {"rounds", a.rounds},
                      {"fit_error", s.fit},
                      {"starts", a.starts},
                      {"iterations", a.fit.iterations},
                      {"prior_weight", a.fit.prior_weight}};
  if (hidden.gap()) j["anchored_error"] = s.anchored;
  write_examples(a, m, truth, s.baseline_clips, s.repaired, baseline_name, "completions.png");
  finish(a, j, "completion.json");
  return 0;
}

int run_denoise(const RepairArgs& a) {
  const wae::TrainedModel m = wae::load_trained_model(a.checkpoint);
  std::vector<double> sigmas;
  for (const std::string& s : parse_list(a.sigmas)) {
    try {
      sigmas.push_back(std::stod(s));
    } catch (const std::exception&) {
      throw CLI::ValidationError("--sigmas", fmt::format("'{}' is not a number", s));
    }
    if (!(sigmas.back() >= 0 && std::isfinite(sigmas.back())))
      throw CLI::ValidationError("--sigmas", fmt::format("{} is not a standard deviation", s));
  }
  if (sigmas.empty()) throw CLI::ValidationError("--sigmas", "give at least one");
  const HeldOut held_out = held_out_clips(a, m);
  const std::vector<wae::Frames>& truth = held_out.clips;
  std::mt19937_64 noise(a.seed + 0x9e3779b97f4a7c15ull);  // a stream apart from the prior starts' (seeded a.seed)
  nlohmann::json j = {{"checkpoint", a.checkpoint},     {"test_subjects", a.data.test},
                      {"clips", truth.size()},          {"starts", a.starts},
                      {"iterations", a.fit.iterations}, {"per_sigma", nlohmann::json::array()}};
  fmt::print(
      "denoising {} held-out clips of {}: Gaussian noise of std sigma (normalized units) added, then projected\n"
      "onto the manifold; error against the clean clip (the training loss's units)\n",
      truth.size(), a.data.test);
  fmt::print("{:>8} {:>10} {:>10} {:>10}\n", "sigma", "noisy", "encoder", "fit");
  for (size_t i = 0; i < sigmas.size(); ++i) {
    const wae::DenoisingScores s =
        wae::denoise_clips(m, truth, sigmas[i], noise, {0, a.starts, a.fit, a.seed}, held_out.labels);
    fmt::print("{:>8.3f} {:>10.4f} {:>10.4f} {:>10.4f}\n", sigmas[i], s.noisy, s.encoder, s.fit);
    j["per_sigma"].push_back(
        {{"sigma", sigmas[i]}, {"noisy_error", s.noisy}, {"encoder_error", s.encoder}, {"fit_error", s.fit}});
    if (i + 1 == sigmas.size()) write_examples(a, m, truth, s.noisy_clips, s.decoded, "noisy", "denoised.png");
  }
  finish(a, j, "denoising.json");
  return 0;
}

}  // namespace app
