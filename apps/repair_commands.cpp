// motion-wae complete | denoise: held-out clips with a part missing or under noise, repaired by
// fitting a code to what is there (wae/model/code_fit.hpp) and decoding it. Each is scored on the
// part it repairs, in the training loss's units (mean per-joint distance in normalized space),
// beside simple baselines computed on the same clips:
//   complete --joints: the training mean pose on the missing joints;
//   complete --gap:    linear interpolation between the frames on either side of the gap;
//   denoise:           the noisy clip itself.
// "encoder" decodes the encoder's code of the clip as given (missing parts filled by the
// baseline); "fit" runs Adam on the code from that start and from prior draws. complete also
// reports, with --rounds R, the autoencoder's own fill (wae/model/autoencoder_fill.hpp: R rounds of
// encoding and decoding, the seen part kept), from which the fit then starts; and for a gap the
// "anchored" fill: the interpolation plus what the fit's decoding adds to its own interpolation,
// baseline(x) + y − baseline(y), the same reading as predict's anchored one.

#include <cmath>
#include <filesystem>
#include <random>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "apps/commands.hpp"
#include "nn/io/atomic_file.hpp"
#include "wae/model/autoencoder_fill.hpp"
#include "wae/model/code_fit.hpp"
#include "wae/motion/bvh.hpp"
#include "wae/evaluation/motion_metrics.hpp"
#include "wae/motion/skeleton.hpp"
#include "wae/motion/synthetic.hpp"
#include "wae/pictures/filmstrip.hpp"

namespace app {

namespace {

namespace fs = std::filesystem;

// The held-out clips (normalized [T, D]), at most `count`, evenly spread over the test frames.
std::vector<wae::Frames> held_out_clips(const RepairArgs& a, const wae::TrainedModel& m) {
  const wae::MotionData data = load_data_with_stats(a.data, m.stats, m.actions);
  print_data_notes(data);
  const wae::ClipSampler test(data.test, int(m.config.frames), 0);
  std::vector<wae::Frames> clips;
  for (const wae::Clip& c : wae::spread(test.grid(int(m.config.frames)), size_t(a.count))) clips.push_back(test.frames_of(c));
  return clips;
}

// Mean over the joint-frames where `where` is 1 of ‖y − x‖ over the joint's three dims.
double error_on(const wae::Frames& y, const wae::Frames& x, const wae::Frames& where) {
  double sum = 0, n = 0;
  for (Eigen::Index t = 0; t < x.rows(); ++t)
    for (Eigen::Index g = 0; g < x.cols() / 3; ++g)
      if (where(t, 3 * g) == 1) {
        sum += (y.row(t).segment(3 * g, 3) - x.row(t).segment(3 * g, 3)).norm();
        n += 1;
      }
  return n > 0 ? sum / n : 0;
}

// The normalized dims' joints: which of D/3 groups are the named joints (or a preset: legs, arms).
std::vector<int> joint_groups(const wae::Normalization& stats, const std::string& list) {
  const auto& skeleton = wae::h36m_skeleton();
  std::vector<int> groups;
  for (const std::string& item : parse_list(list)) {
    bool found = false;
    for (int g = 0; g < stats.dims() / 3; ++g) {
      const int raw = stats.used[size_t(3 * g)];
      if (raw < 3) continue;  // the root's position
      const std::string name = skeleton[size_t((raw - 3) / 3)].name;
      const bool leg = name.find("Leg") != std::string::npos || name.find("Foot") != std::string::npos ||
                       name.find("Toe") != std::string::npos;
      const bool arm = name.find("Shoulder") != std::string::npos || name.find("Arm") != std::string::npos ||
                       name.find("Hand") != std::string::npos || name.find("Wrist") != std::string::npos;
      if (item == name || (item == "legs" && leg) || (item == "arms" && arm)) {
        groups.push_back(g);
        found = true;
      }
    }
    if (!found)
      throw CLI::ValidationError("--joints", fmt::format("'{}' is not legs, arms or the name of a joint the model "
                                                         "keeps (as in docs/data.md, e.g. LeftLeg)", item));
  }
  std::sort(groups.begin(), groups.end());
  groups.erase(std::unique(groups.begin(), groups.end()), groups.end());
  return groups;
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
                                     {baseline_name, &baseline[k]}, {"fit", &repaired[k]}}) {
      const wae::Frames motion = m.stats.unnormalize(*clip);
      const std::string name = fmt::format("clip{:02}_{}", k, kind);
      wae::write_bvh((fs::path(a.out) / (name + ".bvh")).string(), motion);
      wae::write_expmap_file((fs::path(a.out) / (name + ".txt")).string(), motion);
      rows.push_back({name, wae::forward_kinematics_sequence(motion)});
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
  cmd.add_option("--count", a.count, "held-out clips, evenly spread over the test frames")->check(CLI::Range(1L, 4096L))->capture_default_str();
  add_code_fit_options(cmd, a.fit, a.starts, "codes fitted a clip: the encoder's, then prior draws");
  cmd.add_option("--every", a.every, "filmstrip: one figure every N frames")->check(at_least(1))->capture_default_str();
  cmd.add_flag("--json", a.json, "print the results as one JSON object on the last line");
  add_view_flag(cmd, a.view);
}

int run_complete(const RepairArgs& a) {
  const wae::TrainedModel m = wae::load_trained_model(a.checkpoint);
  const long T = m.config.frames, D = m.config.dims;
  if (a.joints.empty() == a.gap.empty())
    throw CLI::ValidationError("--joints/--gap", "give one of them: --joints legs (or arms, or joint names) or --gap START,LENGTH");
  // missing: 1 where the clip is hidden.
  wae::Frames missing = wae::Frames::Zero(T, D);
  long gap_start = 0, gap_length = 0;
  if (!a.joints.empty()) {
    const std::vector<int> hidden = joint_groups(m.stats, a.joints);
    if (long(hidden.size()) == D / 3)
      throw CLI::ValidationError("--joints", fmt::format("'{}' hides every joint: nothing is left to fit to", a.joints));
    for (int g : hidden) missing.middleCols(3 * g, 3).setOnes();
  } else {
    const std::vector<std::string> parts = parse_list(a.gap);
    try {
      if (parts.size() != 2) throw std::invalid_argument(a.gap);
      size_t used_start = 0, used_length = 0;
      gap_start = std::stol(parts[0], &used_start);
      gap_length = std::stol(parts[1], &used_length);
      if (used_start != parts[0].size() || used_length != parts[1].size()) throw std::invalid_argument(a.gap);
    } catch (const std::exception&) {
      throw CLI::ValidationError("--gap", fmt::format("'{}' is not START,LENGTH", a.gap));
    }
    if (gap_start < 1 || gap_length < 1 || gap_start > T - 2 || gap_length > T - 1 - gap_start)
      throw CLI::ValidationError("--gap", fmt::format("{} frames from frame {} must lie inside the clip's 0..{} with a "
                                                      "frame seen on either side", gap_length, gap_start, T - 1));
    missing.middleRows(gap_start, gap_length).setOnes();
  }
  const wae::Frames seen_mask = wae::Frames::Ones(T, D) - missing;

  const std::vector<wae::Frames> truth = held_out_clips(a, m);
  // The baseline's guess from a clip's seen part: the mean pose (0) on missing joints, or the chord
  // between the frames on either side of the gap.
  const auto baseline_of = [&](const wae::Frames& x) {
    wae::Frames b = x.cwiseProduct(seen_mask);
    if (a.joints.empty())
      for (long t = gap_start; t < gap_start + gap_length; ++t) {
        const double alpha = double(t - gap_start + 1) / double(gap_length + 1);
        b.row(t) = (1 - alpha) * x.row(gap_start - 1) + alpha * x.row(gap_start + gap_length);
      }
    return b;
  };
  std::vector<wae::Frames> baseline, seen(truth.size(), seen_mask);
  for (const wae::Frames& x : truth) baseline.push_back(baseline_of(x));
  const std::vector<wae::Frames> encoder = m.decode_normalized(m.encode(baseline));
  const std::vector<wae::Frames> filled = wae::autoencoder_fill(m, baseline, seen, int(a.rounds));
  std::mt19937_64 rng(a.seed);
  const wae::CodeFit fit = wae::fit_codes(m, filled, seen, wae::encoder_and_prior_starts(m, filled, a.starts, rng), a.fit);
  const std::vector<wae::Frames> decoded = m.decode_normalized(fit.z);
  std::vector<wae::Frames> repaired;
  double e_base = 0, e_enc = 0, e_fill = 0, e_fit = 0, e_anchored = 0;
  const double N = double(truth.size());
  for (size_t k = 0; k < truth.size(); ++k) {
    repaired.push_back(truth[k].cwiseProduct(seen_mask) + decoded[k].cwiseProduct(missing));
    e_base += error_on(baseline[k], truth[k], missing) / N;
    e_enc += error_on(encoder[k], truth[k], missing) / N;
    e_fill += error_on(filled[k], truth[k], missing) / N;
    e_fit += error_on(decoded[k], truth[k], missing) / N;
    // anchored: the baseline's guess plus what the fit's decoding adds to its own baseline guess
    e_anchored += error_on(baseline[k] + decoded[k] - baseline_of(decoded[k]), truth[k], missing) / N;
  }
  const char* baseline_name = a.joints.empty() ? "linear_interpolation" : "mean_pose";
  const std::string what = a.joints.empty() ? fmt::format("frames {}..{} of {}", gap_start, gap_start + gap_length - 1, T)
                                            : fmt::format("joints {} ({} of {} dims)", a.joints, missing.row(0).sum(), D);
  const std::string fill_name = fmt::format("autoencoder x{}", a.rounds);
  fmt::print("completing {} held-out clips of {} with {} missing; error on the missing part (the training loss's units)\n",
             truth.size(), a.data.test, what);
  const auto row = [](const std::string& method, double error) { fmt::print("{:<22} {:>8.4f}\n", method, error); };
  fmt::print("{:<22} {:>8}\n", "method", "error");
  row(baseline_name, e_base);
  row("encoder", e_enc);
  if (a.rounds > 0) row(fill_name, e_fill);
  row("fit", e_fit);
  if (a.joints.empty()) row("anchored", e_anchored);
  fmt::print("encoder: the decoding of the encoder's code of the clip as given{}; fit: {} starts a clip, {} Adam steps "
             "(lr {}, prior weight {})\n",
             a.rounds > 0 ? fmt::format("; {}: {} rounds of it, the seen part kept, then the fit from there", fill_name, a.rounds) : "",
             a.starts, a.fit.iterations, a.fit.lr, a.fit.prior_weight);
  if (a.joints.empty())
    fmt::print("anchored: the interpolation plus what the fit's decoding adds to its own interpolation over the gap\n");
  nlohmann::json j = {{"checkpoint", a.checkpoint}, {"test_subjects", a.data.test}, {"clips", truth.size()},
                      {"missing", what}, {"baseline", baseline_name}, {"baseline_error", e_base},
                      {"encoder_error", e_enc}, {"autoencoder_error", e_fill}, {"rounds", a.rounds},
                      {"fit_error", e_fit}, {"starts", a.starts}, {"iterations", a.fit.iterations},
                      {"prior_weight", a.fit.prior_weight}};
  if (a.joints.empty()) j["anchored_error"] = e_anchored;
  write_examples(a, m, truth, baseline, repaired, baseline_name, "completions.png");
  finish(a, j, "completion.json");
  return 0;
}

int run_denoise(const RepairArgs& a) {
  const wae::TrainedModel m = wae::load_trained_model(a.checkpoint);
  const long T = m.config.frames, D = m.config.dims;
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
  const std::vector<wae::Frames> truth = held_out_clips(a, m);
  const wae::Frames all = wae::Frames::Ones(T, D);
  const std::vector<wae::Frames> seen(truth.size(), all);
  std::mt19937_64 rng(a.seed + 0x9e3779b97f4a7c15ull);  // a stream apart from the prior starts' (seeded a.seed)
  nlohmann::json j = {{"checkpoint", a.checkpoint}, {"test_subjects", a.data.test}, {"clips", truth.size()},
                      {"starts", a.starts}, {"iterations", a.fit.iterations}, {"per_sigma", nlohmann::json::array()}};
  fmt::print("denoising {} held-out clips of {}: Gaussian noise of std sigma (normalized units) added, then projected\n"
             "onto the manifold; error against the clean clip (the training loss's units)\n", truth.size(), a.data.test);
  fmt::print("{:>8} {:>10} {:>10} {:>10}\n", "sigma", "noisy", "encoder", "fit");
  for (size_t i = 0; i < sigmas.size(); ++i) {
    std::vector<wae::Frames> noisy;
    for (const wae::Frames& x : truth) {
      wae::Frames y = x;
      for (Eigen::Index k = 0; k < y.size(); ++k) y.data()[k] += sigmas[i] * ad::standard_normal(rng);
      noisy.push_back(y);
    }
    const std::vector<wae::Frames> encoder = m.decode_normalized(m.encode(noisy));
    std::mt19937_64 starts_rng(a.seed);
    const wae::CodeFit fit = wae::fit_codes(m, noisy, seen, wae::encoder_and_prior_starts(m, noisy, a.starts, starts_rng), a.fit);
    const std::vector<wae::Frames> decoded = m.decode_normalized(fit.z);
    double e_noisy = 0, e_enc = 0, e_fit = 0;
    const double N = double(truth.size());
    for (size_t k = 0; k < truth.size(); ++k) {
      e_noisy += error_on(noisy[k], truth[k], all) / N;
      e_enc += error_on(encoder[k], truth[k], all) / N;
      e_fit += error_on(decoded[k], truth[k], all) / N;
    }
    fmt::print("{:>8.3f} {:>10.4f} {:>10.4f} {:>10.4f}\n", sigmas[i], e_noisy, e_enc, e_fit);
    j["per_sigma"].push_back({{"sigma", sigmas[i]}, {"noisy_error", e_noisy}, {"encoder_error", e_enc}, {"fit_error", e_fit}});
    if (i + 1 == sigmas.size()) write_examples(a, m, truth, noisy, decoded, "noisy", "denoised.png");
  }
  finish(a, j, "denoising.json");
  return 0;
}

}  // namespace app
