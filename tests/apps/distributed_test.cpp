// Data-parallel training on the program itself, under mpirun with two ranks on this machine
// (docs/distributed.md): the run of 2 ranks is the run of 1, a checkpoint resumes with either, and
// Ctrl-C, a killed rank or one rank's error stop every rank, with a message, without hanging.
//
// The tolerance of "the same run": both runs draw the same clips, masks and prior samples and take
// the same steps; they differ only in the order of the float sums of the gradient over the batch
// (one product over the 8 clips against two over 4, then their sum) and of the reported means.
// Each such sum changes by a few float roundings (2⁻²⁴ ≈ 6·10⁻⁸ relative). Adam's update
// m̂ / (√v̂ + ε) is smooth in the gradient, so after 40 steps at lr 10⁻³ the weights stay within
// about 10⁻⁶ of each other (measured: below 3·10⁻⁷ relative to the largest weight). The checks allow
// 10⁻⁵ for the weights and the logged means (printed with 6 digits), and, for the MMD, an absolute
// 10⁻⁵: it is a difference of kernel sums near 1, so its rounding is absolute, not relative.
// A wrong split (a rank's MMD of its own codes only, or its own masks) differs at 10⁻² (checked
// once by breaking model.hpp's shard code).

#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "nn/io/folder_lock.hpp"
#include "nn/io/read_file.hpp"
#include "nn/safetensors.hpp"
#include "tests/apps/csv_log.hpp"
#include "tests/apps/shell.hpp"

namespace {

namespace fs = std::filesystem;
using namespace std::chrono_literals;

bool contains(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

// The options of mpirun's ranks: in the sanitizer pass, LeakSanitizer's leak check is off for the
// ranks of several processes, as OpenMPI keeps (and frees at no point) its own tables after
// MPI_Finalize; every other check stays on, and a run of one process (which never starts MPI)
// keeps the leak check, over the same training code.
std::string rank_options() {
  const char* asan = std::getenv("ASAN_OPTIONS");
  return asan ? std::string(" -x ASAN_OPTIONS=") + asan + ":detect_leaks=0" : std::string();
}

// mpirun with N ranks of motion-wae; --oversubscribe lets 2 ranks share fewer cores.
std::string mpirun(int ranks) {
  return std::string(MWAE_MPIEXEC) + " --oversubscribe" + rank_options() + " -np " + std::to_string(ranks) + " " +
         MWAE_BINARY;
}

// The weights of a checkpoint, by name: its tensors but the optimizer's (nn/checkpoint.hpp).
std::vector<std::pair<std::string, std::vector<double>>> weights(const std::string& path) {
  const nn::SafetensorsFile f = nn::read_safetensors(path);
  std::vector<std::pair<std::string, std::vector<double>>> w;
  for (const nn::TensorInfo& t : f.tensors())
    if (t.name.rfind("optimizer.", 0) != 0) w.emplace_back(t.name, f.values(t.name));
  return w;
}

// The largest difference between two checkpoints' weights, over the largest weight.
double weight_difference(const std::string& a, const std::string& b) {
  const auto wa = weights(a), wb = weights(b);
  EXPECT_EQ(wa.size(), wb.size());
  double worst = 0, largest = 0;
  for (std::size_t k = 0; k < wa.size() && k < wb.size(); ++k) {
    EXPECT_EQ(wa[k].first, wb[k].first);
    for (std::size_t i = 0; i < wa[k].second.size(); ++i) {
      worst = std::max(worst, std::abs(wa[k].second[i] - wb[k].second[i]));
      largest = std::max(largest, std::abs(wa[k].second[i]));
    }
  }
  return worst / largest;
}

// Every logged step of `b` is `a`'s step, to the tolerance above.
void expect_same_log(const std::string& a, const std::string& b) {
  const CsvLog la = read_csv_log(a), lb = read_csv_log(b);
  ASSERT_EQ(la.column("step"), lb.column("step"));
  for (const char* name : {"train_reconstruction", "val_reconstruction", "grad_norm", "lr"})
    for (std::size_t r = 0; r < la.rows(); ++r) {
      const double x = la.column(name)[r], y = lb.column(name)[r];
      EXPECT_LE(std::abs(x - y), 1e-5 * std::abs(x)) << name << " at step " << la.column("step")[r];
    }
  for (const char* name : {"train_mmd", "val_mmd"})
    for (std::size_t r = 0; r < la.rows(); ++r)
      EXPECT_NEAR(la.column(name)[r], lb.column(name)[r], 1e-5) << name << " at step " << la.column("step")[r];
}

// The pids of `parent`'s children (mpirun's ranks).
std::vector<pid_t> children(pid_t parent) {
  std::ifstream in("/proc/" + std::to_string(parent) + "/task/" + std::to_string(parent) + "/children");
  std::vector<pid_t> pids;
  for (pid_t p; in >> p;) pids.push_back(p);
  return pids;
}

bool alive(pid_t pid) {
  std::ifstream stat("/proc/" + std::to_string(pid) + "/stat");
  std::string line;
  if (!std::getline(stat, line)) return false;
  const std::size_t state = line.rfind(')') + 2;
  return state < line.size() && line[state] != 'Z';  // a zombie has ended
}

// Whether `pid` still runs 5 s from now: a process killed a moment ago may still be ending (a
// sanitized one unmaps its large shadow memory).
bool still_alive_after_5s(pid_t pid) {
  for (int k = 0; k < 100 && alive(pid); ++k) std::this_thread::sleep_for(50ms);
  return alive(pid);
}

// Waits for `pid` to end, at most `limit`; kills it (and the test fails) when it hangs.
int wait_for(pid_t pid, std::chrono::seconds limit, const std::string& log) {
  const auto deadline = std::chrono::steady_clock::now() + limit;
  int status = 0;
  while (waitpid(pid, &status, WNOHANG) == 0) {
    if (std::chrono::steady_clock::now() > deadline) {
      for (pid_t child : children(pid)) kill(child, SIGKILL);
      kill(pid, SIGKILL);
      waitpid(pid, &status, 0);
      ADD_FAILURE() << "the run hung: killed after " << limit.count() << " s\n" << io::read_file(log);
      return -1;
    }
    std::this_thread::sleep_for(50ms);
  }
  return status;
}

class Distributed : public testing::Test {
 protected:
  static void SetUpTestSuite() {
    // OpenMPI refuses to start as root (as CI runs) unless told that it is meant.
    setenv("OMPI_ALLOW_RUN_AS_ROOT", "1", 1);
    setenv("OMPI_ALLOW_RUN_AS_ROOT_CONFIRM", "1", 1);
  }
  void SetUp() override {
    root_ = (fs::temp_directory_path() / ("motion-wae-mpi-" + std::to_string(::getpid()))).string();
    fs::remove_all(root_);
    fs::create_directories(root_);
  }
  void TearDown() override { fs::remove_all(root_); }
  // A small model with every random draw of training on: dropout, speeds, input noise. Without
  // train's default position term: its forward kinematics in float rounds differently with the
  // ranks' order of sums, by 4e-5 of the gradient norm at step 25 of a resumed run (measured),
  // above the 1e-5 these comparisons allow for the rest of the loss. Nor the speed- and
  // acceleration-matching terms: the speed term's |·| and norms moved a resumed run's MMD by 1e-5
  // at step 30 (measured), and the acceleration term is the same on second differences; their parts
  // over ranks are checked in double in sharded_loss_test.cpp.
  static std::string train(const std::string& out, long steps, const std::string& more = "") {
    return " train --hidden 12 --latent 4 --frames 10 --batch 8 --position-weight 0 --speed-match 0 --accel-match 0 "
           "--dropout 0.1 --speed-min 0.8 --speed-max 1.2 "
           "--input-noise 0.05 --threads 1 --log-every 5 --checkpoint-every 10 --actions walking "
           "--synthetic-dir " MWAE_SYNTHETIC_DIR " --steps " +
           std::to_string(steps) + " --out " + out + " " + more + " 2>&1";
  }
  std::string root_;
};

TEST_F(Distributed, TwoRanksFollowOneStepForStep) {
  const ShellResult one = shell(mpirun(1) + train(root_ + "/one", 40));
  ASSERT_EQ(one.status, 0) << one.output;
  const ShellResult two = shell(mpirun(2) + train(root_ + "/two", 40));
  ASSERT_EQ(two.status, 0) << two.output;
  EXPECT_TRUE(contains(two.output, "2 processes, 4 clips each")) << two.output;
  expect_same_log(root_ + "/one/train_log.csv", root_ + "/two/train_log.csv");
  const double d = weight_difference(root_ + "/one/final.safetensors", root_ + "/two/final.safetensors");
  EXPECT_LT(d, 1e-5);
  std::cout << "after 40 steps, the weights of 1 and 2 ranks differ by " << d << " of the largest weight\n";
  // Rank 0 alone writes: one log line a step, and no file of another rank's.
  EXPECT_EQ(read_csv_log(root_ + "/two/train_log.csv").rows(), 8u);
}

// The samples' moment term, feature MMD and second-moment term compare the whole batch's features, which each rank
// gathers: 2 ranks still follow 1, to the tolerance of the rest of the log (measured: the logged
// moment term the same to its printed digits over the 40 steps; summed over the ranks, it doubles
// and fails at step 5). The MMD is an unbiased estimate and may be below 0: its tolerance is
// relative to the larger of |x| and 10⁻³ (the second-moment term's too).
// In either units: each batch's real clips' (gathered), or the training set's (each rank's own).
TEST_F(Distributed, TheSamplesTermsFollowOneRankStepForStep) {
  for (const std::string units : {"batch", "training"}) {
    SCOPED_TRACE("--sample-units " + units);
    const std::string terms = "--sample-moments 1 --sample-mmd 1 --sample-covariance 1 --sample-units " + units;
    const std::string dir = root_ + "/" + units;
    const ShellResult one = shell(mpirun(1) + train(dir + "/one", 40, terms));
    ASSERT_EQ(one.status, 0) << one.output;
    const ShellResult two = shell(mpirun(2) + train(dir + "/two", 40, terms));
    ASSERT_EQ(two.status, 0) << two.output;
    expect_same_log(dir + "/one/train_log.csv", dir + "/two/train_log.csv");
    // The terms themselves, logged as the whole batch's (not summed over the ranks, like their parts).
    const CsvLog a = read_csv_log(dir + "/one/train_log.csv"), b = read_csv_log(dir + "/two/train_log.csv");
    ASSERT_EQ(a.rows(), b.rows());
    for (const char* column : {"train_sample_moments", "train_sample_mmd", "train_sample_covariance"}) {
      double worst = 0;
      for (std::size_t r = 0; r < a.rows(); ++r) {
        const double x = a.column(column)[r], y = b.column(column)[r], scale = std::max(std::abs(x), 1e-3);
        EXPECT_NE(x, 0) << column << " at step " << a.column("step")[r];
        EXPECT_LE(std::abs(x - y), 1e-5 * scale) << column << " at step " << a.column("step")[r];
        worst = std::max(worst, std::abs(x - y) / scale);
      }
      std::cout << units << " units: " << column << " of 1 and 2 ranks differs by " << worst << " of itself at most\n";
    }
    EXPECT_LT(weight_difference(dir + "/one/final.safetensors", dir + "/two/final.safetensors"), 1e-5);
  }
}

TEST_F(Distributed, ACheckpointResumesWithAnyNumberOfRanks) {
  const ShellResult straight = shell(std::string(MWAE_BINARY) + train(root_ + "/straight", 40));
  ASSERT_EQ(straight.status, 0) << straight.output;
  // 2 ranks to step 20, then 1 to 40; and 1 rank to 20, then 2 to 40.
  const ShellResult a = shell(mpirun(2) + train(root_ + "/a", 20));
  ASSERT_EQ(a.status, 0) << a.output;
  const ShellResult a2 =
      shell(std::string(MWAE_BINARY) + train(root_ + "/a", 40, "--resume " + root_ + "/a/last.safetensors"));
  ASSERT_EQ(a2.status, 0) << a2.output;
  const ShellResult b = shell(std::string(MWAE_BINARY) + train(root_ + "/b", 20));
  ASSERT_EQ(b.status, 0) << b.output;
  const ShellResult b2 = shell(mpirun(2) + train(root_ + "/b", 40, "--resume " + root_ + "/b/last.safetensors"));
  ASSERT_EQ(b2.status, 0) << b2.output;
  for (const char* run : {"a", "b"}) {
    SCOPED_TRACE(run);
    expect_same_log(root_ + "/straight/train_log.csv", root_ + "/" + run + "/train_log.csv");
    EXPECT_LT(weight_difference(root_ + "/straight/final.safetensors", root_ + "/" + run + "/final.safetensors"), 1e-5);
  }
}

TEST_F(Distributed, CtrlCStopsEveryRankWithACheckpoint) {
  const std::string log = root_ + "/run.txt";
  const pid_t pid =
      start(mpirun(2) +
                " train --hidden 12 --latent 4 --frames 10 --batch 8 --threads 1 --steps 1000000 "
                "--checkpoint-every 1000 --actions walking --synthetic-dir " MWAE_SYNTHETIC_DIR " --out " +
                root_ + "/run",
            log);
  ASSERT_GT(pid, 0);
  // Training has begun when the log has its header (written after the data and the model).
  const auto deadline = std::chrono::steady_clock::now() + 60s;
  while (!fs::exists(root_ + "/run/train_log.csv") && std::chrono::steady_clock::now() < deadline)
    std::this_thread::sleep_for(50ms);
  std::this_thread::sleep_for(500ms);
  const std::vector<pid_t> ranks = children(pid);
  ASSERT_EQ(ranks.size(), 2u) << io::read_file(log);
  kill(pid, SIGINT);  // as a terminal's Ctrl-C reaches mpirun: it sends its ranks SIGTERM
  const int status = wait_for(pid, 30s, log);
  const std::string output = io::read_file(log);
  EXPECT_TRUE(contains(output, "(all 2 processes): saved")) << output;
  EXPECT_NO_THROW(nn::read_safetensors(root_ + "/run/last.safetensors")) << output;
  EXPECT_NE(status, 0);
  for (pid_t r : ranks) EXPECT_FALSE(still_alive_after_5s(r)) << "rank pid " << r << " outlived mpirun";
}

TEST_F(Distributed, AKilledRankStopsTheOthers) {
  const std::string log = root_ + "/run.txt";
  const pid_t pid = start(mpirun(2) +
                              " train --hidden 12 --latent 4 --frames 10 --batch 8 --threads 1 --steps 1000000 "
                              "--actions walking --synthetic-dir " MWAE_SYNTHETIC_DIR " --out " +
                              root_ + "/run",
                          log);
  ASSERT_GT(pid, 0);
  const auto deadline = std::chrono::steady_clock::now() + 60s;
  while (!fs::exists(root_ + "/run/train_log.csv") && std::chrono::steady_clock::now() < deadline)
    std::this_thread::sleep_for(50ms);
  const std::vector<pid_t> ranks = children(pid);
  ASSERT_EQ(ranks.size(), 2u) << io::read_file(log);
  kill(ranks[1], SIGKILL);  // a rank that dies: a node lost, the out-of-memory killer
  const int status = wait_for(pid, 30s, log);
  const std::string output = io::read_file(log);
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) != 0) << output;
  EXPECT_TRUE(contains(output, "exited on signal 9")) << output;  // mpirun names the rank and its end
  EXPECT_FALSE(still_alive_after_5s(ranks[0])) << output;
}

TEST_F(Distributed, OneRanksErrorStopsEveryRankWithItsMessage) {
  // The folder is locked by another writer: rank 0 alone sees it; rank 1 would wait for it forever.
  fs::create_directories(root_ + "/locked");
  const io::FolderLock lock(root_ + "/locked", "another train");
  const ShellResult r = shell(mpirun(2) + train(root_ + "/locked", 40));
  EXPECT_NE(r.status, 0);
  EXPECT_TRUE(contains(r.output, "error (rank 0 of 2): ")) << r.output;
  EXPECT_TRUE(contains(r.output, "another process writes into this folder")) << r.output;
}

TEST_F(Distributed, RanksThatDisagreeAreRefused) {
  // Two seeds in one run (mpirun's MPMD form): the ranks would train different models.
  const std::string args =
      " train --hidden 12 --latent 4 --frames 10 --batch 8 --steps 5 --actions walking "
      "--synthetic-dir " MWAE_SYNTHETIC_DIR " --out " +
      root_ + "/run";
  const ShellResult r = shell(std::string(MWAE_MPIEXEC) + " --oversubscribe" + rank_options() + " -np 1 " +
                              MWAE_BINARY + args + " --seed 1 : -np 1 " + MWAE_BINARY + args + " --seed 2 2>&1");
  EXPECT_NE(r.status, 0);
  EXPECT_TRUE(contains(r.output, "rank 1 of 2 holds other weights, data or options than rank 0")) << r.output;
}

TEST_F(Distributed, OtherCommandsRefuseSeveralProcesses) {
  const ShellResult r = shell(mpirun(2) + " sample --checkpoint " MWAE_BINARY " --out " + root_ + "/s 2>&1");
  EXPECT_NE(r.status, 0);
  EXPECT_TRUE(contains(r.output, "sample: only train and bench run as several processes")) << r.output;
}

}  // namespace
