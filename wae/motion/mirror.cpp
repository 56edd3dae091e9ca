// Left/right mirroring; the derivation is in mirror.hpp.
#include "wae/motion/mirror.hpp"

#include <fmt/format.h>

#include <stdexcept>
#include <string>

namespace wae {

namespace {

// "LeftArm" → "RightArm", "L_Wrist_End" → "R_Wrist_End"; a centre joint's name is its own.
std::string partner_name(const std::string& name) {
  for (const auto& [a, b] :
       {std::pair<std::string, std::string>{"Left", "Right"}, {"Right", "Left"}, {"L_", "R_"}, {"R_", "L_"}}) {
    if (name.rfind(a, 0) == 0) return b + name.substr(a.size());
  }
  return name;
}

std::array<int, kNumJoints> find_partners() {
  const auto& joints = h36m_skeleton();
  std::array<int, kNumJoints> sigma{};
  for (int i = 0; i < kNumJoints; ++i) {
    const std::string wanted = partner_name(joints[i].name);
    sigma[i] = -1;
    for (int j = 0; j < kNumJoints; ++j) {
      if (wanted == joints[j].name) sigma[i] = j;
    }
    if (sigma[i] < 0) throw std::logic_error(fmt::format("mirror: joint {} has no partner {}", joints[i].name, wanted));
  }
  return sigma;
}

}  // namespace

const std::array<int, kNumJoints>& mirror_joints() {
  static const std::array<int, kNumJoints> sigma = find_partners();
  return sigma;
}

Frames mirror_frames(const Frames& frames) {
  if (frames.cols() != kFrameDims) {
    throw std::invalid_argument(
        fmt::format("mirror_frames: frames have {} values a frame, expected {}", frames.cols(), kFrameDims));
  }
  const auto& sigma = mirror_joints();
  Frames out(frames.rows(), frames.cols());
  // Root translation: a position in the root's frame, reflected in x.
  out.col(0) = -frames.col(0);
  out.col(1) = frames.col(1);
  out.col(2) = frames.col(2);
  for (int j = 0; j < kNumJoints; ++j) {
    const int from = expmap_dim(sigma[j]), to = expmap_dim(j);
    out.col(to) = frames.col(from);           // r_x: the axis' x is kept ...
    out.col(to + 1) = -frames.col(from + 1);  // ... and y, z negated (a pseudovector under M)
    out.col(to + 2) = -frames.col(from + 2);
  }
  return out;
}

std::vector<Sequence> mirrored(const std::vector<Sequence>& sequences) {
  std::vector<Sequence> out;
  out.reserve(sequences.size());
  for (const Sequence& s : sequences) {
    Sequence m = s;
    m.frames = mirror_frames(s.frames);
    m.mirrored = !s.mirrored;
    out.push_back(std::move(m));
  }
  return out;
}

}  // namespace wae
