#pragma once
// The commands of motion-wae, each a function of its parsed options; main.cpp wires them to CLI11.

#include <cstdint>
#include <string>

#include <CLI/CLI.hpp>

#include "apps/data_source.hpp"
#include "apps/option_checks.hpp"
#include "wae/evaluation/prediction.hpp"
#include "wae/model/code_fit.hpp"
#include "wae/model/config.hpp"
#include "wae/model/trainer.hpp"
#include "wae/recognition/recognizer_training.hpp"
#include "wae/viewer/viewer_layout.hpp"

namespace app {

// Eigen's threads for the large products (effective when built with OpenMP); 0 keeps the default.
void set_threads(int threads);

void add_model_options(CLI::App& command, wae::ModelConfig& config);

struct TrainArgs {
  // train's defaults are the library's final recipe (wae/model/recipe.hpp, docs/results.md);
  // --actions walking, --no-mirror, --no-residual, --position-weight 0, --adversarial-weight 0 and
  // --speed-match 0 give the seed's recipe back. With --conditional, add_train_options takes the
  // recipe's condition_every_step and conditional_mmd unless they are given.
  TrainArgs();
  DataOptions data;
  wae::ModelConfig config;
  wae::TrainOptions options;
  std::string out = "out/train";
  long steps = 0;  // the recipe's
  std::string init, resume;
  long checkpoint_every = 1000;
  long log_every = 100;
  long patience = 0;  // stop after this many validations without a better one (0: never)
  int threads = 0;
  bool conditional = false;  // config.actions = the number of --actions
};
void add_train_options(CLI::App& command, TrainArgs& args);
int run_train(const TrainArgs& args);

// sample, reconstruct, interpolate: a trained model and where its pictures and files go.
struct GenerateArgs {
  GenerateArgs() { data.actions = ""; }  // the checkpoint's actions
  DataOptions data;                      // reconstruct and interpolate draw their clips from the test subjects
  std::string checkpoint;
  std::string out;
  std::uint64_t seed = 1;
  long count = 16;    // sample: motions; reconstruct: clips
  long steps = 7;     // interpolate: codes along the way, ends included
  long every = 5;     // filmstrip: one figure each `every` frames
  std::string clips;  // reconstruct/interpolate: "SEQUENCE:START,..." clips of the test part (default random)
  // analogy: A, B and C as SUBJECT/ACTION_TAKE:START (25 Hz frames)
  std::string analogy[3] = {"S1/walking_1:0", "S1/walkingdog_1:0", "S5/walking_1:0"};
  bool view = false;   // write view.html, the browser viewer of the clips
  std::string action;  // sample: draws of a Gaussian fitted to this action's training codes (wae/model/action_codes)
  double temperature = 1;     // sample: the draws' spread (wae::prior_samples)
  bool fitted_codes = false;  // sample --action: a conditional model's draws from its fitted codes too
};
void add_generate_options(CLI::App& command, GenerateArgs& args, const std::string& default_out);
int run_sample(const GenerateArgs& args);
int run_reconstruct(const GenerateArgs& args);
int run_interpolate(const GenerateArgs& args);
int run_analogy(const GenerateArgs& args);

}  // namespace app

namespace app {

struct EvaluateArgs {
  EvaluateArgs() { data.actions = ""; }  // the checkpoint's actions
  DataOptions data;
  std::string checkpoint;
  std::string out = "out/evaluate";
  std::uint64_t seed = 1;
  long samples = 256;         // prior samples for diversity, the C2ST and the Fréchet distance
  int nearest_stride = 1;     // the nearest-clip search's grid (1: every start)
  size_t max_clips = 0;       // held-out clips scored (0: all)
  std::string recognizer;     // an action recognizer: also ACTOR's measures of each action's samples
  int repetitions = 20;       // of those measures (ACTOR's)
  double temperature = 1;     // of every draw of codes, as sample --temperature
  bool fitted_codes = false;  // a conditional model's action samples from its fitted codes (ActionEvaluationOptions)
  bool json = false;          // print one JSON object as the last line of standard output
};
void add_evaluate_options(CLI::App& command, EvaluateArgs& args);
int run_evaluate(const EvaluateArgs& args);

// The options of a code fit (predict, complete, denoise): --starts, --iterations, --lr, --prior-weight.
void add_code_fit_options(CLI::App& command, wae::CodeFitOptions& fit, long& starts, const std::string& starts_help);

// predict: Martinez et al.'s test windows of the test subjects, continued by the manifold.
struct PredictArgs {
  PredictArgs() { data.actions = ""; }  // the checkpoint's actions
  DataOptions data;
  std::string checkpoint;
  std::string out = "out/predict";
  wae::PredictionOptions prediction;  // K, the starts, the fit and α (wae/evaluation/prediction.hpp)
  long every = 5;                     // filmstrip: one figure each `every` frames
  bool json = false;
  bool view = false;
};
void add_predict_options(CLI::App& command, PredictArgs& args);
int run_predict(const PredictArgs& args);

// complete and denoise: held-out clips repaired by fitting a code to what is there.
struct RepairArgs {
  RepairArgs() { data.actions = ""; }  // the checkpoint's actions
  DataOptions data;
  std::string checkpoint;
  std::string out;
  std::uint64_t seed = 1;
  long count = 64;  // held-out clips
  long starts = 4;  // the encoder's code and 3 prior draws a clip
  wae::CodeFitOptions fit;
  long every = 5;  // filmstrip: one figure each `every` frames
  bool json = false;
  std::string joints;                    // complete: missing joints ("legs", "arms" or names)
  std::string gap;                       // complete: missing frames "START,LENGTH"
  long rounds = 0;                       // complete: rounds of the autoencoder's fill before the fit
  std::string sigmas = "0.1,0.3,0.5,1";  // denoise: the noise's standard deviations
  bool view = false;
};
void add_repair_options(CLI::App& command, RepairArgs& args);
int run_complete(const RepairArgs& args);
int run_denoise(const RepairArgs& args);

// The viewer (wae/viewer/): every command that writes BVH files writes their layout as view.json
// beside them, and with --view the page view.html too; `view DIR` writes the page of any folder.
void add_view_flag(CLI::App& command, bool& view);
void write_views(const std::string& folder, const wae::ViewerLayout& layout, bool page);
void print_viewer(const std::string& page);
std::string file_url(const std::string& path);  // file:///abs/path, percent-encoded
struct ViewArgs {
  std::string folder;
};
void add_view_options(CLI::App& command, ViewArgs& args);
int run_view(const ViewArgs& args);

// tape: one training step's graph, drawn (a tiny model) and summed up by op (a full-size one).
struct TapeArgs {
  DataOptions data;  // the clips stepped on (synthetic by default)
  std::string out = "out/tape";
  std::uint64_t seed = 1;
  long full_hidden = 256;
};
void add_tape_options(CLI::App& command, TapeArgs& args);
int run_tape(const TapeArgs& args);

struct BenchArgs {
  DataOptions data;  // the clips stepped on (synthetic by default: the timing does not depend on them)
  wae::ModelConfig config;
  long batch = 32;
  long steps = 20;
  long warmup = 3;
  int threads = 0;
  long gemm_size = 1024;
  std::string kernel;  // the float products' kernel, "eigen" or "tile" (empty: MWAE_KERNEL's, else tile with AVX-512)
  std::string out = "out/bench";
  std::uint64_t seed = 1;
  bool json = false;
  // --inference: the model's work in sample, reconstruct (and evaluate) and predict instead of a step
  bool inference = false;
  long fit_iterations = 10;  // of predict's 200: the time per iteration is what matters
};
void add_bench_options(CLI::App& command, BenchArgs& args);
int run_bench(const BenchArgs& args);

struct DemoArgs {
  std::string out = "out/demo";
  long steps = 1500;
  long hidden = 256;
  std::uint64_t seed = 1;
  std::string synthetic;  // where the synthetic motions are written (empty: out/synthetic-data)
};
void add_demo_options(CLI::App& command, DemoArgs& args);
int run_demo(const DemoArgs& args);

// recognizer train: the action recognizer of issue 29 (wae/recognition), on every action with the
// mirror images, as train's default data.
struct RecognizerArgs {
  RecognizerArgs() {
    data.actions = "all";
    data.mirror = true;
  }
  DataOptions data;
  wae::RecognizerConfig config;
  wae::RecognizerOptions options;
  std::string out = "out/recognizer";
  bool score_test = false;  // the test subjects' confusions too: once, for the recognizer kept
  int threads = 0;
};
void add_recognizer_options(CLI::App& command, RecognizerArgs& args);
int run_recognizer(const RecognizerArgs& args);

}  // namespace app
