#pragma once
// The files every command writes for a motion it shows: name.bvh (for a viewer or Blender) and
// name.txt (99 exp-map values a frame, 25 Hz), and the motion's row of a filmstrip.

#include <string>

#include "wae/motion/frames.hpp"
#include "wae/pictures/filmstrip.hpp"

namespace app {

// out/name.bvh and out/name.txt for one motion [T, 99]; returns its filmstrip row labelled `name`,
// whose frames from `boundary` on are drawn as predicted (< 0: none).
wae::FilmstripRow write_motion(const std::string& out, const std::string& name, const wae::Frames& motion,
                               int boundary = -1);

}  // namespace app
