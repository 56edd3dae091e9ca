// motion-wae predict: the manifold as a predictor of motion (wae/evaluation/prediction.hpp). For each
// of Martinez et al.'s eight test windows of each action of the test subject, a code is fitted to
// the window's last K observed frames, and its decoding's last T − K frames, read as they are
// ("model") and anchored to the last observed frame ("anchored"), are scored by the field's
// Euler-angle error at 80, 160, 320 and 400 ms beside zero-velocity, with each action's worst window.

#include <algorithm>
#include <filesystem>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "apps/commands.hpp"
#include "apps/motion_files.hpp"
#include "nn/io/atomic_file.hpp"
#include "wae/evaluation/prediction.hpp"
#include "wae/motion/bvh.hpp"
#include "wae/motion/skeleton.hpp"
#include "wae/motion/synthetic.hpp"
#include "wae/pictures/filmstrip.hpp"

namespace app {

namespace {

namespace fs = std::filesystem;

// The Martinez windows of every test subject × action that has both sub-sequences; the others are
// named in `skipped`.
std::vector<wae::PredictionCase> test_cases(const PredictArgs& a, const std::vector<std::string>& actions, int future,
                                            std::vector<std::string>& skipped) {
  const std::string root = data_root(a.data);
  const std::vector<int> subjects = parse_subjects("--test-subjects", a.data.test);
  std::vector<wae::PredictionCase> cases;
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
      cases.push_back({name, wae::martinez_test_windows(two, future)});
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
  cmd.add_option("--seed", a.prediction.seed, "random seed (the prior's starts)")->capture_default_str();
  cmd.add_option("--observed", a.prediction.observed, "frames seen of the model's T (the rest, T - K, are predicted)")
      ->check(at_least(1))
      ->capture_default_str();
  add_code_fit_options(
      cmd, a.prediction.fit, a.prediction.starts,
      "codes fitted a window: the encoder's (of the seen frames, the last one repeated), then prior draws");
  cmd.add_option("--motion-scale", a.prediction.motion_scale,
                 "anchored reading: the last observed frame plus this times the decoder's motion from it")
      ->check(CLI::Range(0.0, 10.0))
      ->capture_default_str();
  cmd.add_option("--every", a.every, "filmstrip: one figure every N frames")->check(at_least(1))->capture_default_str();
  cmd.add_flag("--json", a.json, "print the results as one JSON object on the last line");
  add_view_flag(cmd, a.view);
}

int run_predict(const PredictArgs& a) {
  const wae::TrainedModel m = wae::load_trained_model(a.checkpoint);
  const wae::PredictionOptions& o = a.prediction;
  const long T = m.config.frames, K = o.observed, F = T - K;
  if (K >= T)
    throw CLI::ValidationError("--observed",
                               fmt::format("{} leaves nothing to predict: the model's clips are {} frames", K, T));
  if (K > 50) throw CLI::ValidationError("--observed", fmt::format("{}: Martinez's windows observe 50 frames", K));
  const std::vector<std::string> actions = a.data.actions.empty() ? m.actions : parse_actions(a.data.actions);
  std::vector<std::string> skipped;
  const std::vector<wae::PredictionCase> cases = test_cases(a, actions, int(F), skipped);
  if (!skipped.empty())
    fmt::print(stderr, "note: no Martinez windows (sub-sequence 1 or 2 missing) for {}\n", fmt::join(skipped, ", "));
  const wae::PredictionResult r = wae::predict_windows(m, cases, o);

  // The errors, per case and averaged over the cases, and each case's worst window at the last frame.
  const std::vector<int> frames = horizons(int(F));
  std::vector<int> ms;
  for (int f : frames) ms.push_back((f + 1) * 40);
  nlohmann::json j = {{"checkpoint", a.checkpoint},
                      {"test_subjects", a.data.test},
                      {"observed", K},
                      {"predicted", F},
                      {"starts", o.starts},
                      {"iterations", o.fit.iterations},
                      {"lr", o.fit.lr},
                      {"prior_weight", o.fit.prior_weight},
                      {"motion_scale", o.motion_scale},
                      {"horizons_ms", ms},
                      {"per_action", nlohmann::json::object()}};
  const char* methods[] = {"zero_velocity", "model", "anchored"};
  fmt::print(
      "Euler-angle error of Martinez et al.'s test windows of {} ({} observed frames of each, the last {} used;\n"
      "{} predicted): zero-velocity holds the last observed frame; model decodes the fitted code; anchored\n"
      "shifts that decoding to start at the last observed frame{}\n",
      a.data.test, 50, K, F, o.motion_scale == 1 ? "" : fmt::format(", its motion scaled by {}", o.motion_scale));
  fmt::print("{:<18} {:<14}", "action", "method");
  for (int t : ms) fmt::print(" {:>7}", fmt::format("{} ms", t));
  fmt::print("   worst window at {} ms (zero-velocity there)\n", F * 40);
  for (const wae::PredictedCase& c : r.cases) {
    nlohmann::json& cj = j["per_action"][c.name];
    double fit_error = 0;
    for (double e : c.seen_error) fit_error += e / double(c.seen_error.size());
    cj = {{"windows", c.model.size()},
          {"seen_frame_error", fit_error},
          {"encoder_start_won", std::count(c.start.begin(), c.start.end(), 0)}};
    for (int k = 0; k < 3; ++k) {
      const Eigen::VectorXd& e = c.error.of(methods[k]);
      const wae::WorstWindow w = c.worst(methods[k]);
      cj[methods[k]] = at(e, frames);
      cj[std::string(methods[k]) + "_every_frame"] = std::vector<double>(e.data(), e.data() + F);
      cj[std::string(methods[k]) + "_worst_window"] = {
          {"window", w.index}, {"error", w.error}, {"zero_velocity", w.zero_velocity}};
      fmt::print("{:<18} {:<14}", k == 0 ? c.name : "", methods[k]);
      for (double v : at(e, frames)) fmt::print(" {:>7.3f}", v);
      fmt::print("   #{} {:.3f} ({:.3f})\n", w.index, w.error, w.zero_velocity);
    }
  }
  if (r.cases.size() > 1) {
    for (int k = 0; k < 3; ++k) {
      j["mean"][methods[k]] = at(r.mean.of(methods[k]), frames);
      fmt::print("{:<18} {:<14}", k == 0 ? "mean" : "", methods[k]);
      for (double v : at(r.mean.of(methods[k]), frames)) fmt::print(" {:>7.3f}", v);
      fmt::print("\n");
    }
  }
  long windows = 0;
  for (const wae::PredictedCase& c : r.cases) windows += long(c.model.size());
  j["seen_frame_error"] = r.seen_error;
  fmt::print(
      "the fit: {} windows x {} starts, {} Adam steps (lr {}), seen-frame error {:.4f} (the training loss's units)\n",
      windows, o.starts, o.fit.iterations, o.fit.lr, r.seen_error);

  // The first window of each case, seen then predicted, beside the truth: text, BVH and one filmstrip.
  fs::create_directories(a.out);
  std::vector<wae::FilmstripRow> rows;
  wae::ViewerLayout layout{fmt::format("the first window of each action: {} frames seen, then predicted", K), {}};
  for (size_t n = 0; n < cases.size(); ++n) {
    const wae::PredictionCase& c = cases[n];
    const wae::PredictedCase& p = r.cases[n];
    std::string base = c.name;
    std::replace(base.begin(), base.end(), '/', '_');
    const wae::TestWindow& w = c.windows.front();
    const wae::Frames seen_raw = w.observed.bottomRows(K);
    for (const auto& [kind, future] : {std::pair<const char*, const wae::Frames*>{"truth", &w.future},
                                       {"anchored", &p.anchored.front()},
                                       {"model", &p.model.front()}}) {
      wae::Frames motion(T, wae::kFrameDims);
      motion << seen_raw, *future;
      const std::string name = fmt::format("{}_{}", base, kind);
      wae::FilmstripRow row = write_motion(a.out, name, motion, int(K));
      if (std::string(kind) != "model") rows.push_back(std::move(row));
      if (layout.rows.empty() || layout.rows.back().label != c.name) layout.rows.push_back({c.name, {}});
      layout.rows.back().clips.push_back({name + ".bvh", kind, K});
    }
  }
  wae::FilmstripOptions strip_options;
  strip_options.every = int(a.every);
  const std::string strip = (fs::path(a.out) / "predictions.png").string();
  wae::write_filmstrip(strip, rows, strip_options);
  const std::string path = (fs::path(a.out) / "prediction.json").string();
  io::write_file_atomically(path, j.dump(2) + "\n");
  fmt::print(
      "filmstrip   {} (the predicted frames on grey)\nresults     {}; each action's first window as "
      "<action>_{{truth,anchored,model}}.bvh, .txt\n",
      strip, path);
  write_views(a.out, layout, a.view);
  if (a.json) fmt::print("{}\n", j.dump());
  return 0;
}

}  // namespace app
