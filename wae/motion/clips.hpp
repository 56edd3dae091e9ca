#pragma once
// Training data for the model: subjects split into train / validation / test, and random clips of
// T frames from the training sequences, batched in the model's time-major layout.
//
// Shapes: B clips a batch, T frames a clip (50 = 2 s at 25 Hz), D normalized dims (54).
//   inputs  [T·B, D]: row t·B + b is frame t of clip b (rows t·B .. t·B + B − 1 are time step t)
//   targets [T·B, D]: row t·B + b is frame T − 1 − t of clip b (the clip reversed, docs/model.md §3)
//
// Worked example:
//   wae::MotionData data = wae::load_motion_data(dir, wae::martinez_split(), {"walking", "walkingdog"});
//   wae::ClipSampler sampler(data.train, /*frames=*/50, /*seed=*/1);
//   ad::Tensor<float> x(50 * 32, 54), y(50 * 32, 54);
//   sampler.fill(x, y);      // 32 random clips; x.row(0) is frame 0 of clip 0, y.row(0) its frame 49
//
// A sequence shorter than T frames holds no clip: the sampler lists it in too_short() for the caller
// to report, and throws only when no sequence is long enough.

#include <cstddef>
#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include "autodiff/tensor.hpp"
#include "wae/motion/h36m.hpp"
#include "wae/motion/normalization.hpp"

namespace wae {

// Subjects of each part; a subject is in at most one list.
struct Split {
  std::vector<int> train;
  std::vector<int> validation;
  std::vector<int> test;
};

// Martinez et al.: train S1, S6, S7, S8, S9; no validation; test S5.
Split martinez_split();
// This project's: Martinez et al.'s with S6 held out to choose models on (train S1, S7, S8, S9;
// validation S6; test S5), so that the test subject S5 informs no choice. Of the training subjects,
// S1, S6 and S8 have all fifteen actions (S7 and S9 lack some); S6 keeps S1, the subject with the
// most walking, in training. The program's --subjects, --validation-subjects and --test-subjects
// default to it.
Split default_split();
// {1, 7} → "S1,S7"
std::string subject_list(const std::vector<int>& subjects);

// Throws std::invalid_argument when train is empty or a subject is listed twice (in one list or two).
void check_split(const Split& split);

// Every part of a split, preprocessed (25 Hz, normalized, [N, D]) with statistics fitted on the raw
// 50 Hz training frames.
struct MotionData {
  Split split;
  std::vector<std::string> actions;
  Normalization stats;
  std::vector<Sequence> train, validation, test;
  std::vector<std::string> missing;  // "S5/waiting": subject × action without files (reported, not read)
  std::vector<std::string> dropped;  // "training: S8/smoking_1 (the frames of S5/smoking_1)" (copies.hpp)
};

// Loads the actions of every subject of `split` (see load_h36m; absent subject × action pairs go to
// MotionData::missing), fits the statistics on the training part and preprocesses all three parts.
// With `mirror`, the training part also holds each sequence's mirror image (wae/motion/mirror.hpp),
// and the statistics are fitted on both. A training sequence that copies a validation or test one, and
// a validation sequence that copies a test one, is left out and listed in MotionData::dropped.
// Throws as load_h36m and check_split, and when the training part is empty.
MotionData load_motion_data(const std::string& root, const Split& split, const std::vector<std::string>& actions,
                            bool mirror = false);

// Which parts a trained model's reader loads: the test part; the test and training parts; or the
// training part alone, for which the test files are read only to leave out the training copies of
// them, and may be missing (S5 has no waiting to hold out, yet its training clips can be sampled).
enum class DataParts { test, test_and_training, training };

// Those parts of `split` (its validation part is never read, so it may name a test subject), normalized with a trained model's
// statistics rather than refitted. With `mirror`, the training part also holds each sequence's
// mirror image, as the model saw it. Throws as load_h36m, and when a part asked for has no files or
// every training sequence copies a test one.
MotionData load_motion_data(const std::string& root, const Split& split, const std::vector<std::string>& actions,
                            const Normalization& stats, DataParts parts, bool mirror = false);

// n of the items, evenly spread over them in order (all of them when there are no more than n): a
// fixed subset of clips for validation and evaluation that covers every sequence.
template <typename V>
V spread(const V& items, std::size_t n) {
  if (items.size() <= n) return items;
  V out;
  for (std::size_t k = 0; k < n; ++k) out.push_back(items[k * items.size() / n]);
  return out;
}

// One clip: frames start .. start + T − 1 of sampler.sequences()[sequence].
struct Clip {
  int sequence = 0;
  int start = 0;
};

class ClipSampler {
 public:
  // sequences: preprocessed, [N, D] each, all of one D. Keeps those with at least `frames` frames.
  // Throws when frames < 1, the sequences disagree on D, or none is long enough.
  ClipSampler(const std::vector<Sequence>& sequences, int frames = 50, std::uint64_t seed = 0);

  int frames() const { return frames_; }  // T
  int dims() const { return dims_; }      // D
  const std::vector<Sequence>& sequences() const { return sequences_; }
  // "S1/walking_1: 40 frames, fewer than T = 50" for each sequence left out.
  const std::vector<std::string>& too_short() const { return too_short_; }
  // The number of distinct clips (start positions over all kept sequences).
  std::int64_t clip_count() const { return cumulative_.back(); }

  // A clip drawn uniformly over all clip_count() start positions (so a long sequence is drawn
  // more often than a short one, and every frame is equally likely to be seen).
  Clip draw();
  // The same, from the caller's generator (a training run keeps all its draws in one generator,
  // which its checkpoints store).
  Clip draw(std::mt19937_64& rng) const;
  // Every clip whose start is a multiple of `stride`, in order: a fixed set for validation.
  std::vector<Clip> grid(int stride) const;
  // [T, D] frames of one clip, as stored (double).
  Frames frames_of(const Clip& clip) const;
  // [T, D] frames of the clip played `speed` times as fast: frame t is the sequence at time
  // start + t·speed, linearly interpolated between its two neighbouring frames. When the clip
  // would run past the sequence's end, it starts earlier (or, in a sequence too short for it,
  // plays at the fastest speed that fits). speed 1 is frames_of.
  Frames frames_at_speed(const Clip& clip, double speed) const;

  // Draws B = inputs.rows() / T clips and writes them into inputs and targets, both preallocated
  // [T·B, D] (see the header comment for the layout). Returns the clips drawn.
  std::vector<Clip> fill(ad::Tensor<float>& inputs, ad::Tensor<float>& targets);
  // Writes the given clips (B = clips.size()) into inputs and targets, preallocated [T·B, D], each
  // clip at its speed (none: all at 1). Throws when a shape is wrong or a clip is out of range.
  void fill(const std::vector<Clip>& clips, ad::Tensor<float>& inputs, ad::Tensor<float>& targets,
            const std::vector<double>& speeds = {}) const;

 private:
  int frames_;
  int dims_ = 0;
  std::vector<Sequence> sequences_;
  std::vector<std::string> too_short_;
  std::vector<std::int64_t> cumulative_;  // cumulative_[i] = clips in sequences 0..i−1; back() = all
  std::mt19937_64 rng_;
};

}  // namespace wae
