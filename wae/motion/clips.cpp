// Splits and training clips; see clips.hpp.
#include "wae/motion/clips.hpp"

#include "wae/motion/copies.hpp"
#include "wae/motion/mirror.hpp"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <iterator>
#include <stdexcept>

#include "autodiff/random.hpp"

namespace wae {

Split martinez_split() { return {{1, 6, 7, 8, 9}, {}, {5}}; }
Split default_split() { return {{1, 7, 8, 9}, {6}, {5}}; }

std::string subject_list(const std::vector<int>& subjects) {
  std::string out;
  for (int s : subjects) out += (out.empty() ? "S" : ",S") + std::to_string(s);
  return out;
}

void check_split(const Split& split) {
  if (split.train.empty()) throw std::invalid_argument("split: the training part has no subject");
  std::vector<std::pair<int, const char*>> all;
  for (int s : split.train) all.emplace_back(s, "train");
  for (int s : split.validation) all.emplace_back(s, "validation");
  for (int s : split.test) all.emplace_back(s, "test");
  for (std::size_t i = 0; i < all.size(); ++i) {
    for (std::size_t j = 0; j < i; ++j) {
      if (all[i].first == all[j].first) {
        throw std::invalid_argument(
            fmt::format("split: subject S{} is in {} and in {}", all[i].first, all[j].second, all[i].second));
      }
    }
  }
}

MotionData load_motion_data(const std::string& root, const Split& split, const std::vector<std::string>& actions,
                            bool mirror) {
  check_split(split);
  MotionData data;
  data.split = split;
  data.actions = actions;
  std::vector<Sequence> train = load_h36m(root, split.train, actions, &data.missing);
  std::vector<Sequence> validation, test;
  if (!split.validation.empty()) validation = load_h36m(root, split.validation, actions, &data.missing);
  if (!split.test.empty()) test = load_h36m(root, split.test, actions, &data.missing);
  // A part never holds a copy of a part held out further (wae/motion/copies.hpp).
  for (const std::vector<Sequence>* held_out : {&test, &validation}) {
    for (std::string& d : drop_copies(train, *held_out)) data.dropped.push_back("training: " + d);
  }
  for (std::string& d : drop_copies(validation, test)) data.dropped.push_back("validation: " + d);
  if (train.empty()) throw std::runtime_error(fmt::format("{}: every training sequence copies a held-out one", root));
  if (mirror) {
    std::vector<Sequence> m = mirrored(train);
    train.insert(train.end(), std::make_move_iterator(m.begin()), std::make_move_iterator(m.end()));
  }
  // Statistics from the 50 Hz training frames, before downsampling (Martinez et al.).
  data.stats = Normalization::fit(train);
  data.train = preprocess(train, data.stats);
  data.validation = preprocess(validation, data.stats);
  data.test = preprocess(test, data.stats);
  return data;
}

MotionData load_motion_data(const std::string& root, const Split& split, const std::vector<std::string>& actions,
                            const Normalization& stats, DataParts parts, bool mirror) {
  MotionData data;
  data.split = split;
  data.actions = actions;
  data.stats = stats;
  const auto no_files = [&](const std::vector<int>& subjects) {
    return std::runtime_error(fmt::format("{}: no files for subjects {} and actions {}", root, subject_list(subjects),
                                          fmt::join(actions, ",")));
  };
  std::vector<Sequence> test;
  try {
    test = load_h36m(root, split.test, actions, &data.missing);
  } catch (const std::runtime_error&) {
    // load_h36m throws when it finds nothing at all, after noting what is missing; the training
    // part alone may do without held-out files (a bad file is still an error: nothing is missing).
    if (parts != DataParts::training || data.missing.empty()) throw;
  }
  data.test = preprocess(test, stats);
  if (data.test.empty() && parts != DataParts::training) throw no_files(split.test);
  if (parts == DataParts::test) return data;
  std::vector<Sequence> train = load_h36m(root, split.train, actions, &data.missing);
  const std::size_t loaded = train.size();
  for (std::string& c : drop_copies(train, test)) data.dropped.push_back("training: " + c);
  if (loaded > 0 && train.empty())
    throw std::runtime_error(fmt::format("{}: every training sequence of {} is a copy of a test one of {}", root,
                                         subject_list(split.train), subject_list(split.test)));
  if (mirror) {
    std::vector<Sequence> m = mirrored(train);
    train.insert(train.end(), std::make_move_iterator(m.begin()), std::make_move_iterator(m.end()));
  }
  data.train = preprocess(train, stats);
  if (data.train.empty()) throw no_files(split.train);
  return data;
}

ClipSampler::ClipSampler(const std::vector<Sequence>& sequences, int frames, std::uint64_t seed)
    : frames_(frames), rng_(seed) {
  if (frames < 1) throw std::invalid_argument(fmt::format("ClipSampler: clips of {} frames; need at least 1", frames));
  if (sequences.empty()) throw std::invalid_argument("ClipSampler: no sequences");
  dims_ = static_cast<int>(sequences.front().frames.cols());
  cumulative_.push_back(0);
  for (const Sequence& s : sequences) {
    if (s.frames.cols() != dims_) {
      throw std::invalid_argument(fmt::format("ClipSampler: {} has {} dims, {} has {}", sequence_name(s),
                                              s.frames.cols(), sequence_name(sequences.front()), dims_));
    }
    if (s.frames.rows() < frames) {
      too_short_.push_back(fmt::format("{}: {} frames, fewer than T = {}", sequence_name(s), s.frames.rows(), frames));
      continue;
    }
    sequences_.push_back(s);
    cumulative_.push_back(cumulative_.back() + s.frames.rows() - frames + 1);
  }
  if (sequences_.empty()) {
    throw std::invalid_argument(
        fmt::format("ClipSampler: none of the {} sequences has T = {} frames", sequences.size(), frames));
  }
}

Clip ClipSampler::draw() { return draw(rng_); }

Clip ClipSampler::draw(std::mt19937_64& rng) const {
  const auto k = static_cast<std::int64_t>(ad::uniform_index(rng, static_cast<std::uint64_t>(clip_count())));
  // The sequence i with cumulative_[i] ≤ k < cumulative_[i + 1].
  const auto it = std::upper_bound(cumulative_.begin(), cumulative_.end(), k);
  const auto i = static_cast<std::size_t>(it - cumulative_.begin()) - 1;
  return {static_cast<int>(i), static_cast<int>(k - cumulative_[i])};
}

std::vector<Clip> ClipSampler::grid(int stride) const {
  if (stride < 1) throw std::invalid_argument(fmt::format("ClipSampler::grid: stride {}; need at least 1", stride));
  std::vector<Clip> out;
  for (std::size_t i = 0; i < sequences_.size(); ++i) {
    const auto last = sequences_[i].frames.rows() - frames_;
    for (Eigen::Index s = 0; s <= last; s += stride) out.push_back({static_cast<int>(i), static_cast<int>(s)});
  }
  return out;
}

Frames ClipSampler::frames_of(const Clip& clip) const {
  if (clip.sequence < 0 || static_cast<std::size_t>(clip.sequence) >= sequences_.size() || clip.start < 0 ||
      clip.start + frames_ > sequences_[static_cast<std::size_t>(clip.sequence)].frames.rows()) {
    throw std::out_of_range(fmt::format("ClipSampler: clip (sequence {}, start {}) of T = {} frames is out of range",
                                        clip.sequence, clip.start, frames_));
  }
  return sequences_[static_cast<std::size_t>(clip.sequence)].frames.middleRows(clip.start, frames_);
}

std::vector<Clip> ClipSampler::fill(ad::Tensor<float>& inputs, ad::Tensor<float>& targets) {
  if (inputs.rows() % frames_ != 0 || inputs.rows() == 0) {
    throw std::invalid_argument(
        fmt::format("ClipSampler::fill: inputs {} must have T·B rows, T = {}", ad::shape_str(inputs), frames_));
  }
  std::vector<Clip> clips(static_cast<std::size_t>(inputs.rows() / frames_));
  for (Clip& c : clips) c = draw();
  fill(clips, inputs, targets);
  return clips;
}

Frames ClipSampler::frames_at_speed(const Clip& clip, double speed) const {
  if (!(speed > 0) || !std::isfinite(speed))
    throw std::invalid_argument(fmt::format("ClipSampler: clip speed {}; must be > 0", speed));
  const Frames at_start = frames_of(clip);  // checks the clip's range
  if (speed == 1.0 || frames_ == 1) return at_start;
  const Frames& seq = sequences_[static_cast<std::size_t>(clip.sequence)].frames;
  const double last = double(seq.rows() - 1);
  speed = std::min(speed, last / double(frames_ - 1));
  const double begin = std::min(double(clip.start), last - speed * double(frames_ - 1));
  Frames out(frames_, dims_);
  for (int t = 0; t < frames_; ++t) {
    const double time = std::clamp(begin + speed * double(t), 0.0, last);
    const Eigen::Index i = std::min<Eigen::Index>(static_cast<Eigen::Index>(time), seq.rows() - 2);
    const double w = time - double(i);  // exactly 0 at integer times, so speed 1 copies the frames
    out.row(t) = (1.0 - w) * seq.row(i) + w * seq.row(i + 1);
  }
  return out;
}

void ClipSampler::fill(const std::vector<Clip>& clips, ad::Tensor<float>& inputs, ad::Tensor<float>& targets,
                       const std::vector<double>& speeds) const {
  const Eigen::Index B = static_cast<Eigen::Index>(clips.size());
  const Eigen::Index T = frames_;
  if (B == 0 || inputs.rows() != T * B || inputs.cols() != dims_ || targets.rows() != T * B ||
      targets.cols() != dims_) {
    throw std::invalid_argument(fmt::format("ClipSampler::fill: inputs {} and targets {} must both be [T·B, D] = {}",
                                            ad::shape_str(inputs), ad::shape_str(targets),
                                            ad::shape_str(T * B, dims_)));
  }
  if (!speeds.empty() && speeds.size() != clips.size())
    throw std::invalid_argument(fmt::format("ClipSampler::fill: {} speeds for {} clips", speeds.size(), clips.size()));
  for (Eigen::Index b = 0; b < B; ++b) {
    const std::size_t k = static_cast<std::size_t>(b);
    const Frames x = speeds.empty() ? frames_of(clips[k]) : frames_at_speed(clips[k], speeds[k]);
    // Time-major: frame t of clip b at row t·B + b; the target is the clip reversed.
    for (Eigen::Index t = 0; t < T; ++t) {
      inputs.row(t * B + b) = x.row(t).cast<float>();
      targets.row(t * B + b) = x.row(T - 1 - t).cast<float>();
    }
  }
}

}  // namespace wae
