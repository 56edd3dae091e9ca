#pragma once
// The body of the synthetic motions, in anatomical angles (degrees), and its frame of 99 numbers.
//
// Rotations are column-vector ones in the parent's frame; in the rest pose every frame is the
// root's: x to the body's left, y up, z forward. Rx(+a) tilts an upward bone forward and a downward
// bone backward, and Rx(−a) lifts the toes. Left and right are mirror images (x → −x), which turns
// Rz(a) into Rz(−a) and Ry(a) into Ry(−a) and leaves Rx alone; `s` is +1 left, −1 right.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <optional>

#include "wae/motion/skeleton.hpp"
#include "wae/motion/synthetic.hpp"
#include "wae/motion/synthetic/curves.hpp"

namespace wae::synthetic {

inline Eigen::Matrix3d Rx(double deg) {
  return Eigen::AngleAxisd(rad(deg), Eigen::Vector3d::UnitX()).toRotationMatrix();
}
inline Eigen::Matrix3d Ry(double deg) {
  return Eigen::AngleAxisd(rad(deg), Eigen::Vector3d::UnitY()).toRotationMatrix();
}
inline Eigen::Matrix3d Rz(double deg) {
  return Eigen::AngleAxisd(rad(deg), Eigen::Vector3d::UnitZ()).toRotationMatrix();
}

struct Leg {
  double hip_flexion = 0, hip_abduction = 0, hip_rotation = 0;  // relative to the pelvis
  std::optional<Eigen::Matrix3d> hip;  // if set, the hip's rotation itself (from inverse kinematics)
  double knee = 0;                     // flexion, ≥ 0
  // The foot in the world (the ankle is solved for it): yaw from the body's heading (+ turns the
  // toes to the left) and pitch (0 flat, + toes up).
  double foot_yaw = 0, foot_pitch = 0;
  double toe = 0;  // toes bent up from the foot, ≥ 0
};

struct Arm {
  double clavicle = 0, clavicle_forward = 0, clavicle_roll = 0;  // elevation, protraction, roll
  double flexion = 0, abduction = 10, twist = 0;                 // upper arm relative to the chest
  double elbow = 15;                                             // flexion, ≥ 0
  double wrist_flexion = 0, wrist_deviation = 0, wrist_twist = 0;
};

struct Body {
  double heading = 0;  // yaw of the walking direction in the world
  double pelvis_tilt = 0, pelvis_obliquity = 0, pelvis_rotation = 0;
  Leg left, right;
  double spine_lean = 0, spine_bend = 0, spine_twist = 0;
  double chest_lean = 0, chest_bend = 0, chest_twist = 0;
  double neck_lean = 0, neck_bend = 0, neck_turn = 0;
  double head_lean = 0, head_tilt = 0, head_turn = 0;
  Arm left_arm, right_arm;
};

// The skeleton's joints that a leg's and an arm's angles set.
struct LegJoints {
  int hip, knee, ankle, toe;
};
struct ArmJoints {
  int clavicle, shoulder, elbow, wrist;
};
inline constexpr LegJoints kRightLeg{joint::right_up_leg, joint::right_leg, joint::right_foot, joint::right_toe_base};
inline constexpr LegJoints kLeftLeg{joint::left_up_leg, joint::left_leg, joint::left_foot, joint::left_toe_base};
inline constexpr ArmJoints kLeftArm{joint::left_shoulder, joint::left_arm, joint::left_fore_arm, joint::left_hand};
inline constexpr ArmJoints kRightArm{joint::right_shoulder, joint::right_arm, joint::right_fore_arm, joint::right_hand};

// The pelvis's orientation in the world (a column rotation).
Eigen::Matrix3d pelvis_orientation(const Body& b);

// The 99 numbers of one body: dims 0-2 zero (the motions place the root), dims 3-5 the pelvis's
// absolute orientation, then each joint's local exponential map.
Eigen::RowVectorXd body_frame(const Body& b);

// A person's resting posture: arms hanging, a slight lean balanced by the neck and head.
inline Body standing(const MotionStyle& style) {
  Body b;
  b.left.foot_yaw = style.toe_out;
  b.right.foot_yaw = -style.toe_out;
  b.spine_lean = 0.6 * style.trunk_lean;
  b.chest_lean = 0.4 * style.trunk_lean;
  b.neck_lean = 8.0;
  b.head_lean = -8.0 - style.trunk_lean;
  for (Arm* a : {&b.left_arm, &b.right_arm}) {
    a->abduction = style.shoulder_width;
    a->elbow = style.elbow;
    a->twist = 10.0;
  }
  for (Leg* l : {&b.left, &b.right}) {
    l->hip_flexion = 2.0;
    l->knee = 3.0;
    l->hip_rotation = 0.5 * style.toe_out;
  }
  return b;
}

// The pelvis starts level, as the captured files' first frame (the identity): subtracts `weight` ×
// the first frame's pelvis angles, a weight that fades from 1 to 0 within half a second.
inline void level_pelvis(Body& b, const Body& first, double weight) {
  b.pelvis_tilt -= weight * first.pelvis_tilt;
  b.pelvis_obliquity -= weight * first.pelvis_obliquity;
  b.pelvis_rotation -= weight * first.pelvis_rotation;
}

}  // namespace wae::synthetic
