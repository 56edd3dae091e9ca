#pragma once
// The Human3.6M 32-joint skeleton (Martinez et al.'s forward_kinematics.py) and its forward
// kinematics (FK): joint angles → joint positions.
//
// Shapes: T frames. A frame is 99 numbers: dims 0-2 the root translation, dims 3+3j..5+3j the
// exponential map of joint j (j = 0 is the hips, the root). A pose is 32 joints × 3 coordinates,
// in mm, in H3.6M's frame: y up, and in the root's own frame the body faces +z (the toes' offsets
// point +z) with its right side at −x.
//
// FK composes row vectors, as the data was made (docs/data.md §4):
//   Rw_0 = expmap(a_0),               p_0 = root translation
//   Rw_i = expmap(a_i) · Rw_parent,   p_i = offset_i · Rw_parent + p_parent
// so a column-vector reader (BVH) sees each local rotation transposed.
//
// Sides, from the joints' names in H3.6M and the offsets' signs: joints 1-5 are the right leg
// (the hip joint 1 sits at x = −133 mm, the body's right when facing +z with y up), 6-10 the left
// leg (x = +133 mm), 16-23 the left arm and 24-31 the right arm, 0 and 11-15 the centre (hips,
// spine, neck, head). The arms' offsets all point along +y: which side an arm hangs on comes from
// the shoulders' rotations in the data (measured on S1: the left arm ends at +x).
//
// Worked example:
//   Eigen::RowVectorXd frame = Eigen::RowVectorXd::Zero(wae::kFrameDims);
//   wae::Pose p = wae::forward_kinematics(frame);   // the rest pose
//   p.row(3);                                       // right ankle: (−132.95, −897.10, 0)
//
// The root translation in the H3.6M files is a per-frame increment expressed in the previous
// frame's root coordinates, and the root rotation a per-frame increment too (Martinez et al.'s
// revert_coordinate_space). FK of a frame takes the numbers as they are; integrate_root() turns a
// sequence's increments into an absolute trajectory, for pictures and BVH files that walk.

#include <Eigen/Core>
#include <array>
#include <string>
#include <utility>
#include <vector>

#include "wae/motion/frames.hpp"

namespace wae {

inline constexpr int kNumJoints = 32;
static_assert(kFrameDims == 3 + 3 * kNumJoints, "a frame is the root translation and each joint's exponential map");

// The joints' indices by their H3.6M names (h36m_skeleton()[j].name, in snake case), for code that
// poses particular joints; tests/wae/motion/skeleton_test.cpp checks them against the names.
namespace joint {
enum : int {
  hips,
  right_up_leg,
  right_leg,
  right_foot,
  right_toe_base,
  right_toe_base_site,
  left_up_leg,
  left_leg,
  left_foot,
  left_toe_base,
  left_toe_base_site,
  spine,
  spine1,
  neck,
  head,
  head_site,
  left_shoulder,
  left_arm,
  left_fore_arm,
  left_hand,
  left_hand_thumb,
  left_hand_thumb_site,
  l_wrist_end,
  l_wrist_end_site,
  right_shoulder,
  right_arm,
  right_fore_arm,
  right_hand,
  right_hand_thumb,
  right_hand_thumb_site,
  r_wrist_end,
  r_wrist_end_site,
};
}  // namespace joint
static_assert(joint::r_wrist_end_site + 1 == kNumJoints);

// 32 × 3 joint positions in mm, one joint per row.
using Pose = Eigen::Matrix<double, kNumJoints, 3, Eigen::RowMajor>;

enum class Side { centre, left, right };

struct Joint {
  const char* name;           // unique (H3.6M's "Site" joints get their parent's name + "_Site")
  int parent;                 // −1 for the root
  Eigen::RowVector3d offset;  // mm, in the parent's frame (a row vector: it is multiplied as offset · R)
  Side side;
};

// The 32 joints in data order (joint j's angles are dims 3+3j..5+3j).
const std::array<Joint, kNumJoints>& h36m_skeleton();

// The parent → child pairs whose offset is longer than 1 mm: the bones worth drawing. The
// duplicate joints (zero offset: 0, 20, 23, 28, 31; and 11 at 0.1 mm) add none of their own.
std::vector<std::pair<int, int>> h36m_bones();

// |offset_j|: the length of the bone from parent(j) to j, in mm (0 for the root).
double bone_length(int joint);

// The first frame index of joint j's exponential map: 3 + 3j.
inline int expmap_dim(int joint) { return 3 + 3 * joint; }

// World rotations Rw_j (row-vector convention, so a point's world position is p · Rw_j + ...) and
// positions of one frame (99 numbers). Throws std::invalid_argument unless frame has 99 entries.
struct WorldPose {
  std::array<Eigen::Matrix3d, kNumJoints> rotation;
  Pose position;
};
WorldPose forward_kinematics_full(const Eigen::Ref<const Eigen::RowVectorXd>& frame);

// Joint positions of one frame of 99 numbers.
Pose forward_kinematics(const Eigen::Ref<const Eigen::RowVectorXd>& frame);

// Joint positions of each of T frames (T × 99), each frame taken as it is.
std::vector<Pose> forward_kinematics_sequence(const Frames& frames);

// Martinez et al.'s revert_coordinate_space, from the identity and the origin:
//   R_t = expmap(a_t[3:6]) · R_{t−1},   p_t = p_{t−1} + a_t[0:3] · R_{t−1}   (R_{−1} = I, p_{−1} = 0)
// and the result's dims 0-2 are p_t and dims 3-5 expmap⁻¹(R_t); the other 93 dims are copied.
// steps_per_frame > 1 applies each frame's increment that many times: the increments are per
// 50 Hz frame, so a sequence downsampled to 25 Hz (every other frame) walks its full path with 2.
// Throws std::invalid_argument unless frames is T × 99 and steps_per_frame ≥ 1.
Frames integrate_root(const Frames& frames, int steps_per_frame = 1);

// The inverse of integrate_root: absolute root translations and rotations back to increments.
Frames differentiate_root(const Frames& absolute);

// Joint positions of T frames with the root's increments integrated: the body moves through the
// room as it did in the capture. Equal to forward_kinematics_sequence(integrate_root(frames, steps)).
std::vector<Pose> forward_kinematics_integrated(const Frames& frames, int steps_per_frame = 1);

}  // namespace wae
