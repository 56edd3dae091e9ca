// motion-wae evaluate: how well a trained model reconstructs held-out motion, how close its codes
// are to the prior, and how varied and realistic its samples are. Prints a table, writes JSON.

#include <filesystem>
#include <random>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "apps/commands.hpp"
#include "nn/io/atomic_file.hpp"
#include "wae/motion/euler_error.hpp"
#include "wae/model/trained_model.hpp"
#include "wae/model/mmd.hpp"
#include "wae/motion/motion_metrics.hpp"

namespace app {

namespace {

// At most this many held-out clips (evenly spread over the held-out frames) are scored.
constexpr size_t kMaxClips = 512;

}  // namespace

void add_evaluate_options(CLI::App& cmd, EvaluateArgs& a) {
  cmd.add_option("--checkpoint", a.checkpoint, "a trained model")->required()->check(CLI::ExistingFile);
  add_data_options(cmd, a.data);
  cmd.add_option("--out", a.out, "output folder")->capture_default_str();
  cmd.add_option("--seed", a.seed, "random seed (prior samples)")->capture_default_str();
  cmd.add_option("--samples", a.samples, "prior samples for diversity and realism")->check(CLI::Range(2L, 100000L))->capture_default_str();
  cmd.add_flag("--json", a.json, "print the results as one JSON object on the last line");
}

int run_evaluate(const EvaluateArgs& a) {
  const wae::TrainedModel m = wae::load_trained_model(a.checkpoint);
  const wae::MotionData data = load_data_with_stats(a.data, m.stats);
  const wae::ClipSampler test(data.test, int(m.config.frames), 0);
  std::vector<wae::Clip> grid = test.grid(int(m.config.frames));
  std::vector<wae::Clip> clips;
  for (size_t k = 0; k < std::min(grid.size(), kMaxClips); ++k) clips.push_back(grid[k * grid.size() / std::min(grid.size(), kMaxClips)]);
  if (clips.size() < 2) throw std::runtime_error("evaluate: fewer than 2 held-out clips");
  std::vector<wae::Frames> real;
  for (const wae::Clip& c : clips) real.push_back(test.frames_of(c));

  // Reconstruction: normalized joint distance (the training metric) and the Euler-angle error.
  const ad::Tensor<float> z = m.encode(real);
  const std::vector<wae::Frames> recon = m.decode_normalized(z);
  const std::vector<int> dims = wae::metric_dims(m.stats);
  double rec = 0, euler = 0;
  for (size_t k = 0; k < real.size(); ++k) {
    rec += wae::joint_distance(recon[k], real[k]);
    euler += wae::euler_error(m.stats.unnormalize(recon[k]), m.stats.unnormalize(real[k]), dims).mean();
  }
  rec /= double(real.size());
  euler /= double(real.size());

  // The codes against the prior.
  std::mt19937_64 rng(a.seed);
  double code_mmd = 0;
  {
    ad::Tape<double> tape;
    const ad::Tensor<double> prior = wae::prior_samples(long(clips.size()), m.config.latent, rng).cast<double>();
    code_mmd = wae::mmd(tape.constant(z.cast<double>()), tape.constant(prior)).value()(0, 0);
  }
  // Samples: diversity against that of real clips, and the Fréchet distance of clip features.
  const std::vector<wae::Frames> samples = m.decode_normalized(wae::prior_samples(a.samples, m.config.latent, rng));
  const double sample_diversity = wae::diversity(samples), real_diversity = wae::diversity(real);
  const double frechet = wae::frechet_distance(samples, real);

  nlohmann::json j = {{"checkpoint", a.checkpoint},
                      {"data", a.data.data.empty() ? "synthetic" : a.data.data},
                      {"test_subjects", a.data.test},
                      {"actions", a.data.actions},
                      {"clips", clips.size()},
                      {"reconstruction_error", rec},
                      {"euler_error", euler},
                      {"code_mmd", code_mmd},
                      {"samples", a.samples},
                      {"sample_diversity", sample_diversity},
                      {"real_diversity", real_diversity},
                      {"frechet_distance", frechet}};
  std::filesystem::create_directories(a.out);
  const std::string path = (std::filesystem::path(a.out) / "evaluation.json").string();
  io::write_file_atomically(path, j.dump(2) + "\n");
  fmt::print("{:<34} {:>10}\n", "metric", "value");
  fmt::print("{:<34} {:>10.4f}\n", "reconstruction (normalized, joint)", rec);
  fmt::print("{:<34} {:>10.4f}\n", "reconstruction (Euler angle)", euler);
  fmt::print("{:<34} {:>10.4f}\n", "MMD(codes, prior)", code_mmd);
  fmt::print("{:<34} {:>10.4f}\n", "sample diversity", sample_diversity);
  fmt::print("{:<34} {:>10.4f}\n", "real-clip diversity", real_diversity);
  fmt::print("{:<34} {:>10.4f}\n", "Frechet distance (samples, real)", frechet);
  fmt::print("{} held-out clips of {} ({}); results in {}\n", clips.size(), a.data.test, a.data.actions, path);
  if (a.json) fmt::print("{}\n", j.dump());
  return 0;
}

}  // namespace app
