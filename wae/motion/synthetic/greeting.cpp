// greeting: standing with weight shifts, raising an arm and waving (the elbow swinging the forearm
// side to side), lowering it; once or twice.

#include <cmath>
#include <utility>
#include <vector>

#include "wae/motion/synthetic/motions.hpp"
#include "wae/motion/synthetic/standing_actions.hpp"
#include "wae/motion/synthetic/wobbles.hpp"

namespace wae::synthetic {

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
  return standing_frames(std::move(bodies));
}

}  // namespace wae::synthetic
