#pragma once
// BVH (Biovision Hierarchy) motion files: H3.6M exp-map frames → BVH, and a general BVH reader.
//
// Shapes: T frames; C channels a frame (6 for a root + 3 for each other joint in our files);
// J nodes (joints and End Sites) of the hierarchy.
//
// BVH semantics (column vectors, the convention of Blender's and three.js's importers): a node's
// transform relative to its parent is  T(offset + position channels) · R_c1(a1) · R_c2(a2) · R_c3(a3)
// for the rotation channels c1 c2 c3 in the order listed, angles in degrees; a node's global
// transform is its parent's global transform times its own. An End Site has an OFFSET and no
// channels.
//
// From H3.6M (row vectors, R_world_child = R_local · R_world_parent, skeleton.hpp) a local
// rotation R becomes the column-vector rotation Rᵀ: then C_world_child = C_world_parent · C_local,
// and the positions agree: p_child = p_parent + C_world_parent · offsetᵀ = offset · R_world_parent.
//
// Our files: the 32 H3.6M joints in data order, the 7 leaves (5, 10, 15, 21, 23, 29, 31) written
// as End Sites, every other joint a JOINT with H3.6M's (unique) name; the root with the channels
// Xposition Yposition Zposition and three rotations, every other joint three rotations, in the
// orders of BvhWriteOptions (stated on every CHANNELS line); offsets in mm, y up; numbers in plain
// decimal; Frame Time 0.04 s (25 Hz).
//
// Worked example:
//   wae::Frames clip = ...;                                    // [T, 99] exp-map frames, 25 Hz
//   wae::write_bvh("walk.bvh", clip);                          // atomically: a temporary file, rename
//   wae::Bvh bvh = wae::read_bvh("walk.bvh");                  // bvh.nodes.size() == 32, 78 channels
//   std::vector<wae::JointPositions> p = wae::bvh_positions(bvh);   // T × [32, 3], mm
//
// The reader throws std::runtime_error naming the source and the line for anything it cannot read.

#include <Eigen/Core>
#include <string>
#include <string_view>
#include <vector>

#include "wae/motion/skeleton.hpp"

namespace wae {

enum class BvhChannel { Xposition, Yposition, Zposition, Xrotation, Yrotation, Zrotation };

struct BvhNode {
  std::string name;  // an End Site is named after its parent: "<parent>_End"
  int parent = -1;   // index into Bvh::nodes, −1 for a ROOT
  bool end_site = false;
  Eigen::RowVector3d offset = Eigen::RowVector3d::Zero();
  std::vector<BvhChannel> channels;  // in file order
  int first_channel = 0;             // the column of channels[0] in Bvh::motion
};

struct Bvh {
  std::vector<BvhNode> nodes;  // in file order (depth first), so parents precede children
  Frames motion;               // [T, C], the MOTION values as written (degrees, file units)
  double frame_time = 0.0;     // seconds
  int channels() const { return static_cast<int>(motion.cols()); }
};

// [J, 3] node positions of one frame, in the file's units.
using JointPositions = Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor>;

struct BvhWriteOptions {
  // The rotation channels' order, e.g. "ZXY" for "Zrotation Xrotation Yrotation": C = Rz · Rx · Ry.
  // Any order gives the same poses; it matters to a viewer that interpolates between frames, since
  // the middle angle meets gimbal lock at ±90°. Measured on the 32 real files (every 2nd frame, all
  // 25 rotated joints, 967,575 rotations): the middle angle exceeds 75° in 4,066 of them with XYZ
  // (2,467 of those at the root, whose heading turns freely), 5,554 with ZYX, 21,992 with ZXY;
  // with the heading (Y) outermost the root never does (YZX: 0 at the root). Hence XYZ for the
  // joints, YZX for the root.
  std::string rotation_order = "XYZ";
  std::string root_rotation_order = "YZX";
  double frame_time = 0.04;  // seconds a frame: 25 Hz
  // Integrate the root's per-frame increments (skeleton.hpp's integrate_root), so the figure walks
  // through the room; if false, dims 0-5 are written as a pose (the figure walks on the spot, with
  // the root's small per-frame jitter).
  bool integrate_root = true;
  // Increments applied per frame when integrating: H3.6M's increments are per 50 Hz frame, so a
  // clip at 25 Hz (every other frame) covers its path with 2. Use 1 for 50 Hz frames.
  int root_steps_per_frame = 2;
  double units_per_mm = 1.0;  // scale of offsets and positions: 0.001 writes metres
};

// [3, 3] column-vector rotation R_c1(a1) · R_c2(a2) · R_c3(a3) of an order such as "ZXY", angles in
// radians (a1 for the first axis named). Throws std::invalid_argument on an order that is not a
// permutation of X, Y, Z.
Eigen::Matrix3d euler_to_matrix(const Eigen::Vector3d& angles, const std::string& order);

// The inverse: angles (a1, a2, a3) with a2 ∈ [−π/2, π/2] and a1, a3 ∈ (−π, π] whose product is R.
// In gimbal lock (a2 = ±π/2) a1 is 0 and a3 carries the whole remaining rotation.
Eigen::Vector3d matrix_to_euler_order(const Eigen::Matrix3d& R, const std::string& order);

// The BVH text of T exp-map frames ([T, 99]) on the H3.6M skeleton. Throws std::invalid_argument
// on frames without 99 columns or with a non-finite value, and on bad options.
std::string h36m_to_bvh(const Frames& frames, const BvhWriteOptions& options = {});

// Writes h36m_to_bvh(frames, options) to `path` atomically (io::AtomicFile: a temporary file, fsync, rename). Throws
// std::runtime_error naming the path when it cannot be written.
void write_bvh(const std::string& path, const Frames& frames, const BvhWriteOptions& options = {});

// Parses any BVH text: one or more ROOTs, JOINTs, End Sites, any channels in any order, then
// MOTION with "Frames: N", "Frame Time: t" and N lines of C numbers. `source` names the text in
// errors, which read "<source>:<line>: <what>".
Bvh parse_bvh(std::string_view text, const std::string& source);

// Reads and parses a file; throws std::runtime_error naming the path when it cannot be opened.
Bvh read_bvh(const std::string& path);

// The global positions of every node (End Sites included) at each frame: T × [J, 3].
std::vector<JointPositions> bvh_positions(const Bvh& bvh);

}  // namespace wae
