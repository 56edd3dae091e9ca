// Bad luck while training, tried on the program itself: killed at random moments (during a
// checkpoint's write among them), a file-size limit as a full disk, a read-only output folder, two
// runs into one folder, and checkpoints of another model or format given to the commands. Each
// must end in a clear error naming the file or option at fault, and lose nothing already saved.
//
// The kill trials: MWAE_KILL_TRIALS of them (5 here; the test apps_kill_trials_50, label long,
// runs 50; docs/reliability.md records its output). A kill in the middle of a checkpoint's write is
// also forced, at a chosen write, so that every run of the suite tries one.

#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include "nn/checkpoint.hpp"
#include "nn/io/read_file.hpp"
#include "nn/safetensors.hpp"
#include "tests/apps/csv_log.hpp"
#include "tests/apps/shell.hpp"
#include "wae/model/trained_model.hpp"

namespace {

namespace fs = std::filesystem;

ShellResult run(const std::string& args) { return shell(std::string(MWAE_BINARY) + " " + args + " 2>&1"); }

bool contains(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

// The names of the temporary files in `folder` (AtomicFile's, and the rolling checkpoint's link).
std::vector<std::string> temporary_files_in(const std::string& folder) {
  std::vector<std::string> found;
  if (!fs::is_directory(folder)) return found;
  for (const fs::directory_entry& e : fs::directory_iterator(folder))
    if (e.path().extension() == ".tmp") found.push_back(e.path().filename().string());
  return found;
}

class Faults : public testing::Test {
 protected:
  void SetUp() override {
    root_ = (fs::temp_directory_path() / ("motion-wae-faults-" + std::to_string(::getpid()))).string();
    fs::remove_all(root_);
    fs::create_directories(root_);
  }
  void TearDown() override { fs::remove_all(root_); }
  // A tiny model that writes a checkpoint and a log row at every step.
  static std::string train_args(const std::string& out, long steps) {
    return "train --hidden 12 --latent 4 --frames 10 --batch 4 --steps " + std::to_string(steps) +
           " --log-every 1 --checkpoint-every 1 --actions walking --synthetic-dir " MWAE_SYNTHETIC_DIR " --out " + out;
  }
  std::string root_;
};

TEST_F(Faults, KilledAtRandomMomentsItAlwaysLeavesACheckpointThatResumes) {
  const char* env = std::getenv("MWAE_KILL_TRIALS");
  const int trials = env ? std::atoi(env) : 5;
  ASSERT_GT(trials, 0);
  const std::string out = root_ + "/run", log = root_ + "/trial.txt";
  std::mt19937_64 rng(20261217);
  // The first moments of a run load the data and write nothing; then every step writes a log row
  // and a checkpoint (fsynced), which is most of a step's time. The kills fall between a quarter of
  // and four times the time a first run takes to its first checkpoint (measured here, as a
  // sanitized build is slower), so that most land in the writing and a few before it (a fresh run
  // leaves no checkpoint with a chance of 1/5, so 5 trials all without one: 1 in 3,000).
  std::chrono::milliseconds first_checkpoint{0};
  {
    const auto begin = std::chrono::steady_clock::now();
    const pid_t pid = start(std::string(MWAE_BINARY) + " " + train_args(root_ + "/timing", 1000000), log);
    ASSERT_GT(pid, 0);
    while (!fs::exists(root_ + "/timing/last.safetensors") &&
           std::chrono::steady_clock::now() - begin < std::chrono::minutes(1))
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    first_checkpoint = std::chrono::duration_cast<std::chrono::milliseconds>(std::chrono::steady_clock::now() - begin);
    kill(pid, SIGKILL);
    waitpid(pid, nullptr, 0);
    ASSERT_TRUE(fs::exists(root_ + "/timing/last.safetensors")) << "no checkpoint in a minute:\n" << io::read_file(log);
  }
  std::uniform_int_distribution<long> delay_ms(first_checkpoint.count() / 4, 4 * first_checkpoint.count());
  long last_step = 0;
  int with_checkpoint = 0, mid_write = 0;
  for (int trial = 0; trial < trials; ++trial) {
    std::string args = train_args(out, 1000000);
    const bool resuming = fs::exists(out + "/last.safetensors");
    if (resuming) args += " --resume " + out + "/last.safetensors";
    const std::vector<std::string> left_before = temporary_files_in(out);  // by an earlier trial, if any
    const pid_t pid = start(std::string(MWAE_BINARY) + " " + args, log);
    ASSERT_GT(pid, 0);
    const long ms = delay_ms(rng);
    std::this_thread::sleep_for(std::chrono::milliseconds(ms));
    kill(pid, SIGKILL);
    int status = 0;
    ASSERT_EQ(waitpid(pid, &status, 0), pid);
    // Killed, unless it failed on its own before: then its output says why.
    ASSERT_TRUE(WIFSIGNALED(status)) << "trial " << trial << " ended by itself:\n" << io::read_file(log);
    for (const std::string& name : temporary_files_in(out))  // one this trial left: killed mid-write
      if (std::find(left_before.begin(), left_before.end(), name) == left_before.end()) {
        ++mid_write;
        break;
      }
    if (!fs::exists(out + "/last.safetensors")) {
      EXPECT_FALSE(resuming) << "trial " << trial << ": a run resumed from last.safetensors and lost it";
      continue;
    }
    ++with_checkpoint;
    // The checkpoint loads in full (metadata, every tensor, the training state), and the run made
    // progress or stood still, never went back.
    const std::string last = out + "/last.safetensors";
    try {
      const wae::TrainedModel m = wae::load_trained_model(last);
      const nn::SafetensorsFile file = nn::read_safetensors(last);
      nn::checkpoint_rng(file);
      const long step = nn::checkpoint_step(file);
      EXPECT_GE(step, last_step) << "trial " << trial << " after " << ms << " ms";
      last_step = step;
    } catch (const std::exception& e) {
      FAIL() << "trial " << trial << " after " << ms << " ms: " << e.what();
    }
  }
  std::printf(
      "%d kill trials, each %ld to %ld ms after the start (a first checkpoint took %ld ms): %d left a "
      "checkpoint, %d of them killed while writing a file (it left a temporary file); the last checkpoint was "
      "of step %ld\n",
      trials, delay_ms.a(), delay_ms.b(), long(first_checkpoint.count()), with_checkpoint, mid_write, last_step);
  ASSERT_GT(with_checkpoint, 0) << "no trial lived long enough to write a checkpoint";
  // The run, resumed once more, finishes: the log holds each step once, in order, and the
  // temporary files of the killed writers are gone.
  const ShellResult r = run(train_args(out, last_step + 3) + " --resume " + out + "/last.safetensors");
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_TRUE(fs::exists(out + "/final.safetensors"));
  EXPECT_TRUE(temporary_files_in(out).empty());
  const CsvLog csv = read_csv_log(out + "/train_log.csv");
  const std::vector<double>& steps = csv.column("step");
  ASSERT_EQ(steps.size(), std::size_t(last_step + 3));
  for (std::size_t k = 0; k < steps.size(); ++k) EXPECT_EQ(steps[k], double(k + 1)) << "row " << k;
  if (trials >= 20) {
    EXPECT_GT(mid_write, 0) << "no kill landed during a write: the trials did not test one";
  }
}

// The same, forced: MWAE_KILL_DURING_WRITE (nn/io/atomic_file.hpp) kills the run in its third write
// of last.safetensors, half of it written. The second checkpoint stays whole under its name, and a
// resumed run removes the half-written file and finishes the log in order.
TEST_F(Faults, KilledWhileWritingACheckpointItResumesFromTheOneBefore) {
  const std::string out = root_ + "/run";
  const ShellResult killed = shell("MWAE_KILL_DURING_WRITE=last.safetensors:3 " + std::string(MWAE_BINARY) + " " +
                                   train_args(out, 100) + " 2>&1");
  // Killed: by the signal, or as the shell reports a child it killed (128 + 9).
  const bool by_sigkill = (WIFSIGNALED(killed.status) && WTERMSIG(killed.status) == SIGKILL) ||
                          (WIFEXITED(killed.status) && WEXITSTATUS(killed.status) == 128 + SIGKILL);
  ASSERT_TRUE(by_sigkill) << killed.status << "\n" << killed.output;
  const std::vector<std::string> left = temporary_files_in(out);
  ASSERT_EQ(left.size(), 1u);
  EXPECT_EQ(left[0].rfind("last.safetensors.", 0), 0u) << left[0];
  EXPECT_EQ(nn::checkpoint_step(nn::read_safetensors(out + "/last.safetensors")), 2);
  // previous became a second name of the last one before its replacement began.
  EXPECT_TRUE(fs::equivalent(out + "/previous.safetensors", out + "/last.safetensors"));
  EXPECT_NO_THROW(wae::load_trained_model(out + "/last.safetensors"));

  const ShellResult r = run(train_args(out, 5) + " --resume " + out + "/last.safetensors");
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_TRUE(contains(r.output, "removed")) << r.output;
  EXPECT_TRUE(temporary_files_in(out).empty());
  const CsvLog csv = read_csv_log(out + "/train_log.csv");
  const std::vector<double>& steps = csv.column("step");
  ASSERT_EQ(steps.size(), 5u);
  for (std::size_t k = 0; k < steps.size(); ++k) EXPECT_EQ(steps[k], double(k + 1)) << "row " << k;
}

TEST_F(Faults, ASecondRunIntoTheSameFolderIsRefused) {
  const std::string out = root_ + "/run", log = root_ + "/first.txt";
  const pid_t pid = start(std::string(MWAE_BINARY) + " " + train_args(out, 1000000), log);
  ASSERT_GT(pid, 0);
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  while (!fs::exists(out + "/last.safetensors") && std::chrono::steady_clock::now() < deadline)
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  const ShellResult second = run(train_args(out, 5));
  kill(pid, SIGINT);
  int status = 0;
  ASSERT_EQ(waitpid(pid, &status, 0), pid);
  EXPECT_NE(second.status, 0) << second.output;
  EXPECT_TRUE(contains(second.output, out + ": another process writes into this folder (motion-wae train, pid " +
                                          std::to_string(pid) + ")"))
      << second.output;
  EXPECT_FALSE(contains(second.output, "training on")) << second.output;
  // The first run was not disturbed: Ctrl-C saved its step as usual. And the folder is free again.
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 130) << io::read_file(log);
  const ShellResult third = run(train_args(out, 2));
  EXPECT_EQ(third.status, 0) << third.output;
}

TEST_F(Faults, AReadOnlyOutputFolderIsRefusedBeforeTraining) {
  const std::string out = root_ + "/read-only";
  fs::create_directories(out);
  fs::permissions(out, fs::perms::owner_read | fs::perms::owner_exec | fs::perms::group_read | fs::perms::group_exec |
                           fs::perms::others_read | fs::perms::others_exec);
  // Permissions do not stop root: as root the program runs as the user nobody, from a copy that
  // nobody can reach (the build's folder may not be), without the leak check, whose suppressions
  // file it might not read (it stops before it loads anything, at the folder's lock).
  std::string program = MWAE_BINARY;
  if (::geteuid() == 0) {
    program = root_ + "/motion-wae";
    fs::copy_file(MWAE_BINARY, program);
    fs::permissions(root_, fs::perms::owner_all | fs::perms::group_read | fs::perms::group_exec |
                               fs::perms::others_read | fs::perms::others_exec);
    program = "ASAN_OPTIONS=detect_leaks=0 setpriv --reuid=65534 --regid=65534 --clear-groups " + program;
  }
  // The folder exists: its lock is the first write. A folder inside it cannot be made.
  const std::map<std::string, std::string> expected = {
      {out, out + ": cannot write into this folder (" + out + "/.lock: "},
      {out + "/inside", "--out " + out + "/inside: cannot create the folder: "}};
  for (const auto& [folder, message] : expected) {
    const ShellResult r = shell(program + " " + train_args(folder, 5) + " 2>&1");
    EXPECT_NE(r.status, 0) << r.output;
    EXPECT_TRUE(contains(r.output, "error: " + message + "Permission denied")) << r.output;
    EXPECT_FALSE(contains(r.output, "training on")) << r.output;
  }
}

TEST_F(Faults, AFullDiskNamesTheFileAndTheCheckpointSurvives) {
  // A file-size limit below a checkpoint's size: the first checkpoint of a resumed run cannot be
  // written, as on a full disk (the write fails; EFBIG here, ENOSPC there). Without validation
  // subjects no best.safetensors is written, so the failing write is last.safetensors'.
  const std::string out = root_ + "/run", args = train_args(out, 10) + " --validation-subjects ''";
  ASSERT_EQ(run(train_args(out, 3)).status, 0);
  const std::string last = out + "/last.safetensors";
  const std::string before = io::read_file(last);
  // bash's ulimit -f counts KiB (dash's, /bin/sh's, counts 512-byte blocks)
  const ShellResult r = shell("bash -c \"ulimit -f " + std::to_string(before.size() / 1024 / 2) + " && exec " +
                              MWAE_BINARY + " " + args + " --resume " + last + "\" 2>&1");
  EXPECT_NE(r.status, 0) << r.output;
  EXPECT_TRUE(contains(r.output, "error: " + last + ": cannot write " + last + ".")) << r.output;
  EXPECT_TRUE(contains(r.output, ".tmp: File too large; the file was left unchanged")) << r.output;
  EXPECT_EQ(io::read_file(last), before);  // byte for byte
  EXPECT_TRUE(temporary_files_in(out).empty());
}

TEST_F(Faults, ACheckpointOfAnotherModelOrFormatIsNamedWithWhatDiffers) {
  const std::string out = root_ + "/run";
  ASSERT_EQ(run(train_args(out, 2)).status, 0);
  const std::string last = out + "/last.safetensors";
  // Another model size given to --resume: the differing option, both values.
  ShellResult r =
      run(train_args(root_ + "/other", 4).replace(6, 11, "--hidden 16") + " --no-residual --resume " + last);
  EXPECT_NE(r.status, 0) << r.output;
  EXPECT_TRUE(contains(
      r.output,
      last + ": it holds another model: --hidden 12 (this run: --hidden 16), --residual (this run: --no-residual)"))
      << r.output;

  // A file whose metadata says another size than its tensors: named before a model of the
  // metadata's size is allocated (a header must not make the program allocate what it asks).
  const nn::SafetensorsFile file = nn::read_safetensors(last);
  std::map<std::string, std::string> metadata = file.metadata();
  const std::string config = metadata.at("config");
  metadata["config"] = std::string(config).replace(config.find("\"hidden\":12"), 11, "\"hidden\":16");
  std::vector<std::vector<double>> values;
  std::vector<nn::TensorView> views;
  for (const nn::TensorInfo& t : file.tensors()) values.push_back(file.values(t.name));
  for (std::size_t k = 0; k < values.size(); ++k)
    views.emplace_back(file.tensors()[k].name, file.tensors()[k].shape, values[k].data());
  const std::string edited = root_ + "/edited.safetensors";
  nn::write_safetensors(edited, views, metadata);
  const std::string data = " --actions walking --synthetic-dir " MWAE_SYNTHETIC_DIR;
  for (const std::string& command : {std::string("sample --count 1"), "evaluate" + data}) {
    r = run(command + " --checkpoint " + edited + " --out " + root_ + "/o");
    EXPECT_NE(r.status, 0) << r.output;
    EXPECT_TRUE(contains(r.output, edited +
                                       ": its tensors do not fit its configuration (hidden 16, latent 4, dims 54): "
                                       "'encoder.weight_ih_l0' is [36, 54], the configuration needs [48, 54]"))
        << command << "\n"
        << r.output;
  }

  // safetensors of another program (no metadata), and a file of another format.
  views.erase(views.begin() + 2, views.end());
  const std::string foreign = root_ + "/foreign.safetensors", bvh = root_ + "/walk.bvh";
  nn::write_safetensors(foreign, views);
  std::ofstream(bvh) << "HIERARCHY\nROOT Hips\n{\n";
  for (const std::string& checkpoint : {foreign, bvh}) {
    for (const std::string& command : {"sample --count 1 --checkpoint " + checkpoint + " --out " + root_ + "/o",
                                       "evaluate --checkpoint " + checkpoint + data,
                                       train_args(root_ + "/resumed", 4) + " --resume " + checkpoint}) {
      r = run(command);
      EXPECT_NE(r.status, 0) << r.output;
      EXPECT_TRUE(contains(r.output, "error: " + checkpoint + ": ")) << command << "\n" << r.output;
      EXPECT_FALSE(contains(r.output, checkpoint + ": " + checkpoint)) << r.output;  // named once
    }
  }
  EXPECT_TRUE(
      contains(run("sample --checkpoint " + foreign).output, "not a motion-wae model: its metadata has no 'config'"));
}

}  // namespace
