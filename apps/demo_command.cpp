// motion-wae demo: the whole pipeline on the embedded synthetic motions, in a few minutes on two
// cores: train a small model, then sample, reconstruct, interpolate (each with its viewer page) and
// evaluate, and say where every file is.

#include <filesystem>

#include <fmt/format.h>

#include "apps/commands.hpp"

namespace app {

void add_demo_options(CLI::App& cmd, DemoArgs& a) {
  cmd.add_option("--out", a.out, "output folder")->capture_default_str();
  cmd.add_option("--steps", a.steps, "training steps")->check(at_least(1))->capture_default_str();
  cmd.add_option("--hidden", a.hidden, "GRU units")->check(at_least(1))->capture_default_str();
  cmd.add_option("--seed", a.seed, "random seed")->capture_default_str();
  cmd.add_option("--synthetic-dir", a.synthetic,
                 "where the synthetic motions are written, or read if there (default: "
                 "OUT/synthetic-data)");
}

int run_demo(const DemoArgs& a) {
  namespace fs = std::filesystem;
  const auto dir = [&](const char* name) { return (fs::path(a.out) / name).string(); };
  fmt::print("== 1/5 train: synthetic walking and other actions, H {}, {} steps\n", a.hidden, a.steps);
  TrainArgs train;
  train.out = dir("train");
  train.steps = a.steps;
  train.log_every = std::max(1L, a.steps / 20);
  train.checkpoint_every = a.steps;
  train.config.hidden = a.hidden;
  train.options.seed = a.seed;
  train.data.actions = "walking,greeting,sittingdown";
  train.data.synthetic = a.synthetic.empty() ? dir("synthetic-data") : a.synthetic;
  if (int rc = run_train(train)) return rc;
  const std::string checkpoint = dir("train") + "/final.safetensors";

  GenerateArgs g;
  g.checkpoint = checkpoint;
  g.seed = a.seed;
  g.data = train.data;
  g.data.data = "";
  g.view = true;
  fmt::print("== 2/5 sample: 16 random points of the prior, decoded\n");
  g.out = dir("sample");
  g.count = 16;
  if (int rc = run_sample(g)) return rc;
  fmt::print("== 3/5 reconstruct: test clips, encoded and decoded\n");
  g.out = dir("reconstruct");
  g.count = 4;
  if (int rc = run_reconstruct(g)) return rc;
  fmt::print("== 4/5 interpolate: between the codes of two test clips\n");
  g.out = dir("interpolate");
  if (int rc = run_interpolate(g)) return rc;
  fmt::print("== 5/5 evaluate: held-out reconstruction, Euler error, MMD, sample diversity and realism\n");
  EvaluateArgs e;
  e.checkpoint = checkpoint;
  e.data = g.data;
  e.out = dir("evaluate");
  e.seed = a.seed;
  if (int rc = run_evaluate(e)) return rc;
  fmt::print(
      "\nall files are under {}/: train/ (checkpoints, train_log.csv, loss.png), sample/, reconstruct/,\n"
      "interpolate/ (BVH, 99-value text, filmstrip PNG and view.html each), evaluate/ (evaluation.json)\n"
      "watch the samples move: open {} in a browser\n",
      a.out, file_url(dir("sample") + "/view.html"));
  return 0;
}

}  // namespace app
