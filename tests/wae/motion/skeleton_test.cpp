// The H3.6M skeleton and its forward kinematics: structure, rest pose, rigid bones, the row-vector
// convention's directions, and the root integration of the files' per-frame increments.

#include "wae/motion/skeleton.hpp"

#include <gtest/gtest.h>

#include <Eigen/LU>
#include <cmath>
#include <cstdlib>
#include <random>
#include <set>
#include <string>

#include "wae/motion/h36m.hpp"
#include "wae/motion/rotation.hpp"

namespace {

using wae::Frames;
using wae::kFrameDims;
using wae::kNumJoints;
using wae::Pose;

// T random frames: translations of a few hundred mm and exponential maps of norm up to π.
Frames random_frames(int T, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> angle(-1.8, 1.8);
  std::uniform_real_distribution<double> mm(-300.0, 300.0);
  Frames f(T, kFrameDims);
  for (int t = 0; t < T; ++t) {
    for (int d = 0; d < 3; ++d) f(t, d) = mm(rng);
    for (int d = 3; d < kFrameDims; ++d) f(t, d) = angle(rng);
  }
  return f;
}

// Rest position of joint j, summed up its parent chain (independently of FK's forward loop).
Eigen::RowVector3d chain_sum(int j) {
  Eigen::RowVector3d p = Eigen::RowVector3d::Zero();
  for (; j >= 0; j = wae::h36m_skeleton()[j].parent) p += wae::h36m_skeleton()[j].offset;
  return p;
}

void expect_rigid(const Pose& p, double rel_tol, const std::string& where) {
  const auto& joints = wae::h36m_skeleton();
  for (int j = 1; j < kNumJoints; ++j) {
    const double want = joints[j].offset.norm();
    const double got = (p.row(j) - p.row(joints[j].parent)).norm();
    if (want == 0.0) {
      EXPECT_LE(got, 1e-9) << where << " joint " << j;
    } else {
      EXPECT_NEAR(got, want, rel_tol * want) << where << " joint " << j << " (" << joints[j].name << ")";
    }
  }
}

TEST(Skeleton, StructureMatchesDesign) {
  const auto& joints = wae::h36m_skeleton();
  const int parents[kNumJoints] = {-1, 0,  1,  2,  3,  4,  0,  6,  7,  8,  9,  0,  11, 12, 13, 14,
                                   12, 16, 17, 18, 19, 20, 19, 22, 12, 24, 25, 26, 27, 28, 27, 30};
  std::set<std::string> names;
  for (int j = 0; j < kNumJoints; ++j) {
    EXPECT_EQ(joints[j].parent, parents[j]) << j;
    EXPECT_LT(joints[j].parent, j) << "parents must precede children";
    names.insert(joints[j].name);
  }
  EXPECT_EQ(names.size(), static_cast<std::size_t>(kNumJoints)) << "joint names must be unique";
  for (int j : {0, 20, 23, 28, 31}) EXPECT_EQ(joints[j].offset.norm(), 0.0) << j;
  EXPECT_DOUBLE_EQ(wae::bone_length(2), 442.894612);
  EXPECT_DOUBLE_EQ(wae::bone_length(30), 137.499922);
  EXPECT_THROW(wae::bone_length(32), std::invalid_argument);
  // The bones longer than 1 mm: 31 non-root joints minus the zero offsets of 20, 23, 28, 31 and
  // Spine's 0.1 mm.
  EXPECT_EQ(wae::h36m_bones().size(), 26u);
}

// wae::joint's names are the skeleton's names in snake case ("RightToeBase_Site" → right_toe_base_site),
// so code that poses a joint by name poses the joint of that name.
std::string snake_case(const std::string& name) {
  std::string out;
  for (std::size_t i = 0; i < name.size(); ++i) {
    const char c = name[i];
    const bool upper = c >= 'A' && c <= 'Z';
    if (upper && i > 0 && name[i - 1] != '_' && !(name[i - 1] >= 'A' && name[i - 1] <= 'Z')) out += '_';
    out += upper ? static_cast<char>(c - 'A' + 'a') : c;
  }
  return out;
}

TEST(Skeleton, JointNamesAreTheSkeletonsNames) {
  const auto& joints = wae::h36m_skeleton();
  EXPECT_EQ(snake_case("RightToeBase_Site"), "right_toe_base_site");
  EXPECT_EQ(snake_case("L_Wrist_End"), "l_wrist_end");
  const std::pair<int, const char*> named[] = {
      {wae::joint::hips, "hips"},
      {wae::joint::right_up_leg, "right_up_leg"},
      {wae::joint::right_leg, "right_leg"},
      {wae::joint::right_foot, "right_foot"},
      {wae::joint::right_toe_base, "right_toe_base"},
      {wae::joint::right_toe_base_site, "right_toe_base_site"},
      {wae::joint::left_up_leg, "left_up_leg"},
      {wae::joint::left_leg, "left_leg"},
      {wae::joint::left_foot, "left_foot"},
      {wae::joint::left_toe_base, "left_toe_base"},
      {wae::joint::left_toe_base_site, "left_toe_base_site"},
      {wae::joint::spine, "spine"},
      {wae::joint::spine1, "spine1"},
      {wae::joint::neck, "neck"},
      {wae::joint::head, "head"},
      {wae::joint::head_site, "head_site"},
      {wae::joint::left_shoulder, "left_shoulder"},
      {wae::joint::left_arm, "left_arm"},
      {wae::joint::left_fore_arm, "left_fore_arm"},
      {wae::joint::left_hand, "left_hand"},
      {wae::joint::left_hand_thumb, "left_hand_thumb"},
      {wae::joint::left_hand_thumb_site, "left_hand_thumb_site"},
      {wae::joint::l_wrist_end, "l_wrist_end"},
      {wae::joint::l_wrist_end_site, "l_wrist_end_site"},
      {wae::joint::right_shoulder, "right_shoulder"},
      {wae::joint::right_arm, "right_arm"},
      {wae::joint::right_fore_arm, "right_fore_arm"},
      {wae::joint::right_hand, "right_hand"},
      {wae::joint::right_hand_thumb, "right_hand_thumb"},
      {wae::joint::right_hand_thumb_site, "right_hand_thumb_site"},
      {wae::joint::r_wrist_end, "r_wrist_end"},
      {wae::joint::r_wrist_end_site, "r_wrist_end_site"},
  };
  ASSERT_EQ(std::size(named), static_cast<std::size_t>(kNumJoints));
  for (const auto& [j, name] : named) EXPECT_EQ(snake_case(joints[j].name), name) << j;
}

TEST(Skeleton, SidesAgreeWithRestOffsets) {
  // Facing +z with y up, the body's right is −x: the right leg's joints sit at x < 0.
  const auto& joints = wae::h36m_skeleton();
  const Pose rest = wae::forward_kinematics(Eigen::RowVectorXd::Zero(kFrameDims));
  for (int j = 1; j <= 10; ++j) {
    const bool right = rest(j, 0) < 0.0;
    EXPECT_EQ(joints[j].side, right ? wae::Side::right : wae::Side::left) << joints[j].name;
  }
  for (int j : {0, 11, 12, 13, 14, 15}) EXPECT_EQ(joints[j].side, wae::Side::centre) << j;
  for (int j = 16; j <= 23; ++j) EXPECT_EQ(joints[j].side, wae::Side::left) << j;
  for (int j = 24; j <= 31; ++j) EXPECT_EQ(joints[j].side, wae::Side::right) << j;
  // The toes point forward, +z.
  EXPECT_GT(rest(4, 2), rest(3, 2));
  EXPECT_GT(rest(9, 2), rest(8, 2));
}

TEST(Skeleton, ZeroPoseIsCumulativeOffsets) {
  const Pose rest = wae::forward_kinematics(Eigen::RowVectorXd::Zero(kFrameDims));
  for (int j = 0; j < kNumJoints; ++j)
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(rest(j, c), chain_sum(j)(c), 1e-9) << j << "," << c;
  // The header's worked example: the right ankle.
  EXPECT_NEAR(rest(3, 0), -132.948591, 1e-9);
  EXPECT_NEAR(rest(3, 1), -442.894612 - 454.206447, 1e-9);
  // A root translation moves every joint by the same amount.
  Eigen::RowVectorXd moved = Eigen::RowVectorXd::Zero(kFrameDims);
  moved.head<3>() << 10, -20, 30;
  const Pose shifted = wae::forward_kinematics(moved);
  for (int j = 0; j < kNumJoints; ++j) EXPECT_NEAR((shifted.row(j) - rest.row(j) - moved.head<3>()).norm(), 0, 1e-9);
}

TEST(Skeleton, WorldRotationsAreRotationsAndBonesRigid) {
  std::mt19937_64 rng(11);
  const Frames frames = random_frames(20, rng);
  for (int t = 0; t < frames.rows(); ++t) {
    const wae::WorldPose w = wae::forward_kinematics_full(frames.row(t));
    for (int j = 0; j < kNumJoints; ++j) {
      const Eigen::Matrix3d& R = w.rotation[j];
      EXPECT_LE((R * R.transpose() - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff(), 1e-12) << t << "," << j;
      EXPECT_NEAR(R.determinant(), 1.0, 1e-12) << t << "," << j;
    }
    expect_rigid(w.position, 1e-12, "random frame " + std::to_string(t));
  }
  EXPECT_EQ(wae::forward_kinematics_sequence(frames).size(), 20u);
}

TEST(Skeleton, RowVectorConventionDirections) {
  // p_child = offset · Rw_parent: a positive x exp-map at a hip swings its thigh forward (+z), a
  // negative one at a knee swings the shank backward (−z), as in the captured walks.
  Eigen::RowVectorXd frame = Eigen::RowVectorXd::Zero(kFrameDims);
  frame(wae::expmap_dim(1)) = 0.5;  // right hip
  Pose p = wae::forward_kinematics(frame);
  EXPECT_NEAR(p(2, 2) - p(1, 2), 442.894612 * std::sin(0.5), 1e-9);
  EXPECT_NEAR(p(2, 1) - p(1, 1), -442.894612 * std::cos(0.5), 1e-9);

  frame.setZero();
  frame(wae::expmap_dim(7)) = -1.0;  // left knee
  p = wae::forward_kinematics(frame);
  EXPECT_NEAR(p(8, 2) - p(7, 2), -454.206590 * std::sin(1.0), 1e-9);
  EXPECT_NEAR(p(8, 0) - p(7, 0), 0.0, 1e-12);

  // Rotations compose child-first: the ankle sees hip · root. Check one chain by hand.
  std::mt19937_64 rng(5);
  const Frames f = random_frames(1, rng);
  const Eigen::Matrix3d R0 = wae::expmap_to_matrix(f.row(0).segment<3>(3).transpose());
  const Eigen::Matrix3d R1 = wae::expmap_to_matrix(f.row(0).segment<3>(6).transpose());
  const Eigen::Matrix3d R2 = wae::expmap_to_matrix(f.row(0).segment<3>(9).transpose());
  const auto& J = wae::h36m_skeleton();
  const Eigen::RowVector3d ankle =
      f.row(0).head<3>() + J[1].offset * R0 + J[2].offset * R1 * R0 + J[3].offset * R2 * R1 * R0;
  EXPECT_LE((wae::forward_kinematics(f.row(0)).row(3) - ankle).norm(), 1e-9);
}

TEST(Skeleton, RejectsWrongFrameSize) {
  EXPECT_THROW(wae::forward_kinematics(Eigen::RowVectorXd::Zero(54)), std::invalid_argument);
  EXPECT_THROW(wae::integrate_root(Frames::Zero(3, 98)), std::invalid_argument);
  EXPECT_THROW(wae::forward_kinematics_sequence(Frames::Zero(3, 100)), std::invalid_argument);
}

TEST(Skeleton, IntegrateRootAccumulatesIncrements) {
  // Constant increments: 20 mm forward (+z in the root's frame) and a yaw of 0.01 rad per frame.
  const int T = 100;
  Frames f = Frames::Zero(T, kFrameDims);
  for (int t = 0; t < T; ++t) {
    f(t, 2) = 20.0;
    f(t, 4) = 0.01;
  }
  const Frames a = wae::integrate_root(f);
  // Heading after t + 1 increments is a pure yaw of 0.01 (t + 1).
  EXPECT_NEAR(a(T - 1, 4), 0.01 * T, 1e-12);
  EXPECT_NEAR(a(T - 1, 3), 0.0, 1e-12);
  // Each step is 20 mm long and the path keeps to the ground plane, turning on a circle.
  for (int t = 1; t < T; ++t) {
    EXPECT_NEAR((a.row(t).head<3>() - a.row(t - 1).head<3>()).norm(), 20.0, 1e-9);
    EXPECT_NEAR(a(t, 1), 0.0, 1e-12);
  }
  const double radius = 20.0 / (2.0 * std::sin(0.005));
  // Equal chords turning by equal angles lie on a circle through the origin (p_{−1}); its centre is
  // on the bisector z = 10 of the first chord, from the origin to (0, 0, 20).
  const double xc = std::sqrt(radius * radius - 100.0);
  for (int t = 0; t < T; ++t) {
    const Eigen::RowVector3d p = a.row(t).head<3>();
    const double r_plus = std::hypot(p(0) - xc, p(2) - 10.0);
    const double r_minus = std::hypot(p(0) + xc, p(2) - 10.0);
    EXPECT_NEAR(std::min(r_plus, r_minus), radius, 1e-6 * radius) << t;
  }
  // differentiate_root undoes it, and leaves the joints' dims alone.
  std::mt19937_64 rng(3);
  Frames g = random_frames(30, rng);
  for (int t = 0; t < g.rows(); ++t) g.row(t).segment<3>(3) *= 0.05;  // root increments are small
  const Frames back = wae::differentiate_root(wae::integrate_root(g));
  EXPECT_LE((back - g).cwiseAbs().maxCoeff(), 1e-9);
  const Frames ig = wae::integrate_root(g);
  EXPECT_EQ(ig.rightCols(kFrameDims - 6), g.rightCols(kFrameDims - 6));
  // Two steps a frame equal one step a frame over each row repeated twice (a 25 Hz clip walks
  // the path of the 50 Hz sequence it came from).
  Frames doubled(2 * g.rows(), kFrameDims);
  for (Eigen::Index t = 0; t < g.rows(); ++t) doubled.row(2 * t) = doubled.row(2 * t + 1) = g.row(t);
  const Frames twice = wae::integrate_root(g, 2), once = wae::integrate_root(doubled);
  for (Eigen::Index t = 0; t < g.rows(); ++t)
    EXPECT_LE((twice.row(t) - once.row(2 * t + 1)).cwiseAbs().maxCoeff(), 1e-9);
  EXPECT_THROW(wae::integrate_root(g, 0), std::invalid_argument);
  // forward_kinematics_integrated is FK of the integrated frames.
  const auto pi = wae::forward_kinematics_integrated(g);
  const auto pj = wae::forward_kinematics_sequence(ig);
  for (int t = 0; t < g.rows(); ++t) EXPECT_LE((pi[t] - pj[t]).cwiseAbs().maxCoeff(), 1e-12);
}

TEST(Skeleton, RealSequenceKeepsBonesAndSides) {
  const char* dir = std::getenv("H36M_DIR");
  if (dir == nullptr) GTEST_SKIP() << "H36M_DIR is not set";
  const Frames frames = wae::read_expmap_file(wae::h36m_dataset_dir(dir) + "/S1/walking_1.txt");
  ASSERT_EQ(frames.cols(), kFrameDims);
  Eigen::RowVector3d left_hand = Eigen::RowVector3d::Zero(), right_hand = Eigen::RowVector3d::Zero();
  for (Eigen::Index t = 0; t < frames.rows(); t += 7) {
    const wae::WorldPose w = wae::forward_kinematics_full(frames.row(t));
    for (int j = 0; j < kNumJoints; ++j) {
      ASSERT_LE((w.rotation[j] * w.rotation[j].transpose() - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff(), 1e-12);
      ASSERT_NEAR(w.rotation[j].determinant(), 1.0, 1e-12);
    }
    expect_rigid(w.position, 1e-9, "S1/walking_1 frame " + std::to_string(t));
    left_hand += w.position.row(19) - w.position.row(0);
    right_hand += w.position.row(27) - w.position.row(0);
  }
  // The arms' sides come from the shoulders' rotations: the left hand hangs at +x, like the left hip.
  EXPECT_GT(left_hand(0), 0.0);
  EXPECT_LT(right_hand(0), 0.0);
  // Integrated, the walk covers ground: several metres over ~70 s.
  const auto walk = wae::forward_kinematics_integrated(frames);
  double travelled = 0;
  for (std::size_t t = 1; t < walk.size(); ++t) travelled += (walk[t].row(0) - walk[t - 1].row(0)).norm();
  EXPECT_GT(travelled, 10000.0);
}

}  // namespace
