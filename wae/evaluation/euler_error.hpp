#pragma once
// The Euler-angle error of motion prediction (the field's standard metric), and Martinez et al.'s
// eight test windows per action on which it is reported.
//
// Shapes: F frames predicted; 99 raw values a frame (exponential maps, as in the files).
//
// The metric (SRNN, Jain et al. 2016; Martinez et al. 2017), per frame t:
//   E(x) = x with every joint triple 3..98 replaced by RotMat2Euler(expmap(triple)), dims 0–5 zeroed
//   error_t = ‖E(pred_t) − E(truth_t)‖₂ over the dims d that vary in the ground truth
// The dims that vary are, as in Martinez et al.'s code (translate.py, np.std(gt_i, 0) > 1e-4), those
// whose std over the F ground-truth Euler frames of the window exceeds 1e-4 (varying_dims below).
// The training set's used dims from 6 on (metric_dims) are the same 48 on every walking and walking
// dog window of S5 (tested), and either reproduces the published zero-velocity errors.
//
// The windows (Martinez et al.'s find_indices_srnn / get_batch_srnn): for subject 5 (here any subject),
// window k = 0..7 uses sub-sequence (k mod 2) + 1 at 25 Hz and a start idx_k drawn by numpy's
// RandomState(1234567890).randint(16, N − 150), alternating N = N₁, N₂; centre c = idx_k + 50;
// observed frames [c − 50, c − 1], future frames c .. c + F − 1. The errors of the 8 windows are
// averaged per future frame and read at frames 1, 3, 7, 9 = 80, 160, 320, 400 ms.
//
// Worked example (zero-velocity: predict frame c − 1 forever):
//   auto raw = wae::load_h36m(dir, {5}, {"walking"});            // walking_1, walking_2 at 50 Hz
//   auto windows = wae::martinez_test_windows(raw, 10);           // 8 windows, starts 1087, 955, ...
//   Eigen::VectorXd e = wae::mean_euler_error(windows, wae::zero_velocity(windows));   // [10]
//   e(1), e(3), e(7), e(9)   // 0.394, 0.678, 0.986, 1.152 (docs/data.md §5)

#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include "wae/motion/h36m.hpp"
#include "wae/motion/normalization.hpp"

namespace wae {

// [F, 99] exponential maps → [F, 99]: each triple 3..98 as SRNN Euler angles, dims 0–2 copied.
Frames expmap_frames_to_euler(const Frames& expmap);

// The dims of E(truth) (Euler, dims 0–5 zeroed, [F, 99]) whose std over the F frames exceeds 1e-4.
std::vector<int> varying_dims(const Frames& truth_euler);

// Per-frame Euler error [F] between pred and truth (both [F, 99] exponential maps), over the dims
// that vary in truth. Throws when the shapes differ or are not 99 wide.
Eigen::VectorXd euler_error(const Frames& pred, const Frames& truth);
// The same over the given dims of the Euler frames (ascending, in [6, 99)).
Eigen::VectorXd euler_error(const Frames& pred, const Frames& truth, const std::vector<int>& dims);

// The training set's alternative: the dims used by `stats` (std > 1e-4 over the training frames),
// without the root dims 0–5. 48 on H3.6M.
std::vector<int> metric_dims(const Normalization& stats);

// numpy's legacy RandomState(seed).randint(low, high), one draw at a time: MT19937 seeded as
// init_genrand(seed) (std::mt19937's seeding), then masked rejection sampling of high − 1 − low.
class NumpyRandint {
 public:
  explicit NumpyRandint(std::uint32_t seed) : mt_(seed) {}
  // A uniform integer in [low, high). Throws when high ≤ low.
  long operator()(long low, long high);

 private:
  std::mt19937 mt_;
};

// Martinez et al.'s eight starts idx_0..idx_7 (25 Hz) for sub-sequences of n1 and n2 frames at 25 Hz.
// Throws when a sub-sequence is too short (randint(16, n − 150) needs n > 166).
std::vector<int> martinez_test_starts(Eigen::Index n1, Eigen::Index n2);

struct TestWindow {
  int subject = 0;
  std::string action;
  int subsequence = 0;  // 1 or 2
  int start = 0;        // idx_k, in 25 Hz frames of the sub-sequence; centre c = start + 50
  Frames observed;      // [50, 99] raw frames c − 50 .. c − 1
  Frames future;        // [F, 99] raw frames c .. c + F − 1
};

// The eight windows of one subject and action from its raw 50 Hz sequences (sub-sequences 1 and 2
// must both be there; other sequences are an error). Throws when F is not in [1, 100] or the
// sequences are not one subject and action with sub-sequences 1 and 2.
std::vector<TestWindow> martinez_test_windows(const std::vector<Sequence>& raw, int future_frames = 10);

// The zero-velocity prediction of each window: its last observed frame, repeated F times.
std::vector<Frames> zero_velocity(const std::vector<TestWindow>& windows);

// The Euler error of each window's prediction ([F, 99] raw each), averaged over the windows: [F].
Eigen::VectorXd mean_euler_error(const std::vector<TestWindow>& windows, const std::vector<Frames>& predictions);

}  // namespace wae
