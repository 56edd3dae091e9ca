#pragma once
// Completion and denoising through the manifold (docs/applications.md): held-out clips with a part
// hidden, or under noise, repaired by fitting a code to what is there (wae/model/code_fit.hpp) and
// decoding it. Each is scored on the part it repairs, in the training loss's units (the mean
// per-joint distance in normalized space), beside a baseline that needs no model:
//   hidden joints:     the training mean pose (0 in normalized units) on them;
//   a gap of frames:   the chord between the frames on either side of it;
//   noise:             the noisy clip itself.
// "encoder" decodes the encoder's code of the clip as given (the hidden part filled by the
// baseline); "fit" runs Adam on the code from that start and from prior draws. Completion also
// reports, with R rounds, the autoencoder's own fill (wae/model/autoencoder_fill.hpp), from which the
// fit then starts; and for a gap the "anchored" fill, baseline(x) + y − baseline(y): the chord plus
// what the fit's decoding adds to its own chord, the same reading as prediction's anchored one.
//
//   wae::Hidden h = wae::hide_gap(50, 54, 20, 10);                 // frames 20..29 of 50
//   wae::CompletionScores s = wae::complete_clips(model, clips, h, {});
//   s.fit    // the fit's error on the gap, beside s.baseline (the chord's)

#include <cstdint>
#include <string>
#include <vector>

#include "wae/model/code_fit.hpp"
#include "wae/model/trained_model.hpp"
#include "wae/motion/frames.hpp"
#include "wae/motion/normalization.hpp"

namespace wae {

// The mean over the joint-frames where `where` is 1 (its first dim of each joint decides) of
// ‖y − x‖ over the joint's three dims; 0 where nothing is marked. All three [T, D], D a multiple of 3.
double masked_joint_error(const Frames& y, const Frames& x, const Frames& where);

// The normalized dims' joint groups (of D/3) of the named joints or presets: "legs" (each side's
// UpLeg, Leg, Foot, ToeBase), "arms" (Shoulder, Arm, ForeArm, Hand, HandThumb, Wrist_End), or a
// joint's name as in the skeleton (docs/data.md). Sorted, each once. Throws std::invalid_argument
// naming an item that is none of these, or a joint whose rotation the normalization dropped.
std::vector<int> joint_groups(const Normalization& stats, const std::vector<std::string>& items);

// What a completion hides of a T-frame clip of D dims.
struct Hidden {
  Frames missing;      // [T, D]: 1 where hidden
  long gap_start = 0;  // a gap of frames: its first frame and length (0: hidden joints)
  long gap_length = 0;
  bool gap() const { return gap_length > 0; }
  std::string describe() const;  // "frames 3..6 of 10" or "24 of 54 dims"
};
// Throws std::invalid_argument when the items hide every joint (nothing left to fit to), or as joint_groups.
Hidden hide_joints(const Normalization& stats, long frames, const std::vector<std::string>& items);
// Throws std::invalid_argument unless the gap lies inside the clip with a frame seen on either side.
Hidden hide_gap(long frames, long dims, long start, long length);
// The baseline's guess from x's seen part: 0 (the mean pose) on hidden joints, the chord over a gap.
Frames baseline_fill(const Hidden& hidden, const Frames& x);

struct CompletionOptions {
  long rounds = 0;  // the autoencoder's fill before the fit (0: none)
  long starts = 4;  // codes fitted a clip: the encoder's, then prior draws
  CodeFitOptions fit;
  std::uint64_t seed = 1;  // the prior draws'
};
struct CompletionScores {
  double baseline = 0, encoder = 0, autoencoder = 0, fit = 0, anchored = 0;  // anchored: a gap's only
  std::vector<Frames> baseline_clips;                                        // the baseline's guesses
  std::vector<Frames> repaired;  // the clips' seen part with the fit's decoding in the hidden part
};
// truth: the held-out clips, normalized [T, D] each, T and D the model's; labels: a conditional
// model's, their actions [N, A] (TrainedModel::labels), here and below.
CompletionScores complete_clips(const TrainedModel& m, const std::vector<Frames>& truth, const Hidden& hidden,
                                const CompletionOptions& options, const ad::Tensor<float>& labels = {});

struct DenoisingScores {
  double noisy = 0, encoder = 0, fit = 0;
  std::vector<Frames> noisy_clips, decoded;
};
// The clips under Gaussian noise of std sigma (normalized units, drawn from `noise`), projected onto
// the manifold; every error against the clean clip.
DenoisingScores denoise_clips(const TrainedModel& m, const std::vector<Frames>& truth, double sigma,
                              std::mt19937_64& noise, const CompletionOptions& options,
                              const ad::Tensor<float>& labels = {});

}  // namespace wae
