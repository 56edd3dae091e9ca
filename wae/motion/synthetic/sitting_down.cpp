// sittingdown: standing, sitting down (trunk leaning forward, hips and knees to ~90°), sitting,
// standing up again.

#include <algorithm>
#include <cmath>
#include <utility>
#include <vector>

#include "wae/motion/synthetic/motions.hpp"
#include "wae/motion/synthetic/standing_actions.hpp"
#include "wae/motion/synthetic/wobbles.hpp"

namespace wae::synthetic {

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
  return standing_frames(std::move(bodies));
}

}  // namespace wae::synthetic
