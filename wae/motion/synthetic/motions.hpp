#pragma once
// The three synthetic actions, each in its own file; synthesize() (style.cpp) picks one by name.

#include <random>

#include "wae/motion/frames.hpp"
#include "wae/motion/synthetic.hpp"

namespace wae::synthetic {

Frames walk(double seconds, std::mt19937_64& rng, const MotionStyle& style);      // walking.cpp
Frames wave(double seconds, std::mt19937_64& rng, const MotionStyle& style);      // greeting.cpp
Frames sit_down(double seconds, std::mt19937_64& rng, const MotionStyle& style);  // sitting_down.cpp

}  // namespace wae::synthetic
