// BVH: Euler angles of every order, H3.6M frames → BVH → joint positions equal to our FK, a general
// reader on hand-made files with unusual layouts, and errors that name the line.

#include "wae/motion/bvh.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>
#include <regex>
#include <set>
#include <sstream>

#include "tests/temporary_files.hpp"
#include "wae/motion/h36m.hpp"
#include "wae/motion/pi.hpp"
#include "wae/motion/rotation.hpp"

namespace {

using wae::Frames;
using wae::kFrameDims;
using wae::kNumJoints;

using wae::kPi;
const char* kOrders[] = {"XYZ", "XZY", "YXZ", "YZX", "ZXY", "ZYX"};

// The standing height, ankle to the head's site in the rest pose (1,624 mm): the skeleton's size the
// tolerances are relative to.
double skeleton_size() {
  const wae::Pose rest = wae::forward_kinematics(Eigen::RowVectorXd::Zero(kFrameDims));
  return rest(15, 1) - rest(3, 1);
}

// T frames of plausible magnitudes: root increments of a few mm and small turns, joints up to ±2 rad.
Frames random_motion(int T, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Frames f(T, kFrameDims);
  for (int t = 0; t < T; ++t) {
    for (int d = 0; d < 3; ++d) f(t, d) = 20.0 * u(rng);
    for (int d = 3; d < 6; ++d) f(t, d) = 0.05 * u(rng);
    for (int d = 6; d < kFrameDims; ++d) f(t, d) = 2.0 * u(rng);
  }
  return f;
}

std::string temp_path(const std::string& name) {
  const auto dir = std::filesystem::temp_directory_path() / ("mwae_bvh_test_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  return (dir / name).string();
}

// Removes a file of temp_path, and its folder once empty.
void remove_temp(const std::string& path) {
  std::filesystem::remove(path);
  std::error_code ec;
  std::filesystem::remove(std::filesystem::path(path).parent_path(), ec);  // fails while not empty
}

// Writes, reads back and compares every joint at every frame with FK of the same root treatment.
void expect_round_trip(const Frames& frames, const wae::BvhWriteOptions& options, const std::string& what) {
  const std::string path = temp_path("round_trip.bvh");
  wae::write_bvh(path, frames, options);
  EXPECT_TRUE(temporary_files(path).empty()) << what;
  const wae::Bvh bvh = wae::read_bvh(path);
  ASSERT_EQ(bvh.nodes.size(), static_cast<std::size_t>(kNumJoints)) << what;
  ASSERT_EQ(bvh.channels(), 6 + 3 * 24) << what;
  ASSERT_EQ(bvh.motion.rows(), frames.rows()) << what;
  EXPECT_DOUBLE_EQ(bvh.frame_time, options.frame_time) << what;
  const std::vector<wae::Pose> fk = wae::forward_kinematics_sequence(
      options.integrate_root ? wae::integrate_root(frames, options.root_steps_per_frame) : frames);
  const std::vector<wae::JointPositions> got = wae::bvh_positions(bvh);
  const double tol = 1e-6 * skeleton_size();
  double worst = 0;
  for (Eigen::Index t = 0; t < frames.rows(); ++t)
    worst = std::max(worst, (got[t] / options.units_per_mm - fk[t]).cwiseAbs().maxCoeff());
  EXPECT_LE(worst, tol) << what << ": worst joint error " << worst << " mm";
  ::testing::Test::RecordProperty(what, std::to_string(worst));
  remove_temp(path);
}

// The error message of parsing `text`, or "" when it parses.
std::string parse_error(const std::string& text) {
  try {
    wae::parse_bvh(text, "snippet.bvh");
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "";
}

TEST(Bvh, EulerAnglesOfEveryOrder) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> full(-kPi, kPi), half(-kPi / 2, kPi / 2);
  for (const char* order : kOrders) {
    for (int n = 0; n < 200; ++n) {
      const Eigen::Vector3d a(full(rng), half(rng), full(rng));
      const Eigen::Matrix3d R = wae::euler_to_matrix(a, order);
      EXPECT_LE((wae::matrix_to_euler_order(R, order) - a).cwiseAbs().maxCoeff(), 1e-9) << order;
      // Any rotation comes back as itself.
      const Eigen::Vector3d r(full(rng), full(rng), full(rng));
      const Eigen::Matrix3d Q = wae::expmap_to_matrix(r.normalized() * std::abs(full(rng)));
      EXPECT_LE((wae::euler_to_matrix(wae::matrix_to_euler_order(Q, order), order) - Q).cwiseAbs().maxCoeff(), 1e-12)
          << order;
    }
    // Gimbal lock: the middle angle at ±90°, the outer pair's sum or difference is all that matters.
    for (double middle : {kPi / 2, -kPi / 2}) {
      const Eigen::Matrix3d R = wae::euler_to_matrix(Eigen::Vector3d(0.3, middle, -1.1), order);
      const Eigen::Vector3d e = wae::matrix_to_euler_order(R, order);
      EXPECT_EQ(e(0), 0.0) << order;
      EXPECT_LE((wae::euler_to_matrix(e, order) - R).cwiseAbs().maxCoeff(), 1e-12) << order;
    }
  }
  // The first angle is the outermost rotation: "ZXY" with only Z = 90° maps x to y.
  const Eigen::Vector3d x_to = wae::euler_to_matrix(Eigen::Vector3d(kPi / 2, 0, 0), "ZXY") * Eigen::Vector3d::UnitX();
  EXPECT_LE((x_to - Eigen::Vector3d::UnitY()).norm(), 1e-15);
  // Rz(a) · Rx(b) is not Rx(b) · Rz(a): the order is honoured.
  const Eigen::Matrix3d zx = wae::euler_to_matrix(Eigen::Vector3d(0.5, 0.7, 0), "ZXY");
  const Eigen::Matrix3d xz = wae::euler_to_matrix(Eigen::Vector3d(0.7, 0, 0.5), "XYZ");
  EXPECT_GT((zx - xz).cwiseAbs().maxCoeff(), 0.1);
  EXPECT_THROW(wae::euler_to_matrix(Eigen::Vector3d::Zero(), "XXY"), std::invalid_argument);
  EXPECT_THROW(wae::matrix_to_euler_order(Eigen::Matrix3d::Identity(), "XY"), std::invalid_argument);
}

TEST(Bvh, RandomMotionRoundTripsThroughAFile) {
  std::mt19937_64 rng(21);
  const Frames f = random_motion(40, rng);
  expect_round_trip(f, {}, "defaults");
  for (const char* order : kOrders) {
    wae::BvhWriteOptions o;
    o.rotation_order = order;
    o.root_rotation_order = order;
    o.integrate_root = false;
    expect_round_trip(f, o, order);
  }
  wae::BvhWriteOptions metres;
  metres.units_per_mm = 0.001;
  metres.root_steps_per_frame = 1;
  metres.frame_time = 0.02;
  expect_round_trip(f, metres, "metres at 50 Hz");
}

TEST(Bvh, RealSequenceRoundTripsThroughAFile) {
  const char* dir = std::getenv("H36M_DIR");
  if (dir == nullptr) GTEST_SKIP() << "H36M_DIR is not set";
  const Frames raw = wae::read_expmap_file(wae::h36m_dataset_dir(dir) + "/S5/walking_1.txt");
  // 25 Hz, as the model sees it: every other frame.
  Frames clip(raw.rows() / 2, kFrameDims);
  for (Eigen::Index t = 0; t < clip.rows(); ++t) clip.row(t) = raw.row(2 * t);
  expect_round_trip(clip, {}, "S5/walking_1 at 25 Hz, integrated root");
  wae::BvhWriteOptions on_the_spot;
  on_the_spot.integrate_root = false;
  expect_round_trip(clip.topRows(200), on_the_spot, "S5/walking_1, root as given");
}

TEST(Bvh, FileLayoutIsWhatImportersRead) {
  std::mt19937_64 rng(4);
  const Frames f = random_motion(5, rng);
  const std::string text = wae::h36m_to_bvh(f);
  std::istringstream in(text);
  std::string line;
  std::vector<std::string> lines;
  while (std::getline(in, line)) lines.push_back(line);
  ASSERT_GE(lines.size(), 10u);
  EXPECT_EQ(lines[0], "HIERARCHY");
  // Line by line, as three.js's BVHLoader reads: braces alone on their lines, OFFSET with exactly
  // three numbers, CHANNELS with its count, unique joint names, an End Site under every leaf.
  const std::regex decimal("-?[0-9]+\\.[0-9]+");
  std::set<std::string> names;
  std::size_t motion = 0;
  int end_sites = 0, joints = 0;
  for (std::size_t n = 0; n < lines.size() && motion == 0; ++n) {
    std::istringstream words(lines[n]);
    std::vector<std::string> w;
    for (std::string s; words >> s;) w.push_back(s);
    ASSERT_FALSE(w.empty()) << "blank line " << n + 1;
    if (w[0] == "ROOT" || w[0] == "JOINT") {
      ASSERT_EQ(w.size(), 2u) << lines[n];
      EXPECT_TRUE(names.insert(w[1]).second) << "duplicate name " << w[1];
      ++joints;
    } else if (w[0] == "End") {
      EXPECT_EQ(lines[n].substr(lines[n].find("End")), "End Site");
      ++end_sites;
    } else if (w[0] == "{" || w[0] == "}") {
      EXPECT_EQ(w.size(), 1u) << lines[n];
    } else if (w[0] == "OFFSET") {
      ASSERT_EQ(w.size(), 4u) << lines[n];
      for (int c = 1; c < 4; ++c) EXPECT_TRUE(std::regex_match(w[c], decimal)) << w[c];
    } else if (w[0] == "CHANNELS") {
      EXPECT_EQ(std::stoul(w[1]) + 2, w.size()) << lines[n];
    } else if (w[0] == "MOTION") {
      motion = n;
    } else if (n > 0) {
      ADD_FAILURE() << "unexpected line " << n + 1 << ": " << lines[n];
    }
  }
  EXPECT_EQ(joints, 25);
  EXPECT_EQ(end_sites, 7);
  ASSERT_GT(motion, 0u);
  EXPECT_EQ(lines[motion + 1], "Frames: 5");
  EXPECT_EQ(lines[motion + 2], "Frame Time: 0.040000");
  ASSERT_EQ(lines.size(), motion + 3 + 5);
  for (std::size_t n = motion + 3; n < lines.size(); ++n) {
    std::istringstream words(lines[n]);
    int count = 0;
    for (std::string s; words >> s; ++count) EXPECT_TRUE(std::regex_match(s, decimal)) << s;
    EXPECT_EQ(count, 78);
  }
  // The stated orders: the root's Y outermost, XYZ elsewhere.
  EXPECT_NE(text.find("CHANNELS 6 Xposition Yposition Zposition Yrotation Zrotation Xrotation\n"), std::string::npos);
  EXPECT_NE(text.find("CHANNELS 3 Xrotation Yrotation Zrotation\n"), std::string::npos);
  // The right hip's offset, as docs/data.md §4 and wae/motion/skeleton.cpp give it.
  EXPECT_NE(text.find("JOINT RightUpLeg\n  {\n    OFFSET -132.948591 0.000000 0.000000\n"), std::string::npos);
}

TEST(Bvh, WriterRejectsBadInputAndWritesAtomically) {
  std::mt19937_64 rng(9);
  Frames f = random_motion(3, rng);
  EXPECT_THROW(wae::h36m_to_bvh(Frames::Zero(3, 54)), std::invalid_argument);
  wae::BvhWriteOptions bad;
  bad.rotation_order = "XYX";
  EXPECT_THROW(wae::h36m_to_bvh(f, bad), std::invalid_argument);
  bad = {};
  bad.frame_time = 0;
  EXPECT_THROW(wae::h36m_to_bvh(f, bad), std::invalid_argument);
  Frames nan = f;
  nan(1, 40) = std::nan("");
  EXPECT_THROW(wae::h36m_to_bvh(nan), std::invalid_argument);
  // A directory that does not exist: an error naming the path, and nothing left behind.
  try {
    wae::write_bvh("/nonexistent-dir/x.bvh", f);
    ADD_FAILURE() << "no error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent-dir/x.bvh"), std::string::npos) << e.what();
  }
  // Overwriting keeps the old file whole until the new one is complete: the result is the new text.
  const std::string path = temp_path("atomic.bvh");
  wae::write_bvh(path, f);
  wae::write_bvh(path, f.topRows(2));
  EXPECT_EQ(wae::read_bvh(path).motion.rows(), 2);
  EXPECT_TRUE(temporary_files(path).empty());
  remove_temp(path);
}

// A hand-made file: CRLF line ends, tabs, a blank line, braces on the keyword's line, a name with
// a space, channels in an unusual order (positions between rotations), a joint without channels,
// two roots.
const char* kOddFile =
    "HIERARCHY\r\n"
    "ROOT\tpelvis {\r\n"
    "\tOFFSET 1 2 3\r\n"
    "\tCHANNELS 6 Zrotation Xposition Yrotation Yposition Xrotation Zposition\r\n"
    "\tJOINT left thigh\r\n"
    "\t{\r\n"
    "\t\tOFFSET 10 0 0\r\n"
    "\t\tCHANNELS 3 Yrotation Zrotation Xrotation\r\n"
    "\t\tJOINT shin { OFFSET 0 -20 0\r\n"
    "\t\t\tEnd Site { OFFSET 0 0 5 }\r\n"
    "\t\t}\r\n"
    "\t}\r\n"
    "\r\n"
    "}\r\n"
    "ROOT prop\r\n"
    "{\r\n"
    "  OFFSET 0 0 0\r\n"
    "  CHANNELS 1 Xposition\r\n"
    "}\r\n"
    "MOTION\r\n"
    "Frames:\t2\r\n"
    "Frame Time: 0.0333333\r\n"
    "0 0 0 0 0 0  0 0 0  0\r\n"
    "90 100 0 200 0 300  90 0 0  +7.5\r\n";

TEST(Bvh, ReaderParsesUnusualLayouts) {
  const wae::Bvh bvh = wae::parse_bvh(kOddFile, "odd.bvh");
  ASSERT_EQ(bvh.nodes.size(), 5u);
  EXPECT_EQ(bvh.nodes[0].name, "pelvis");
  EXPECT_EQ(bvh.nodes[1].name, "left thigh");
  EXPECT_EQ(bvh.nodes[2].name, "shin");
  EXPECT_TRUE(bvh.nodes[2].channels.empty());
  EXPECT_TRUE(bvh.nodes[3].end_site);
  EXPECT_EQ(bvh.nodes[3].name, "shin_End");
  EXPECT_EQ(bvh.nodes[3].parent, 2);
  EXPECT_EQ(bvh.nodes[4].parent, -1);
  EXPECT_EQ(bvh.nodes[4].first_channel, 9);
  EXPECT_EQ(bvh.channels(), 10);
  EXPECT_DOUBLE_EQ(bvh.frame_time, 0.0333333);
  const auto p = wae::bvh_positions(bvh);
  ASSERT_EQ(p.size(), 2u);
  // Frame 0: the rest pose, offsets summed.
  EXPECT_LE((p[0].row(3) - Eigen::RowVector3d(11, -18, 8)).norm(), 1e-12);
  // Frame 1: the pelvis at offset + (100, 200, 300), turned by Rz(90°) (its Y and X angles are 0);
  // the thigh turned by Ry(90°) more; the shin has no channels of its own.
  const Eigen::Matrix3d Rz = wae::euler_to_matrix(Eigen::Vector3d(kPi / 2, 0, 0), "ZXY");
  const Eigen::Matrix3d Ry = wae::euler_to_matrix(Eigen::Vector3d(kPi / 2, 0, 0), "YXZ");
  const Eigen::Vector3d pelvis(101, 202, 303);
  const Eigen::Vector3d thigh = pelvis + Rz * Eigen::Vector3d(10, 0, 0);
  const Eigen::Vector3d shin = thigh + Rz * Ry * Eigen::Vector3d(0, -20, 0);
  const Eigen::Vector3d site = shin + Rz * Ry * Eigen::Vector3d(0, 0, 5);
  EXPECT_LE((p[1].row(0).transpose() - pelvis).norm(), 1e-12);
  EXPECT_LE((p[1].row(1).transpose() - thigh).norm(), 1e-12);
  EXPECT_LE((p[1].row(2).transpose() - shin).norm(), 1e-12);
  EXPECT_LE((p[1].row(3).transpose() - site).norm(), 1e-12);
  // By hand: thigh = pelvis + (0, 10, 0); shin = thigh + (20, 0, 0); site = shin + (0, 5, 0).
  EXPECT_LE((p[1].row(3) - Eigen::RowVector3d(121, 217, 303)).norm(), 1e-12);
  EXPECT_LE((p[1].row(4) - Eigen::RowVector3d(7.5, 0, 0)).norm(), 1e-12);
}

TEST(Bvh, MalformedFilesNameTheLine) {
  struct Case {
    std::string text;
    std::string expected;  // must appear in the message
  };
  const std::string head = "HIERARCHY\nROOT a\n{\n  OFFSET 0 0 0\n  CHANNELS 3 Xrotation Yrotation Zrotation\n";
  const std::string motion = "}\nMOTION\nFrames: 2\nFrame Time: 0.04\n";
  const Case cases[] = {
      {"ROOT a\n", "snippet.bvh:1: expected HIERARCHY"},
      {"HIERARCHY\nROOT a\n{\n  OFFSET 0 x 0\n", "snippet.bvh:4: expected OFFSET y (a number), got \"x\""},
      {"HIERARCHY\nROOT a\n{\n  OFFSET 0 0 0\n  CHANNELS 2 Xrotation Wrotation\n",
       "snippet.bvh:5: unknown channel \"Wrotation\""},
      {"HIERARCHY\nROOT a\n{\n  OFFSET 0 0 0\n  CHANNELS 7\n", "snippet.bvh:5: CHANNELS count"},
      {head + "  JOINT\n  {\n", "snippet.bvh:6: a ROOT or JOINT needs a name"},
      {head + "  End Site\n  {\n    OFFSET 0 0 1\n    CHANNELS 1 Xrotation\n",
       "snippet.bvh:9: an End Site holds only an OFFSET"},
      {head + "  Joint b\n", "snippet.bvh:6: expected JOINT, End Site or } in \"a\", got \"Joint\""},
      {head + "  JOINT b\n  {\n    OFFSET 0 0 0\n", "snippet.bvh:8: unexpected end of file"},
      {head + "}\nFrames: 2\n", "snippet.bvh:7: expected ROOT or MOTION, got \"Frames:\""},
      {head + "}\nMOTION\nFrame Time: 0.04\n", "snippet.bvh:8: expected \"Frames: <number>\""},
      {head + "}\nMOTION\nFrames: 2.5\n", "snippet.bvh:8: Frames must be a count"},
      {head + "}\nMOTION\nFrames: 1\nFrameTime: 0.04\n", "snippet.bvh:9: expected \"Frame Time: <seconds>\""},
      {head + "}\nMOTION\nFrames: 1\nFrame Time: -1\n", "snippet.bvh:9: Frame Time must be positive"},
      {head + motion + "1 2 3\n4 5\n", "snippet.bvh:11: frame 1 has 2 values, the hierarchy has 3 channels"},
      {head + motion + "1 2 3\n4 5 six\n", "snippet.bvh:11: value 3 of frame 1 is not a number: \"six\""},
      {head + motion + "1 2 3\n4 5 nan\n", "snippet.bvh:11: value 3 of frame 1 is not a number"},
      {head + motion + "1 2 3\n", "snippet.bvh:10: the file ends after 1 of the 2 frames"},
      {head + motion + "1 2 3\n4 5 6\n7 8 9\n", "snippet.bvh:12: more frame lines than the 2"},
  };
  for (const Case& c : cases) {
    const std::string message = parse_error(c.text);
    EXPECT_NE(message.find(c.expected), std::string::npos)
        << "message: \"" << message << "\"\nexpected: \"" << c.expected << "\"\nfor:\n"
        << c.text;
  }
  EXPECT_EQ(parse_error(head + motion + "1 2 3\n4 5 6\n"), "");
  EXPECT_THROW(wae::read_bvh("/nonexistent-dir/none.bvh"), std::runtime_error);
}

}  // namespace
