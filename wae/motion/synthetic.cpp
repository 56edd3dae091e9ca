#include "wae/motion/synthetic.hpp"

#include <fmt/format.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>
#include <filesystem>
#include <optional>
#include <stdexcept>
#include <utility>

#include "nn/io/atomic_file.hpp"
#include "wae/motion/rotation.hpp"

namespace wae {

namespace {

constexpr double kPi = 3.14159265358979323846;
double rad(double deg) { return deg * kPi / 180.0; }

// ---- randomness: only the generator's raw 64-bit outputs, for the same numbers everywhere ----

// Uniform in [lo, hi) from the top 53 bits of one output.
double uniform(std::mt19937_64& rng, double lo = 0.0, double hi = 1.0) {
  return lo + (hi - lo) * static_cast<double>(rng() >> 11) * 0x1.0p-53;
}

std::uint64_t splitmix64(std::uint64_t x) {
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}
std::uint64_t mix(std::uint64_t a, std::uint64_t b) { return splitmix64(splitmix64(a) ^ b); }
std::uint64_t hash_string(const std::string& s) {
  std::uint64_t h = 0xcbf29ce484222325ULL;  // FNV-1a
  for (unsigned char c : s) h = (h ^ c) * 0x100000001b3ULL;
  return h;
}

// ---- smooth curves ----

// 0 below a, 1 above b, the cubic 3s² − 2s³ between.
double smoothstep(double a, double b, double x) {
  const double s = std::clamp((x - a) / (b - a), 0.0, 1.0);
  return s * s * (3.0 - 2.0 * s);
}

// sin(π s) for s = (x − a)/(b − a) inside [a, b], else 0: a hump over a transition.
double hump(double a, double b, double x) {
  const double s = (x - a) / (b - a);
  return (s <= 0.0 || s >= 1.0) ? 0.0 : std::sin(kPi * s);
}

// A slow random wander: amp · Σ_k w_k sin(2π f_k t + φ_k), three terms with frequencies in
// [lo, hi] Hz and weights summing to 1, so it stays within ±amp.
class Wobble {
 public:
  Wobble() = default;
  Wobble(std::mt19937_64& rng, double amp, double lo = 0.15, double hi = 1.2) : amp_(amp) {
    double total = 0;
    for (int k = 0; k < 3; ++k) {
      f_[k] = uniform(rng, lo, hi);
      phase_[k] = uniform(rng, 0.0, 2.0 * kPi);
      w_[k] = uniform(rng, 0.3, 1.0);
      total += w_[k];
    }
    for (double& w : w_) w /= total;
  }
  double operator()(double t) const {
    double v = 0;
    for (int k = 0; k < 3; ++k) v += w_[k] * std::sin(2.0 * kPi * f_[k] * t + phase_[k]);
    return amp_ * v;
  }

 private:
  double amp_ = 0;
  std::array<double, 3> f_{}, phase_{}, w_{};
};

// ---- the body, in anatomical angles (degrees) ----
//
// Rotations are column-vector ones in the parent's frame; in the rest pose every frame is the
// root's: x to the body's left, y up, z forward. Rx(+a) tilts an upward bone forward and a downward
// bone backward, and Rx(−a) lifts the toes. Left and right are mirror images (x → −x), which turns
// Rz(a) into Rz(−a) and Ry(a) into Ry(−a) and leaves Rx alone; `s` is +1 left, −1 right.

Eigen::Matrix3d Rx(double deg) { return Eigen::AngleAxisd(rad(deg), Eigen::Vector3d::UnitX()).toRotationMatrix(); }
Eigen::Matrix3d Ry(double deg) { return Eigen::AngleAxisd(rad(deg), Eigen::Vector3d::UnitY()).toRotationMatrix(); }
Eigen::Matrix3d Rz(double deg) { return Eigen::AngleAxisd(rad(deg), Eigen::Vector3d::UnitZ()).toRotationMatrix(); }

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

// The 99 numbers of one body: dims 0-2 zero (place_on_ground fills the root's path), dims 3-5 the
// pelvis's absolute orientation, then each joint's local exponential map. The row-vector matrix of
// a column rotation C is Cᵀ. 1-DOF joints (knees, toes, elbows) get pure x rotations, so their y
// and z dims are exactly 0, as in the captured files.
Eigen::RowVectorXd body_frame(const Body& b) {
  Eigen::RowVectorXd f = Eigen::RowVectorXd::Zero(kFrameDims);
  auto set = [&](int joint, const Eigen::Matrix3d& C) {
    f.segment<3>(expmap_dim(joint)) = matrix_to_expmap(C.transpose()).transpose();
  };
  // A pure Rx(deg), whose row-vector matrix Rx(−deg) has the exponential map (−deg, 0, 0).
  auto set_x = [&](int joint, double deg) { f(expmap_dim(joint)) = -rad(deg); };

  const Eigen::Matrix3d pelvis = Ry(b.heading) * Rx(b.pelvis_tilt) * Rz(b.pelvis_obliquity) * Ry(b.pelvis_rotation);
  set(0, pelvis);

  auto leg = [&](const Leg& l, double s, int hip_j) {
    const Eigen::Matrix3d hip =
        l.hip ? *l.hip : Eigen::Matrix3d(Rx(-l.hip_flexion) * Rz(s * l.hip_abduction) * Ry(s * l.hip_rotation));
    set(hip_j, hip);
    set_x(hip_j + 1, l.knee);
    // The ankle takes whatever turns the shank into the foot's world orientation: the foot is set
    // in the world, so a stance foot is flat however the leg above it moves.
    const Eigen::Matrix3d shank = pelvis * hip * Rx(l.knee);
    const Eigen::Matrix3d foot = Ry(b.heading + l.foot_yaw) * Rx(-l.foot_pitch);
    set(hip_j + 2, shank.transpose() * foot);
    set_x(hip_j + 3, -l.toe);
  };
  leg(b.right, -1.0, 1);
  leg(b.left, 1.0, 6);

  set(11, Rx(b.spine_lean) * Rz(b.spine_bend) * Ry(b.spine_twist));
  set(12, Rx(b.chest_lean) * Rz(b.chest_bend) * Ry(b.chest_twist));
  set(13, Rx(b.neck_lean) * Rz(b.neck_bend) * Ry(b.neck_turn));
  set(14, Rx(b.head_lean) * Rz(b.head_tilt) * Ry(b.head_turn));

  auto arm = [&](const Arm& a, double s, int clavicle_j) {
    // The clavicle turns the shoulder's bone from straight up to the side, ~20° below horizontal.
    const Eigen::Matrix3d clavicle = Ry(-s * a.clavicle_forward) * Rz(-s * (110.0 - a.clavicle)) * Rx(a.clavicle_roll);
    set(clavicle_j, clavicle);
    // The upper arm hangs (abduction from straight down), then swings forward (flexion), about
    // the chest's axes; its own rotation is what is left after the clavicle's.
    const Eigen::Matrix3d upper = Rx(-a.flexion) * Rz(-s * (180.0 - a.abduction)) * Ry(-s * a.twist);
    set(clavicle_j + 1, clavicle.transpose() * upper);
    set_x(clavicle_j + 2, a.elbow);
    set(clavicle_j + 3, Rx(-a.wrist_flexion) * Rz(s * a.wrist_deviation) * Ry(-s * a.wrist_twist));
  };
  arm(b.left_arm, 1.0, 16);
  arm(b.right_arm, -1.0, 24);
  return f;
}

constexpr int kFootJoints[] = {3, 4, 5, 8, 9, 10};  // ankles, toes, toe tips

// Fills dims 0-2 of absolute frames (pelvis orientation in dims 3-5) so that the lowest foot
// joint is on the floor and, while it stays the lowest, does not slide; then turns the absolute
// root into the files' per-frame increments. The floor is where the lowest foot joint is at frame
// 0, with the root at the origin.
Frames place_on_ground(Frames absolute) {
  const Eigen::Index T = absolute.rows();
  std::vector<Pose> q(static_cast<std::size_t>(T));
  for (Eigen::Index t = 0; t < T; ++t) q[t] = forward_kinematics(absolute.row(t));  // root at 0
  auto lowest = [&](Eigen::Index t) {
    int best = kFootJoints[0];
    for (int j : kFootJoints)
      if (q[t](j, 1) < q[t](best, 1)) best = j;
    return best;
  };
  const double floor = q[0](lowest(0), 1);
  Eigen::RowVector3d p = Eigen::RowVector3d::Zero();
  for (Eigen::Index t = 0; t < T; ++t) {
    const int c = lowest(t);
    if (t > 0) {
      // The standing joint keeps its place: p_t + q_c(t) = p_{t−1} + q_c(t−1) across the floor.
      p(0) += q[t - 1](c, 0) - q[t](c, 0);
      p(2) += q[t - 1](c, 2) - q[t](c, 2);
    }
    p(1) = floor - q[t](c, 1);
    absolute.row(t).head<3>() = p;
  }
  return differentiate_root(absolute);
}

// The pelvis starts level and facing +z, as the captured files' first frame (the identity): its
// oscillations' initial values fade out within half a second (time constant 0.15 s).
void start_level(std::vector<Body>& bodies) {
  if (bodies.empty()) return;
  const Body first = bodies.front();
  for (std::size_t t = 0; t < bodies.size(); ++t) {
    const double fade = std::exp(-static_cast<double>(t) / kSyntheticHz / 0.15);
    bodies[t].heading -= first.heading;
    bodies[t].pelvis_tilt -= fade * first.pelvis_tilt;
    bodies[t].pelvis_obliquity -= fade * first.pelvis_obliquity;
    bodies[t].pelvis_rotation -= fade * first.pelvis_rotation;
  }
}

// Small wobbles on every degree of freedom, so that no used dim is ever constant and no two
// cycles are quite the same.
enum class Planted {
  by_ik,      // walking: inverse kinematics places the legs and the pelvis may move freely
  both_feet,  // standing: the legs wobble together and the pelvis only tilts, so both feet stay put
};

struct Wobbles {
  Wobble spine[3], chest[3], neck[3], head[3], pelvis[3];
  Wobble hip_flexion, hip_abduction, knee;
  Wobble clavicle[2][3], shoulder[2][3], elbow[2], wrist[2][3];

  Wobbles(std::mt19937_64& rng, double amp) {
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

  void apply(Body& b, double t, Planted planted) const {
    add(t, spine, b.spine_lean, b.spine_bend, b.spine_twist);
    add(t, chest, b.chest_lean, b.chest_bend, b.chest_twist);
    add(t, neck, b.neck_lean, b.neck_bend, b.neck_turn);
    add(t, head, b.head_lean, b.head_tilt, b.head_turn);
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
      add(t, clavicle[s], a.clavicle, a.clavicle_forward, a.clavicle_roll);
      add(t, shoulder[s], a.flexion, a.abduction, a.twist);
      add(t, wrist[s], a.wrist_flexion, a.wrist_deviation, a.wrist_twist);
      a.elbow = std::max(0.0, a.elbow + elbow[s](t));
    }
  }

 private:
  static void add(double t, const Wobble* w, double& a, double& b, double& c) {
    a += w[0](t);
    b += w[1](t);
    c += w[2](t);
  }
};

// A person's resting posture: arms hanging, a slight lean balanced by the neck and head.
Body standing(const MotionStyle& style) {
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

// ---- walking ----
//
// The feet lead: each foot has footprints on the floor (where the path is when the body passes
// over it, a little to its side), stays on its footprint through the stance (heel first, flat,
// then the heel rising about the toes until toe-off) and swings to the next one clear of the floor.
// The pelvis follows the path, as high as the stance legs allow; inverse kinematics gives the hips
// and knees (so the knee's ~55° in swing and its small flexion while loading come from the
// geometry, not from a curve). Arms, torso and head swing with the gait's phase.
//
// Phases: one gait cycle per unit of phase, from the right heel's strike; the left leg runs half a
// cycle behind. Stance is the first 62 % of a leg's cycle.

constexpr double kStance = 0.62;     // toe-off
constexpr double kMidStance = 0.25;  // when the pelvis passes over the foot
constexpr double kHeelRise = 0.38;   // the heel starts to rise
constexpr double kToeOffPitch = -45.0, kStrikePitch = 15.0;

// The foot's pitch (degrees, + toes up) at phase q ∈ [0, 1) of its leg's cycle.
double foot_pitch_at(double q) {
  if (q < kStance)
    return kStrikePitch * (1.0 - smoothstep(0.0, 0.07, q)) + kToeOffPitch * smoothstep(kHeelRise, kStance, q);
  const double s = (q - kStance) / (1.0 - kStance);
  return kToeOffPitch * (1.0 - smoothstep(0.0, 0.5, s)) + kStrikePitch * smoothstep(0.5, 1.0, s);
}

// The toes' bend at phase q: flat on the floor while the heel rises, relaxing early in the swing.
double toe_bend_at(double q) {
  if (q < kStance) return std::max(0.0, -foot_pitch_at(q));
  return -kToeOffPitch * (1.0 - smoothstep(0.0, 0.3, (q - kStance) / (1.0 - kStance)));
}

// Height of the foot's lowest point (ankle, toe, toe tip) above the ankle, for pitch and toe bend.
double foot_lowest(double pitch, double toe, double foot, double toes) {
  const double to_toe = foot * std::sin(rad(pitch));
  return std::min({0.0, to_toe, to_toe + toes * std::sin(rad(pitch + toe))});
}

double min_jerk(double s) { return s * s * s * (10.0 - 15.0 * s + 6.0 * s * s); }

// A soft minimum, below both and within τ·ln 2 of the smaller.
double soft_min(double a, double b, double tau) {
  return std::min(a, b) - tau * std::log1p(std::exp(-std::abs(a - b) / tau));
}

// Hip and knee for the ankle to reach A from the hip H with the knee bending forward (towards
// `forward`): the thigh's world rotation (its bone along −y, its x the knee's axis) and the knee's
// flexion. Out of reach, the leg points at A as straight as allowed.
struct LegSolution {
  Eigen::Matrix3d thigh;
  double knee;  // degrees
};
LegSolution solve_leg(const Eigen::Vector3d& H, const Eigen::Vector3d& A, const Eigen::Vector3d& forward, double L1,
                      double L2, double min_knee) {
  const Eigen::Vector3d v = A - H;
  const double d_max = std::sqrt(L1 * L1 + L2 * L2 + 2.0 * L1 * L2 * std::cos(rad(min_knee)));
  const double d = std::clamp(v.norm(), std::abs(L1 - L2) + 1.0, d_max);
  const Eigen::Vector3d along = v.normalized();
  // Law of cosines: the knee's inner angle γ (flexion π − γ), and the thigh's angle α from H→A.
  const double gamma = std::acos(std::clamp((L1 * L1 + L2 * L2 - d * d) / (2.0 * L1 * L2), -1.0, 1.0));
  const double alpha = std::acos(std::clamp((L1 * L1 + d * d - L2 * L2) / (2.0 * L1 * d), -1.0, 1.0));
  const Eigen::Vector3d f = (forward - forward.dot(along) * along).normalized();
  const Eigen::Vector3d u = std::cos(alpha) * along + std::sin(alpha) * f;  // hip → knee
  const Eigen::Vector3d z = (f - f.dot(u) * u).normalized();
  const Eigen::Vector3d y = -u;
  Eigen::Matrix3d C;
  C.col(0) = y.cross(z);
  C.col(1) = y;
  C.col(2) = z;
  return {C, (kPi - gamma) * 180.0 / kPi};
}

Frames walk(double seconds, std::mt19937_64& rng, const MotionStyle& style) {
  const int T = static_cast<int>(std::lround(seconds * kSyntheticHz));
  const auto& skeleton = h36m_skeleton();
  const double phase0 = uniform(rng);
  const double cadence_period = uniform(rng, 8.0, 20.0), cadence_phase = uniform(rng, 0, 2 * kPi);
  const double turn_mean = uniform(rng, -12.0, 12.0), turn_amp = uniform(rng, 5.0, 20.0);
  const double turn_period = uniform(rng, 6.0, 14.0), turn_phase = uniform(rng, 0, 2 * kPi);
  const double foot_width = uniform(rng, 70.0, 100.0), clearance = style.foot_clearance;
  const Wobble stride_wander(rng, 0.06, 0.03, 0.15), arm_wander(rng, 0.2, 0.03, 0.2);
  const Wobbles wobbles(rng, 1.0);

  // Phase, heading and path on a grid reaching 3 s beyond both ends (footprints of steps that
  // began before the first frame or end after the last); index n ↔ time (n − pad)/50.
  const int pad = static_cast<int>(3 * kSyntheticHz), N = T + 2 * pad;
  std::vector<double> phase(N), heading(N), step(N);
  std::vector<Eigen::Vector3d> path(N);
  double p = 0, h = 0;
  for (int n = 0; n < N; ++n) {
    const double t = (n - pad) / kSyntheticHz;
    const double cadence = style.cadence * (1.0 + 0.04 * std::sin(2.0 * kPi * t / cadence_period + cadence_phase));
    step[n] = 620.0 * style.stride * (1.0 + stride_wander(t));  // mm
    phase[n] = p;
    heading[n] = h;
    p += cadence / 120.0 / kSyntheticHz;
    h += (turn_mean + turn_amp * std::sin(2.0 * kPi * t / turn_period + turn_phase)) / kSyntheticHz;
  }
  const double p_at0 = phase[pad], h_at0 = heading[pad];
  for (int n = 0; n < N; ++n) {
    phase[n] += phase0 - p_at0;
    heading[n] -= h_at0;  // facing +z at the first frame
  }
  // The path advances a step per half cycle: speed = 2 · step · cycles per second.
  Eigen::Vector3d x = Eigen::Vector3d::Zero();
  for (int n = 0; n < N; ++n) {
    path[n] = x;
    const double speed = 2.0 * step[n] * (n + 1 < N ? phase[n + 1] - phase[n] : phase[n] - phase[n - 1]);
    x += speed * (Ry(heading[n]) * Eigen::Vector3d::UnitZ());
  }
  const Eigen::Vector3d x_at0 = path[pad];
  for (Eigen::Vector3d& q : path) q -= x_at0;

  // Path point and heading when the (monotone) phase reaches `target`.
  auto at_phase = [&](double target) {
    const auto it = std::lower_bound(phase.begin(), phase.end(), target);
    const int n = std::clamp(static_cast<int>(it - phase.begin()), 1, N - 1);
    const double w = std::clamp((target - phase[n - 1]) / (phase[n] - phase[n - 1]), 0.0, 1.0);
    return std::make_pair(Eigen::Vector3d((1 - w) * path[n - 1] + w * path[n]),
                          (1 - w) * heading[n - 1] + w * heading[n]);
  };
  struct Footprint {
    Eigen::Vector3d ankle;  // on the floor, y = 0
    double yaw;             // of the foot, degrees
  };
  // Footprint k of a leg (s = +1 left, −1 right; its cycle starts at phase offset o): beside the
  // path where the pelvis is at mid-stance.
  auto footprint = [&](double s, double o, double k) {
    const auto [where, yaw] = at_phase(k + kMidStance - o);
    return Footprint{where + Ry(yaw) * Eigen::Vector3d(s * foot_width, 0, 0), yaw + s * style.toe_out};
  };
  struct Target {
    Eigen::Vector3d ankle;
    double yaw, pitch, toe;
    double weight;    // how much this leg limits the pelvis's height: 1 from late swing to mid-stance
    double min_knee;  // the knee's flexion when it does: ~15° while loading
  };
  const double foot = skeleton[4].offset.norm(), toes = skeleton[5].offset.norm();
  auto target = [&](double s, double o, double leg_phase) {
    const double k = std::floor(leg_phase), q = leg_phase - k;
    const double pitch = foot_pitch_at(q), toe = toe_bend_at(q);
    // The ankle of a foot on footprint F with the given pitch: turning about the ankle when the
    // toes are up, about the toe joint (which stays on the floor) when the heel is up.
    auto on_print = [&](const Footprint& F, double pitch_deg) {
      if (pitch_deg >= 0.0) return F.ankle;
      const Eigen::Matrix3d yaw = Ry(F.yaw);
      return Eigen::Vector3d(F.ankle + yaw * Eigen::Vector3d(0, 0, foot) -
                             yaw * Rx(-pitch_deg) * Eigen::Vector3d(0, 0, foot));
    };
    const Footprint F = footprint(s, o, k);
    // In stance the leg bears the pelvis until the other foot has struck, then lets it go (the
    // knee bends into the push-off).
    const double min_knee = 4.0 + 11.0 * hump(0.0, 0.3, q) + 36.0 * smoothstep(0.3, kStance, q);
    if (q < kStance) return Target{on_print(F, pitch), F.yaw, pitch, toe, 1.0 - smoothstep(0.45, kStance, q), min_knee};
    // Swing: across the floor by a minimum-jerk path from toe-off to the next strike, high enough
    // that the lowest point of the foot clears the floor by `clearance` at mid-swing.
    const double sw = (q - kStance) / (1.0 - kStance);
    const Footprint next = footprint(s, o, k + 1);
    const Eigen::Vector3d from = on_print(F, kToeOffPitch);
    Eigen::Vector3d A = from + min_jerk(sw) * (next.ankle - from);
    A.y() = clearance * std::sin(kPi * sw) - foot_lowest(pitch, toe, foot, toes);
    // It takes the pelvis again as it reaches for the next print.
    return Target{A, F.yaw + min_jerk(sw) * (next.yaw - F.yaw), pitch, toe, smoothstep(0.3, 0.6, sw), 4.0};
  };

  Frames f(T, kFrameDims);
  Eigen::Vector3d root0 = Eigen::Vector3d::Zero();
  std::array<double, 3> first_pelvis{};
  for (int m = 0; m < T; ++m) {
    const int n = m + pad;
    const double t = m / kSyntheticHz, ph = phase[n];
    const double fade = 1.0 - std::exp(-t / 0.15);  // the pelvis starts level (as the files' first frame)
    const double stride = style.stride * (1.0 + stride_wander(t));
    Body b = standing(style);
    b.heading = heading[n];
    // Pelvis: a forward tilt twice a cycle, the swing side dropping, a yaw with the swinging leg,
    // a sway over the stance foot.
    b.pelvis_tilt = 2.0 * std::sin(4.0 * kPi * ph);
    b.pelvis_obliquity = -3.0 * std::sin(2.0 * kPi * ph);
    b.pelvis_rotation = 5.0 * stride * std::cos(2.0 * kPi * ph);
    b.spine_twist = -0.4 * b.pelvis_rotation;
    b.chest_twist = -0.6 * b.pelvis_rotation;
    b.spine_lean += 2.0;  // a walker leans into the walk
    const double sway = -20.0 * std::sin(2.0 * kPi * ph);
    // Each arm swings with the opposite leg; the elbow bends more as the arm comes forward.
    auto arm = [&](Arm& a, double opposite_leg_phase) {
      const double forward = std::cos(2.0 * kPi * opposite_leg_phase);
      const double amp = style.arm_swing * (1.0 + arm_wander(t));
      a.flexion = 3.0 + amp * forward;
      a.elbow = style.elbow + 0.6 * amp * (0.5 + 0.5 * forward);
    };
    arm(b.left_arm, ph);
    arm(b.right_arm, ph + 0.5);
    b.head_lean += 1.0 * std::sin(4.0 * kPi * ph);  // a small nod with each step
    wobbles.apply(b, t, Planted::by_ik);
    if (m == 0) first_pelvis = {b.pelvis_tilt, b.pelvis_obliquity, b.pelvis_rotation};
    b.pelvis_tilt -= (1.0 - fade) * first_pelvis[0];
    b.pelvis_obliquity -= (1.0 - fade) * first_pelvis[1];
    b.pelvis_rotation -= (1.0 - fade) * first_pelvis[2];

    const Eigen::Matrix3d pelvis = Ry(b.heading) * Rx(b.pelvis_tilt) * Rz(b.pelvis_obliquity) * Ry(b.pelvis_rotation);
    const Target right = target(-1.0, 0.0, ph), left = target(1.0, 0.5, ph + 0.5);
    Eigen::Vector3d P = path[n] + Ry(b.heading) * Eigen::Vector3d(sway, 0, 0);
    // The pelvis as high as each weighted leg reaches with its knee bent by min_knee.
    auto limit = [&](const Target& g, int hip_j) {
      const double L1 = skeleton[hip_j + 1].offset.norm(), L2 = skeleton[hip_j + 2].offset.norm();
      const double reach = std::sqrt(L1 * L1 + L2 * L2 + 2.0 * L1 * L2 * std::cos(rad(g.min_knee)));
      const Eigen::Vector3d hip = pelvis * skeleton[hip_j].offset.transpose();
      const double dx = P.x() + hip.x() - g.ankle.x(), dz = P.z() + hip.z() - g.ankle.z();
      const double height = std::sqrt(std::max(0.0, reach * reach - dx * dx - dz * dz));
      return g.ankle.y() + height - hip.y() + (1.0 - g.weight) * 150.0;
    };
    P.y() = soft_min(limit(right, 1), limit(left, 6), 5.0);

    auto place = [&](Leg& l, const Target& g, int hip_j) {
      const Eigen::Vector3d H = P + pelvis * skeleton[hip_j].offset.transpose();
      const Eigen::Vector3d forward = Ry(0.5 * (b.heading + g.yaw)) * Eigen::Vector3d::UnitZ();
      const LegSolution sol =
          solve_leg(H, g.ankle, forward, skeleton[hip_j + 1].offset.norm(), skeleton[hip_j + 2].offset.norm(), 0.0);
      l.hip = pelvis.transpose() * sol.thigh;
      l.knee = sol.knee;
      l.foot_yaw = g.yaw - b.heading;
      l.foot_pitch = g.pitch;
      l.toe = g.toe;
    };
    place(b.right, right, 1);
    place(b.left, left, 6);
    f.row(m) = body_frame(b);
    if (m == 0) root0 = P;
    f.row(m).head<3>() = (P - root0).transpose();  // the root starts at the origin
  }
  return differentiate_root(f);
}

// ---- standing actions ----

// The weight shifting from foot to foot: both legs tilt sideways together (a parallelogram, so
// both feet stay flat on the floor) and the knees give a little.
void sway(Body& b, double t, double amp, double period, double phase) {
  const double d = amp * std::sin(2.0 * kPi * t / period + phase);
  b.right.hip_abduction -= d;
  b.left.hip_abduction += d;
  b.spine_bend -= 0.5 * d;
}

Frames wave(double seconds, std::mt19937_64& rng, const MotionStyle& style) {
  const int T = static_cast<int>(std::lround(seconds * kSyntheticHz));
  const double sway_amp = uniform(rng, 1.0, 3.0), sway_period = uniform(rng, 3.0, 6.0),
               sway_phase = uniform(rng, 0, 2 * kPi);
  // One or two waves: start, arm (+1 left, −1 right), raise, wave and lower times, frequency.
  struct Episode {
    double start, raise, waving, lower, freq, side, elbow_amp;
  };
  std::vector<Episode> episodes;
  double t0 = uniform(rng, 0.8, 2.0);
  while (true) {
    Episode e{t0,
              uniform(rng, 0.6, 0.9) / style.tempo,
              uniform(rng, 1.8, 3.5) / style.tempo,
              uniform(rng, 0.6, 0.9) / style.tempo,
              uniform(rng, 1.8, 2.6) * style.tempo,
              uniform(rng) < 0.75 ? -1.0 : 1.0,
              uniform(rng, 15.0, 25.0)};
    if (e.start + e.raise + e.waving + e.lower > seconds) break;
    episodes.push_back(e);
    t0 = e.start + e.raise + e.waving + e.lower + uniform(rng, 1.0, 2.5);
    if (episodes.size() == 2) break;
  }
  const Wobbles wobbles(rng, 1.0);
  std::vector<Body> bodies(static_cast<std::size_t>(T));
  for (int n = 0; n < T; ++n) {
    const double t = n / kSyntheticHz;
    Body b = standing(style);
    sway(b, t, sway_amp, sway_period, sway_phase);
    for (const Episode& e : episodes) {
      const double end = e.start + e.raise + e.waving + e.lower;
      const double up = smoothstep(e.start, e.start + e.raise, t) - smoothstep(end - e.lower, end, t);
      if (up <= 0.0) continue;
      // The upper arm rises to the side a little above horizontal and turns outwards by 90°, so
      // that the bent elbow holds the forearm up; the elbow then swings it side to side.
      const double waving =
          smoothstep(e.start + 0.5 * e.raise, e.start + e.raise, t) - smoothstep(end - e.lower, end - 0.5 * e.lower, t);
      const double swing = std::sin(2.0 * kPi * e.freq * (t - e.start));
      Arm& a = e.side > 0 ? b.left_arm : b.right_arm;
      a.flexion += 20.0 * up;
      a.abduction += (100.0 - a.abduction) * up;
      a.twist += (90.0 - a.twist) * up;
      a.elbow += (80.0 - a.elbow) * up + e.elbow_amp * waving * swing;
      a.wrist_deviation += 15.0 * waving * std::sin(2.0 * kPi * e.freq * (t - e.start) + 0.6);
      a.clavicle += 8.0 * up;
      b.neck_turn += 8.0 * e.side * up;  // a glance towards the hand
      b.spine_bend -= 3.0 * e.side * up;
    }
    wobbles.apply(b, t, Planted::both_feet);
    bodies[static_cast<std::size_t>(n)] = b;
  }
  start_level(bodies);
  Frames f(T, kFrameDims);
  for (int n = 0; n < T; ++n) f.row(n) = body_frame(bodies[static_cast<std::size_t>(n)]);
  return place_on_ground(std::move(f));
}

Frames sit_down(double seconds, std::mt19937_64& rng, const MotionStyle& style) {
  const int T = static_cast<int>(std::lround(seconds * kSyntheticHz));
  const double down = uniform(rng, 0.8, 1.8), down_time = uniform(rng, 1.8, 2.4) / style.tempo;
  const double seated = uniform(rng, 2.5, 4.5), up_time = uniform(rng, 1.6, 2.2) / style.tempo;
  const double up = down + down_time + seated;
  const double seat_hip = uniform(rng, 85.0, 95.0), seat_knee = uniform(rng, 85.0, 100.0);
  const double lean_peak = uniform(rng, 25.0, 40.0);
  const double sway_amp = uniform(rng, 0.5, 1.5), sway_period = uniform(rng, 3.0, 6.0),
               sway_phase = uniform(rng, 0, 2 * kPi);
  const Wobbles wobbles(rng, 1.0);
  std::vector<Body> bodies(static_cast<std::size_t>(T));
  for (int n = 0; n < T; ++n) {
    const double t = n / kSyntheticHz;
    Body b = standing(style);
    // u: 0 standing, 1 seated; m: a hump over each transition, when the trunk leans forward to
    // carry the weight over the feet.
    const double u = smoothstep(down, down + down_time, t) - smoothstep(up, up + up_time, t);
    const double m = std::max(hump(down, down + down_time, t), hump(up, up + up_time, t));
    sway(b, t, sway_amp * (1.0 - u), sway_period, sway_phase);
    b.pelvis_tilt = 12.0 * m + 4.0 * u;
    b.spine_lean += lean_peak * m;
    b.chest_lean += 0.3 * lean_peak * m;
    b.neck_lean -= 0.3 * lean_peak * m;
    b.head_lean -= 0.2 * lean_peak * m;
    for (Leg* l : {&b.left, &b.right}) {
      const double thigh = 2.0 + (seat_hip - 2.0) * u;       // forward angle in the world
      l->knee = 3.0 + (seat_knee - 3.0) * std::pow(u, 1.3);  // the knees lead: shanks tilt forward
      l->hip_flexion = thigh + b.pelvis_tilt;
      l->hip_rotation = 0.0;  // turned about its own axis, a bent leg would drag its foot sideways
      l->foot_pitch = 0.0;    // feet flat throughout
    }
    for (Arm* a : {&b.left_arm, &b.right_arm}) {
      a->flexion += 30.0 * u + 25.0 * m;  // forward for balance, then the hands rest on the thighs
      a->elbow += 45.0 * u + 10.0 * m;
    }
    wobbles.apply(b, t, Planted::both_feet);
    bodies[static_cast<std::size_t>(n)] = b;
  }
  start_level(bodies);
  Frames f(T, kFrameDims);
  for (int n = 0; n < T; ++n) f.row(n) = body_frame(bodies[static_cast<std::size_t>(n)]);
  return place_on_ground(std::move(f));
}

// 7 decimals, as the captured files; exact zeros as "0.0000000".
void append_value(std::string& out, double x) {
  if (x == 0.0) {
    out += "0.0000000";
    return;
  }
  out += fmt::format("{:.7f}", x);
}

}  // namespace

const std::vector<std::string>& synthetic_actions() {
  static const std::vector<std::string> names = {"walking", "greeting", "sittingdown"};
  return names;
}

MotionStyle random_style(std::mt19937_64& rng) {
  MotionStyle s;
  s.cadence = uniform(rng, 95.0, 125.0);
  s.stride = uniform(rng, 0.8, 1.2);
  s.foot_clearance = uniform(rng, 50.0, 90.0);
  s.arm_swing = uniform(rng, 8.0, 30.0);
  s.elbow = uniform(rng, 8.0, 25.0);
  s.trunk_lean = uniform(rng, 2.0, 8.0);
  s.toe_out = uniform(rng, 3.0, 10.0);
  s.shoulder_width = uniform(rng, 6.0, 14.0);
  s.tempo = uniform(rng, 0.85, 1.15);
  return s;
}

Frames synthesize(const std::string& action, double seconds, std::mt19937_64& rng, const MotionStyle& style) {
  if (!(seconds >= 0.1) || !std::isfinite(seconds))
    throw std::invalid_argument(fmt::format("synthesize: seconds must be at least 0.1, got {}", seconds));
  if (action == "walking") return walk(seconds, rng, style);
  if (action == "greeting") return wave(seconds, rng, style);
  if (action == "sittingdown") return sit_down(seconds, rng, style);
  throw std::invalid_argument(fmt::format("synthesize: unknown action '{}'; the synthetic actions are: {}", action,
                                          fmt::join(synthetic_actions(), ", ")));
}

Frames synthesize(const std::string& action, double seconds, std::mt19937_64& rng) {
  const MotionStyle style = random_style(rng);
  return synthesize(action, seconds, rng, style);
}

std::string format_expmap_text(const Frames& frames) {
  if (frames.cols() != kFrameDims)
    throw std::invalid_argument(fmt::format("format_expmap_text: frames must be [T, {}], got [{}, {}]", kFrameDims,
                                            frames.rows(), frames.cols()));
  if (!frames.allFinite()) throw std::invalid_argument("format_expmap_text: frames hold a NaN or an infinity");
  std::string out;
  out.reserve(static_cast<std::size_t>(frames.rows()) * 700);
  for (Eigen::Index t = 0; t < frames.rows(); ++t) {
    for (int d = 0; d < kFrameDims; ++d) {
      if (d > 0) out += ',';
      append_value(out, frames(t, d));
    }
    out += '\n';
  }
  return out;
}

void write_expmap_file(const std::string& path, const Frames& frames) {
  io::write_file_atomically(path, format_expmap_text(frames));
}

Frames synthetic_sequence(const SyntheticOptions& options, int subject, const std::string& action, int k) {
  std::mt19937_64 style_rng(mix(options.seed, static_cast<std::uint64_t>(subject)));
  const MotionStyle style = random_style(style_rng);
  std::mt19937_64 rng(mix(mix(mix(options.seed, static_cast<std::uint64_t>(subject)), hash_string(action)),
                          static_cast<std::uint64_t>(k)));
  return synthesize(action, action == "walking" ? options.walking_seconds : options.other_seconds, rng, style);
}

void write_synthetic_dataset(const std::string& dir, const SyntheticOptions& options) {
  if (options.sequences < 1)
    throw std::invalid_argument(
        fmt::format("write_synthetic_dataset: sequences must be >= 1, got {}", options.sequences));
  if (options.subjects.empty() || options.actions.empty())
    throw std::invalid_argument("write_synthetic_dataset: no subjects or no actions");
  for (int s : options.subjects)
    if (s < 0) throw std::invalid_argument(fmt::format("write_synthetic_dataset: subject {} is negative", s));
  for (const std::string& a : options.actions)
    if (std::find(synthetic_actions().begin(), synthetic_actions().end(), a) == synthetic_actions().end())
      throw std::invalid_argument(
          fmt::format("write_synthetic_dataset: unknown action '{}'; the synthetic actions are: {}", a,
                      fmt::join(synthetic_actions(), ", ")));
  for (int subject : options.subjects) {
    const std::filesystem::path folder = std::filesystem::path(dir) / fmt::format("S{}", subject);
    std::error_code ec;
    std::filesystem::create_directories(folder, ec);
    if (ec)
      throw std::runtime_error(
          fmt::format("write_synthetic_dataset: cannot create {}: {}", folder.string(), ec.message()));
    for (const std::string& action : options.actions)
      for (int k = 1; k <= options.sequences; ++k)
        write_expmap_file((folder / fmt::format("{}_{}.txt", action, k)).string(),
                          synthetic_sequence(options, subject, action, k));
  }
}

}  // namespace wae
