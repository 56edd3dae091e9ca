#pragma once
// Left/right mirroring of Human3.6M frames: the motion a person would make reflected in a mirror
// that stands in the body's sagittal plane. Twice the training motions for free, and no new
// subject's style: a right-footed walker becomes a left-footed one.
//
// The derivation. The skeleton's lateral axis is x (the right hip sits at x = −133 mm, the left at
// +133 mm), so the mirror is the reflection M = diag(−1, 1, 1) of the root's frame. Positions are
// row vectors (skeleton.hpp: p_i = offset_i · Rw_parent + p_parent, Rw_i = R_i · Rw_parent). Ask
// for the mirrored motion's joint i to sit where the original's partner σ(i) sits, reflected:
//   p'_i = p_σ(i) · M.
// Take R'_i = M · R_σ(i) · M for every joint. Then by induction from the root
//   Rw'_i = M R_σ(i) M · M Rw_σ(parent) M = M · Rw_σ(i) · M          (M M = I, σ(parent) = parent(σ))
//   p'_i  = offset_i · M Rw_σ(parent) M + p_σ(parent) M = p_σ(i) · M  when offset_i · M = offset_σ(i),
// which holds for the skeleton: its left and right offsets differ by at most 0.011 mm, except the
// wrists' end sites (100 and 137.5 mm), which no exponential map in the data moves.
// A rotation's exponential map r is an axis times an angle, and an axis is a pseudovector:
//   M · R(r) · M = R(det M · M r) = R((r_x, −r_y, −r_z)).
// So the mirrored frame takes, for each joint, its partner's exponential map with y and z negated.
// The root's per-frame increments (skeleton.hpp) reflect the same way: its rotation as every
// rotation, its translation (expressed in the root's frame) as a position, (−t_x, t_y, t_z).
// Mirroring twice gives the frames back exactly.

#include <array>
#include <vector>

#include "wae/motion/frames.hpp"
#include "wae/motion/h36m.hpp"
#include "wae/motion/skeleton.hpp"

namespace wae {

// σ: each joint's mirror partner ("LeftArm" ↔ "RightArm", "L_Wrist_End" ↔ "R_Wrist_End"); the
// centre joints are their own.
const std::array<int, kNumJoints>& mirror_joints();

// [T, 99] raw frames → the mirrored motion, [T, 99]. Throws std::invalid_argument unless 99 columns.
Frames mirror_frames(const Frames& frames);

// Each sequence's mirror image (raw 99-value frames), marked `mirrored`.
std::vector<Sequence> mirrored(const std::vector<Sequence>& sequences);

}  // namespace wae
