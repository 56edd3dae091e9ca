// The public face of the synthetic motions: who moves (random_style) and what they do (synthesize).

#include <fmt/format.h>

#include <cmath>
#include <stdexcept>

#include "wae/motion/synthetic.hpp"
#include "wae/motion/synthetic/motions.hpp"
#include "wae/motion/synthetic/random.hpp"

namespace wae {

const std::vector<std::string>& synthetic_actions() {
  static const std::vector<std::string> names = {"walking", "greeting", "sittingdown"};
  return names;
}

MotionStyle random_style(std::mt19937_64& rng) {
  using synthetic::uniform;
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
  if (action == "walking") return synthetic::walk(seconds, rng, style);
  if (action == "greeting") return synthetic::wave(seconds, rng, style);
  if (action == "sittingdown") return synthetic::sit_down(seconds, rng, style);
  throw std::invalid_argument(fmt::format("synthesize: unknown action '{}'; the synthetic actions are: {}", action,
                                          fmt::join(synthetic_actions(), ", ")));
}

Frames synthesize(const std::string& action, double seconds, std::mt19937_64& rng) {
  const MotionStyle style = random_style(rng);
  return synthesize(action, seconds, rng, style);
}

}  // namespace wae
