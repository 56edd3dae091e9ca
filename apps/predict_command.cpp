// motion-wae predict: the manifold as a predictor of motion. For each of Martinez et al.'s eight
// test windows of each action of the test subject, the code whose decoding matches the window's
// last K observed frames is found by Adam on z through the frozen decoder (wae/model/code_fit.hpp);
// the decoding's last T − K frames are the prediction. It is scored by the field's Euler-angle
// error at 80, 160, 320 and 400 ms beside the zero-velocity baseline (the last observed frame held),
// computed by the same code. Two readings of the decoding are reported, each on its own:
//   model:    the decoded frames K … T − 1 as they are;
//   anchored: the same frames shifted (in normalized units) by the gap between the last observed
//             frame and its decoding, so that the prediction starts where the motion is: the
//             zero-velocity baseline plus the decoder's motion from that frame on, scaled by
//             --motion-scale α (x_{K−1} + α (y_t − y_{K−1}); α = 1 the plain shift, α = 0 the
//             baseline itself).

#include <filesystem>
#include <map>
#include <random>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "apps/commands.hpp"
#include "nn/io/atomic_file.hpp"
#include "wae/model/code_fit.hpp"
#include "wae/motion/bvh.hpp"
#include "wae/evaluation/euler_error.hpp"
#include "wae/motion/skeleton.hpp"
#include "wae/motion/synthetic.hpp"
#include "wae/pictures/filmstrip.hpp"

namespace app {

namespace {

namespace fs = std::filesystem;

// One subject's action: its eight windows and what each method predicted for them ([F, 99] raw).
struct Case {
  std::string name;  // "walking", or "S5/walking" when several subjects are tested
  std::vector<wae::TestWindow> windows;
  std::vector<wae::Frames> model, anchored;
  std::vector<double> fit_error;  // each window's seen-frame distance after the fit
  std::vector<int> start;         // each window's winning start (0: the encoder's code)
};

// The Martinez windows of every test subject × action that has both sub-sequences; the others are
// named in `skipped`.
std::vector<Case> test_cases(const PredictArgs& a, const std::vector<std::string>& actions, int future,
                             std::vector<std::string>& skipped) {
  const std::string root = data_root(a.data);
  const std::vector<int> subjects = parse_subjects("--test-subjects", a.data.test);
  std::vector<Case> cases;
  for (int subject : subjects)
    for (const std::string& action : actions) {
      // An action without files is skipped, not an error (the loader throws when it finds nothing
      // at all, after noting what is missing); a bad file is still an error.
      std::vector<wae::Sequence> two;
      std::vector<std::string> missing;
      try {
        for (wae::Sequence& s : wae::load_h36m(root, {subject}, {action}, &missing))
          if (s.index == 1 || s.index == 2) two.push_back(std::move(s));
      } catch (const std::runtime_error&) {
        if (missing.empty()) throw;
      }
      const std::string name = subjects.size() == 1 ? action : fmt::format("S{}/{}", subject, action);
      if (two.size() != 2) {
        skipped.push_back(fmt::format("S{}/{}", subject, action));
        continue;
      }
      cases.push_back({name, wae::martinez_test_windows(two, future), {}, {}, {}, {}});
    }
  if (cases.empty())
    throw std::runtime_error(fmt::format("{}: no test subject ({}) has sub-sequences 1 and 2 of any action of {}", root,
                                         a.data.test, fmt::join(actions, ",")));
  return cases;
}

// The frames to read the Euler error at: 1, 3, 7, 9 (80, 160, 320, 400 ms at 25 Hz) when predicted.
std::vector<int> horizons(int future) {
  std::vector<int> out;
  for (int f : {1, 3, 7, 9})
    if (f < future) out.push_back(f);
  if (out.empty()) out.push_back(future - 1);
  return out;
}

std::vector<double> at(const Eigen::VectorXd& e, const std::vector<int>& frames) {
  std::vector<double> out;
  for (int f : frames) out.push_back(e(f));
  return out;
}

}  // namespace

void add_predict_options(CLI::App& cmd, PredictArgs& a) {
  cmd.add_option("--checkpoint", a.checkpoint, "a trained model")->required()->check(CLI::ExistingFile);
  add_data_options(cmd, a.data);
  cmd.add_option("--out", a.out, "output folder")->capture_default_str();
  cmd.add_option("--seed", a.seed, "random seed (the prior's starts)")->capture_default_str();
  cmd.add_option("--observed", a.observed, "frames seen of the model's T (the rest, T - K, are predicted)")
      ->check(at_least(1))->capture_default_str();
  add_code_fit_options(cmd, a.fit, a.starts, "codes fitted a window: the encoder's (of the seen frames, the last one repeated), then prior draws");
  cmd.add_option("--motion-scale", a.motion_scale,
                 "anchored reading: the last observed frame plus this times the decoder's motion from it")
      ->check(CLI::Range(0.0, 10.0))->capture_default_str();
  cmd.add_option("--every", a.every, "filmstrip: one figure every N frames")->check(at_least(1))->capture_default_str();
  cmd.add_flag("--json", a.json, "print the results as one JSON object on the last line");
  add_view_flag(cmd, a.view);
}

int run_predict(const PredictArgs& a) {
  const wae::TrainedModel m = wae::load_trained_model(a.checkpoint);
  const long T = m.config.frames, K = a.observed, F = T - K, S = a.starts;
  if (K >= T)
    throw CLI::ValidationError("--observed", fmt::format("{} leaves nothing to predict: the model's clips are {} frames", K, T));
  if (K > 50) throw CLI::ValidationError("--observed", fmt::format("{}: Martinez's windows observe 50 frames", K));
  const std::vector<std::string> actions = a.data.actions.empty() ? m.actions : parse_actions(a.data.actions);
  std::vector<std::string> skipped;
  std::vector<Case> cases = test_cases(a, actions, int(F), skipped);
  if (!skipped.empty())
    fmt::print(stderr, "note: no Martinez windows (sub-sequence 1 or 2 missing) for {}\n", fmt::join(skipped, ", "));

  // Every window of every case in one fit: its seen frames, and its starts.
  std::vector<wae::Frames> clips, seen, padded;
  for (const Case& c : cases)
    for (const wae::TestWindow& w : c.windows) {
      const wae::Frames observed = m.stats.normalize(w.observed.bottomRows(K));  // [K, D]
      wae::Frames clip = wae::Frames::Zero(T, m.config.dims), mask = clip;
      clip.topRows(K) = observed;
      mask.topRows(K).setOnes();
      clips.push_back(clip);
      seen.push_back(mask);
      clip.bottomRows(F) = observed.bottomRows(1).replicate(F, 1);
      padded.push_back(clip);
    }
  const long N = long(clips.size());
  std::mt19937_64 rng(a.seed);
  const wae::CodeFit fit = wae::fit_codes(m, clips, seen, wae::encoder_and_prior_starts(m, padded, S, rng), a.fit);
  const std::vector<wae::Frames> decoded = m.decode_normalized(fit.z);

  long n = 0;
  for (Case& c : cases)
    for (size_t k = 0; k < c.windows.size(); ++k, ++n) {
      const wae::Frames& y = decoded[size_t(n)];
      const wae::Frames motion = y.bottomRows(F).rowwise() - y.row(K - 1);
      c.model.push_back(m.stats.unnormalize(y.bottomRows(F)));
      c.anchored.push_back(m.stats.unnormalize(wae::Frames((a.motion_scale * motion).rowwise() + clips[size_t(n)].row(K - 1))));
      c.fit_error.push_back(fit.seen_error[size_t(n)]);
      c.start.push_back(fit.start[size_t(n)]);
    }

  // The errors, per case and averaged over the cases.
  const std::vector<int> frames = horizons(int(F));
  std::vector<int> ms;
  for (int f : frames) ms.push_back((f + 1) * 40);
  nlohmann::json j = {{"checkpoint", a.checkpoint}, {"test_subjects", a.data.test}, {"observed", K}, {"predicted", F},
                      {"starts", S}, {"iterations", a.fit.iterations}, {"lr", a.fit.lr},
                      {"prior_weight", a.fit.prior_weight}, {"motion_scale", a.motion_scale}, {"horizons_ms", ms},
                      {"per_action", nlohmann::json::object()}};
  const char* methods[] = {"zero_velocity", "model", "anchored"};
  std::map<std::string, Eigen::VectorXd> mean;
  for (const char* method : methods) mean[method] = Eigen::VectorXd::Zero(F);
  fmt::print("Euler-angle error of Martinez et al.'s test windows of {} ({} observed frames of each, the last {} used;\n"
             "{} predicted): zero-velocity holds the last observed frame; model decodes the fitted code; anchored\n"
             "shifts that decoding to start at the last observed frame{}\n",
             a.data.test, 50, K, F, a.motion_scale == 1 ? "" : fmt::format(", its motion scaled by {}", a.motion_scale));
  fmt::print("{:<18} {:<14}", "action", "method");
  for (int t : ms) fmt::print(" {:>7}", fmt::format("{} ms", t));
  fmt::print("\n");
  for (const Case& c : cases) {
    const Eigen::VectorXd errors[] = {wae::mean_euler_error(c.windows, wae::zero_velocity(c.windows)),
                                      wae::mean_euler_error(c.windows, c.model), wae::mean_euler_error(c.windows, c.anchored)};
    nlohmann::json& cj = j["per_action"][c.name];
    double fit_error = 0;
    for (double e : c.fit_error) fit_error += e / double(c.fit_error.size());
    cj = {{"windows", c.windows.size()}, {"seen_frame_error", fit_error},
          {"encoder_start_won", std::count(c.start.begin(), c.start.end(), 0)}};
    for (int k = 0; k < 3; ++k) {
      cj[methods[k]] = at(errors[k], frames);
      cj[std::string(methods[k]) + "_every_frame"] = std::vector<double>(errors[k].data(), errors[k].data() + F);
      mean[methods[k]] += errors[k] / double(cases.size());
      fmt::print("{:<18} {:<14}", k == 0 ? c.name : "", methods[k]);
      for (double e : at(errors[k], frames)) fmt::print(" {:>7.3f}", e);
      fmt::print("\n");
    }
  }
  if (cases.size() > 1) {
    for (int k = 0; k < 3; ++k) {
      j["mean"][methods[k]] = at(mean[methods[k]], frames);
      fmt::print("{:<18} {:<14}", k == 0 ? "mean" : "", methods[k]);
      for (double e : at(mean[methods[k]], frames)) fmt::print(" {:>7.3f}", e);
      fmt::print("\n");
    }
  }
  double seen_error = 0;
  for (double e : fit.seen_error) seen_error += e / double(N);
  j["seen_frame_error"] = seen_error;
  fmt::print("the fit: {} windows x {} starts, {} Adam steps (lr {}), seen-frame error {:.4f} (the training loss's units)\n",
             N, S, a.fit.iterations, a.fit.lr, seen_error);

  // The first window of each case, seen then predicted, beside the truth: text, BVH and one filmstrip.
  fs::create_directories(a.out);
  std::vector<wae::FilmstripRow> rows;
  wae::ViewerLayout layout{fmt::format("the first window of each action: {} frames seen, then predicted", K), {}};
  for (const Case& c : cases) {
    std::string base = c.name;
    std::replace(base.begin(), base.end(), '/', '_');
    const wae::TestWindow& w = c.windows.front();
    const wae::Frames seen_raw = w.observed.bottomRows(K);
    for (const auto& [kind, future] : {std::pair<const char*, const wae::Frames*>{"truth", &w.future},
                                       {"anchored", &c.anchored.front()}, {"model", &c.model.front()}}) {
      wae::Frames motion(T, wae::kFrameDims);
      motion << seen_raw, *future;
      const std::string name = fmt::format("{}_{}", base, kind);
      wae::write_bvh((fs::path(a.out) / (name + ".bvh")).string(), motion);
      wae::write_expmap_file((fs::path(a.out) / (name + ".txt")).string(), motion);
      if (std::string(kind) != "model") rows.push_back({name, wae::forward_kinematics_sequence(motion), int(K)});
      if (layout.rows.empty() || layout.rows.back().label != c.name) layout.rows.push_back({c.name, {}});
      layout.rows.back().clips.push_back({name + ".bvh", kind, K});
    }
  }
  wae::FilmstripOptions o;
  o.every = int(a.every);
  const std::string strip = (fs::path(a.out) / "predictions.png").string();
  wae::write_filmstrip(strip, rows, o);
  const std::string path = (fs::path(a.out) / "prediction.json").string();
  io::write_file_atomically(path, j.dump(2) + "\n");
  fmt::print("filmstrip   {} (the predicted frames on grey)\nresults     {}; each action's first window as "
             "<action>_{{truth,anchored,model}}.bvh, .txt\n", strip, path);
  write_views(a.out, layout, a.view);
  if (a.json) fmt::print("{}\n", j.dump());
  return 0;
}

}  // namespace app
