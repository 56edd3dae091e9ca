// Mirroring: the partner map is a symmetry of the skeleton, mirroring twice is the identity, and
// forward kinematics of the mirrored frames puts every joint where its partner was, reflected in x.

#include "wae/motion/mirror.hpp"

#include <gtest/gtest.h>

#include <cstdlib>
#include <random>
#include <string>

#include "wae/motion/h36m.hpp"
#include "wae/motion/skeleton.hpp"

namespace {

using wae::Frames;
using wae::kFrameDims;
using wae::kNumJoints;
using wae::Pose;

const Eigen::RowVector3d kReflect(-1, 1, 1);  // M = diag(−1, 1, 1)

// The wrists' end sites: the one place where the skeleton itself is not symmetric (100 vs 137.5 mm).
bool is_wrist_end(int j) { return j == 22 || j == 23 || j == 30 || j == 31; }

Frames random_frames(int T, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> angle(-1.5, 1.5), mm(-50.0, 50.0);
  Frames f(T, kFrameDims);
  for (int t = 0; t < T; ++t) {
    for (int d = 0; d < 3; ++d) f(t, d) = mm(rng);
    for (int d = 3; d < kFrameDims; ++d) f(t, d) = angle(rng);
  }
  return f;
}

// max over frames and joints (wrist ends aside) of |p'_i − p_σ(i) · M|, in mm. It is not 0: the
// skeleton's left and right offsets differ by up to 0.011 mm a bone, 0.018 mm summed along an arm,
// so the tests allow 0.05 mm; one wrong sign or partner misplaces a joint by tens of mm.
double mirror_mismatch(const std::vector<Pose>& original, const std::vector<Pose>& mirror) {
  const auto& sigma = wae::mirror_joints();
  double worst = 0;
  for (std::size_t t = 0; t < original.size(); ++t) {
    for (int i = 0; i < kNumJoints; ++i) {
      if (is_wrist_end(i)) continue;
      const Eigen::RowVector3d expected = original[t].row(sigma[i]).cwiseProduct(kReflect);
      worst = std::max(worst, (mirror[t].row(i) - expected).cwiseAbs().maxCoeff());
    }
  }
  return worst;
}

TEST(Mirror, PartnersAreASymmetryOfTheSkeleton) {
  const auto& joints = wae::h36m_skeleton();
  const auto& sigma = wae::mirror_joints();
  for (int i = 0; i < kNumJoints; ++i) {
    EXPECT_EQ(sigma[sigma[i]], i) << joints[i].name;
    const int p = joints[i].parent;
    EXPECT_EQ(p < 0 ? -1 : sigma[p], joints[sigma[i]].parent) << joints[i].name;
    if (joints[i].side == wae::Side::centre) {
      EXPECT_EQ(sigma[i], i) << joints[i].name;
    } else {
      EXPECT_NE(joints[sigma[i]].side, joints[i].side) << joints[i].name;
    }
    if (!is_wrist_end(i)) {  // offset_i · M = offset_σ(i), to the skeleton's own asymmetry
      EXPECT_LT((joints[i].offset.cwiseProduct(kReflect) - joints[sigma[i]].offset).norm(), 0.011) << joints[i].name;
    }
  }
  EXPECT_EQ(sigma[1], 6);    // RightUpLeg ↔ LeftUpLeg
  EXPECT_EQ(sigma[17], 25);  // LeftArm ↔ RightArm
}

TEST(Mirror, TwiceIsTheIdentity) {
  std::mt19937_64 rng(3);
  const Frames f = random_frames(7, rng);
  EXPECT_TRUE(wae::mirror_frames(wae::mirror_frames(f)) == f);
  EXPECT_THROW(wae::mirror_frames(Frames::Zero(2, 98)), std::invalid_argument);
}

TEST(Mirror, ForwardKinematicsOfTheMirrorIsTheReflection) {
  std::mt19937_64 rng(5);
  const Frames f = random_frames(20, rng);
  const Frames m = wae::mirror_frames(f);
  // Each frame alone (root translation and rotation taken as they are) ...
  EXPECT_LT(mirror_mismatch(wae::forward_kinematics_sequence(f), wae::forward_kinematics_sequence(m)), 0.05);
  // ... and the whole walk, with the root's per-frame increments integrated.
  EXPECT_LT(mirror_mismatch(wae::forward_kinematics_integrated(f), wae::forward_kinematics_integrated(m)), 0.05);
  // Not a symmetry by accident: the original is far from its own reflection.
  EXPECT_GT(mirror_mismatch(wae::forward_kinematics_sequence(f), wae::forward_kinematics_sequence(f)), 10.0);
}

TEST(Mirror, RealWalkMirrorsAndKeepsItsNames) {
  const char* dir = std::getenv("H36M_DIR");
  if (dir == nullptr) GTEST_SKIP() << "H36M_DIR is not set";
  auto seqs = wae::load_h36m(dir, {1}, {"walking"});
  seqs.resize(1);
  seqs[0].frames.conservativeResize(200, kFrameDims);
  const std::vector<wae::Sequence> m = wae::mirrored(seqs);
  ASSERT_EQ(m.size(), 1u);
  EXPECT_TRUE(m[0].mirrored);
  EXPECT_EQ(wae::sequence_name(m[0]), "S1/walking_1 mirrored");
  EXPECT_LT(mirror_mismatch(wae::forward_kinematics_integrated(seqs[0].frames),
                            wae::forward_kinematics_integrated(m[0].frames)),
            0.05);
  // The values that are 0 in every frame of the data stay 0: the 54 varying dims stay the 54.
  for (int d = 0; d < kFrameDims; ++d) {
    if ((seqs[0].frames.col(d).array() == 0).all()) {
      const int j = d < 3 ? -1 : (d - 3) / 3;
      const int partner_dim = j < 0 ? d : wae::expmap_dim(wae::mirror_joints()[j]) + (d - 3) % 3;
      EXPECT_TRUE((m[0].frames.col(partner_dim).array() == 0).all()) << "dim " << d;
    }
  }
}

}  // namespace
