#pragma once
// Martinez et al.'s preprocessing of the H3.6M joint angles: statistics, 50 → 25 Hz, normalization.
//
// Shapes: N frames; 99 raw values a frame; D the used dims (54 on H3.6M).
//   fit:         training sequences at 50 Hz, [N, 99] each → mean, std over all their frames
//   downsample:  [N, 99] → [⌈N/2⌉, 99], the even frames 0, 2, 4, ... (50 → 25 Hz)
//   normalize:   [N, 99] → [N, D],  (x − mean)/std on the used dims only
//   unnormalize: [N, D] → [N, 99],  x·std + mean, the ignored dims set to their mean
//
// As Martinez et al.'s code: the statistics come from every training frame at 50 Hz, before the
// downsampling; std is the population std (divide by N); a dim with std < 1e-4 is ignored (its std
// set to 1) and left out of the model's D dims. On the H3.6M files 45 dims are 0.0 in every frame
// and D = 54.
//
// Worked example:
//   auto train = wae::load_h36m(dir, {1, 6, 7, 8, 9}, {"walking"});
//   auto stats = wae::Normalization::fit(train);      // stats.used.size() == 54
//   wae::Frames x = stats.normalize(wae::downsample(train[0].frames));   // [1738, 54]
//   wae::Frames back = stats.unnormalize(x);          // [1738, 99], the 45 ignored dims = their mean

#include <string>
#include <vector>

#include "wae/motion/h36m.hpp"

namespace wae {

// Dims whose std is below this carry no signal and are left out (Martinez et al.: 1e-4).
inline constexpr double kMinStd = 1e-4;

struct Normalization {
  Eigen::RowVectorXd mean;   // [99]
  Eigen::RowVectorXd std;    // [99], 1 where a dim is ignored
  std::vector<int> used;     // the D dims kept, ascending
  std::vector<int> ignored;  // the others, ascending

  // Statistics over every frame of `sequences` (raw, [N, 99] each, 50 Hz). Throws when there are
  // no frames, or the sequences disagree on the number of values.
  static Normalization fit(const std::vector<Sequence>& sequences, double min_std = kMinStd);

  int dims() const { return static_cast<int>(used.size()); }    // D
  int values() const { return static_cast<int>(mean.size()); }  // 99

  // [N, 99] → [N, D]. Throws when raw has not values() columns.
  Frames normalize(const Frames& raw) const;
  // [N, D] → [N, 99]. Throws when normalized has not D columns.
  Frames unnormalize(const Frames& normalized) const;

  // {"mean": [..], "std": [..], "used": [..], "ignored": [..]}, doubles written to round-trip exactly.
  std::string to_json() const;
  // Throws std::runtime_error naming the field at fault (missing, wrong length, non-finite, a std
  // not positive, used/ignored not a partition of the dims, an ignored dim's std not 1).
  static Normalization from_json(const std::string& json);
};

// The even frames 0, 2, 4, ... of a 50 Hz sequence: [N, C] → [⌈N/2⌉, C], 25 Hz.
Frames downsample(const Frames& frames);

// Each sequence downsampled to 25 Hz and normalized: frames [N, 99] → [⌈N/2⌉, D]. The rest of each
// Sequence (subject, action, index, path) is kept.
std::vector<Sequence> preprocess(const std::vector<Sequence>& raw, const Normalization& stats);

}  // namespace wae
