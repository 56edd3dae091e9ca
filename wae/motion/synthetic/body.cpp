#include "wae/motion/synthetic/body.hpp"

#include "wae/motion/rotation.hpp"

namespace wae::synthetic {

namespace {

// Joint `joint`'s dims hold the exponential map of C's row-vector matrix, Cᵀ.
void set_rotation(Eigen::RowVectorXd& f, int joint, const Eigen::Matrix3d& C) {
  f.segment<3>(expmap_dim(joint)) = matrix_to_expmap(C.transpose()).transpose();
}

// A pure Rx(deg), whose row-vector matrix Rx(−deg) has the exponential map (−deg, 0, 0): the y and
// z dims of the 1-DOF joints (knees, toes, elbows) stay exactly 0, as in the captured files.
void set_flexion(Eigen::RowVectorXd& f, int joint, double deg) { f(expmap_dim(joint)) = -rad(deg); }

void set_leg(Eigen::RowVectorXd& f, const Body& b, const Eigen::Matrix3d& pelvis, const Leg& l, double s,
             const LegJoints& j) {
  const Eigen::Matrix3d hip =
      l.hip ? *l.hip : Eigen::Matrix3d(Rx(-l.hip_flexion) * Rz(s * l.hip_abduction) * Ry(s * l.hip_rotation));
  set_rotation(f, j.hip, hip);
  set_flexion(f, j.knee, l.knee);
  // The ankle takes whatever turns the shank into the foot's world orientation: the foot is set
  // in the world, so a stance foot is flat however the leg above it moves.
  const Eigen::Matrix3d shank = pelvis * hip * Rx(l.knee);
  const Eigen::Matrix3d foot = Ry(b.heading + l.foot_yaw) * Rx(-l.foot_pitch);
  set_rotation(f, j.ankle, shank.transpose() * foot);
  set_flexion(f, j.toe, -l.toe);
}

void set_arm(Eigen::RowVectorXd& f, const Arm& a, double s, const ArmJoints& j) {
  // The clavicle turns the shoulder's bone from straight up to the side, ~20° below horizontal.
  const Eigen::Matrix3d clavicle = Ry(-s * a.clavicle_forward) * Rz(-s * (110.0 - a.clavicle)) * Rx(a.clavicle_roll);
  set_rotation(f, j.clavicle, clavicle);
  // The upper arm hangs (abduction from straight down), then swings forward (flexion), about
  // the chest's axes; its own rotation is what is left after the clavicle's.
  const Eigen::Matrix3d upper = Rx(-a.flexion) * Rz(-s * (180.0 - a.abduction)) * Ry(-s * a.twist);
  set_rotation(f, j.shoulder, clavicle.transpose() * upper);
  set_flexion(f, j.elbow, a.elbow);
  set_rotation(f, j.wrist, Rx(-a.wrist_flexion) * Rz(s * a.wrist_deviation) * Ry(-s * a.wrist_twist));
}

}  // namespace

Eigen::Matrix3d pelvis_orientation(const Body& b) {
  return Ry(b.heading) * Rx(b.pelvis_tilt) * Rz(b.pelvis_obliquity) * Ry(b.pelvis_rotation);
}

Eigen::RowVectorXd body_frame(const Body& b) {
  Eigen::RowVectorXd f = Eigen::RowVectorXd::Zero(kFrameDims);
  const Eigen::Matrix3d pelvis = pelvis_orientation(b);
  set_rotation(f, joint::hips, pelvis);
  set_leg(f, b, pelvis, b.right, -1.0, kRightLeg);
  set_leg(f, b, pelvis, b.left, 1.0, kLeftLeg);
  set_rotation(f, joint::spine, Rx(b.spine_lean) * Rz(b.spine_bend) * Ry(b.spine_twist));
  set_rotation(f, joint::spine1, Rx(b.chest_lean) * Rz(b.chest_bend) * Ry(b.chest_twist));
  set_rotation(f, joint::neck, Rx(b.neck_lean) * Rz(b.neck_bend) * Ry(b.neck_turn));
  set_rotation(f, joint::head, Rx(b.head_lean) * Rz(b.head_tilt) * Ry(b.head_turn));
  set_arm(f, b.left_arm, 1.0, kLeftArm);
  set_arm(f, b.right_arm, -1.0, kRightArm);
  return f;
}

}  // namespace wae::synthetic
