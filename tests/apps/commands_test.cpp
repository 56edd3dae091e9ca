// The motion-wae program end to end, at small sizes: every command runs on the synthetic default
// and writes its files; bad options and bad files give clear errors and a non-zero exit.

#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "nn/checkpoint.hpp"
#include "nn/io/read_file.hpp"
#include "nn/safetensors.hpp"
#include "tests/apps/csv_log.hpp"
#include "tests/apps/shell.hpp"
#include "tests/wae/pictures/png_reader.hpp"
#include "wae/evaluation/euler_error.hpp"
#include "wae/model/recipe.hpp"
#include "wae/model/trained_model.hpp"
#include "wae/motion/synthetic_folder.hpp"
#include "wae/viewer/viewer_layout.hpp"

namespace {

namespace fs = std::filesystem;

using Result = ShellResult;  // output: stdout and stderr together

Result run(const std::string& args) { return shell(std::string(MWAE_BINARY) + " " + args + " 2>&1"); }

std::string read_text(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// The JSON line of --json: the last line that starts with '{' (a sanitizer's report, such as
// LeakSanitizer's list of the suppressions it used, may follow it on the combined output).
nlohmann::json last_line_json(const std::string& output) {
  std::istringstream lines(output);
  std::string line, json;
  while (std::getline(lines, line))
    if (!line.empty() && line[0] == '{') json = line;
  return nlohmann::json::parse(json);
}

class Commands : public testing::Test {
 protected:
  // The suite's model, trained once for every test process of this build (ctest runs each test in
  // a process of its own) and copied into each process's folder: under the sanitizers the training
  // costs 5 s of CPU, and there are 30 processes. Its folder is kept like the synthetic one: the
  // first process trains it while the others wait on its lock, and its marker names the training's
  // options, the program's build and OMP_NUM_THREADS, so a rebuilt program trains it again.
  static void SetUpTestSuite() {
    root_ = (fs::temp_directory_path() / fs::path("motion-wae-commands-" + std::to_string(::getpid()))).string();
    fs::remove_all(root_);
    const char* threads = std::getenv("OMP_NUM_THREADS");  // the products' sums depend on the threads
    const std::string version = train_args("OUT", 6) + " program " + std::to_string(fs::file_size(MWAE_BINARY)) + " " +
                                std::to_string(fs::last_write_time(MWAE_BINARY).time_since_epoch().count()) +
                                " threads " + (threads ? threads : "default");
    try {
      wae::generated_folder(MWAE_SUITE_MODEL_DIR, version, [](const std::string& dir) {
        const Result r = run(train_args(dir, 6));
        if (r.status != 0) throw std::runtime_error("the suite's training failed:\n" + r.output);
      });
      fs::create_directories(root_);
      fs::copy(MWAE_SUITE_MODEL_DIR, root_ + "/train", fs::copy_options::recursive);
    } catch (const std::exception& e) {
      setup_error_ = e.what();
    }
  }
  // A failure in SetUpTestSuite would mark every test skipped (and ctest counts a skip as a pass):
  // each test fails instead.
  void SetUp() override {
    if (!setup_error_.empty()) FAIL() << setup_error_;
  }
  static void TearDownTestSuite() { fs::remove_all(root_); }
  static std::string train_args(const std::string& out, int steps, int checkpoint_every = 3) {
    return "train --hidden 12 --latent 4 --frames 10 --batch 4 --steps " + std::to_string(steps) +
           " --log-every 2 --checkpoint-every " + std::to_string(checkpoint_every) +
           " --actions walking,greeting --synthetic-dir " + synthetic() + " --out " + out;
  }
  static std::string data() { return " --actions walking --synthetic-dir " + synthetic(); }
  static std::string checkpoint() { return root_ + "/train/final.safetensors"; }
  // One synthetic folder for every test process of this build: its lock lets the first write it
  // while the others wait, and its marker lets the rest read it (writing it costs most of a
  // sanitized test's time).
  static std::string synthetic() { return MWAE_SYNTHETIC_DIR; }
  static std::string root_, setup_error_;
};
std::string Commands::root_, Commands::setup_error_;

TEST_F(Commands, TrainWritesCheckpointsLogAndCurves) {
  for (const char* f : {"final.safetensors", "last.safetensors", "best.safetensors", "train_log.csv", "loss.png"})
    EXPECT_TRUE(fs::exists(fs::path(root_) / "train" / f)) << f;
  const CsvLog log = read_csv_log(root_ + "/train/train_log.csv");
  EXPECT_EQ(log.rows(), 3u);  // steps 2, 4, 6
  EXPECT_EQ(log.column("step").back(), 6);
}

// best.safetensors holds the weights of the logged step with the least validation reconstruction.
void expect_best_is_the_logs_minimum(const std::string& dir) {
  const CsvLog log = read_csv_log(dir + "/train_log.csv");
  const std::vector<double>& val = log.column("val_reconstruction");
  const auto k = std::size_t(std::min_element(val.begin(), val.end()) - val.begin());
  const nn::SafetensorsFile best = nn::read_safetensors(dir + "/best.safetensors");
  EXPECT_EQ(double(nn::checkpoint_step(best)), log.column("step")[k]);
  EXPECT_NEAR(std::stod(best.metadata().at("val_reconstruction")), val[k], 1e-4 * val[k]);
}

TEST_F(Commands, BestCheckpointAndPatience) {
  expect_best_is_the_logs_minimum(root_ + "/train");
  // At a learning rate this high the validation loss soon stops improving: patience 1 stops the
  // run at the first validation that is not better, well before the 200 steps asked for.
  const std::string out = root_ + "/patience";
  const Result r = run(train_args(out, 200, 100) + " --lr 0.05 --patience 1");
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("no better validation reconstruction in 1 validations"), std::string::npos) << r.output;
  const CsvLog log = read_csv_log(out + "/train_log.csv");
  EXPECT_LT(log.column("step").back(), 200);
  const std::vector<double>& val = log.column("val_reconstruction");
  EXPECT_GE(val.back(), *std::min_element(val.begin(), val.end() - 1));  // it stopped on no progress
  EXPECT_TRUE(fs::exists(out + "/final.safetensors"));
  expect_best_is_the_logs_minimum(out);
  // Without validation subjects there is nothing to select on, and the program says so.
  const Result none = run(train_args(root_ + "/noval", 2) + " --validation-subjects ''");
  ASSERT_EQ(none.status, 0) << none.output;
  EXPECT_NE(none.output.find("no validation clips (--validation-subjects '': 0 clips"), std::string::npos)
      << none.output;
  EXPECT_FALSE(fs::exists(root_ + "/noval/best.safetensors"));
  // One validation clip is too few for the MMD: the program says so at the start, the training
  // finishes, and its log holds empty cells (never "nan", which its own reader refuses).
  const std::string one = root_ + "/one-clip";
  fs::create_directories(one + "/S6");
  for (const char* s : {"/S1", "/S5"}) fs::copy(synthetic() + s, one + s, fs::copy_options::recursive);
  {
    std::istringstream lines(read_text(synthetic() + "/S6/walking_1.txt"));
    std::ofstream out(one + "/S6/walking_1.txt");
    std::string line;
    for (int k = 0; k < 22 && std::getline(lines, line); ++k) out << line << "\n";  // 11 frames at 25 Hz
  }
  const Result single =
      run("train --hidden 12 --latent 4 --frames 10 --batch 4 --steps 2 --log-every 1 --actions walking "
          "--subjects S1 --data " +
          one + " --out " + one + "/out");
  ASSERT_EQ(single.status, 0) << single.output;
  EXPECT_NE(single.output.find("(--validation-subjects 'S6': 1 clips of 10 frames; validation needs 2"),
            std::string::npos)
      << single.output;
  EXPECT_EQ(read_text(one + "/out/train_log.csv").find("nan"), std::string::npos);
  const CsvLog single_log = read_csv_log(one + "/out/train_log.csv");
  ASSERT_EQ(single_log.rows(), 2u);
  for (double v : single_log.column("val_reconstruction")) EXPECT_TRUE(std::isnan(v)) << v;
}

TEST_F(Commands, AugmentedTrainingResumesExactly) {
  const std::string args = " --mirror --speed-min 0.8 --speed-max 1.2 --input-noise 0.1";
  const std::string straight = root_ + "/aug", resumed = root_ + "/aug-resumed";
  ASSERT_EQ(run(train_args(straight, 4) + args).status, 0);
  ASSERT_EQ(run(train_args(resumed, 3) + args).status, 0);
  const Result r = run(train_args(resumed, 4) + args + " --resume " + resumed + "/last.safetensors");
  ASSERT_EQ(r.status, 0) << r.output;
  const CsvLog a = read_csv_log(straight + "/train_log.csv"), b = read_csv_log(resumed + "/train_log.csv");
  EXPECT_EQ(a.column("train_reconstruction").back(), b.column("train_reconstruction").back());
  // ... and the augmentation changed the training: not the plain run's numbers.
  const CsvLog plain = read_csv_log(root_ + "/train/train_log.csv");
  EXPECT_NE(a.column("train_reconstruction")[1], plain.column("train_reconstruction")[1]);
}

// A continuation is exact only with the same options and data: anything else is refused, named.
TEST_F(Commands, ResumeRefusesOtherOptionsOrData) {
  const std::string last = root_ + "/train/last.safetensors";
  // The learning-rate schedule alone may change on purpose, and the program says so.
  Result r = run(train_args(root_ + "/other-lr", 7) + " --lr 0.01 --resume " + last);
  EXPECT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("note: --lr 0.001 (this run: --lr 0.01)"), std::string::npos) << r.output;
  r = run(train_args(root_ + "/other-seed", 8) + " --seed 9 --speed-max 1.5 --resume " + last);
  EXPECT_NE(r.status, 0);
  EXPECT_NE(r.output.find("--seed 1 (this run: --seed 9), --speed-max 1.0 (this run: --speed-max 1.5)"),
            std::string::npos)
      << r.output;
  r = run(train_args(root_ + "/other-data", 8) + " --no-mirror --resume " + last);
  EXPECT_NE(r.status, 0);
  EXPECT_NE(r.output.find("trained on other data"), std::string::npos) << r.output;
}

TEST_F(Commands, ResumeContinuesExactly) {
  // 6 steps straight against 3 steps, stop, resume to 6: the same log, bit for bit.
  const std::string out = root_ + "/resumed";
  ASSERT_EQ(run(train_args(out, 3)).status, 0);
  const Result r = run(train_args(out, 6) + " --resume " + out + "/last.safetensors");
  ASSERT_EQ(r.status, 0) << r.output;
  const CsvLog a = read_csv_log(root_ + "/train/train_log.csv"), b = read_csv_log(out + "/train_log.csv");
  // The stopped run also logged its last step (3); compare the steps both logged (2, 4, 6).
  const std::vector<double>& steps_b = b.column("step");
  ASSERT_EQ(steps_b, (std::vector<double>{2, 3, 4, 6}));
  for (const char* c : {"train_reconstruction", "train_mmd", "val_reconstruction", "grad_norm"}) {
    std::vector<double> common;
    for (size_t r = 0; r < steps_b.size(); ++r)
      if (steps_b[r] != 3) common.push_back(b.column(c)[r]);
    EXPECT_EQ(a.column(c), common) << c;
  }
}

TEST_F(Commands, AResumedRunsCurvesHoldTheEarlierRows) {
  // Resumed at the step it stopped at, the run trains no further: its loss.png can only come from
  // the rows the log kept, and shows the first run's curves. Both draw the values as logged (6
  // significant digits), so the pictures are the same to the pixel.
  const std::string out = root_ + "/curves";
  ASSERT_EQ(run(train_args(out, 3)).status, 0);
  const RgbImage first = read_png(out + "/loss.png");
  fs::remove(out + "/loss.png");
  const Result r = run(train_args(out, 3) + " --resume " + out + "/last.safetensors");
  ASSERT_EQ(r.status, 0) << r.output;
  const RgbImage resumed = read_png(out + "/loss.png");
  ASSERT_EQ(resumed.width, first.width);
  ASSERT_EQ(resumed.height, first.height);
  std::size_t differ = 0;
  for (std::size_t i = 0; i < first.pixels.size(); ++i) {
    const wae::Rgb a = first.pixels[i], b = resumed.pixels[i];
    if (a.r != b.r || a.g != b.g || a.b != b.b) ++differ;
  }
  EXPECT_EQ(differ, 0u);
}

TEST_F(Commands, ResumeNamesTheLineOfABrokenLog) {
  const std::string out = root_ + "/broken-log";
  ASSERT_EQ(run(train_args(out, 4, 2)).status, 0);
  std::string log = read_text(out + "/train_log.csv");
  log.replace(log.find('\n') + 1, 1, "x");  // row 2 (step 2) no longer starts with a step
  std::ofstream(out + "/train_log.csv", std::ios::binary) << log;
  const Result r = run(train_args(out, 6) + " --resume " + out + "/last.safetensors");
  EXPECT_NE(r.status, 0);
  EXPECT_NE(r.output.find("train_log.csv:2: the step"), std::string::npos) << r.output;
}

// More clips than a picture holds rows: every clip is written, decoded a part at a time (1,024
// codes), the filmstrip draws the first 96 and says so, and a bad count is named.
TEST_F(Commands, SampleWritesEveryClipWhenThePictureCannotHoldThem) {
  const std::string out = root_ + "/many";
  const Result r = run("sample --count 1030 --checkpoint " + checkpoint() + " --out " + out);
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_TRUE(fs::exists(fs::path(out) / "sample_1029.bvh"));
  EXPECT_FALSE(fs::exists(fs::path(out) / "sample_1030.bvh"));
  EXPECT_NE(r.output.find("the first 96 of 1030 rows"), std::string::npos) << r.output;
  EXPECT_TRUE(fs::exists(fs::path(out) / "samples.png"));
  const Result zero = run("sample --count 0 --checkpoint " + checkpoint() + " --out " + out);
  EXPECT_NE(zero.status, 0);
  EXPECT_NE(zero.output.find("--count: must be at least 1, not 0"), std::string::npos) << zero.output;
}

// sample --action: draws of a Gaussian fitted to that action's training codes; an action the model
// was not trained on is refused, naming the ones it was.
TEST_F(Commands, SampleOfOneAction) {
  const std::string out = root_ + "/greeting";
  const Result r = run("sample --count 3 --action greeting --checkpoint " + checkpoint() + " --synthetic-dir " +
                       synthetic() + " --out " + out);
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("greeting: a Gaussian fitted to the codes of"), std::string::npos) << r.output;
  for (const char* file : {"sample_00.bvh", "sample_02.txt", "samples.png"})
    EXPECT_TRUE(fs::exists(out + "/" + file)) << file;
  const Result bad = run("sample --action sitting --checkpoint " + checkpoint() + " --synthetic-dir " + synthetic() +
                         " --out " + root_ + "/sitting");
  EXPECT_NE(bad.status, 0);
  EXPECT_NE(bad.output.find("walking, greeting"), std::string::npos) << bad.output;
  // The codes are fitted on the training subjects: a test subject without the action (as S5 has no
  // waiting) does not stop it.
  const std::string partial = root_ + "/no-test-greeting";
  fs::create_directories(partial + "/S5");
  fs::copy(synthetic() + "/S1", partial + "/S1", fs::copy_options::recursive);
  for (const char* file : {"/S5/walking_1.txt", "/S5/walking_2.txt"}) fs::copy(synthetic() + file, partial + file);
  const Result no_test = run("sample --count 2 --action greeting --checkpoint " + checkpoint() + " --data " + partial +
                             " --subjects S1 --out " + out + "-partial");
  ASSERT_EQ(no_test.status, 0) << no_test.output;
  EXPECT_NE(no_test.output.find("greeting: a Gaussian fitted to the codes of"), std::string::npos) << no_test.output;
}

// A conditional model answers sample --action with its condition, and the commands that read clips
// give each its own label; a condition of one action is refused.
TEST_F(Commands, AConditionalModelSamplesTheActionAskedFor) {
  const std::string out = root_ + "/conditional";
  Result r = run(train_args(out, 2) + " --conditional");
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("conditioned on the action (of 2)"), std::string::npos) << r.output;
  r = run("sample --count 3 --action greeting --checkpoint " + out + "/final.safetensors --out " + out + "/greeting");
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("prior draws decoded under the condition greeting"), std::string::npos) << r.output;
  r = run("sample --count 3 --action greeting --fitted-codes --checkpoint " + out +
          "/final.safetensors --synthetic-dir " + synthetic() + " --out " + out + "/greeting-fitted");
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("greeting: a Gaussian fitted to the codes of"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("decoded under its label"), std::string::npos) << r.output;
  r = run("sample --count 3 --fitted-codes --checkpoint " + out + "/final.safetensors --out " + out + "/unfitted");
  EXPECT_NE(r.status, 0);
  EXPECT_NE(r.output.find("--fitted-codes: the codes of which action? give --action too"), std::string::npos)
      << r.output;
  r = run("sample --action sitting --checkpoint " + out + "/final.safetensors --out " + out + "/sitting");
  EXPECT_NE(r.status, 0);
  EXPECT_NE(r.output.find("which is conditioned on: walking, greeting"), std::string::npos) << r.output;
  r = run("reconstruct --count 2 --checkpoint " + out + "/final.safetensors --synthetic-dir " + synthetic() +
          " --out " + out + "/rec");
  EXPECT_EQ(r.status, 0) << r.output;
  // Judged by a recognizer, its samples of an action are the condition's, not fitted codes'.
  ASSERT_EQ(run("recognizer train --hidden 4 --features 2 --frames 10 --steps 2 --validate-every 2 --batch 4 "
                "--actions walking,greeting --synthetic-dir " +
                synthetic() + " --out " + out + "/recognizer")
                .status,
            0);
  r = run("evaluate --json --samples 8 --nearest-stride 4 --repetitions 2 --recognizer " + out +
          "/recognizer/recognizer.safetensors --checkpoint " + out + "/final.safetensors --synthetic-dir " +
          synthetic() + " --out " + out + "/eval");
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("samples of each action (the condition)"), std::string::npos) << r.output;
  const nlohmann::json warm = last_line_json(r.output).at("recognized");
  EXPECT_EQ(warm.at("samples_from"), "prior draws under the action's label");
  for (const char* set : {"real_held_out", "real_training", "samples"})
    EXPECT_TRUE(warm.at(set).at("diversity").at("mean").is_number()) << set;
  // --temperature draws nearer the middle: the same draws at 0.001 vary about 1000 times less
  // within an action (multimodality); across actions (diversity) the labels still part them.
  r = run("evaluate --json --samples 8 --nearest-stride 4 --repetitions 2 --temperature 0.001 --recognizer " + out +
          "/recognizer/recognizer.safetensors --checkpoint " + out + "/final.safetensors --synthetic-dir " +
          synthetic() + " --out " + out + "/eval-cool");
  ASSERT_EQ(r.status, 0) << r.output;
  const nlohmann::json cool = last_line_json(r.output).at("recognized");
  EXPECT_EQ(cool.at("temperature"), 0.001);
  const auto mean = [](const nlohmann::json& j, const char* measure) {
    return j.at("samples").at(measure).at("mean").get<double>();
  };
  EXPECT_LT(mean(cool, "multimodality"), 0.01 * mean(warm, "multimodality"));
  EXPECT_LT(mean(cool, "diversity"), mean(warm, "diversity"));
  // --fitted-codes: the same labels, codes drawn about each action's own mean (at 0.001, the mean
  // itself) rather than about the prior's 0, so other clips.
  r =
      run("evaluate --json --samples 8 --nearest-stride 4 --repetitions 2 --temperature 0.001 --fitted-codes "
          "--recognizer " +
          out + "/recognizer/recognizer.safetensors --checkpoint " + out + "/final.safetensors --synthetic-dir " +
          synthetic() + " --out " + out + "/eval-fitted");
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("samples (the condition, fitted codes)"), std::string::npos) << r.output;
  const nlohmann::json fitted = last_line_json(r.output).at("recognized");
  EXPECT_EQ(fitted.at("samples_from"), "a Gaussian fitted to the action's codes, under its label");
  EXPECT_LT(mean(fitted, "multimodality"), 0.01 * mean(warm, "multimodality"));
  EXPECT_GT(std::abs(mean(fitted, "fid") - mean(cool, "fid")), 1e-6 * mean(cool, "fid"));
  r = run("sample --temperature 0 --checkpoint " + out + "/final.safetensors --out " + out + "/cold");
  EXPECT_NE(r.status, 0);
  EXPECT_NE(r.output.find("--temperature: must be more than 0, not 0"), std::string::npos) << r.output;
  std::string one_action = train_args(root_ + "/one-action", 2) + " --conditional";
  one_action.replace(one_action.find("walking,greeting"), std::string("walking,greeting").size(), "walking");
  r = run(one_action);
  EXPECT_NE(r.status, 0);
  EXPECT_NE(r.output.find("--conditional: a condition needs two actions or more"), std::string::npos) << r.output;
}

// demo builds its options without the parser: it must still train the library's recipe (a demo
// stopped once on a default the parser alone corrected) and get through every stage.
TEST_F(Commands, DemoTrainsTheRecipeAndRunsEveryStage) {
  const std::string out = root_ + "/demo";
  const Result r = run("demo --steps 4 --hidden 8 --synthetic-dir " + synthetic() + " --out " + out);
  ASSERT_EQ(r.status, 0) << r.output;
  for (const char* f : {"train/final.safetensors", "sample/view.html", "reconstruct/view.html", "interpolate/view.html",
                        "evaluate/evaluation.json"})
    EXPECT_TRUE(fs::exists(fs::path(out) / f)) << f;
  const wae::TrainedModel m = wae::load_trained_model(out + "/train/final.safetensors");
  wae::ModelConfig expected = wae::recipe().config;
  expected.hidden = 8;
  EXPECT_EQ(wae::to_json(m.config), wae::to_json(expected));
  EXPECT_EQ(m.mirrored, wae::recipe().mirror);
}

TEST_F(Commands, SampleWritesBvhTextAndFilmstrip) {
  const std::string out = root_ + "/sample";
  const Result r = run("sample --count 3 --checkpoint " + checkpoint() + " --out " + out);
  ASSERT_EQ(r.status, 0) << r.output;
  for (const char* f : {"sample_00.bvh", "sample_02.txt", "samples.png"})
    EXPECT_TRUE(fs::exists(fs::path(out) / f)) << f;
  std::ifstream txt(out + "/sample_00.txt");
  std::string line;
  int lines = 0;
  while (std::getline(txt, line)) {
    ++lines;
    EXPECT_EQ(std::count(line.begin(), line.end(), ','), 98);
  }
  EXPECT_EQ(lines, 10);  // --frames 10
  // --seed makes it repeatable
  ASSERT_EQ(run("sample --count 3 --checkpoint " + checkpoint() + " --out " + out + "2").status, 0);
  std::ifstream a(out + "/sample_01.txt"), b(out + "2/sample_01.txt");
  std::stringstream sa, sb;
  sa << a.rdbuf();
  sb << b.rdbuf();
  EXPECT_EQ(sa.str(), sb.str());
}

TEST_F(Commands, ReconstructAndInterpolate) {
  Result r = run("reconstruct --count 2 --checkpoint " + checkpoint() + data() + " --out " + root_ + "/rec");
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_TRUE(fs::exists(root_ + "/rec/reconstructions.png"));
  r = run("interpolate --steps 3 --checkpoint " + checkpoint() + data() + " --out " + root_ + "/int");
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_TRUE(fs::exists(root_ + "/int/linear_02.bvh"));
  EXPECT_TRUE(fs::exists(root_ + "/int/spherical_00.txt"));
  EXPECT_TRUE(fs::exists(root_ + "/int/interpolation.png"));
}

TEST_F(Commands, EvaluatePrintsATableAndJson) {
  // Every 4th start of a training clip for the nearest one: the search is most of the command's
  // time under the sanitizers.
  const Result r = run("evaluate --json --samples 8 --nearest-stride 4 --checkpoint " + checkpoint() +
                       " --synthetic-dir " + synthetic() + " --out " + root_ + "/eval");
  ASSERT_EQ(r.status, 0) << r.output;
  for (const char* text : {"mean pose", "nearest", "model/nearest", "Euler", "C2ST against held-out", "real reference",
                           "still", "PCA 2x", "model/PCA", "reconstructions", "speed (mean |velocity|)", "fitted codes",
                           "PCA samples", "power-spectrum KL", "memorization"})
    EXPECT_NE(r.output.find(text), std::string::npos) << text << "\n" << r.output;
  const nlohmann::json j = last_line_json(r.output);
  // The keys scripts/results.sh reads, and the baselines and realism tests beside them.
  for (const char* key : {"reconstruction_error",
                          "euler_error",
                          "code_mmd",
                          "sample_diversity",
                          "real_diversity",
                          "frechet_distance",
                          "mean_pose_error",
                          "nearest_clip_error",
                          "ratio_to_mean_pose",
                          "ratio_to_nearest_clip",
                          "c2st_accuracy",
                          "c2st_reference",
                          "frechet_reference",
                          "fitted_c2st_accuracy",
                          "fitted_frechet_distance",
                          "fitted_diversity",
                          "fitted_code_mmd",
                          "c2st_training_vs_held_out",
                          "frechet_training_vs_held_out",
                          "c2st_samples_vs_training",
                          "frechet_samples_vs_training"})
    EXPECT_TRUE(j.at(key).is_number()) << key << ": " << j.dump();
  // Without --actions, the checkpoint's actions: a row each, and the whole is their clips' mean.
  EXPECT_EQ(j.at("actions"), "walking,greeting");
  ASSERT_EQ(j.at("per_action").size(), 2u) << j.at("per_action").dump();
  double clips = 0, error = 0;
  for (const auto& [action, a] : j.at("per_action").items()) {
    clips += a.at("clips").get<double>();
    error += a.at("clips").get<double>() * a.at("reconstruction_error").get<double>();
    EXPECT_NEAR(a.at("ratio_to_mean_pose").get<double>(),
                a.at("reconstruction_error").get<double>() / a.at("mean_pose_error").get<double>(), 1e-12)
        << action;
    EXPECT_NEAR(a.at("ratio_to_still_pose").get<double>(),
                a.at("reconstruction_error").get<double>() / a.at("still_pose_error").get<double>(), 1e-12)
        << action;
  }
  EXPECT_EQ(clips, j.at("clips").get<double>());
  EXPECT_NEAR(error / clips, j.at("reconstruction_error").get<double>(), 1e-12);
  // What gives the samples (and the reconstructions) away: one C2ST a feature kind, and the
  // magnitudes of the spread, speed and acceleration against the real clips'.
  for (const char* map : {"c2st_by_feature", "c2st_reconstructions_by_feature", "fitted_c2st_by_feature"})
    EXPECT_EQ(j.at(map).size(), 4u) << map;
  for (const char* map :
       {"sample_to_real_by_feature", "reconstruction_to_real_by_feature", "fitted_to_real_by_feature"}) {
    EXPECT_EQ(j.at(map).size(), 3u) << map;
    for (const auto& [kind, ratio] : j.at(map).items()) EXPECT_GT(ratio.get<double>(), 0.0) << map << " " << kind;
  }
  for (const char* key : {"c2st_accuracy", "c2st_reference", "c2st_reconstructions", "fitted_c2st_accuracy"}) {
    EXPECT_GE(j.at(key).get<double>(), 0.0) << key;
    EXPECT_LE(j.at(key).get<double>(), 1.0) << key;
  }
  // The held-out subject is in no training clip: its nearest one is a real distance away.
  EXPECT_GT(j.at("nearest_clip_error").get<double>(), 0.0);
  EXPECT_EQ(j.at("realism_clips"), 8);  // --samples 8 is the smallest side
  EXPECT_TRUE(fs::exists(root_ + "/eval/evaluation.json"));
}

// predict on the test subject's Martinez windows: the zero-velocity row is what the library's own
// protocol code gives for the same windows, the model's rows are errors too, and the files are there.
TEST_F(Commands, PredictScoresMartinezWindowsBesideZeroVelocity) {
  const Result r = run("predict --json --observed 7 --starts 2 --iterations 5 --checkpoint " + checkpoint() + data() +
                       " --out " + root_ + "/predict");
  ASSERT_EQ(r.status, 0) << r.output;
  const nlohmann::json j = last_line_json(r.output);
  EXPECT_EQ(j.at("observed"), 7);
  EXPECT_EQ(j.at("predicted"), 3);  // the model's clips are 10 frames
  EXPECT_EQ(j.at("horizons_ms"), nlohmann::json::parse("[80]"));
  const nlohmann::json& walking = j.at("per_action").at("walking");
  EXPECT_EQ(walking.at("windows"), 8);
  const std::vector<wae::TestWindow> windows =
      wae::martinez_test_windows(wae::load_h36m(synthetic(), {5}, {"walking"}), 3);
  const Eigen::VectorXd zero = wae::mean_euler_error(windows, wae::zero_velocity(windows));
  EXPECT_NEAR(walking.at("zero_velocity")[0].get<double>(), zero(1), 1e-12);
  for (const char* method : {"model", "anchored"}) {
    EXPECT_EQ(walking.at(method).size(), 1u) << method;
    EXPECT_GT(walking.at(method)[0].get<double>(), 0.0) << method;
    EXPECT_EQ(walking.at(std::string(method) + "_every_frame").size(), 3u) << method;
  }
  for (const char* f :
       {"predictions.png", "prediction.json", "walking_truth.bvh", "walking_anchored.txt", "walking_model.bvh"})
    EXPECT_TRUE(fs::exists(fs::path(root_) / "predict" / f)) << f;
  // The viewer's layout: each action a row of truth, anchored and model, the future from frame 7.
  const wae::ViewerLayout layout = wae::read_layout(root_ + "/predict/view.json");
  ASSERT_EQ(layout.rows.size(), 1u);
  EXPECT_EQ(layout.rows[0].label, "walking");
  ASSERT_EQ(layout.rows[0].clips.size(), 3u);
  for (const wae::ViewerClip& c : layout.rows[0].clips) EXPECT_EQ(c.boundary, 7) << c.file;
  EXPECT_EQ(layout.rows[0].clips[2].file, "walking_model.bvh");
  // Seen, then predicted: the truth file holds the first window's last 7 seen frames and its 3 true ones.
  const wae::Frames truth = wae::read_expmap_file(root_ + "/predict/walking_truth.txt");
  ASSERT_EQ(truth.rows(), 10);
  EXPECT_LT((truth.topRows(7) - windows[0].observed.bottomRows(7)).cwiseAbs().maxCoeff(), 1e-6);
  EXPECT_LT((truth.bottomRows(3) - windows[0].future).cwiseAbs().maxCoeff(), 1e-6);

  // anchored = the last seen frame + α × the decoder's motion from it: in raw units too, since
  // unnormalizing is affine per dim, anchored moves α times as far as the model from frame to frame.
  EXPECT_EQ(j.at("motion_scale"), 0.5);
  EXPECT_EQ(j.at("lr"), 0.01);  // the defaults chosen on S6
  const wae::Frames model = wae::read_expmap_file(root_ + "/predict/walking_model.txt");
  const wae::Frames anchored = wae::read_expmap_file(root_ + "/predict/walking_anchored.txt");
  ASSERT_EQ(model.rows(), 10);
  EXPECT_EQ(model.topRows(7), truth.topRows(7));                            // the seen frames, as they were
  EXPECT_GT((anchored.row(7) - model.row(7)).cwiseAbs().maxCoeff(), 1e-3);  // moved to the seen motion
  for (long t = 8; t < 10; ++t) {
    EXPECT_GT((model.row(t) - model.row(7)).cwiseAbs().maxCoeff(), 1e-4) << t;
    EXPECT_LT((anchored.row(t) - anchored.row(7) - 0.5 * (model.row(t) - model.row(7))).cwiseAbs().maxCoeff(), 1e-5)
        << t;
  }

  // A test subject without an action's files: that action is skipped with a note, the others scored.
  const std::string partial = root_ + "/partial";
  fs::copy(synthetic(), partial, fs::copy_options::recursive);
  for (const char* f : {"/S5/greeting_1.txt", "/S5/greeting_2.txt"}) fs::remove(partial + f);
  const Result skipped =
      run("predict --json --observed 7 --starts 1 --iterations 1 --actions walking,greeting --data " + partial +
          " --checkpoint " + checkpoint() + " --out " + root_ + "/predict-partial");
  ASSERT_EQ(skipped.status, 0) << skipped.output;
  EXPECT_NE(skipped.output.find("note: no Martinez windows (sub-sequence 1 or 2 missing) for S5/greeting"),
            std::string::npos)
      << skipped.output;
  EXPECT_EQ(last_line_json(skipped.output).at("per_action").size(), 1u);

  const Result bad =
      run("predict --observed 10 --checkpoint " + checkpoint() + data() + " --out " + root_ + "/predict-bad");
  EXPECT_NE(bad.status, 0);
  EXPECT_NE(bad.output.find("--observed"), std::string::npos) << bad.output;
}

// analogy: A, B, C named by subject, take and start; C + (B − A) decoded beside them; a clip that is
// not there is an error naming its option.
TEST_F(Commands, AnalogyDecodesCPlusBMinusA) {
  const std::string common = " --checkpoint " + checkpoint() + data();
  Result r = run("analogy --a S1/walking_1:0 --b S1/greeting_1:0 --c S5/walking_1:20" + common + " --out " + root_ +
                 "/analogy");
  ASSERT_EQ(r.status, 0) << r.output;
  for (const char* f : {"analogy.png", "a_original.bvh", "c_decoded.txt", "c_plus_b_minus_a_decoded.bvh"})
    EXPECT_TRUE(fs::exists(fs::path(root_) / "analogy" / f)) << f;
  // The original C is S5's walking_1 from frame 20 at 25 Hz: its first frame is frame 40 of the 50 Hz file.
  const wae::Frames c = wae::read_expmap_file(root_ + "/analogy/c_original.txt");
  const wae::Frames file = wae::read_expmap_file(synthetic() + "/S5/walking_1.txt");
  const wae::TrainedModel m = wae::load_trained_model(checkpoint());
  const std::vector<int> used = m.stats.used;
  for (int d : used) EXPECT_NEAR(c(0, d), file(40, d), 1e-6) << "dim " << d;
  r = run("analogy --a S1/walking_1:0 --b S1/greeting_1:0 --c S5/walking_9:0" + common + " --out " + root_ +
          "/analogy-bad");
  EXPECT_NE(r.status, 0);
  EXPECT_NE(r.output.find("--c: S5/walking_9:0: no file"), std::string::npos) << r.output;
  r = run("analogy --a S1/walking_1:0 --c S5/walking_1:0" + common + " --out " + root_ +
          "/analogy-bad");  // B's default
  EXPECT_NE(r.status, 0);   // is not synthetic
  EXPECT_NE(r.output.find("--b: S1/walkingdog_1:0: no file walkingdog"), std::string::npos) << r.output;
  for (const char* bad : {"walking", "S1/walking_1x:0", "S1/walking_1:3abc", "S1/walking_1:9223372036854775800"}) {
    r = run(std::string("analogy --a ") + bad + " --b S1/greeting_1:0 --c S5/walking_1:0" + common + " --out " + root_ +
            "/analogy-bad");
    EXPECT_NE(r.status, 0) << bad;
    EXPECT_NE(r.output.find("--a"), std::string::npos) << bad << ": " << r.output;
  }
}

// complete: missing joints or a gap of frames, each scored beside its baseline; bad masks are
// errors naming the option.
TEST_F(Commands, CompleteFillsMissingJointsOrFrames) {
  const std::string common = " --json --count 6 --starts 2 --iterations 5 --checkpoint " + checkpoint() + data();
  Result r = run("complete --joints legs" + common + " --out " + root_ + "/complete-legs");
  ASSERT_EQ(r.status, 0) << r.output;
  nlohmann::json j = last_line_json(r.output);
  EXPECT_EQ(j.at("baseline"), "mean_pose");
  EXPECT_EQ(j.at("clips"), 6);
  for (const char* key : {"baseline_error", "encoder_error", "fit_error"})
    EXPECT_GT(j.at(key).get<double>(), 0.0) << key;
  EXPECT_TRUE(fs::exists(root_ + "/complete-legs/completions.png"));
  EXPECT_TRUE(fs::exists(root_ + "/complete-legs/clip00_fit.bvh"));
  EXPECT_FALSE(j.contains("anchored_error"));  // the mean pose adds nothing to anchor to
  // No step from one start: the fit is the encoder's code. With rounds, the autoencoder's own fill.
  const std::string one = " --json --count 6 --starts 1 --iterations 0 --checkpoint " + checkpoint() + data();
  r = run("complete --joints legs" + one + " --out " + root_ + "/complete-legs0");
  ASSERT_EQ(r.status, 0) << r.output;
  j = last_line_json(r.output);
  EXPECT_DOUBLE_EQ(j.at("fit_error").get<double>(), j.at("encoder_error").get<double>());
  r = run("complete --joints legs --rounds 2" + one + " --out " + root_ + "/complete-legs2");
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("autoencoder x2"), std::string::npos) << r.output;
  j = last_line_json(r.output);
  EXPECT_EQ(j.at("rounds"), 2);
  EXPECT_NE(j.at("autoencoder_error").get<double>(), j.at("encoder_error").get<double>());
  r = run("complete --gap 3,4" + common + " --out " + root_ + "/complete-gap");
  ASSERT_EQ(r.status, 0) << r.output;
  j = last_line_json(r.output);
  EXPECT_EQ(j.at("baseline"), "linear_interpolation");
  EXPECT_EQ(j.at("missing"), "frames 3..6 of 10");
  EXPECT_GT(j.at("anchored_error").get<double>(), 0.0);
  EXPECT_NE(j.at("anchored_error").get<double>(), j.at("fit_error").get<double>());
  {
    const std::string dir = root_ + "/complete-gap/";
    const wae::Frames truth = wae::read_expmap_file(dir + "clip00_truth.txt");
    const wae::Frames line = wae::read_expmap_file(dir + "clip00_linear_interpolation.txt");
    const wae::Frames fit = wae::read_expmap_file(dir + "clip00_fit.txt");
    for (long t = 3; t <= 6; ++t) {  // between frames 2 and 7: weight (t − 2)/5 on frame 7
      const double alpha = double(t - 2) / 5.0;
      EXPECT_LT((line.row(t) - ((1 - alpha) * truth.row(2) + alpha * truth.row(7))).cwiseAbs().maxCoeff(), 1e-5) << t;
    }
    for (long t : {0L, 1L, 2L, 7L, 8L, 9L}) EXPECT_LT((fit.row(t) - truth.row(t)).cwiseAbs().maxCoeff(), 1e-6) << t;
    EXPECT_GT((fit.middleRows(3, 4) - truth.middleRows(3, 4)).cwiseAbs().maxCoeff(), 1e-3);  // the gap is the model's
  }
  for (const char* bad : {" --gap 0,3", " --gap 5,5", " --gap 3", " --gap 3x,4", " --gap 1,9223372036854775807",
                          " --joints legs --gap 3,4", ""}) {
    r = run(std::string("complete") + bad + common + " --out " + root_ + "/complete-bad");
    EXPECT_NE(r.status, 0) << bad;
    EXPECT_NE(r.output.find("--gap"), std::string::npos) << bad << ": " << r.output;
  }
  r = run("complete --joints LeftTail" + common + " --out " + root_ + "/complete-bad");
  EXPECT_NE(r.status, 0);
  EXPECT_NE(r.output.find("'LeftTail'"), std::string::npos) << r.output;
}

// denoise: with sigma 0 the noisy clips are the clean ones (error 0); with noise they are not.
TEST_F(Commands, DenoiseReportsTheErrorBeforeAndAfter) {
  const Result r = run("denoise --json --sigmas 0,0.5 --count 6 --starts 2 --iterations 5 --checkpoint " +
                       checkpoint() + data() + " --out " + root_ + "/denoise");
  ASSERT_EQ(r.status, 0) << r.output;
  const nlohmann::json per = last_line_json(r.output).at("per_sigma");
  ASSERT_EQ(per.size(), 2u);
  EXPECT_EQ(per[0].at("noisy_error").get<double>(), 0.0);
  // ‖ε‖ of a joint's three dims, ε ~ N(0, σ² I): its mean is σ·2√(2/π) ≈ 0.798 at σ = 0.5; over
  // 6 clips × 10 frames × the joints its standard error is under 0.01.
  EXPECT_NEAR(per[1].at("noisy_error").get<double>(), 0.5 * 2 * std::sqrt(2 / M_PI), 0.05);
  EXPECT_GT(per[1].at("fit_error").get<double>(), 0.0);
  EXPECT_TRUE(fs::exists(root_ + "/denoise/denoised.png"));
  for (const char* bad : {"0.1,x", "inf"}) {
    const Result b = run(std::string("denoise --sigmas ") + bad + " --checkpoint " + checkpoint() + data());
    EXPECT_NE(b.status, 0) << bad;
    EXPECT_NE(b.output.find("--sigmas"), std::string::npos) << bad << ": " << b.output;
  }
}

// Every command that writes BVH files lays them out in view.json; --view adds the page, and `view`
// writes the page of any folder. (tests/apps/viewer_browser_test.cpp opens such pages in a browser.)
TEST_F(Commands, ViewerPagesOfTheWrittenClips) {
  const std::string s = root_ + "/view-sample", rec = root_ + "/view-rec", in = root_ + "/view-int";
  Result r = run("sample --count 5 --view --checkpoint " + checkpoint() + " --out " + s);
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("viewer      file://" + fs::absolute(s + "/view.html").lexically_normal().string()),
            std::string::npos)
      << r.output;
  EXPECT_TRUE(fs::exists(s + "/view.html"));
  wae::ViewerLayout layout = wae::read_layout(s + "/view.json");
  ASSERT_EQ(layout.rows.size(), 2u);  // 5 samples in rows of ⌈√5⌉ = 3
  EXPECT_EQ(layout.rows[1].clips.back().file, "sample_04.bvh");
  // A page written before is written again with the clips, --view or not.
  ASSERT_EQ(run("sample --count 2 --checkpoint " + checkpoint() + " --out " + s).status, 0);
  EXPECT_EQ(io::read_file(s + "/view.html").find("id=\"bvh-2\""), std::string::npos) << "the page still holds 5 clips";
  // Without --view, the layout alone.
  ASSERT_EQ(run("reconstruct --count 2 --checkpoint " + checkpoint() + data() + " --out " + rec).status, 0);
  EXPECT_FALSE(fs::exists(rec + "/view.html"));
  layout = wae::read_layout(rec + "/view.json");
  ASSERT_EQ(layout.rows.size(), 2u);
  EXPECT_NE(layout.rows[0].clips[1].file.find("_reconstruction.bvh"), std::string::npos);
  ASSERT_EQ(run("interpolate --steps 3 --view --checkpoint " + checkpoint() + data() + " --out " + in).status, 0);
  layout = wae::read_layout(in + "/view.json");
  ASSERT_EQ(layout.rows.size(), 2u);
  EXPECT_EQ(layout.rows[1].label, "spherical");
  EXPECT_EQ(layout.rows[1].clips[2].label, "1.00");
  // `view` uses the folder's layout, or lays out its BVH files when it has none.
  r = run("view " + rec);
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(io::read_file(rec + "/view.html").find(R"("label":"reconstruction")"), std::string::npos);
  fs::remove(rec + "/view.json");
  ASSERT_EQ(run("view " + rec).status, 0);
  EXPECT_NE(io::read_file(rec + "/view.html").find(R"(_reconstruction"})"), std::string::npos);  // the files' names
  // Bad folders and layouts name what is wrong, and leave no page behind.
  fs::remove(rec + "/view.html");
  std::ofstream(rec + "/view.json") << R"({"rows": [{"clips": [{"file": "missing.bvh"}]}]})";
  r = run("view " + rec);
  EXPECT_NE(r.status, 0);
  EXPECT_NE(r.output.find(rec + "/missing.bvh"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(rec + "/view.html"));
  std::ofstream(rec + "/view.json") << R"({"rows": 1})";
  r = run("view " + rec);
  EXPECT_NE(r.output.find(rec + "/view.json: \"rows\" is not a non-empty array"), std::string::npos) << r.output;
  // An address a browser reads as it is: a space and a '#' percent-encoded.
  const std::string odd = root_ + "/view #1";
  fs::create_directories(odd);
  fs::copy_file(s + "/sample_00.bvh", odd + "/a.bvh");
  r = run("view '" + odd + "'");
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("/view%20%231/view.html"), std::string::npos) << r.output;
  fs::create_directories(root_ + "/view-empty");
  r = run("view " + root_ + "/view-empty");
  EXPECT_NE(r.status, 0);
  EXPECT_NE(r.output.find("no .bvh files"), std::string::npos) << r.output;
  r = run("view " + root_ + "/no-such-folder");
  EXPECT_NE(r.status, 0);
  EXPECT_NE(r.output.find("no-such-folder"), std::string::npos) << r.output;
}

// The graph of a tiny model's training step (composed ops: one node each) and the by-op summary of
// a full-size one, fused beside composed. Graphviz renders the graph where it is installed.
TEST_F(Commands, TapeDrawsAStepAndSumsUpAFullOne) {
  const std::string out = root_ + "/tape";
  const Result r = run("tape --hidden 16 --synthetic-dir " + synthetic() + " --out " + out);
  ASSERT_EQ(r.status, 0) << r.output;
  const nlohmann::json step = nlohmann::json::parse(io::read_file(out + "/step.json"));
  std::map<std::string, int> ops;
  int named = 0, first_turn = 0;
  for (const nlohmann::json& n : step.at("nodes")) {
    ++ops[n.at("op").get<std::string>()];
    named += n.contains("name");
    if (n.at("backward_turn") == 1) first_turn = n.at("id");
  }
  EXPECT_EQ(ops.count("gru_sequence") + ops.count("gru_decoder"), 0u);  // composed: no fused node
  EXPECT_GT(ops["sigmoid"], 0);
  EXPECT_EQ(ops["tanh"], 6) << "a tanh a frame of the encoder and of the decoder, T = 3";
  EXPECT_GT(named, 8);                                      // the parameters, by their dotted names
  EXPECT_EQ(first_turn, int(step.at("nodes").size()) - 1);  // backward starts at the loss, the newest node
  const nlohmann::json sum = nlohmann::json::parse(io::read_file(out + "/summary.json"));
  EXPECT_EQ(sum.at("hidden"), 16);
  EXPECT_TRUE(sum.at("fused").at("ops").contains("gru_sequence"));
  EXPECT_TRUE(sum.at("fused").at("ops").contains("gru_decoder"));
  EXPECT_FALSE(sum.at("composed").at("ops").contains("gru_sequence"));
  EXPECT_GT(sum.at("composed").at("nodes").get<int>(), 10 * sum.at("fused").at("nodes").get<int>());
  EXPECT_NE(r.output.find("composed nodes"), std::string::npos) << r.output;
  if (shell("command -v dot >/dev/null 2>&1").status != 0)
    GTEST_SKIP() << "Graphviz's dot is not installed (scripts/test.sh installs it): the step's graph was not rendered";
  const ShellResult svg = shell("dot -Tsvg " + out + "/step.dot -o " + out + "/step.svg 2>&1");
  EXPECT_EQ(svg.status, 0) << svg.output;
  EXPECT_NE(io::read_file(out + "/step.svg").find("backward turn 1"), std::string::npos);
}

TEST_F(Commands, BadOptionsAndFilesGiveClearErrors) {
  Result r = run("train --batch 1 --out " + root_ + "/bad");
  EXPECT_NE(r.status, 0);
  EXPECT_NE(r.output.find("--batch"), std::string::npos) << r.output;
  r = run("train --optimizer adagrad --out " + root_ + "/bad");
  EXPECT_NE(r.status, 0);
  EXPECT_NE(r.output.find("--optimizer"), std::string::npos) << r.output;
  r = run("train --subjects X1 --steps 1 --out " + root_ + "/bad" + data());
  EXPECT_NE(r.status, 0);
  EXPECT_NE(r.output.find("X1"), std::string::npos) << r.output;
  r = run("sample --checkpoint /nonexistent.safetensors");
  EXPECT_NE(r.status, 0);
  EXPECT_NE(r.output.find("nonexistent"), std::string::npos) << r.output;
  std::ofstream(root_ + "/junk.safetensors") << "not a checkpoint";
  r = run("sample --checkpoint " + root_ + "/junk.safetensors --out " + root_ + "/bad");
  EXPECT_NE(r.status, 0);
  EXPECT_NE(r.output.find("junk.safetensors"), std::string::npos) << r.output;
  r = run("train --actions all,walking --steps 1 --out " + root_ + "/bad" + data());
  EXPECT_NE(r.status, 0);
  EXPECT_NE(r.output.find("--actions"), std::string::npos) << r.output;
  r = run("nosuchcommand");
  EXPECT_NE(r.status, 0);
  // an unknown product kernel in the environment, before any work
  r = shell("MWAE_KERNEL=fast " + std::string(MWAE_BINARY) + " train --steps 0 --out " + root_ + "/bad" + data() +
            " 2>&1");
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.output.find("error: MWAE_KERNEL=fast: the kernels are 'eigen' and 'tile'"), std::string::npos)
      << r.output;
  EXPECT_FALSE(fs::exists(root_ + "/bad/final.safetensors"));
}

TEST_F(Commands, ActionsAllMeansTheFifteen) {
  // The synthetic data holds three of them: the other twelve are reported missing, by name, one line
  // a subject. "all" is train's default: given or not, the same.
  for (const std::string actions : {" --actions all", ""}) {
    const Result r = run("train --hidden 12 --latent 4 --frames 10 --batch 4 --steps 0" + actions +
                         " --synthetic-dir " + synthetic() + " --out " + root_ + "/all");
    ASSERT_EQ(r.status, 0) << r.output;
    const std::size_t line = r.output.find("note: S1 has no files for ");
    ASSERT_NE(line, std::string::npos) << r.output;
    EXPECT_EQ(r.output.substr(line, r.output.find('\n', line) - line),
              "note: S1 has no files for directions, discussion, eating, phoning, posing, purchases, sitting, smoking, "
              "takingphoto, waiting, walkingdog, walkingtogether");
  }
}

// train's defaults are the ablations' winners: the residual decoder, the joint-position term at 5,
// the critic at 0.1 on reconstructions and samples (and the mirror images, which change the
// statistics); --no-residual, --position-weight 0, --adversarial-weight 0 and --no-mirror give the
// seed's recipe.
TEST_F(Commands, TrainDefaultsAreTheRecipeAndSwitchOff) {
  const std::string base = "train --hidden 12 --latent 4 --frames 10 --batch 4 --steps 0" + data() + " --out " + root_;
  ASSERT_EQ(run(base + "/defaults").status, 0);
  const Result r = run(base + "/seed-recipe --no-residual --no-mirror --position-weight 0 --adversarial-weight 0");
  ASSERT_EQ(r.status, 0) << r.output;
  const wae::TrainedModel on = wae::load_trained_model(root_ + "/defaults/final.safetensors"),
                          off = wae::load_trained_model(root_ + "/seed-recipe/final.safetensors");
  EXPECT_TRUE(on.config.residual);
  EXPECT_FALSE(off.config.residual);
  EXPECT_EQ(on.config.position_weight, 5);
  EXPECT_EQ(off.config.position_weight, 0);
  EXPECT_EQ(on.config.adversarial_weight, 0.1);
  EXPECT_TRUE(on.config.adversarial_samples);
  EXPECT_EQ(off.config.adversarial_weight, 0);
  EXPECT_EQ(on.config.speed_match_weight, 5);
  EXPECT_EQ(off.config.speed_match_weight, 5);  // not part of the seed's switches: --speed-match 0
  EXPECT_EQ(on.config.accel_match_weight, 0);
  EXPECT_NE(on.stats.mean, off.stats.mean);  // the mirror images are in one's statistics only
}

// recognizer train on the synthetic motions, then evaluate --recognizer: ACTOR's measures of each
// action's samples beside the real held-out clips', and a recognizer of other clips refused.
TEST_F(Commands, RecognizerTrainsAndJudgesEachActionsSamples) {
  const std::string rec = root_ + "/recognizer";
  // An action the model was not trained on comes first, so that the recognizer's labels and the
  // scored actions' indices differ.
  const Result t =
      run("recognizer train --hidden 8 --features 4 --frames 10 --steps 40 --validate-every 20 --batch 8 "
          "--stride 10 --actions sittingdown,walking,greeting --score-test --synthetic-dir " +
          synthetic() + " --out " + rec);
  ASSERT_EQ(t.status, 0) << t.output;
  for (const char* file :
       {"recognizer.safetensors", "recognizer.json", "confusion_validation.png", "confusion_test.png"})
    EXPECT_TRUE(fs::exists(rec + "/" + file)) << file;
  const nlohmann::json report = nlohmann::json::parse(io::read_file(rec + "/recognizer.json"));
  const double test_accuracy = report.at("test").at("accuracy").get<double>();
  EXPECT_GE(test_accuracy, 0.0);
  EXPECT_LE(test_accuracy, 1.0);
  EXPECT_NE(t.output.find(fmt::format("accuracy {:.3f}", test_accuracy)), std::string::npos) << t.output;

  const Result r = run("evaluate --json --samples 8 --nearest-stride 4 --repetitions 3 --recognizer " + rec +
                       "/recognizer.safetensors --checkpoint " + checkpoint() + " --synthetic-dir " + synthetic() +
                       " --out " + root_ + "/eval-recognized");
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("multimodality"), std::string::npos) << r.output;
  const nlohmann::json j = last_line_json(r.output).at("recognized");
  EXPECT_EQ(j.at("actions"), nlohmann::json({"walking", "greeting"}));
  EXPECT_EQ(j.at("samples_from"), "a Gaussian fitted to the action's codes");
  // Over every held-out clip (the recognizer's own test clips: stride 10 = T), its recall of each
  // action as recognizer train measured it.
  for (const char* action : {"walking", "greeting"})
    EXPECT_NEAR(j.at("real_held_out_recall").at(action).get<double>(),
                report.at("test").at("recall").at(action).get<double>(), 1e-12)
        << action;
  for (const char* set : {"real_held_out", "samples"})
    for (const char* measure : {"accuracy", "fid", "diversity", "multimodality"}) {
      const nlohmann::json& m = j.at(set).at(measure);
      EXPECT_GE(m.at("mean").get<double>(), 0.0) << set << " " << measure;
      EXPECT_GE(m.at("interval").get<double>(), 0.0) << set << " " << measure;
    }
  EXPECT_LE(j.at("samples").at("accuracy").at("mean").get<double>(), 1.0);
  EXPECT_TRUE(j.at("prior").at("accuracy").at("mean").is_null());  // no action asked of the prior
  EXPECT_GT(j.at("prior").at("fid").at("mean").get<double>(), 0.0);

  // A recognizer of 12-frame clips cannot judge the model's 10-frame ones: said before any work.
  ASSERT_EQ(run("recognizer train --hidden 4 --features 2 --frames 12 --steps 2 --validate-every 2 --batch 4 "
                "--actions walking,greeting --synthetic-dir " +
                synthetic() + " --out " + root_ + "/rec12")
                .status,
            0);
  // Without --score-test, the test subjects are not read out: settings are chosen on validation.
  EXPECT_FALSE(nlohmann::json::parse(io::read_file(root_ + "/rec12/recognizer.json")).contains("test"));
  EXPECT_FALSE(fs::exists(root_ + "/rec12/confusion_test.png"));
  const Result bad = run("evaluate --recognizer " + root_ + "/rec12/recognizer.safetensors --checkpoint " +
                         checkpoint() + " --synthetic-dir " + synthetic() + " --out " + root_ + "/eval-bad");
  EXPECT_NE(bad.status, 0);
  EXPECT_NE(bad.output.find("12 frames"), std::string::npos) << bad.output;
}

TEST_F(Commands, CtrlCSavesACheckpointThatResumes) {
  const std::string out = root_ + "/interrupted", log = root_ + "/interrupted.txt";
  const pid_t pid = start(std::string(MWAE_BINARY) + " " + train_args(out, 1000000, 1000000),
                          log);  // no rolling checkpoint: Ctrl-C's own
  ASSERT_GT(pid, 0);
  // Interrupt once training is under way (its first log row is written at step 2).
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  // The log holds its header from the start, so wait for a second line.
  auto has_a_row = [&] {
    const std::string text = fs::exists(out + "/train_log.csv") ? read_text(out + "/train_log.csv") : "";
    const std::size_t header_end = text.find('\n');
    return header_end != std::string::npos && header_end + 1 < text.size();
  };
  while (!has_a_row() && std::chrono::steady_clock::now() < deadline) usleep(20000);
  ASSERT_TRUE(has_a_row()) << read_text(log);
  kill(pid, SIGINT);
  int status = 0;
  ASSERT_EQ(waitpid(pid, &status, 0), pid);
  ASSERT_TRUE(WIFEXITED(status)) << read_text(log);
  EXPECT_EQ(WEXITSTATUS(status), 130) << read_text(log);
  EXPECT_NE(read_text(log).find("interrupted at step"), std::string::npos) << read_text(log);
  EXPECT_FALSE(fs::exists(out + "/final.safetensors"));
  // The saved run continues (a few steps further) from where it was stopped.
  // It saved the step it stopped at, not only the rolling checkpoint before it.
  const std::string text = read_text(log);
  const std::size_t at = text.find("interrupted at step ");
  ASSERT_NE(at, std::string::npos) << text;
  const long step = std::stol(nn::read_safetensors(out + "/last.safetensors").metadata().at("step"));
  EXPECT_EQ(step, std::stol(text.substr(at + std::string("interrupted at step ").size()))) << text;
  EXPECT_GE(step, 2);
  const Result r = run(train_args(out, int(step) + 2) + " --resume " + out + "/last.safetensors");
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_TRUE(fs::exists(out + "/final.safetensors"));
}

TEST_F(Commands, ANonFiniteLossStopsAndKeepsTheLastGoodCheckpoint) {
  // The suite's run (6 steps) resumed with an absurd learning rate: step 7 is computed on good weights
  // and saved, then its update makes step 8 overflow. The checkpoint of step 7 holds the weights that
  // failed; the last good one is step 6's.
  const std::string out = root_ + "/diverged";
  fs::create_directories(out);
  fs::copy_file(checkpoint(), out + "/last.safetensors");
  const Result r = run(train_args(out, 20, 1) + " --lr 1e30 --resume " + out + "/last.safetensors");
  EXPECT_EQ(r.status, 3) << r.output;
  EXPECT_NE(r.output.find("step 8: the loss is not finite"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("last good checkpoint is " + out + "/last.safetensors (step 6)"), std::string::npos)
      << r.output;
  EXPECT_FALSE(fs::exists(out + "/final.safetensors"));
  EXPECT_EQ(nn::read_safetensors(out + "/diverged.safetensors").metadata().at("step"), "7");
  EXPECT_EQ(run("sample --count 2 --checkpoint " + out + "/last.safetensors --out " + out + "/samples").status, 0);
  // Diverging at once leaves no good checkpoint, and says so.
  const Result at_once = run(train_args(root_ + "/diverged-at-once", 20, 1) + " --lr 1e30");
  EXPECT_EQ(at_once.status, 3) << at_once.output;
  EXPECT_NE(at_once.output.find("No good checkpoint"), std::string::npos) << at_once.output;
}

TEST_F(Commands, BenchReportsStepTimeMemoryAndCeiling) {
  const Result r = run("bench --json --hidden 8 --latent 4 --frames 6 --batch 4 --steps 3 --warmup 1 --gemm-size 64" +
                       data() + " --out " + root_ + "/bench");
  ASSERT_EQ(r.status, 0) << r.output;
  // --json prints the object as the last line (its opening brace is the first of that line)
  const std::size_t last_line = r.output.rfind('\n', r.output.size() - 2);
  const nlohmann::json j = nlohmann::json::parse(r.output.substr(last_line == std::string::npos ? 0 : last_line + 1));
  EXPECT_EQ(j.at("ms_per_step").size(), 3u);
  for (const char* key :
       {"ms_per_step_median", "peak_rss_mb", "gflops", "gemm_ceiling_gflops", "peak_gflops", "peak_gflops_one_thread"})
    EXPECT_GT(j.at(key).get<double>(), 0) << key;
  // every rate also as a fraction of the measured FMA peak, and which vectors the peak ran on
  EXPECT_DOUBLE_EQ(j.at("peak_fraction").get<double>(),
                   j.at("gflops").get<double>() / j.at("peak_gflops").get<double>());
  EXPECT_DOUBLE_EQ(j.at("gemm_peak_fraction").get<double>(),
                   j.at("gemm_ceiling_gflops").get<double>() / j.at("peak_gflops").get<double>());
  EXPECT_TRUE(j.at("peak_isa") == "avx512f" || j.at("peak_isa") == "avx2+fma" || j.at("peak_isa") == "generic")
      << j.at("peak_isa");
  EXPECT_LE(j.at("ms_per_step_min").get<double>(), j.at("ms_per_step_median").get<double>());
  for (const char* phase : {"forward", "backward", "update"})
    EXPECT_GT(j.at("phase_ms_median").at(phase).get<double>(), 0) << phase;
  EXPECT_TRUE(fs::exists(root_ + "/bench/bench.json"));
}

// The same commands on the real Human3.6M files (H36M_DIR), at a tiny size: train, then evaluate,
// sample, reconstruct and interpolate from its checkpoint.
TEST_F(Commands, EveryCommandRunsOnRealData) {
  const char* dir = std::getenv("H36M_DIR");
  if (!dir) GTEST_SKIP() << "H36M_DIR is not set";
  const std::string real = std::string(" --data ") + dir + "/dataset --actions walking", out = root_ + "/real";
  Result r = run("train --hidden 12 --latent 4 --frames 10 --batch 4 --steps 3 --log-every 3" + real + " --out " + out);
  ASSERT_EQ(r.status, 0) << r.output;
  // S1, S7-S9's 8 files and their mirror images; S6 validates
  EXPECT_NE(r.output.find("16 training sequences, 54 dims"), std::string::npos) << r.output;
  const std::string model = " --checkpoint " + out + "/final.safetensors";
  r = run("evaluate --json --samples 8 --nearest-stride 8" + model + real + " --out " + out + "/eval");
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("held-out clips of S5 (walking)"), std::string::npos) << r.output;
  r = run("sample --count 2" + model + " --out " + out + "/samples");
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_TRUE(fs::exists(out + "/samples/sample_01.bvh"));
  r = run("reconstruct --count 2" + model + real + " --out " + out + "/rec");
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_TRUE(fs::exists(out + "/rec/reconstructions.png"));
  r = run("interpolate --steps 3" + model + real + " --out " + out + "/int");
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_TRUE(fs::exists(out + "/int/interpolation.png"));
  // The manifold at work, at the smallest sizes: Martinez's 8 S5 walking windows, 4 clips to repair.
  const std::string fit = " --json --starts 1 --iterations 2";
  r = run("predict --observed 7" + fit + model + real + " --out " + out + "/predict");
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_EQ(last_line_json(r.output).at("per_action").at("walking").at("windows"), 8);
  for (const char* part : {" --joints legs", " --gap 3,4"}) {
    r = run(std::string("complete --count 4") + part + fit + model + real + " --out " + out + "/complete");
    ASSERT_EQ(r.status, 0) << part << ": " << r.output;
    EXPECT_EQ(last_line_json(r.output).at("clips"), 4) << part;
  }
  r = run("denoise --count 4 --sigmas 0.5" + fit + model + real + " --out " + out + "/denoise");
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_EQ(last_line_json(r.output).at("per_sigma").size(), 1u);
  r = run("analogy --a S1/walking_1:0 --b S1/walking_2:0 --c S5/walking_1:0" + model + real + " --out " + out +
          "/analogy");
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_TRUE(fs::exists(out + "/analogy/analogy.png"));
}

TEST_F(Commands, EveryCommandHasHelp) {
  for (const char* c :
       {"train", "sample", "reconstruct", "interpolate", "evaluate", "bench", "demo", "recognizer train"}) {
    const Result r = run(std::string(c) + " --help");
    EXPECT_EQ(r.status, 0) << c;
    EXPECT_NE(r.output.find("--out"), std::string::npos) << c << ": " << r.output;
  }
}

}  // namespace
