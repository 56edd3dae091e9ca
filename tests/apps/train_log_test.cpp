// The training log: rows appended to one open file, and a resume that keeps the rows up to the
// resumed step, so the log holds each step once, in order.
#include "apps/train_log.hpp"

#include <gtest/gtest.h>
#include <sys/resource.h>
#include <unistd.h>

#include <csignal>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "tests/expect_error.hpp"
#include "tests/temporary_files.hpp"

namespace {

namespace fs = std::filesystem;

const std::string kHeader = "step,loss";

class TrainLogTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("mwae_train_log_" + std::to_string(::getpid()) + "_" +
                                        ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    path_ = (dir_ / "train_log.csv").string();
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string text() const {
    std::ifstream in(path_, std::ios::binary);
    std::ostringstream s;
    s << in.rdbuf();
    return s.str();
  }
  void write(const std::string& contents) const { std::ofstream(path_, std::ios::binary) << contents; }
  fs::path dir_;
  std::string path_;
};

TEST_F(TrainLogTest, ANewLogHasItsHeaderAndEachRowAtOnce) {
  write("old,contents\n1,9\n");
  app::TrainLog log(path_, kHeader, std::nullopt);
  EXPECT_EQ(text(), "step,loss\n");
  log.append("1,0.5");
  EXPECT_EQ(text(), "step,loss\n1,0.5\n");  // on file before the next row, not at the end of the run
  log.append("2,0.25");
  EXPECT_EQ(text(), "step,loss\n1,0.5\n2,0.25\n");
}

TEST_F(TrainLogTest, AResumeHoldsEachStepOnceInOrder) {
  {
    app::TrainLog log(path_, kHeader, std::nullopt);
    for (int s = 1; s <= 6; ++s) log.append(std::to_string(s) + ",0." + std::to_string(s));
  }
  // The run stopped at step 6, its last checkpoint at step 4: steps 5 and 6 are done again.
  {
    app::TrainLog log(path_, kHeader, 4);
    EXPECT_EQ(text(), "step,loss\n1,0.1\n2,0.2\n3,0.3\n4,0.4\n");
    for (int s = 5; s <= 8; ++s) log.append(std::to_string(s) + ",1." + std::to_string(s));
  }
  EXPECT_EQ(text(), "step,loss\n1,0.1\n2,0.2\n3,0.3\n4,0.4\n5,1.5\n6,1.6\n7,1.7\n8,1.8\n");
  EXPECT_TRUE(temporary_files(path_).empty());
  // Resumed at its end, the log continues as it is.
  {
    app::TrainLog log(path_, kHeader, 8);
    log.append("9,1.9");
  }
  EXPECT_EQ(text(), "step,loss\n1,0.1\n2,0.2\n3,0.3\n4,0.4\n5,1.5\n6,1.6\n7,1.7\n8,1.8\n9,1.9\n");
}

TEST_F(TrainLogTest, AResumeDropsARowACrashCutShort) {
  write("step,loss\n1,0.1\n2,0.2\n3,0.");
  app::TrainLog log(path_, kHeader, 10);
  log.append("3,0.3");
  EXPECT_EQ(text(), "step,loss\n1,0.1\n2,0.2\n3,0.3\n");
}

TEST_F(TrainLogTest, AResumeWithoutALogStartsOne) {
  app::TrainLog log(path_, kHeader, 5);
  log.append("6,0.6");
  EXPECT_EQ(text(), "step,loss\n6,0.6\n");
}

TEST_F(TrainLogTest, AResumeHandsBackTheKeptRowsValuesWithEmptyCellsAsGaps) {
  write("step,loss,val\n2,0.5,0.75\n4,0.25,\n6,0.125,0.5\n");
  const app::TrainLog resumed(path_, "step,loss,val", 4);
  EXPECT_EQ(resumed.kept_column("step"), (std::vector<double>{2, 4}));  // step 6 is done again
  EXPECT_EQ(resumed.kept_column("loss"), (std::vector<double>{0.5, 0.25}));
  const std::vector<double> val = resumed.kept_column("val");
  ASSERT_EQ(val.size(), 2u);
  EXPECT_EQ(val[0], 0.75);
  EXPECT_TRUE(std::isnan(val[1]));
  expect_error([&] { resumed.kept_column("mmd"); }, {path_, "'mmd'", "step,loss,val"});
  const app::TrainLog fresh(path_, "step,loss,val", std::nullopt);
  EXPECT_TRUE(fresh.kept_column("loss").empty());
}

TEST_F(TrainLogTest, AKeptRowThatIsNotNumbersIsRefusedNamingLineAndColumn) {
  write("step,loss\n1,0.1\n2,abc\n3,x\n");
  expect_error([&] { app::TrainLog log(path_, kHeader, 2); }, {path_ + ":3", "column 2 ('loss')", "'abc'"});
  write("step,loss\n1,0.1,7\n");
  expect_error([&] { app::TrainLog log(path_, kHeader, 2); }, {path_ + ":2", "3 cells", "2 columns"});
  // A row after the resumed step is dropped unread, past its step.
  write("step,loss\n1,0.1\n2,abc\n");
  const app::TrainLog log(path_, kHeader, 1);
  EXPECT_EQ(log.kept_column("loss"), (std::vector<double>{0.1}));
}

TEST_F(TrainLogTest, AnAppendThatCannotBeWrittenNamesTheFile) {
  // A file-size limit a few bytes past the header, as a full disk: the write fails (SIGXFSZ
  // ignored, as motion-wae's main does): the row that does not fit is an error naming the log.
  app::TrainLog log(path_, kHeader, std::nullopt);
  struct FileSizeLimit {  // set for this scope
    explicit FileSizeLimit(rlim_t bytes) {
      getrlimit(RLIMIT_FSIZE, &before);
      handler = std::signal(SIGXFSZ, SIG_IGN);
      const rlimit limit{bytes, before.rlim_max};
      ok = setrlimit(RLIMIT_FSIZE, &limit) == 0;
    }
    ~FileSizeLimit() {
      setrlimit(RLIMIT_FSIZE, &before);
      std::signal(SIGXFSZ, handler);
    }
    rlimit before{};
    void (*handler)(int) = nullptr;
    bool ok = false;
  };
  {
    const FileSizeLimit limit(kHeader.size() + 1 + 4);
    ASSERT_TRUE(limit.ok);
    log.append("1,2");  // 4 bytes: fits
    expect_error([&] { log.append("2,0.25"); }, {path_ + ": cannot append to the training log", "File too large"});
  }
  // A resume of it keeps the rows that were written.
  const app::TrainLog resumed(path_, kHeader, 2);
  EXPECT_EQ(resumed.kept_column("step"), (std::vector<double>{1}));
}

TEST_F(TrainLogTest, AForeignLogIsRefusedNamingTheFileAndLine) {
  write("step,loss\n1,0.1\nx,0.2\n");
  expect_error([&] { app::TrainLog log(path_, kHeader, 3); }, {path_ + ":3", "'x'"});
  write("step,loss\n1,0.1\n2,0.2\n2,0.3\n");  // a step twice (found by fuzzing)
  expect_error([&] { app::TrainLog log(path_, kHeader, 3); }, {path_ + ":4", "step 2 follows step 2", "out of order"});
  write("step,loss\n1e300,0.1\n");
  expect_error([&] { app::TrainLog log(path_, kHeader, 3); }, {path_ + ":2", "'1e300'"});
  write("time,loss\n1,0.1\n");
  expect_error([&] { app::TrainLog log(path_, kHeader, 3); }, {path_ + ":1", "header"});
  EXPECT_EQ(text(), "time,loss\n1,0.1\n");  // left as it was
  expect_error([&] { app::TrainLog log((dir_ / "no" / "log.csv").string(), kHeader, std::nullopt); },
               {(dir_ / "no" / "log.csv").string()});
}

}  // namespace
