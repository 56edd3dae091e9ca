// The synthetic motions: the H3.6M text format and folder layout, the same 54 used dims as the
// captured files, the reader and Martinez et al.'s statistics taking them unchanged, and
// plausibility measured by forward kinematics (feet on the floor and not sliding, knee and elbow
// ranges, speed, posture), for every action over several seeds.

#include "wae/motion/synthetic.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

#include "tests/temporary_files.hpp"
#include "wae/motion/h36m.hpp"
#include "wae/motion/normalization.hpp"
#include "wae/motion/pi.hpp"

namespace {

using wae::Frames;
using wae::kFrameDims;
using wae::Pose;

using wae::kPi;

// The 54 dims that vary in the captured files (docs/data.md §2).
std::vector<int> real_used_dims() {
  std::vector<int> dims;
  for (auto [a, b] : {std::pair{0, 9}, {12, 15}, {21, 24}, {27, 30}, {36, 47}, {51, 57}, {60, 62}, {75, 81}, {84, 86}})
    for (int d = a; d <= b; ++d) dims.push_back(d);
  return dims;
}

// Dims whose population std over `frames` is at least 1e-4 (Martinez et al.'s threshold).
std::vector<int> varying_dims(const Frames& frames) {
  std::vector<int> dims;
  for (int d = 0; d < frames.cols(); ++d) {
    const double mean = frames.col(d).mean();
    const double std = std::sqrt((frames.col(d).array() - mean).square().mean());
    if (std >= wae::kMinStd) dims.push_back(d);
  }
  return dims;
}

Frames stack(const std::vector<Frames>& parts) {
  Eigen::Index rows = 0;
  for (const Frames& p : parts) rows += p.rows();
  Frames all(rows, kFrameDims);
  Eigen::Index at = 0;
  for (const Frames& p : parts) {
    all.middleRows(at, p.rows()) = p;
    at += p.rows();
  }
  return all;
}

std::string temp_dir(const std::string& name) {
  const auto dir =
      std::filesystem::temp_directory_path() / ("mwae_synthetic_test_" + std::to_string(::getpid())) / name;
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir.string();
}

// Angle in degrees between the segments a→b and b→c (0 when straight).
double flexion(const Pose& p, int a, int b, int c) {
  const Eigen::RowVector3d u = (p.row(b) - p.row(a)).normalized(), v = (p.row(c) - p.row(b)).normalized();
  return std::acos(std::clamp(u.dot(v), -1.0, 1.0)) * 180.0 / kPi;
}

constexpr int kFeet[] = {3, 4, 5, 8, 9, 10};

double lowest_foot(const Pose& p) {
  double y = p(kFeet[0], 1);
  for (int j : kFeet) y = std::min(y, p(j, 1));
  return y;
}

// What FK says about one sequence (root integrated, in mm).
struct Measures {
  double floor = 0;        // the lowest foot joint at frame 0
  double below_floor = 0;  // the deepest any foot joint goes below the floor
  double airborne = 0;     // the highest the lowest foot joint gets above the floor
  double slide = 0;        // the largest horizontal step of a foot joint resting on the floor
  double knee_min = 1e9, knee_max = 0, elbow_max = 0, elbow_min = 1e9;
  double head_over_hips = 1e9;              // the smallest height of the head's site over the hips
  double root_low = 1e9, root_high = -1e9;  // the root's height above the floor
  double speed = 0;                         // mean horizontal speed of the root, m/s
  double hand_over_head = -1e9;             // the largest height of a hand over the head
};

Measures measure(const Frames& frames) {
  const std::vector<Pose> P = wae::forward_kinematics_integrated(frames);
  Measures m;
  m.floor = lowest_foot(P[0]);
  double path = 0;
  for (std::size_t t = 0; t < P.size(); ++t) {
    const Pose& p = P[t];
    m.below_floor = std::max(m.below_floor, m.floor - lowest_foot(p));
    m.airborne = std::max(m.airborne, lowest_foot(p) - m.floor);
    if (t > 0)
      for (int j : kFeet)
        if (p(j, 1) - m.floor < 0.5 && P[t - 1](j, 1) - m.floor < 0.5)
          m.slide = std::max(m.slide, std::hypot(p(j, 0) - P[t - 1](j, 0), p(j, 2) - P[t - 1](j, 2)));
    for (auto [hip, knee, ankle] : {std::array{1, 2, 3}, std::array{6, 7, 8}}) {
      const double k = flexion(p, hip, knee, ankle);
      m.knee_min = std::min(m.knee_min, k);
      m.knee_max = std::max(m.knee_max, k);
    }
    for (auto [shoulder, elbow, wrist] : {std::array{17, 18, 19}, std::array{25, 26, 27}}) {
      const double e = flexion(p, shoulder, elbow, wrist);
      m.elbow_min = std::min(m.elbow_min, e);
      m.elbow_max = std::max(m.elbow_max, e);
    }
    m.head_over_hips = std::min(m.head_over_hips, p(15, 1) - p(0, 1));
    m.root_low = std::min(m.root_low, p(0, 1) - m.floor);
    m.root_high = std::max(m.root_high, p(0, 1) - m.floor);
    m.hand_over_head = std::max({m.hand_over_head, p(19, 1) - p(14, 1), p(27, 1) - p(14, 1)});
    if (t > 0) path += std::hypot(p(0, 0) - P[t - 1](0, 0), p(0, 2) - P[t - 1](0, 2));
  }
  m.speed = path / 1000.0 / ((P.size() - 1) / wae::kSyntheticHz);
  return m;
}

TEST(Synthetic, FramesHaveTheFilesShapeAndStart) {
  std::mt19937_64 rng(1);
  for (const std::string& action : wae::synthetic_actions()) {
    const Frames f = wae::synthesize(action, 3.0, rng);
    ASSERT_EQ(f.rows(), 150) << action;
    ASSERT_EQ(f.cols(), kFrameDims) << action;
    ASSERT_TRUE(f.allFinite()) << action;
    // The captured files start at the origin with the identity: their first 6 values are 0.
    EXPECT_LE(f.row(0).head<6>().cwiseAbs().maxCoeff(), 1e-9) << action;
  }
  EXPECT_THROW(wae::synthesize("waving", 3.0, rng), std::invalid_argument);
  EXPECT_THROW(wae::synthesize("walking", 0.05, rng), std::invalid_argument);
  try {
    wae::synthesize("dancing", 3.0, rng);
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("walking, greeting, sittingdown"), std::string::npos) << e.what();
  }
}

TEST(Synthetic, UsesExactlyTheCapturedFilesDims) {
  // Every dim that is 0.0 in the captured files is exactly 0.0 here, in every frame of every action.
  const std::vector<int> used = real_used_dims();
  ASSERT_EQ(used.size(), 54u);
  const std::set<int> used_set(used.begin(), used.end());
  std::vector<Frames> all;
  for (std::uint64_t seed = 1; seed <= 3; ++seed) {
    std::mt19937_64 rng(seed);
    for (const std::string& action : wae::synthetic_actions()) all.push_back(wae::synthesize(action, 6.0, rng));
  }
  const Frames frames = stack(all);
  for (int d = 0; d < kFrameDims; ++d)
    if (!used_set.count(d)) {
      EXPECT_EQ(frames.col(d).cwiseAbs().maxCoeff(), 0.0) << "dim " << d;
    }
  // And all 54 vary (std ≥ 1e-4), walking alone too: the same selection as on the real data.
  EXPECT_EQ(varying_dims(frames), used);
  EXPECT_EQ(varying_dims(all[0]), used) << "walking";
}

TEST(Synthetic, UsedDimsAreASubsetOfTheRealData) {
  const char* dir = std::getenv("H36M_DIR");
  if (dir == nullptr) GTEST_SKIP() << "H36M_DIR is not set";
  const auto real = wae::load_h36m(dir, {1}, {"walking"});
  const wae::Normalization stats = wae::Normalization::fit(real);
  std::mt19937_64 rng(8);
  const Frames synthetic = stack({wae::synthesize("walking", 6.0, rng), wae::synthesize("greeting", 6.0, rng),
                                  wae::synthesize("sittingdown", 6.0, rng)});
  const std::vector<int> mine = varying_dims(synthetic);
  EXPECT_TRUE(std::includes(stats.used.begin(), stats.used.end(), mine.begin(), mine.end()));
  EXPECT_EQ(mine, stats.used);
}

TEST(Synthetic, TextFormatRoundTripsThroughTheReader) {
  std::mt19937_64 rng(2);
  const Frames f = wae::synthesize("greeting", 2.0, rng);
  const std::string text = wae::format_expmap_text(f);
  // 99 values a line with 7 decimals, the zero dims as 0.0000000.
  std::istringstream lines(text);
  std::string line;
  int n = 0;
  while (std::getline(lines, line)) {
    std::istringstream values(line);
    std::string v;
    int count = 0;
    while (std::getline(values, v, ',')) {
      ASSERT_EQ(v.size() - v.find('.'), 8u) << v;
      if (count == 18) {
        EXPECT_EQ(v, "0.0000000");  // joint 5, an end site
      }
      ++count;
    }
    EXPECT_EQ(count, kFrameDims);
    ++n;
  }
  EXPECT_EQ(n, f.rows());
  EXPECT_EQ(text.back(), '\n');
  const Frames back = wae::parse_expmap_text(text, "synthetic");
  ASSERT_EQ(back.rows(), f.rows());
  EXPECT_LE((back - f).cwiseAbs().maxCoeff(), 0.5e-7 + 1e-12);
  EXPECT_THROW(wae::format_expmap_text(Frames::Zero(2, 54)), std::invalid_argument);
}

TEST(Synthetic, DatasetSurvivesTheLoaderAndTheStatistics) {
  const std::string dir = temp_dir("dataset");
  wae::SyntheticOptions o;
  o.seed = 5;
  o.subjects = {1, 5, 6};
  o.sequences = 2;
  o.walking_seconds = 6.0;
  o.other_seconds = 5.0;
  wae::write_synthetic_dataset(dir, o);
  EXPECT_TRUE(std::filesystem::exists(dir + "/S5/sittingdown_2.txt"));
  EXPECT_TRUE(temporary_files(dir + "/S5/sittingdown_2.txt").empty());
  const auto seqs = wae::load_h36m(dir, {1, 6}, {"walking", "greeting", "sittingdown"});
  ASSERT_EQ(seqs.size(), 12u);
  for (const wae::Sequence& s : seqs) {
    const Frames want = wae::synthetic_sequence(o, s.subject, s.action, s.index);
    ASSERT_EQ(s.frames.rows(), want.rows()) << wae::sequence_name(s);
    ASSERT_EQ(s.frames.rows(), s.action == "walking" ? 300 : 250);
    // Unchanged through the text: the only difference is the rounding to 7 decimals.
    EXPECT_LE((s.frames - want).cwiseAbs().maxCoeff(), 0.5e-7 + 1e-12) << wae::sequence_name(s);
  }
  // Martinez et al.'s statistics keep the same 54 dims as on the captured files.
  const wae::Normalization stats = wae::Normalization::fit(seqs);
  EXPECT_EQ(stats.used, real_used_dims());
  const auto pre = wae::preprocess(seqs, stats);
  ASSERT_EQ(pre.size(), seqs.size());
  EXPECT_EQ(pre[0].frames.rows(), 150);
  EXPECT_EQ(pre[0].frames.cols(), 54);
  for (const wae::Sequence& s : pre) EXPECT_TRUE(s.frames.allFinite());
  // Deterministic: the same options write the same bytes; another seed does not.
  const std::string again = temp_dir("again");
  wae::write_synthetic_dataset(again, o);
  auto bytes = [](const std::string& path) {
    std::ifstream f(path, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(f), {});
  };
  EXPECT_EQ(bytes(dir + "/S6/walking_1.txt"), bytes(again + "/S6/walking_1.txt"));
  wae::SyntheticOptions other = o;
  other.seed = 6;
  EXPECT_NE(wae::synthetic_sequence(other, 6, "walking", 1), wae::synthetic_sequence(o, 6, "walking", 1));
  // A subject's sequence does not depend on which other subjects are written.
  wae::SyntheticOptions fewer = o;
  fewer.subjects = {6};
  EXPECT_EQ(wae::synthetic_sequence(fewer, 6, "greeting", 2), wae::synthetic_sequence(o, 6, "greeting", 2));
  std::filesystem::remove_all(std::filesystem::path(dir).parent_path());
}

TEST(Synthetic, DatasetRejectsBadOptions) {
  const std::string dir = temp_dir("bad");
  wae::SyntheticOptions o;
  o.sequences = 0;
  EXPECT_THROW(wae::write_synthetic_dataset(dir, o), std::invalid_argument);
  o = {};
  o.actions = {"walking", "eating"};
  EXPECT_THROW(wae::write_synthetic_dataset(dir, o), std::invalid_argument);
  o = {};
  o.subjects = {};
  EXPECT_THROW(wae::write_synthetic_dataset(dir, o), std::invalid_argument);
  std::filesystem::remove_all(std::filesystem::path(dir).parent_path());
}

TEST(Synthetic, WalkingIsPlausible) {
  for (std::uint64_t seed = 1; seed <= 6; ++seed) {
    std::mt19937_64 rng(seed);
    const Frames f = wae::synthesize("walking", 10.0, rng);
    const Measures m = measure(f);
    SCOPED_TRACE("seed " + std::to_string(seed));
    // One foot always stands on the floor, none goes through it, a foot on the floor stays put.
    EXPECT_LE(m.below_floor, 0.5);
    EXPECT_LE(m.airborne, 0.5);
    EXPECT_LE(m.slide, 0.5);
    // Knees: nearly straight in stance, ~40-75° in swing, never hyperextended.
    EXPECT_LE(m.knee_min, 8.0);
    EXPECT_GE(m.knee_max, 40.0);
    EXPECT_LE(m.knee_max, 80.0);
    EXPECT_LE(m.elbow_max, 70.0);
    // Upright, at a walking speed, with the pelvis bobbing a few centimetres.
    EXPECT_GE(m.head_over_hips, 600.0);
    EXPECT_GE(m.speed, 0.6);
    EXPECT_LE(m.speed, 2.0);
    EXPECT_GE(m.root_high - m.root_low, 15.0);
    EXPECT_LE(m.root_high - m.root_low, 100.0);
    EXPECT_GE(m.root_low, 780.0);
    EXPECT_LT(m.hand_over_head, -300.0);
  }
}

TEST(Synthetic, GreetingIsPlausible) {
  for (std::uint64_t seed = 1; seed <= 6; ++seed) {
    std::mt19937_64 rng(seed);
    const Frames f = wae::synthesize("greeting", 8.0, rng);
    const Measures m = measure(f);
    SCOPED_TRACE("seed " + std::to_string(seed));
    // Standing: both feet flat on the floor throughout.
    EXPECT_LE(m.below_floor, 0.5);
    EXPECT_LE(m.airborne, 0.5);
    EXPECT_LE(m.slide, 0.5);
    EXPECT_LE(m.knee_max, 15.0);
    EXPECT_GE(m.head_over_hips, 600.0);
    EXPECT_LE(m.speed, 0.1);
    // A hand goes up above the head and the elbow swings it; the elbow stays within its range.
    EXPECT_GE(m.hand_over_head, 50.0);
    EXPECT_GE(m.elbow_max, 80.0);
    EXPECT_LE(m.elbow_max, 140.0);
  }
}

TEST(Synthetic, SittingDownIsPlausible) {
  for (std::uint64_t seed = 1; seed <= 6; ++seed) {
    std::mt19937_64 rng(seed);
    const Frames f = wae::synthesize("sittingdown", 12.0, rng);
    const Measures m = measure(f);
    SCOPED_TRACE("seed " + std::to_string(seed));
    EXPECT_LE(m.below_floor, 0.5);
    EXPECT_LE(m.airborne, 0.5);
    EXPECT_LE(m.slide, 0.5);
    // Down to a chair's height (the hips ~40-55 cm above the floor), knees ~90°, and up again.
    EXPECT_GE(m.knee_max, 80.0);
    EXPECT_LE(m.knee_max, 110.0);
    EXPECT_GE(m.root_low, 350.0);
    EXPECT_LE(m.root_low, 550.0);
    EXPECT_GE(m.root_high, 850.0);
    EXPECT_GE(m.head_over_hips, 300.0);
    const Measures start = measure(f.topRows(10));
    EXPECT_GE(start.root_low, 850.0);
  }
}

}  // namespace
