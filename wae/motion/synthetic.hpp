#pragma once
// Synthetic human motions on the H3.6M skeleton, in the H3.6M text format: the default data set,
// so that the demo and the tests run without a download.
//
// Shapes: T frames at 50 Hz, 99 values a frame with the H3.6M files' meaning (docs/data.md §1):
// dims 0-2 the root's translation since the previous frame, in the previous frame's root
// coordinates, dims 3-5 the root's rotation since the previous frame, dims 3+3j..5+3j joint j's
// local exponential map (row vectors, skeleton.hpp). The first frame's root is the origin and the
// identity, as in the captured files.
//
// The motions are built from anatomical angles (trunk lean, arm swing, elbow, foot pitch, ...) set
// by smooth curves over time and composed into each joint's rotation. Walking places its feet
// first (footprints beside a path, the pelvis as high as the stance legs reach) and solves the hips
// and knees by inverse kinematics; the standing actions place the root so that the lowest foot
// joint stands on the floor and does not slide. Actions, with the H3.6M names so that the same
// reader takes them:
//   walking      a gait cycle (stance foot flat, heel rise and toe roll, knee flexion ~55° in
//                swing, arms swinging against the legs, pelvis and torso counter-rotating) at a
//                cadence, stride and arm swing drawn per subject, slowly varying, on a meandering path
//   greeting     standing with weight shifts, raising an arm and waving (the elbow swinging the
//                forearm side to side), lowering it; once or twice
//   sittingdown  standing, sitting down (trunk leaning forward, hips and knees to ~90°), sitting,
//                standing up again
// The 45 dims that are 0.0 in every frame of the captured files (end sites, thumbs, wrist ends, the
// y and z of the 1-DOF knees, toes and elbows) are exactly 0.0 here too; the other 54 all vary, so
// the preprocessing keeps the same 54 dims (normalization.hpp).
//
// Worked example:
//   std::mt19937_64 rng(7);
//   wae::Frames walk = wae::synthesize("walking", 10.0, rng);      // [500, 99], 50 Hz
//   wae::SyntheticOptions o;                                        // S1, S5..S9 × 3 actions × 2
//   wae::write_synthetic_dataset("/tmp/synthetic", o);              // /tmp/synthetic/S1/walking_1.txt, ...
//   auto seqs = wae::load_h36m("/tmp/synthetic", {1}, {"walking"}); // read back as H3.6M
//
// Randomness: every number comes from the 64-bit outputs of std::mt19937_64 (never from the
// standard library's distributions, whose algorithms differ between implementations), so a seed
// gives the same motions with any standard library, up to the last bits of its sin and cos.

#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include "wae/motion/skeleton.hpp"

namespace wae {

inline constexpr double kSyntheticHz = 50.0;

// The actions synthesize() knows: "walking", "greeting", "sittingdown".
const std::vector<std::string>& synthetic_actions();

// How one person moves; drawn by random_style, the same for all of a subject's sequences.
struct MotionStyle {
  double cadence = 110.0;        // steps per minute (two steps a gait cycle)
  double stride = 1.0;           // step length 620 mm × stride
  double foot_clearance = 70.0;  // the swinging foot's lowest point above the floor at mid-swing, mm
  double arm_swing = 18.0;       // shoulder flexion amplitude, degrees
  double elbow = 15.0;           // elbow flexion when the arm hangs, degrees
  double trunk_lean = 5.0;       // forward lean of the spine, degrees
  double toe_out = 6.0;          // feet turned out from the heading, degrees
  double shoulder_width = 10.0;  // arms held away from the body (abduction), degrees
  double tempo = 1.0;            // speed of non-periodic actions (1: as designed; 1.2: 20 % faster)
};

// A person drawn at random: cadence 95-125 steps/min, stride 0.8-1.2, clearance 50-90 mm, arm swing 8-30°,
// elbow 8-25°, lean 2-8°, toe-out 3-10°, abduction 6-14°, tempo 0.85-1.15.
MotionStyle random_style(std::mt19937_64& rng);

// T = round(seconds · 50) frames of `action` by a person of `style`, the rest of the randomness
// (phases, path, timing, small wobbles) drawn from rng. Throws std::invalid_argument on an unknown
// action (naming the known ones) or seconds < 0.1.
Frames synthesize(const std::string& action, double seconds, std::mt19937_64& rng, const MotionStyle& style);
// As above with a style drawn from rng first.
Frames synthesize(const std::string& action, double seconds, std::mt19937_64& rng);

struct SyntheticOptions {
  std::uint64_t seed = 1;
  std::vector<int> subjects = {1, 5, 6, 7, 8, 9};  // Martinez et al.'s train S1, S6-S9 and test S5
  std::vector<std::string> actions = {"walking", "greeting", "sittingdown"};
  int sequences = 2;              // <action>_1.txt .. <action>_<sequences>.txt
  double walking_seconds = 30.0;  // length of each walking sequence
  double other_seconds = 12.0;    // length of each sequence of the other actions
};

// The frames of dir/S<subject>/<action>_<k>.txt as write_synthetic_dataset writes them (before
// rounding to 7 decimals). Subject n's style comes from (seed, n), the sequence's randomness from
// (seed, n, action, k), so adding a subject or an action changes no other sequence.
Frames synthetic_sequence(const SyntheticOptions& options, int subject, const std::string& action, int k);

// Writes dir/S<subject>/<action>_<k>.txt for every subject, action and k in 1..sequences, each file
// atomically (.tmp, then rename); creates the folders. Throws std::invalid_argument on bad options
// and std::runtime_error naming the path it cannot write.
void write_synthetic_dataset(const std::string& dir, const SyntheticOptions& options);

// The H3.6M text of frames: one line a frame, 99 comma-separated values with 7 decimals (zeros as
// "0.0000000"), a newline after every line.
std::string format_expmap_text(const Frames& frames);

// Writes format_expmap_text(frames) to path atomically. Throws std::runtime_error naming the path.
void write_expmap_file(const std::string& path, const Frames& frames);

}  // namespace wae
