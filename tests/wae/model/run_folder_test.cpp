// A run's checkpoints (wae/model/run_folder.hpp): the rolling last and previous, the recovery from a
// failed step, the best validation a resumed run continues from, and patience, on a tiny trainer.

#include <gtest/gtest.h>

#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <limits>
#include <string>

#include "nn/checkpoint.hpp"
#include "wae/model/run_folder.hpp"
#include "wae/motion/synthetic.hpp"

namespace {

namespace fs = std::filesystem;

TEST(Patience, StopsAfterSoManyValidationsWithoutABetterOne) {
  wae::Patience p({std::numeric_limits<double>::infinity(), 0}, 2, 10);
  EXPECT_TRUE(p.improves(1.0, 10));
  EXPECT_FALSE(p.improves(1.5, 20));
  EXPECT_FALSE(p.improves(std::nan(""), 20));
  EXPECT_FALSE(p.exhausted(29));  // 19 steps since the best: fewer than 2 × 10
  EXPECT_TRUE(p.exhausted(30));
  EXPECT_TRUE(p.improves(0.5, 30));
  EXPECT_FALSE(p.exhausted(40));
  EXPECT_EQ(p.best().value, 0.5);
  EXPECT_EQ(p.best().step, 30);
  wae::Patience never({1, 0}, 0, 10);
  EXPECT_FALSE(never.exhausted(1000000));
  EXPECT_THROW(wae::Patience({1, 0}, -1, 10), std::invalid_argument);
}

class RunFolderTest : public testing::Test {
 protected:
  void SetUp() override {
    dir_ = (fs::temp_directory_path() / ("motion-wae-run-folder-" + std::to_string(::getpid()))).string();
    wae::SyntheticOptions s;
    s.subjects = {1};
    s.actions = {"walking"};
    s.sequences = 1;
    s.walking_seconds = 10;
    wae::write_synthetic_dataset(dir_ + "/data", s);
    wae::Split split;
    split.train = {1};
    split.validation = {};
    data_ = wae::load_motion_data(dir_ + "/data", split, {"walking"});
    config_.dims = data_.stats.dims(), config_.hidden = 4, config_.latent = 2, config_.frames = 8;
    options_.batch = 2;
  }
  void TearDown() override { fs::remove_all(dir_); }
  static long step_of(const std::string& path) { return nn::checkpoint_step(nn::read_safetensors(path)); }

  std::string dir_;
  wae::MotionData data_;
  wae::ModelConfig config_;
  wae::TrainOptions options_;
};

TEST_F(RunFolderTest, LastKeepsTheOneBeforeAndAFailedStepGoesBackToIt) {
  wae::Trainer trainer(config_, options_, data_);
  const wae::RunFolder folder(dir_ + "/run");
  fs::create_directories(dir_ + "/run");
  EXPECT_EQ(folder.recover(0), "No good checkpoint was written yet.");
  trainer.step();
  folder.save_last(trainer);
  EXPECT_FALSE(fs::exists(folder.previous()));
  trainer.step();
  folder.save_last(trainer);  // the weights of step 2, whose next step "fails"
  EXPECT_EQ(step_of(folder.last()), 2);
  EXPECT_EQ(step_of(folder.previous()), 1);
  const std::string kept = folder.recover(2);
  EXPECT_EQ(step_of(folder.last()), 1);
  EXPECT_EQ(step_of(folder.diverged()), 2);
  EXPECT_FALSE(fs::exists(folder.previous()));
  EXPECT_NE(kept.find("(step 1)"), std::string::npos) << kept;
  EXPECT_NE(kept.find(folder.diverged()), std::string::npos) << kept;
  // A failure after the last checkpoint's step leaves it: its weights gave finite losses.
  EXPECT_EQ(folder.recover(3).find("The last good checkpoint is"), 0u);
  EXPECT_EQ(step_of(folder.last()), 1);
  folder.save_final(trainer);
  EXPECT_EQ(step_of(folder.final_checkpoint()), 2);
}

TEST_F(RunFolderTest, AResumedRunContinuesFromTheBestBeforeIt) {
  wae::Trainer trainer(config_, options_, data_);
  const wae::RunFolder folder(dir_ + "/run");
  fs::create_directories(dir_ + "/run");
  EXPECT_TRUE(std::isinf(folder.resumed_best(5).value));
  for (int s = 0; s < 3; ++s) trainer.step();
  folder.save_best(trainer, 0.7);
  const wae::BestValidation b = folder.resumed_best(5);
  EXPECT_EQ(b.value, 0.7);
  EXPECT_EQ(b.step, 3);
  const wae::BestValidation future = folder.resumed_best(2);  // from beyond the step resumed
  EXPECT_TRUE(std::isinf(future.value));
  EXPECT_EQ(future.step, 2);
}

}  // namespace
