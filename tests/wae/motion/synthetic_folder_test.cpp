// The synthetic dataset's folder: written once, written again when its marker's version is not
// the generator's, never marked done when a write failed, and written by one of several commands
// that start together.
#include "wae/motion/synthetic_folder.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "tests/expect_error.hpp"
#include "wae/motion/h36m.hpp"

namespace {

namespace fs = std::filesystem;

class SyntheticFolder : public ::testing::Test {
 protected:
  void SetUp() override {
    root_ = fs::temp_directory_path() / ("mwae_synthetic_folder_" + std::to_string(::getpid()) + "_" +
                                         ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(root_);
    dir_ = (root_ / "data").string();
  }
  void TearDown() override { fs::remove_all(root_); }
  static std::string text(const fs::path& p) {
    std::ifstream in(p);
    std::ostringstream s;
    s << in.rdbuf();
    return s.str();
  }
  // A generator that writes one file and counts its runs.
  std::function<void(const std::string&)> counting(std::atomic<int>& runs, const std::string& contents = "data") {
    return [&runs, contents](const std::string& dir) {
      ++runs;
      std::ofstream(fs::path(dir) / "file.txt") << contents;
    };
  }
  fs::path root_;
  std::string dir_;
};

TEST_F(SyntheticFolder, WritesOnceAndMarksItsVersion) {
  std::atomic<int> runs{0};
  EXPECT_EQ(wae::generated_folder(dir_, "v1", counting(runs)), dir_);
  EXPECT_EQ(runs, 1);
  EXPECT_EQ(text(fs::path(dir_) / "done"), "v1\n");
  EXPECT_EQ(text(fs::path(dir_) / "file.txt"), "data");
  wae::generated_folder(dir_, "v1", counting(runs));
  EXPECT_EQ(runs, 1);  // the marker matches: nothing written
}

TEST_F(SyntheticFolder, AStaleMarkerIsWrittenAgain) {
  // A folder from an older build: an empty marker (as the first versions wrote it) and a file the
  // new generator does not write.
  fs::create_directories(dir_);
  std::ofstream(fs::path(dir_) / "done").flush();
  std::ofstream(fs::path(dir_) / "old.txt") << "old";
  std::atomic<int> runs{0};
  wae::generated_folder(dir_, "v2", counting(runs, "new"));
  EXPECT_EQ(runs, 1);
  EXPECT_EQ(text(fs::path(dir_) / "done"), "v2\n");
  EXPECT_EQ(text(fs::path(dir_) / "file.txt"), "new");
  EXPECT_FALSE(fs::exists(fs::path(dir_) / "old.txt"));
  // Another version again.
  wae::generated_folder(dir_, "v3", counting(runs, "newer"));
  EXPECT_EQ(runs, 2);
  EXPECT_EQ(text(fs::path(dir_) / "file.txt"), "newer");
}

TEST_F(SyntheticFolder, AFailedWriteLeavesNoMarker) {
  std::atomic<int> runs{0};
  // The generator fails: its error comes out, and no marker claims the folder is complete.
  expect_error(
      [&] { wae::generated_folder(dir_, "v1", [](const std::string&) { throw std::runtime_error("disk full"); }); },
      {"disk full"});
  EXPECT_FALSE(fs::exists(fs::path(dir_) / "done"));
  // The marker itself cannot be written (a folder is in its place): an error naming it.
  const std::string marker = (fs::path(dir_) / "done").string();
  expect_error(
      [&] {
        wae::generated_folder(dir_, "v1", [&](const std::string& dir) {
          ++runs;
          fs::create_directories(fs::path(dir) / "done" / "in-the-way");
        });
      },
      {marker});
  EXPECT_FALSE(fs::is_regular_file(marker));
  // The next call writes the folder again.
  wae::generated_folder(dir_, "v1", counting(runs));
  EXPECT_EQ(runs, 2);
  EXPECT_EQ(text(marker), "v1\n");
}

TEST_F(SyntheticFolder, CommandsStartingTogetherWriteItOnce) {
  std::atomic<int> runs{0};
  auto slow = [&](const std::string& dir) {
    ++runs;
    std::this_thread::sleep_for(std::chrono::milliseconds(200));  // long enough for the others to arrive
    std::ofstream(fs::path(dir) / "file.txt") << "data";
  };
  std::vector<std::thread> commands;
  std::atomic<int> failures{0};
  for (int k = 0; k < 4; ++k)
    commands.emplace_back([&] {
      try {
        wae::generated_folder(dir_, "v1", slow);
        if (text(fs::path(dir_) / "file.txt") != "data") ++failures;  // each sees the complete folder
      } catch (const std::exception&) {
        ++failures;
      }
    });
  for (std::thread& t : commands) t.join();
  EXPECT_EQ(runs, 1);
  EXPECT_EQ(failures, 0);
  EXPECT_EQ(text(fs::path(dir_) / "done"), "v1\n");
}

TEST_F(SyntheticFolder, TheVersionFollowsTheGeneratorsOptionsAndMotions) {
  wae::SyntheticOptions o;
  const std::string v = wae::synthetic_version(o);
  EXPECT_EQ(wae::synthetic_version(o), v);  // deterministic
  EXPECT_NE(v.find("seed 1"), std::string::npos) << v;
  wae::SyntheticOptions other_seed = o;
  other_seed.seed = 2;  // other motions: the hash of the probe changes with them
  const std::string w = wae::synthetic_version(other_seed);
  EXPECT_NE(w.substr(w.find("motions")), v.substr(v.find("motions"))) << v << "\n" << w;
  wae::SyntheticOptions longer = o;
  longer.walking_seconds = 31;
  EXPECT_NE(wae::synthetic_version(longer), v);
}

TEST_F(SyntheticFolder, TheSyntheticDatasetIsReadable) {
  wae::SyntheticOptions o;
  o.subjects = {1};
  o.actions = {"walking"};
  o.sequences = 1;
  o.walking_seconds = 2.0;
  wae::synthetic_folder(dir_, o);
  EXPECT_EQ(text(fs::path(dir_) / "done"), wae::synthetic_version(o) + "\n");
  EXPECT_EQ(wae::load_h36m(dir_, {1}, {"walking"}).size(), 1u);
}

}  // namespace
