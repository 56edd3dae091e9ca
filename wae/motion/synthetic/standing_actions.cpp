#include "wae/motion/synthetic/standing_actions.hpp"

#include <cmath>
#include <utility>

namespace wae::synthetic {

namespace {

constexpr int kFootJoints[] = {joint::right_foot, joint::right_toe_base, joint::right_toe_base_site,
                               joint::left_foot,  joint::left_toe_base,  joint::left_toe_base_site};

// The pelvis starts level and facing +z, as the captured files' first frame (the identity): its
// oscillations' initial values fade out within half a second (time constant 0.15 s).
void start_level(std::vector<Body>& bodies) {
  if (bodies.empty()) return;
  const Body first = bodies.front();
  for (std::size_t t = 0; t < bodies.size(); ++t) {
    const double fade = std::exp(-static_cast<double>(t) / kSyntheticHz / 0.15);
    bodies[t].heading -= first.heading;
    level_pelvis(bodies[t], first, fade);
  }
}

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

}  // namespace

Frames standing_frames(std::vector<Body> bodies) {
  start_level(bodies);
  const auto T = static_cast<Eigen::Index>(bodies.size());
  Frames f(T, kFrameDims);
  for (Eigen::Index n = 0; n < T; ++n) f.row(n) = body_frame(bodies[static_cast<std::size_t>(n)]);
  return place_on_ground(std::move(f));
}

}  // namespace wae::synthetic
