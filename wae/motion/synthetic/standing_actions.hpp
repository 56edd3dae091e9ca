#pragma once
// What the standing actions (greeting, sitting down) share: the weight shifting from foot to foot,
// a level start, and the root placed so that the feet stand on the floor.

#include <cmath>
#include <vector>

#include "wae/motion/frames.hpp"
#include "wae/motion/synthetic/body.hpp"

namespace wae::synthetic {

// The weight shifting from foot to foot: both legs tilt sideways together (a parallelogram, so
// both feet stay flat on the floor) and the knees give a little.
inline void sway(Body& b, double t, double amp, double period, double phase) {
  const double d = amp * std::sin(2.0 * kPi * t / period + phase);
  b.right.hip_abduction -= d;
  b.left.hip_abduction += d;
  b.spine_bend -= 0.5 * d;
}

// The frames of bodies at 50 Hz: the pelvis starting level and facing +z (level_pelvis), the root
// placed on the floor so that the lowest foot joint does not slide, as the files' increments.
Frames standing_frames(std::vector<Body> bodies);

}  // namespace wae::synthetic
