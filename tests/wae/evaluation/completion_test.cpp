// Completion's and denoising's protocol (wae/evaluation/completion.hpp): the masked error, the
// presets' joints, the hidden parts and their baselines against numbers written out, and the whole
// protocol on a small untrained model, where facts that hold for any model are checked.

#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <random>
#include <set>

#include "tests/wae/evaluation/untrained_model.hpp"
#include "wae/evaluation/completion.hpp"
#include "wae/motion/skeleton.hpp"

namespace {

TEST(Completion, MaskedJointErrorAveragesTheMarkedJointFrames) {
  wae::Frames y = wae::Frames::Zero(2, 6), x = wae::Frames::Zero(2, 6), where = wae::Frames::Zero(2, 6);
  y(0, 0) = 3, y(0, 1) = 4;  // joint 0 of frame 0 is 5 off
  y(1, 3) = 1;               // joint 1 of frame 1 is 1 off
  y(1, 0) = 100;             // unmarked: not counted
  where.block(0, 0, 1, 3).setOnes();
  where.block(1, 3, 1, 3).setOnes();
  EXPECT_DOUBLE_EQ(wae::masked_joint_error(y, x, where), 3.0);
  EXPECT_EQ(wae::masked_joint_error(y, x, wae::Frames::Zero(2, 6)), 0.0);
  EXPECT_THROW(wae::masked_joint_error(y, wae::Frames::Zero(2, 5), where), std::invalid_argument);
}

// Statistics that keep every joint's rotation: each of the skeleton's 32 joints is a group.
wae::Normalization all_joints() {
  wae::Normalization stats;
  for (int d = 0; d < wae::kFrameDims; ++d) stats.used.push_back(d);
  stats.mean = Eigen::RowVectorXd::Zero(wae::kFrameDims), stats.std = Eigen::RowVectorXd::Ones(wae::kFrameDims);
  return stats;
}

TEST(Completion, PresetsNameEachSidesLimbs) {
  const wae::Normalization stats = all_joints();
  const auto& skeleton = wae::h36m_skeleton();
  const auto names = [&](const std::vector<int>& groups) {
    std::set<std::string> out;
    for (int g : groups) out.insert(skeleton[size_t(g - 1)].name);  // group 0 is the root's position
    return out;
  };
  EXPECT_EQ(names(wae::joint_groups(stats, {"legs"})),
            (std::set<std::string>{"LeftUpLeg", "LeftLeg", "LeftFoot", "LeftToeBase", "LeftToeBase_Site", "RightUpLeg",
                                   "RightLeg", "RightFoot", "RightToeBase", "RightToeBase_Site"}));
  const std::set<std::string> arms = names(wae::joint_groups(stats, {"arms"}));
  EXPECT_EQ(arms.size(), 16u);
  EXPECT_TRUE(arms.count("L_Wrist_End_Site") && arms.count("RightShoulder") && !arms.count("Neck"));
  EXPECT_EQ(wae::joint_groups(stats, {"LeftLeg", "legs", "LeftLeg"}).size(), 10u);  // each once
  EXPECT_EQ(wae::joint_groups(stats, {"Head"}), std::vector<int>{15});
  try {
    wae::joint_groups(stats, {"LeftTail"});
    ADD_FAILURE() << "an unknown joint was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("'LeftTail'"), std::string::npos) << e.what();
  }
}

TEST(Completion, HiddenJointsAndGapsAndTheirBaselines) {
  const wae::Normalization stats = all_joints();
  const wae::Hidden legs = wae::hide_joints(stats, 4, {"legs"});
  EXPECT_FALSE(legs.gap());
  EXPECT_EQ(legs.missing.sum(), 4 * 30);
  EXPECT_EQ(legs.describe(), "30 of 99 dims");
  wae::Frames x(5, 3);
  x << 1, 2, 3,  //
      9, 9, 9,   //
      9, 9, 9,   //
      9, 9, 9,   //
      5, 6, 7;
  const wae::Hidden gap = wae::hide_gap(5, 3, 1, 3);
  EXPECT_EQ(gap.describe(), "frames 1..3 of 5");
  wae::Frames chord(5, 3);
  chord << 1, 2, 3,  //
      2, 3, 4,       //
      3, 4, 5,       //
      4, 5, 6,       //
      5, 6, 7;
  EXPECT_EQ(wae::baseline_fill(gap, x), chord);
  const wae::Hidden joint{wae::Frames::Ones(5, 3)};
  EXPECT_EQ(wae::baseline_fill(joint, x), wae::Frames::Zero(5, 3));  // the mean pose, 0
  EXPECT_THROW(wae::hide_gap(5, 3, 0, 2), std::invalid_argument);    // no frame seen before it
  EXPECT_THROW(wae::hide_gap(5, 3, 2, 3), std::invalid_argument);    // none after
  std::vector<std::string> everything;
  for (const auto& j : wae::h36m_skeleton()) everything.push_back(j.name);
  everything.push_back("legs");
  wae::Normalization no_root = stats;
  no_root.used.erase(no_root.used.begin(), no_root.used.begin() + 3);
  no_root.mean = no_root.mean.tail(96).eval(), no_root.std = no_root.std.tail(96).eval();
  EXPECT_THROW(wae::hide_joints(no_root, 4, everything), std::invalid_argument);  // nothing left to fit
}

// The whole protocol on an untrained model: the seen part is kept as it is, the gap's anchored
// reading is the chord plus the decoding's departure from its own chord, and without noise the
// noisy clips are the clean ones.
TEST(Completion, TheProtocolKeepsTheSeenPartAndScoresTheHiddenOne) {
  const long T = 8;
  const std::vector<wae::Sequence> train = wae_test::swinging_sequences(40);
  const wae::TrainedModel m = wae_test::untrained_model(train, T);
  std::vector<wae::Frames> truth;
  for (int k = 0; k < 3; ++k) truth.push_back(m.stats.normalize(train[0].frames.middleRows(5 * k, T)));
  wae::CompletionOptions o;
  o.starts = 2, o.fit.iterations = 3;
  const wae::Hidden gap = wae::hide_gap(T, m.config.dims, 2, 3);
  const wae::CompletionScores s = wae::complete_clips(m, truth, gap, o);
  ASSERT_EQ(s.repaired.size(), 3u);
  double chord = 0;
  for (size_t k = 0; k < 3; ++k) {
    for (long t : {0L, 1L, 5L, 6L, 7L}) EXPECT_EQ(s.repaired[k].row(t), truth[k].row(t)) << t;
    chord += wae::masked_joint_error(wae::baseline_fill(gap, truth[k]), truth[k], gap.missing) / 3;
  }
  EXPECT_DOUBLE_EQ(s.baseline, chord);
  EXPECT_GT(s.baseline, 0);
  EXPECT_NE(s.anchored, s.fit);
  EXPECT_GT(s.fit, 0);
  std::mt19937_64 noise(5);
  const wae::DenoisingScores clean = wae::denoise_clips(m, truth, 0, noise, o);
  EXPECT_EQ(clean.noisy, 0);
  EXPECT_EQ(clean.noisy_clips[1], truth[1]);
  const wae::DenoisingScores noisy = wae::denoise_clips(m, truth, 0.5, noise, o);
  EXPECT_NEAR(noisy.noisy, 0.5 * std::sqrt(2.0) * std::tgamma(2.0) / std::tgamma(1.5), 0.1);  // E‖N(0, σ²I₃)‖
  EXPECT_THROW(wae::denoise_clips(m, truth, -1, noise, o), std::invalid_argument);
}

}  // namespace
