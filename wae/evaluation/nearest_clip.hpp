#pragma once
// The nearest-training-clip baseline of `motion-wae evaluate`: for each held-out clip, the clip of
// the training data closest to it, at any start in any training sequence. A model that reconstructs
// held-out motion no better than this has learned a lookup table, not a manifold.
//
// Shapes: queries [T, D] (normalized, D = 3J), sequences [N, D] (normalized, 25 Hz), N ≥ T.
// Distance: joint_distance (motion_metrics.hpp), the training loss's reconstruction term.
//
// Cost: every start of every sequence is Q · ΣN · T · J three-dim norms (55 S5 walking clips against
// the walking of five training subjects: 0.8 G). The search runs in float over the starts on a grid of `stride`
// frames, keeps each query's `keep` best grid starts, then scores every start within stride − 1 of
// those exactly in double. stride = 1 is the exhaustive search; at stride s it does 1/s of the work
// and misses the optimum only when it lies more than s − 1 frames from each of the `keep` best grid
// points (motion at 25 Hz changes little in a few frames; evaluate reports the stride it used).
//
//   std::vector<wae::NearestClip> best = wae::nearest_clips(test_clips, data.train, 1);
//   best[k].error     // joint_distance(test_clips[k], frames start .. start + T − 1 of data.train[sequence])

#include <vector>

#include "wae/motion/frames.hpp"
#include "wae/motion/h36m.hpp"

namespace wae {

struct NearestClip {
  double error = 0;  // joint_distance to the query, in double
  int sequence = 0;  // index into the sequences searched
  int start = 0;     // first frame
};

// Throws when there is no query or sequence, when the queries differ in shape, when a sequence's
// width is not theirs (naming it), when no sequence has T frames, or when stride or keep is < 1.
// Sequences shorter than T hold no clip and are passed over.
std::vector<NearestClip> nearest_clips(const std::vector<Frames>& queries, const std::vector<Sequence>& sequences,
                                       int stride = 1, int keep = 4);

}  // namespace wae
