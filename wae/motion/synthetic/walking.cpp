// walking: a gait cycle (stance foot flat, heel rise and toe roll, knee flexion ~55° in swing, arms
// swinging against the legs, pelvis and torso counter-rotating) on a meandering path.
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

#include <algorithm>
#include <cmath>
#include <utility>
#include <vector>

#include "wae/motion/synthetic/motions.hpp"
#include "wae/motion/synthetic/wobbles.hpp"

namespace wae::synthetic {

namespace {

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

double bone(int joint) { return h36m_skeleton()[joint].offset.norm(); }

// How far a leg of thigh L1 and shank L2 reaches from hip to ankle with its knee bent by knee° (law
// of cosines on the knee's inner angle 180° − knee).
double reach(double L1, double L2, double knee) {
  return std::sqrt(L1 * L1 + L2 * L2 + 2.0 * L1 * L2 * std::cos(rad(knee)));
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
  const double d = std::clamp(v.norm(), std::abs(L1 - L2) + 1.0, reach(L1, L2, min_knee));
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

// A walk's randomness besides the style: drawn in this order, each once.
struct Gait {
  double phase0;                                        // the gait's phase at the first frame
  double cadence_period, cadence_phase;                 // the cadence's slow ±4 % drift
  double turn_mean, turn_amp, turn_period, turn_phase;  // the path's turning rate, degrees/s
  double foot_width;                                    // footprints beside the path, mm
};

// Phase, heading and path on a grid reaching 3 s beyond both ends (footprints of steps that began
// before the first frame or end after the last); index n ↔ time (n − pad)/50.
struct Route {
  int pad = 0;
  std::vector<double> phase, heading;
  std::vector<Eigen::Vector3d> path;

  Route(int T, const MotionStyle& style, const Gait& g, const Wobble& stride_wander) {
    pad = static_cast<int>(3 * kSyntheticHz);
    const int N = T + 2 * pad;
    phase.resize(N);
    heading.resize(N);
    path.resize(N);
    std::vector<double> step(N);
    double p = 0, h = 0;
    for (int n = 0; n < N; ++n) {
      const double t = (n - pad) / kSyntheticHz;
      const double cadence =
          style.cadence * (1.0 + 0.04 * std::sin(2.0 * kPi * t / g.cadence_period + g.cadence_phase));
      step[n] = 620.0 * style.stride * (1.0 + stride_wander(t));  // mm
      phase[n] = p;
      heading[n] = h;
      p += cadence / 120.0 / kSyntheticHz;
      h += (g.turn_mean + g.turn_amp * std::sin(2.0 * kPi * t / g.turn_period + g.turn_phase)) / kSyntheticHz;
    }
    const double p_at0 = phase[pad], h_at0 = heading[pad];
    for (int n = 0; n < N; ++n) {
      phase[n] += g.phase0 - p_at0;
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
  }

  // Path point and heading when the (monotone) phase reaches `target`.
  std::pair<Eigen::Vector3d, double> at_phase(double target) const {
    const int N = static_cast<int>(phase.size());
    const auto it = std::lower_bound(phase.begin(), phase.end(), target);
    const int n = std::clamp(static_cast<int>(it - phase.begin()), 1, N - 1);
    const double w = std::clamp((target - phase[n - 1]) / (phase[n] - phase[n - 1]), 0.0, 1.0);
    return std::make_pair(Eigen::Vector3d((1 - w) * path[n - 1] + w * path[n]),
                          (1 - w) * heading[n - 1] + w * heading[n]);
  }
};

struct Footprint {
  Eigen::Vector3d ankle;  // on the floor, y = 0
  double yaw;             // of the foot, degrees
};

// Where a foot should be, and how much its leg holds the pelvis up.
struct FootTarget {
  Eigen::Vector3d ankle;
  double yaw, pitch, toe;
  double weight;    // how much this leg limits the pelvis's height: 1 from late swing to mid-stance
  double min_knee;  // the knee's flexion when it does: ~15° while loading
};

// The feet's places through the gait: footprints beside the route, the stance on them, the swing
// between them.
class Feet {
 public:
  Feet(const Route& route, const MotionStyle& style, double foot_width)
      : route_(route),
        foot_width_(foot_width),
        toe_out_(style.toe_out),
        clearance_(style.foot_clearance),
        foot_(bone(joint::right_toe_base)),
        toes_(bone(joint::right_toe_base_site)) {}

  // The foot of leg side s (+1 left, −1 right), whose cycle starts at phase offset o, at the
  // phase leg_phase of the walk.
  FootTarget target(double s, double o, double leg_phase) const {
    const double k = std::floor(leg_phase), q = leg_phase - k;
    const double pitch = foot_pitch_at(q), toe = toe_bend_at(q);
    const Footprint F = footprint(s, o, k);
    // In stance the leg bears the pelvis until the other foot has struck, then lets it go (the
    // knee bends into the push-off).
    const double min_knee = 4.0 + 11.0 * hump(0.0, 0.3, q) + 36.0 * smoothstep(0.3, kStance, q);
    if (q < kStance)
      return FootTarget{on_print(F, pitch), F.yaw, pitch, toe, 1.0 - smoothstep(0.45, kStance, q), min_knee};
    // Swing: across the floor by a minimum-jerk path from toe-off to the next strike, high enough
    // that the lowest point of the foot clears the floor by `clearance` at mid-swing.
    const double sw = (q - kStance) / (1.0 - kStance);
    const Footprint next = footprint(s, o, k + 1);
    const Eigen::Vector3d from = on_print(F, kToeOffPitch);
    Eigen::Vector3d A = from + min_jerk(sw) * (next.ankle - from);
    A.y() = clearance_ * std::sin(kPi * sw) - foot_lowest(pitch, toe, foot_, toes_);
    // It takes the pelvis again as it reaches for the next print.
    return FootTarget{A, F.yaw + min_jerk(sw) * (next.yaw - F.yaw), pitch, toe, smoothstep(0.3, 0.6, sw), 4.0};
  }

 private:
  // Footprint k of a leg: beside the path where the pelvis is at mid-stance.
  Footprint footprint(double s, double o, double k) const {
    const auto [where, yaw] = route_.at_phase(k + kMidStance - o);
    return Footprint{where + Ry(yaw) * Eigen::Vector3d(s * foot_width_, 0, 0), yaw + s * toe_out_};
  }

  // The ankle of a foot on footprint F with the given pitch: turning about the ankle when the
  // toes are up, about the toe joint (which stays on the floor) when the heel is up.
  Eigen::Vector3d on_print(const Footprint& F, double pitch_deg) const {
    if (pitch_deg >= 0.0) return F.ankle;
    const Eigen::Matrix3d yaw = Ry(F.yaw);
    return Eigen::Vector3d(F.ankle + yaw * Eigen::Vector3d(0, 0, foot_) -
                           yaw * Rx(-pitch_deg) * Eigen::Vector3d(0, 0, foot_));
  }

  const Route& route_;
  double foot_width_, toe_out_, clearance_;
  double foot_, toes_;  // ankle → toe and toe → toe tip, mm
};

// Out of line, as walk() has always called them: the fused multiply-adds the compiler forms where it
// inlines (wobbles.hpp) decide the motions' last bits, and the data set stays bit-identical.
[[gnu::noinline]] void add_wobbles(const Wobbles& wobbles, Body& b, double t) { wobbles.apply(b, t, Planted::by_ik); }
[[gnu::noinline]] Body resting(const MotionStyle& style) { return standing(style); }

// The walker's pelvis, trunk, arms and head at gait phase ph and time t, before the legs.
Body upper_body(const MotionStyle& style, double heading, double ph, double stride, double arm_amp) {
  Body b = resting(style);
  b.heading = heading;
  // Pelvis: a forward tilt twice a cycle, the swing side dropping, a yaw with the swinging leg.
  b.pelvis_tilt = 2.0 * std::sin(4.0 * kPi * ph);
  b.pelvis_obliquity = -3.0 * std::sin(2.0 * kPi * ph);
  b.pelvis_rotation = 5.0 * stride * std::cos(2.0 * kPi * ph);
  b.spine_twist = -0.4 * b.pelvis_rotation;
  b.chest_twist = -0.6 * b.pelvis_rotation;
  b.spine_lean += 2.0;  // a walker leans into the walk
  // Each arm swings with the opposite leg; the elbow bends more as the arm comes forward.
  for (auto [arm, opposite_leg_phase] : {std::pair<Arm*, double>{&b.left_arm, ph}, {&b.right_arm, ph + 0.5}}) {
    const double forward = std::cos(2.0 * kPi * opposite_leg_phase);
    arm->flexion = 3.0 + arm_amp * forward;
    arm->elbow = style.elbow + 0.6 * arm_amp * (0.5 + 0.5 * forward);
  }
  b.head_lean += 1.0 * std::sin(4.0 * kPi * ph);  // a small nod with each step
  return b;
}

// The pelvis height P.y at which the leg `j` reaches its target with its knee bent by min_knee
// (pelvis at P, oriented `pelvis`), raised by up to 150 mm as the leg carries less weight.
double pelvis_height_limit(const FootTarget& g, const LegJoints& j, const Eigen::Matrix3d& pelvis,
                           const Eigen::Vector3d& P) {
  const double r = reach(bone(j.knee), bone(j.ankle), g.min_knee);
  const Eigen::Vector3d hip = pelvis * h36m_skeleton()[j.hip].offset.transpose();
  const double dx = P.x() + hip.x() - g.ankle.x(), dz = P.z() + hip.z() - g.ankle.z();
  const double height = std::sqrt(std::max(0.0, r * r - dx * dx - dz * dz));
  return g.ankle.y() + height - hip.y() + (1.0 - g.weight) * 150.0;
}

// Solves the leg `j` so that its ankle reaches the target, from the pelvis at P.
void place_leg(Leg& l, const FootTarget& g, const LegJoints& j, const Eigen::Matrix3d& pelvis, const Eigen::Vector3d& P,
               double heading) {
  const Eigen::Vector3d H = P + pelvis * h36m_skeleton()[j.hip].offset.transpose();
  const Eigen::Vector3d forward = Ry(0.5 * (heading + g.yaw)) * Eigen::Vector3d::UnitZ();
  const LegSolution sol = solve_leg(H, g.ankle, forward, bone(j.knee), bone(j.ankle), 0.0);
  l.hip = pelvis.transpose() * sol.thigh;
  l.knee = sol.knee;
  l.foot_yaw = g.yaw - heading;
  l.foot_pitch = g.pitch;
  l.toe = g.toe;
}

}  // namespace

Frames walk(double seconds, std::mt19937_64& rng, const MotionStyle& style) {
  const int T = static_cast<int>(std::lround(seconds * kSyntheticHz));
  // A braced list: its draws happen in the order written.
  const Gait gait{uniform(rng),
                  uniform(rng, 8.0, 20.0),
                  uniform(rng, 0, 2 * kPi),
                  uniform(rng, -12.0, 12.0),
                  uniform(rng, 5.0, 20.0),
                  uniform(rng, 6.0, 14.0),
                  uniform(rng, 0, 2 * kPi),
                  uniform(rng, 70.0, 100.0)};
  const Wobble stride_wander(rng, 0.06, 0.03, 0.15), arm_wander(rng, 0.2, 0.03, 0.2);
  const Wobbles wobbles(rng, 1.0);
  const Route route(T, style, gait, stride_wander);
  const Feet feet(route, style, gait.foot_width);

  Frames f(T, kFrameDims);
  Eigen::Vector3d root0 = Eigen::Vector3d::Zero();
  Body first;
  for (int m = 0; m < T; ++m) {
    const int n = m + route.pad;
    const double t = m / kSyntheticHz, ph = route.phase[n];
    Body b = upper_body(style, route.heading[n], ph, style.stride * (1.0 + stride_wander(t)),
                        style.arm_swing * (1.0 + arm_wander(t)));
    add_wobbles(wobbles, b, t);
    // The pelvis starts level (as the files' first frame). The weight 1 − (1 − e^(−t/0.15)) is the
    // standing actions' e^(−t/0.15) but for rounding, written so to keep the data set's bits.
    if (m == 0) first = b;
    const double fade = 1.0 - std::exp(-t / 0.15);
    level_pelvis(b, first, 1.0 - fade);

    const Eigen::Matrix3d pelvis = pelvis_orientation(b);
    const FootTarget right = feet.target(-1.0, 0.0, ph), left = feet.target(1.0, 0.5, ph + 0.5);
    // The pelvis sways over the stance foot, as high as the weighted legs reach.
    const double sway = -20.0 * std::sin(2.0 * kPi * ph);
    Eigen::Vector3d P = route.path[n] + Ry(b.heading) * Eigen::Vector3d(sway, 0, 0);
    P.y() =
        soft_min(pelvis_height_limit(right, kRightLeg, pelvis, P), pelvis_height_limit(left, kLeftLeg, pelvis, P), 5.0);
    place_leg(b.right, right, kRightLeg, pelvis, P, b.heading);
    place_leg(b.left, left, kLeftLeg, pelvis, P, b.heading);
    f.row(m) = body_frame(b);
    if (m == 0) root0 = P;
    f.row(m).head<3>() = (P - root0).transpose();  // the root starts at the origin
  }
  return differentiate_root(f);
}

}  // namespace wae::synthetic
