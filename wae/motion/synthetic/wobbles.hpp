#pragma once
// Small wobbles on every degree of freedom, so that no used dim is ever constant and no two
// cycles are quite the same. Inline, as the rest of the generator's small helpers: the compiler
// contracts a·b + c into one fused multiply-add only where it sees both, so where these are inlined
// decides the motions' last bits (the data set is meant to stay bit-identical).

#include <algorithm>
#include <random>

#include "wae/motion/synthetic/body.hpp"
#include "wae/motion/synthetic/curves.hpp"

namespace wae::synthetic {

enum class Planted {
  by_ik,      // walking: inverse kinematics places the legs and the pelvis may move freely
  both_feet,  // standing: the legs wobble together and the pelvis only tilts, so both feet stay put
};

struct Wobbles {
  Wobble spine[3], chest[3], neck[3], head[3], pelvis[3];
  Wobble hip_flexion, hip_abduction, knee;
  Wobble clavicle[2][3], shoulder[2][3], elbow[2], wrist[2][3];

  // Draws every wobble's frequencies, phases and weights from rng, in a fixed order.
  Wobbles(std::mt19937_64& rng, double amp);
  // Adds the wobbles at time t (s) to b's angles.
  void apply(Body& b, double t, Planted planted) const;
};

namespace detail {

inline void add(double t, const Wobble* w, double& a, double& b, double& c) {
  a += w[0](t);
  b += w[1](t);
  c += w[2](t);
}

}  // namespace detail

inline Wobbles::Wobbles(std::mt19937_64& rng, double amp) {
  for (Wobble* group : {spine, chest, neck, head, pelvis})
    for (int k = 0; k < 3; ++k) group[k] = Wobble(rng, amp);
  hip_flexion = Wobble(rng, 0.5 * amp);
  hip_abduction = Wobble(rng, 0.3 * amp);
  knee = Wobble(rng, 0.5 * amp);
  for (int s = 0; s < 2; ++s) {
    for (int k = 0; k < 3; ++k) {
      clavicle[s][k] = Wobble(rng, amp);
      shoulder[s][k] = Wobble(rng, 1.5 * amp);
      wrist[s][k] = Wobble(rng, 3.0 * amp);
    }
    elbow[s] = Wobble(rng, 1.5 * amp);
  }
}

inline void Wobbles::apply(Body& b, double t, Planted planted) const {
  detail::add(t, spine, b.spine_lean, b.spine_bend, b.spine_twist);
  detail::add(t, chest, b.chest_lean, b.chest_bend, b.chest_twist);
  detail::add(t, neck, b.neck_lean, b.neck_bend, b.neck_turn);
  detail::add(t, head, b.head_lean, b.head_tilt, b.head_turn);
  b.pelvis_tilt += pelvis[0](t);
  if (planted == Planted::by_ik) {
    b.pelvis_obliquity += pelvis[1](t);
    b.pelvis_rotation += pelvis[2](t);
  } else {
    // The same flexion on both legs and a parallel sideways tilt: the feet keep their places.
    for (Leg* l : {&b.left, &b.right}) {
      l->hip_flexion += hip_flexion(t);
      l->knee = std::max(0.0, l->knee + knee(t));
    }
    b.left.hip_abduction += hip_abduction(t);
    b.right.hip_abduction -= hip_abduction(t);
  }
  Arm* arms[2] = {&b.left_arm, &b.right_arm};
  for (int s = 0; s < 2; ++s) {
    Arm& a = *arms[s];
    detail::add(t, clavicle[s], a.clavicle, a.clavicle_forward, a.clavicle_roll);
    detail::add(t, shoulder[s], a.flexion, a.abduction, a.twist);
    detail::add(t, wrist[s], a.wrist_flexion, a.wrist_deviation, a.wrist_twist);
    a.elbow = std::max(0.0, a.elbow + elbow[s](t));
  }
}

}  // namespace wae::synthetic
