// motion-wae sample | reconstruct | interpolate: motions decoded from a trained model, written as
// BVH, as the Human3.6M text format (99 values a frame, 25 Hz) and as one PNG filmstrip.

#include <algorithm>
#include <filesystem>
#include <random>

#include <fmt/format.h>

#include "apps/commands.hpp"
#include "wae/motion/bvh.hpp"
#include "wae/pictures/filmstrip.hpp"
#include "wae/model/trained_model.hpp"
#include "wae/motion/skeleton.hpp"
#include "wae/motion/synthetic.hpp"

namespace app {

namespace {

namespace fs = std::filesystem;

// name.bvh and name.txt for one motion [T, 99]; returns the filmstrip row.
wae::FilmstripRow write_motion(const std::string& out, const std::string& name, const wae::Frames& motion) {
  wae::write_bvh((fs::path(out) / (name + ".bvh")).string(), motion);
  wae::write_expmap_file((fs::path(out) / (name + ".txt")).string(), motion);
  wae::FilmstripRow row;
  row.label = name;
  row.poses = wae::forward_kinematics_sequence(motion);
  return row;
}

void write_strip(const GenerateArgs& a, const std::string& file, const std::vector<wae::FilmstripRow>& rows) {
  wae::FilmstripOptions o;
  o.every = int(a.every);
  const std::string path = (fs::path(a.out) / file).string();
  wae::write_filmstrip(path, rows, o);
  fmt::print("filmstrip   {}\n", path);
}

// The clips to encode: --clips "k:start,…" over the test sequences, or `count` random ones.
std::vector<wae::Clip> pick_clips(const GenerateArgs& a, const wae::ClipSampler& test, long count) {
  std::vector<wae::Clip> clips;
  if (!a.clips.empty()) {
    for (const std::string& item : parse_list(a.clips)) {
      const auto colon = item.find(':');
      wae::Clip c;
      try {
        if (colon == std::string::npos) throw std::invalid_argument(item);
        c.sequence = std::stoi(item.substr(0, colon));
        c.start = std::stoi(item.substr(colon + 1));
      } catch (const std::exception&) {
        throw CLI::ValidationError("--clips", fmt::format("'{}' is not SEQUENCE:START", item));
      }
      if (c.sequence < 0 || c.sequence >= int(test.sequences().size()) || c.start < 0 ||
          c.start + test.frames() > test.sequences()[size_t(c.sequence)].frames.rows())
        throw CLI::ValidationError("--clips", fmt::format("clip '{}' is outside the {} test sequences", item,
                                                          test.sequences().size()));
      clips.push_back(c);
    }
    return clips;
  }
  wae::ClipSampler sampler = test;
  std::mt19937_64 rng(a.seed);
  for (long k = 0; k < count; ++k) clips.push_back(sampler.draw(rng));
  return clips;
}

std::string clip_name(const wae::ClipSampler& s, const wae::Clip& c) {
  std::string name = fmt::format("{}_{}", wae::sequence_name(s.sequences()[size_t(c.sequence)]), c.start);
  std::replace(name.begin(), name.end(), '/', '_');  // "S5/walking_1" is one file name, not a folder
  return name;
}

}  // namespace

void add_generate_options(CLI::App& cmd, GenerateArgs& a, const std::string& default_out) {
  a.out = default_out;
  cmd.add_option("--checkpoint", a.checkpoint, "a trained model (train's final.safetensors)")->required()->check(CLI::ExistingFile);
  cmd.add_option("--out", a.out, "output folder")->capture_default_str();
  cmd.add_option("--seed", a.seed, "random seed")->capture_default_str();
  cmd.add_option("--every", a.every, "filmstrip: one figure every N frames")->check(CLI::PositiveNumber)->capture_default_str();
}

int run_sample(const GenerateArgs& a) {
  const wae::TrainedModel m = wae::load_trained_model(a.checkpoint);
  fs::create_directories(a.out);
  std::mt19937_64 rng(a.seed);
  const std::vector<wae::Frames> motions = m.decode(wae::prior_samples(a.count, m.config.latent, rng));
  std::vector<wae::FilmstripRow> rows;
  for (size_t k = 0; k < motions.size(); ++k) rows.push_back(write_motion(a.out, fmt::format("sample_{:02}", k), motions[k]));
  write_strip(a, "samples.png", rows);
  fmt::print("{} samples  {}/sample_*.bvh, .txt (99 exp-map values a frame, 25 Hz)\n", motions.size(), a.out);
  return 0;
}

int run_reconstruct(const GenerateArgs& a) {
  const wae::TrainedModel m = wae::load_trained_model(a.checkpoint);
  const wae::MotionData data = load_data_with_stats(a.data, m.stats, m.actions);
  const wae::ClipSampler test(data.test.empty() ? data.train : data.test, int(m.config.frames), a.seed);
  fs::create_directories(a.out);
  const std::vector<wae::Clip> clips = pick_clips(a, test, a.count);
  std::vector<wae::Frames> originals;
  for (const wae::Clip& c : clips) originals.push_back(test.frames_of(c));
  const std::vector<wae::Frames> recon = m.decode(m.encode(originals));
  std::vector<wae::FilmstripRow> rows;
  for (size_t k = 0; k < clips.size(); ++k) {
    const std::string name = clip_name(test, clips[k]);
    rows.push_back(write_motion(a.out, name + "_original", m.stats.unnormalize(originals[k])));
    rows.push_back(write_motion(a.out, name + "_reconstruction", recon[k]));
  }
  write_strip(a, "reconstructions.png", rows);
  fmt::print("{} clips of {}: originals and reconstructions in {}\n", clips.size(),
             data.test.empty() ? "the training part" : "the test subjects", a.out);
  return 0;
}

int run_interpolate(const GenerateArgs& a) {
  const wae::TrainedModel m = wae::load_trained_model(a.checkpoint);
  const wae::MotionData data = load_data_with_stats(a.data, m.stats, m.actions);
  const wae::ClipSampler test(data.test.empty() ? data.train : data.test, int(m.config.frames), a.seed);
  const std::vector<wae::Clip> clips = pick_clips(a, test, 2);
  if (clips.size() != 2) throw CLI::ValidationError("--clips", "give exactly two clips");
  if (a.steps < 2) throw CLI::ValidationError("--steps", "at least 2 (the two ends)");
  fs::create_directories(a.out);
  const std::vector<wae::Frames> ends = {test.frames_of(clips[0]), test.frames_of(clips[1])};
  const ad::Tensor<float> z = m.encode(ends);
  std::vector<wae::FilmstripRow> rows;
  for (const char* kind : {"linear", "spherical"}) {
    ad::Tensor<float> path(a.steps, m.config.latent);
    for (long k = 0; k < a.steps; ++k) {
      const double alpha = double(k) / double(a.steps - 1);
      path.row(k) = std::string(kind) == "linear" ? wae::lerp(z.row(0), z.row(1), alpha) : wae::slerp(z.row(0), z.row(1), alpha);
    }
    const std::vector<wae::Frames> motions = m.decode(path);
    for (long k = 0; k < a.steps; ++k)
      rows.push_back(write_motion(a.out, fmt::format("{}_{:02}", kind, k), motions[size_t(k)]));
  }
  write_strip(a, "interpolation.png", rows);
  fmt::print("from {} to {}: {} codes each, linear and spherical, in {}\n", clip_name(test, clips[0]),
             clip_name(test, clips[1]), a.steps, a.out);
  return 0;
}

}  // namespace app
