#pragma once
// Forward kinematics on the tape: joint angles → joint positions, differentiable, so that a
// training loss can be put on where the joints are.
//
// Shapes: N frames. frames [N, 99], unnormalized (joint j's exponential map at dims 3+3j..5+3j);
// positions [N, 96], joint j's x, y, z in mm at columns 3j..3j+2.
//
// The composition is wae::forward_kinematics's (wae/motion/skeleton.hpp), in row vectors:
//   Rw_0 = expmap(a_0),  Rw_j = expmap(a_j) · Rw_parent,  p_j = offset_j · Rw_parent + p_parent
// except that p_0 = 0: dims 0-2 are per-frame increments of the root's translation in this data,
// not a place, so they are left out. The root rotation (an increment too) is applied as it is.
//
//   auto p = wae::forward_kinematics(frames);                     // frames: ad::Var<T> [N, 99]
//   auto loss = ad::mean(ad::square(p - tape.constant(target)));  // target: positions [N, 96]

#include <fmt/format.h>

#include <stdexcept>
#include <vector>

#include "autodiff/autodiff.hpp"
#include "wae/motion/skeleton.hpp"

namespace wae {

// Joint positions [N, 96] of frames [N, 99], with the root at the origin.
template <typename T>
ad::Var<T> forward_kinematics(ad::Var<T> frames) {
  if (frames.cols() != kFrameDims)
    throw std::invalid_argument(
        fmt::format("forward_kinematics: frames of shape {}, not [N, {}]", ad::shape_str(frames.value()), kFrameDims));
  ad::Tape<T>& tape = frames.tape();
  const auto& joints = h36m_skeleton();
  // Every joint's local rotation at once: [N, 32 · 9], joint j's row-major 3×3 at columns 9j..9j+8.
  const ad::Var<T> local = ad::expmap_to_rotation(ad::slice_cols(frames, expmap_dim(0), 3 * kNumJoints));
  std::vector<ad::Var<T>> world(kNumJoints), position(kNumJoints);
  world[0] = ad::slice_cols(local, 0, 9);
  position[0] = tape.constant(ad::Tensor<T>::Zero(frames.rows(), 3));
  // Parents come before children in data order, so one pass in order suffices.
  for (int j = 1; j < kNumJoints; ++j) {
    const int parent = joints[j].parent;
    // p_j = offset_j · Rw_parent + p_parent, the product as Rw_parent's rows [N, 9] times O [9, 3]:
    // (offset · Rw)_c = Σ_i offset_i Rw_ic, so O(3i + c, c) = offset_i.
    ad::Tensor<T> O = ad::Tensor<T>::Zero(9, 3);
    for (int i = 0; i < 3; ++i)
      for (int c = 0; c < 3; ++c) O(3 * i + c, c) = T(joints[j].offset(i));
    position[j] = ad::matmul(world[parent], tape.constant(O)) + position[parent];
    // Rw_j = expmap(a_j) · Rw_parent
    world[j] = ad::rowwise_matmul(ad::slice_cols(local, 9 * j, 9), world[parent], 3, 3, 3);
  }
  return ad::concat_cols(position);
}

}  // namespace wae
