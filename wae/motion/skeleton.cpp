#include "wae/motion/skeleton.hpp"

#include <fmt/format.h>

#include <stdexcept>

#include "wae/motion/rotation.hpp"

namespace wae {

namespace {

Eigen::RowVector3d v(double x, double y, double z) { return Eigen::RowVector3d(x, y, z); }

constexpr Side C = Side::centre;
constexpr Side L = Side::left;
constexpr Side R = Side::right;

Eigen::Vector3d triple(const Eigen::Ref<const Eigen::RowVectorXd>& frame, int first) {
  return Eigen::Vector3d(frame(first), frame(first + 1), frame(first + 2));
}

void require_99(Eigen::Index cols, const char* what) {
  if (cols != kFrameDims)
    throw std::invalid_argument(fmt::format("{}: a frame must have {} numbers, got {}", what, kFrameDims, cols));
}

}  // namespace

const std::array<Joint, kNumJoints>& h36m_skeleton() {
  // Parents and offsets from Martinez et al.'s forward_kinematics.py (_some_variables, docs/data.md §4); names from H3.6M.
  static const std::array<Joint, kNumJoints> joints = {{
      {"Hips", -1, v(0, 0, 0), C},
      {"RightUpLeg", 0, v(-132.948591, 0, 0), R},
      {"RightLeg", 1, v(0, -442.894612, 0), R},
      {"RightFoot", 2, v(0, -454.206447, 0), R},
      {"RightToeBase", 3, v(0, 0, 162.767078), R},
      {"RightToeBase_Site", 4, v(0, 0, 74.999437), R},
      {"LeftUpLeg", 0, v(132.948826, 0, 0), L},
      {"LeftLeg", 6, v(0, -442.894413, 0), L},
      {"LeftFoot", 7, v(0, -454.206590, 0), L},
      {"LeftToeBase", 8, v(0, 0, 162.767426), L},
      {"LeftToeBase_Site", 9, v(0, 0, 74.999948), L},
      {"Spine", 0, v(0, 0.1, 0), C},
      {"Spine1", 11, v(0, 233.383263, 0), C},
      {"Neck", 12, v(0, 257.077681, 0), C},
      {"Head", 13, v(0, 121.134938, 0), C},
      {"Head_Site", 14, v(0, 115.002227, 0), C},
      {"LeftShoulder", 12, v(0, 257.077681, 0), L},
      {"LeftArm", 16, v(0, 151.034226, 0), L},
      {"LeftForeArm", 17, v(0, 278.882773, 0), L},
      {"LeftHand", 18, v(0, 251.733451, 0), L},
      {"LeftHandThumb", 19, v(0, 0, 0), L},
      {"LeftHandThumb_Site", 20, v(0, 0, 99.999627), L},
      {"L_Wrist_End", 19, v(0, 100.000188, 0), L},
      {"L_Wrist_End_Site", 22, v(0, 0, 0), L},
      {"RightShoulder", 12, v(0, 257.077681, 0), R},
      {"RightArm", 24, v(0, 151.031437, 0), R},
      {"RightForeArm", 25, v(0, 278.892924, 0), R},
      {"RightHand", 26, v(0, 251.728680, 0), R},
      {"RightHandThumb", 27, v(0, 0, 0), R},
      {"RightHandThumb_Site", 28, v(0, 0, 99.999888), R},
      {"R_Wrist_End", 27, v(0, 137.499922, 0), R},
      {"R_Wrist_End_Site", 30, v(0, 0, 0), R},
  }};
  return joints;
}

std::vector<std::pair<int, int>> h36m_bones() {
  std::vector<std::pair<int, int>> bones;
  const auto& joints = h36m_skeleton();
  for (int j = 1; j < kNumJoints; ++j)
    if (joints[j].offset.norm() > 1.0) bones.emplace_back(joints[j].parent, j);
  return bones;
}

double bone_length(int joint) {
  if (joint < 0 || joint >= kNumJoints)
    throw std::invalid_argument(fmt::format("bone_length: joint {} is not in 0..{}", joint, kNumJoints - 1));
  return h36m_skeleton()[joint].offset.norm();
}

WorldPose forward_kinematics_full(const Eigen::Ref<const Eigen::RowVectorXd>& frame) {
  require_99(frame.size(), "forward_kinematics");
  const auto& joints = h36m_skeleton();
  WorldPose out;
  // Rw_0 = expmap(a_0), p_0 = root translation
  out.rotation[0] = expmap_to_matrix(triple(frame, expmap_dim(0)));
  out.position.row(0) = frame.head<3>();
  // Parents come before children in data order, so one pass in order suffices.
  for (int j = 1; j < kNumJoints; ++j) {
    const int p = joints[j].parent;
    // p_j = offset_j · Rw_parent + p_parent;  Rw_j = expmap(a_j) · Rw_parent
    out.position.row(j) = joints[j].offset * out.rotation[p] + out.position.row(p);
    out.rotation[j] = expmap_to_matrix(triple(frame, expmap_dim(j))) * out.rotation[p];
  }
  return out;
}

Pose forward_kinematics(const Eigen::Ref<const Eigen::RowVectorXd>& frame) {
  return forward_kinematics_full(frame).position;
}

std::vector<Pose> forward_kinematics_sequence(const Frames& frames) {
  require_99(frames.cols(), "forward_kinematics");
  std::vector<Pose> poses;
  poses.reserve(static_cast<std::size_t>(frames.rows()));
  for (Eigen::Index t = 0; t < frames.rows(); ++t) poses.push_back(forward_kinematics(frames.row(t)));
  return poses;
}

Frames integrate_root(const Frames& frames, int steps_per_frame) {
  require_99(frames.cols(), "integrate_root");
  if (steps_per_frame < 1)
    throw std::invalid_argument(fmt::format("integrate_root: steps_per_frame must be >= 1, got {}", steps_per_frame));
  Frames out = frames;
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  Eigen::RowVector3d p = Eigen::RowVector3d::Zero();
  for (Eigen::Index t = 0; t < frames.rows(); ++t) {
    const Eigen::Matrix3d dR = expmap_to_matrix(triple(frames.row(t), 3));
    const Eigen::RowVector3d dp = frames.row(t).head<3>();
    for (int s = 0; s < steps_per_frame; ++s) {
      // p_t = p_{t−1} + a_t[0:3] · R_{t−1};  R_t = expmap(a_t[3:6]) · R_{t−1}
      p += dp * R;
      R = dR * R;
    }
    out.row(t).head<3>() = p;
    out.row(t).segment<3>(3) = matrix_to_expmap(R).transpose();
  }
  return out;
}

Frames differentiate_root(const Frames& absolute) {
  require_99(absolute.cols(), "differentiate_root");
  Frames out = absolute;
  Eigen::Matrix3d R_prev = Eigen::Matrix3d::Identity();
  Eigen::RowVector3d p_prev = Eigen::RowVector3d::Zero();
  for (Eigen::Index t = 0; t < absolute.rows(); ++t) {
    const Eigen::Matrix3d R = expmap_to_matrix(triple(absolute.row(t), 3));
    const Eigen::RowVector3d p = absolute.row(t).head<3>();
    // a_t[3:6] = expmap⁻¹(R_t · R_{t−1}ᵀ);  a_t[0:3] = (p_t − p_{t−1}) · R_{t−1}ᵀ
    out.row(t).segment<3>(3) = matrix_to_expmap(R * R_prev.transpose()).transpose();
    out.row(t).head<3>() = (p - p_prev) * R_prev.transpose();
    R_prev = R;
    p_prev = p;
  }
  return out;
}

std::vector<Pose> forward_kinematics_integrated(const Frames& frames, int steps_per_frame) {
  return forward_kinematics_sequence(integrate_root(frames, steps_per_frame));
}

}  // namespace wae
