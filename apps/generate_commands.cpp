// motion-wae sample | reconstruct | interpolate | analogy: motions decoded from a trained model,
// written as BVH, as the Human3.6M text format (99 values a frame, 25 Hz) and as one PNG filmstrip.

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <random>

#include <fmt/format.h>
#include <fmt/ranges.h>

#include "apps/commands.hpp"
#include "apps/motion_files.hpp"
#include "wae/model/action_codes.hpp"
#include "wae/model/action_condition.hpp"
#include "wae/model/trained_model.hpp"
#include "wae/motion/bvh.hpp"
#include "wae/motion/skeleton.hpp"
#include "wae/motion/synthetic.hpp"
#include "wae/pictures/filmstrip.hpp"

namespace app {

namespace {

namespace fs = std::filesystem;

// sample --action fits its Gaussian to the training clips starting every this many frames (1 s).
constexpr int kActionCodeStride = 25;

// `total`: the rows there were, when `rows` holds only the first of them.
void write_strip(const GenerateArgs& a, const std::string& file, const std::vector<wae::FilmstripRow>& rows,
                 std::size_t total = 0) {
  total = std::max(total, rows.size());
  wae::FilmstripOptions o;
  o.every = int(a.every);
  const std::string path = (fs::path(a.out) / file).string();
  // A picture holds so many rows; the clips the user asked for are written whatever their number.
  const std::size_t fit = wae::filmstrip_max_rows(o);
  if (total <= fit) {
    wae::write_filmstrip(path, rows, o);
    fmt::print("filmstrip   {}\n", path);
    return;
  }
  wae::write_filmstrip(
      path, std::vector<wae::FilmstripRow>(rows.begin(), rows.begin() + long(std::min(fit, rows.size()))), o);
  fmt::print("filmstrip   {} (the first {} of {} rows: a picture holds at most {})\n", path, fit, total, fit);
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
        throw CLI::ValidationError(
            "--clips", fmt::format("clip '{}' is outside the {} test sequences", item, test.sequences().size()));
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

// "S1/walking_1:100" → that sequence's T frames from frame 100 (25 Hz), normalized with the model's
// statistics; throws naming the option and what is wrong.
// The clip and its action (a conditional model's label).
struct NamedClip {
  wae::Frames frames;
  std::string action;
};

NamedClip named_clip(const GenerateArgs& a, const wae::TrainedModel& m, const std::string& option,
                     const std::string& spec) {
  int subject = 0, index = 0;
  long start = 0;
  std::string action;
  const auto slash = spec.find('/'), underscore = spec.rfind('_'), colon = spec.rfind(':');
  try {
    if (spec.size() < 2 || spec[0] != 'S' || slash == std::string::npos || underscore == std::string::npos ||
        colon == std::string::npos || !(slash < underscore && underscore < colon))
      throw std::invalid_argument(spec);
    size_t used = 0;
    subject = std::stoi(spec.substr(1, slash - 1), &used);
    if (used != slash - 1) throw std::invalid_argument(spec);
    action = spec.substr(slash + 1, underscore - slash - 1);
    const std::string take = spec.substr(underscore + 1, colon - underscore - 1), from = spec.substr(colon + 1);
    index = std::stoi(take, &used);
    if (used != take.size()) throw std::invalid_argument(spec);
    start = std::stol(from, &used);
    if (used != from.size()) throw std::invalid_argument(spec);
  } catch (const std::exception&) {
    throw CLI::ValidationError(option,
                               fmt::format("'{}' is not SUBJECT/ACTION_TAKE:START, e.g. S1/walking_1:100", spec));
  }
  std::vector<wae::Sequence> sequences;
  try {
    sequences = wae::preprocess(wae::load_h36m(data_root(a.data), {subject}, {action}), m.stats);
  } catch (const std::exception& e) {
    throw CLI::ValidationError(option, fmt::format("{}: {}", spec, e.what()));
  }
  for (const wae::Sequence& s : sequences) {
    if (s.index != index) continue;
    const long T = m.config.frames;
    if (start < 0 || start > s.frames.rows() - T)
      throw CLI::ValidationError(option, fmt::format("{}: {} frames from frame {} are outside {}'s {} frames at 25 Hz",
                                                     spec, T, start, wae::sequence_name(s), s.frames.rows()));
    return {s.frames.middleRows(start, T), action};
  }
  throw CLI::ValidationError(
      option, fmt::format("{}: no file S{}/{}_{} in {}", spec, subject, action, index, data_root(a.data)));
}

}  // namespace

void add_generate_options(CLI::App& cmd, GenerateArgs& a, const std::string& default_out) {
  a.out = default_out;
  add_view_flag(cmd, a.view);
  cmd.add_option("--checkpoint", a.checkpoint, "a trained model (train's final.safetensors)")
      ->required()
      ->check(CLI::ExistingFile);
  cmd.add_option("--out", a.out, "output folder")->capture_default_str();
  cmd.add_option("--seed", a.seed, "random seed")->capture_default_str();
  cmd.add_option("--every", a.every, "filmstrip: one figure every N frames")->check(at_least(1))->capture_default_str();
}

int run_sample(const GenerateArgs& a) {
  const wae::TrainedModel m = wae::load_trained_model(a.checkpoint);
  fs::create_directories(a.out);
  std::mt19937_64 rng(a.seed);
  // Decoded and written a part at a time, so that memory does not grow with --count; the filmstrip
  // keeps the rows a picture holds, and the viewer's page the first kMaxViewed clips.
  constexpr long kPart = 1024;
  constexpr std::size_t kMaxViewed = 100;
  ad::Tensor<float> codes;
  // A conditional model's labels: the action asked for, else the model's actions in turn.
  const std::vector<std::string> actions = !m.conditional()   ? std::vector<std::string>{}
                                           : a.action.empty() ? wae::in_turn(m.actions, a.count)
                                                              : std::vector<std::string>(size_t(a.count), a.action);
  if (a.fitted_codes && a.action.empty())
    throw CLI::ValidationError("--fitted-codes", "the codes of which action? give --action too");
  if (!a.action.empty() && std::find(m.actions.begin(), m.actions.end(), a.action) == m.actions.end())
    throw CLI::ValidationError(
        "--action", fmt::format("'{}' is not an action of {}, which {}: {}", a.action, a.checkpoint,
                                m.conditional() ? "is conditioned on" : "was trained on", fmt::join(m.actions, ", ")));
  if (a.action.empty() || (m.conditional() && !a.fitted_codes)) {
    codes = wae::prior_samples(a.count, m.config.latent, rng, a.temperature);
    if (m.conditional())
      fmt::print("prior draws decoded under the condition {}\n",
                 a.action.empty() ? fmt::format("of each of the {} actions in turn", m.actions.size()) : a.action);
  } else {
    DataOptions only = a.data;
    only.actions = a.action;
    const wae::MotionData data = load_data_with_stats(only, m.stats, m.actions, DataParts::training, m.mirrored);
    const wae::ActionCodes fitted = wae::fit_action_codes(m, data.train, kActionCodeStride);
    codes = fitted.sample(a.action, a.count, rng, a.temperature);
    fmt::print("{}: a Gaussian fitted to the codes of {} training clips of {}{}\n", a.action, fitted.clips.front(),
               a.data.subjects, m.conditional() ? ", decoded under its label" : "");
  }
  std::vector<wae::FilmstripRow> rows;
  std::vector<wae::ViewerClip> clips;
  const std::size_t kept_rows = wae::filmstrip_max_rows(wae::FilmstripOptions{});
  for (long begin = 0; begin < a.count; begin += kPart) {
    const long part = std::min(kPart, a.count - begin);
    const std::vector<std::string> part_actions =
        m.conditional() ? std::vector<std::string>(actions.begin() + begin, actions.begin() + begin + part)
                        : std::vector<std::string>(size_t(part));
    const std::vector<wae::Frames> motions = m.decode(codes.middleRows(begin, part), m.labels(part_actions));
    for (size_t i = 0; i < motions.size(); ++i) {
      const long k = begin + long(i);
      const std::string name = fmt::format("sample_{:02}", k);
      wae::FilmstripRow row = write_motion(a.out, name, motions[i]);
      if (rows.size() < kept_rows) rows.push_back(std::move(row));
      if (clips.size() < kMaxViewed) clips.push_back({name + ".bvh", fmt::format("sample {}", k)});
    }
  }
  write_strip(a, "samples.png", rows, std::size_t(a.count));
  fmt::print("{} samples  {}/sample_*.bvh, .txt (99 exp-map values a frame, 25 Hz)\n", a.count, a.out);
  const auto columns = static_cast<std::size_t>(std::ceil(std::sqrt(double(clips.size()))));
  const std::string of = a.action.empty() ? "the prior" : a.action;
  const std::string title = long(clips.size()) < a.count
                                ? fmt::format("the first {} of {} samples of {}", clips.size(), a.count, of)
                                : fmt::format("{} samples of {}", clips.size(), of);
  write_views(a.out, wae::grid_layout(title, clips, columns), a.view);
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
  const ad::Tensor<float> labels = m.labels(wae::actions_of(test, clips));
  const std::vector<wae::Frames> recon = m.decode(m.encode(originals, labels), labels);
  std::vector<wae::FilmstripRow> rows;
  wae::ViewerLayout layout{"originals and their reconstructions", {}};
  for (size_t k = 0; k < clips.size(); ++k) {
    const std::string name = clip_name(test, clips[k]);
    rows.push_back(write_motion(a.out, name + "_original", m.stats.unnormalize(originals[k])));
    rows.push_back(write_motion(a.out, name + "_reconstruction", recon[k]));
    layout.rows.push_back(
        {name, {{name + "_original.bvh", "original"}, {name + "_reconstruction.bvh", "reconstruction"}}});
  }
  write_strip(a, "reconstructions.png", rows);
  fmt::print("{} clips of {}: originals and reconstructions in {}\n", clips.size(),
             data.test.empty() ? "the training part" : "the test subjects", a.out);
  write_views(a.out, layout, a.view);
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
  const ad::Tensor<float> end_labels = m.labels(wae::actions_of(test, clips));
  const ad::Tensor<float> z = m.encode(ends, end_labels);
  // A conditional model's labels move from one end's action to the other's along the path.
  ad::Tensor<float> labels(a.steps, end_labels.cols());
  for (long k = 0; k < a.steps; ++k) {
    const float alpha = float(k) / float(a.steps - 1);
    labels.row(k) = (1 - alpha) * end_labels.row(0) + alpha * end_labels.row(1);
  }
  std::vector<wae::FilmstripRow> rows;
  wae::ViewerLayout layout{fmt::format("from {} to {}", clip_name(test, clips[0]), clip_name(test, clips[1])), {}};
  for (const char* kind : {"linear", "spherical"}) {
    ad::Tensor<float> path(a.steps, m.config.latent);
    for (long k = 0; k < a.steps; ++k) {
      const double alpha = double(k) / double(a.steps - 1);
      path.row(k) =
          std::string(kind) == "linear" ? wae::lerp(z.row(0), z.row(1), alpha) : wae::slerp(z.row(0), z.row(1), alpha);
    }
    const std::vector<wae::Frames> motions = m.decode(path, labels);
    layout.rows.push_back({kind, {}});
    for (long k = 0; k < a.steps; ++k) {
      const std::string name = fmt::format("{}_{:02}", kind, k);
      rows.push_back(write_motion(a.out, name, motions[size_t(k)]));
      layout.rows.back().clips.push_back({name + ".bvh", fmt::format("{:.2f}", double(k) / double(a.steps - 1))});
    }
  }
  write_strip(a, "interpolation.png", rows);
  fmt::print("from {} to {}: {} codes each, linear and spherical, in {}\n", clip_name(test, clips[0]),
             clip_name(test, clips[1]), a.steps, a.out);
  write_views(a.out, layout, a.view);
  return 0;
}

// The code arithmetic of word vectors, on motion: z_C + (z_B − z_A) carries C the way B differs
// from A (A one person's walking, B the same person's walking dog, C another person's walking).
int run_analogy(const GenerateArgs& a) {
  const wae::TrainedModel m = wae::load_trained_model(a.checkpoint);
  const std::vector<NamedClip> named = {named_clip(a, m, "--a", a.analogy[0]), named_clip(a, m, "--b", a.analogy[1]),
                                        named_clip(a, m, "--c", a.analogy[2])};
  const std::vector<wae::Frames> clips = {named[0].frames, named[1].frames, named[2].frames};
  const ad::Tensor<float> given = m.labels({named[0].action, named[1].action, named[2].action});
  const ad::Tensor<float> z = m.encode(clips, given);
  // The arithmetic of the codes, and of a conditional model's labels too: C's action + (B's − A's).
  ad::Tensor<float> codes(4, m.config.latent), conditions(4, given.cols());
  codes.topRows(3) = z;
  codes.row(3) = z.row(2) + (z.row(1) - z.row(0));
  conditions.topRows(3) = given;
  conditions.row(3) = given.row(2) + (given.row(1) - given.row(0));
  const std::vector<wae::Frames> motions = m.decode(codes, conditions);
  fs::create_directories(a.out);
  const char* names[] = {"a", "b", "c", "c_plus_b_minus_a"};
  const char* labels[] = {"A", "B", "C", "C + (B - A)"};
  std::vector<wae::FilmstripRow> rows;
  wae::ViewerLayout layout{fmt::format("A {}, B {}, C {}", a.analogy[0], a.analogy[1], a.analogy[2]),
                           {{"originals", {}}, {"decoded", {}}}};
  for (int k = 0; k < 3; ++k) {
    const std::string name = fmt::format("{}_original", names[k]);
    rows.push_back(write_motion(a.out, name, m.stats.unnormalize(clips[size_t(k)])));
    layout.rows[0].clips.push_back({name + ".bvh", labels[k]});
  }
  for (int k = 0; k < 4; ++k) {
    const std::string name = fmt::format("{}_decoded", names[k]);
    rows.push_back(write_motion(a.out, name, motions[size_t(k)]));
    layout.rows[1].clips.push_back({name + ".bvh", labels[k]});
  }
  write_strip(a, "analogy.png", rows);
  fmt::print("A {}, B {}, C {}: the originals, their decodings and C + (B - A) in {}\n", a.analogy[0], a.analogy[1],
             a.analogy[2], a.out);
  write_views(a.out, layout, a.view);
  return 0;
}

}  // namespace app
