// The Euler-angle error and Martinez et al.'s test windows; see euler_error.hpp.
#include "wae/evaluation/euler_error.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "wae/motion/normalization.hpp"
#include "wae/motion/rotation.hpp"

namespace wae {

namespace {

// Martinez et al.'s test protocol: 50 observed frames, 100 future frames reserved by the start draw.
constexpr int kObserved = 50;
constexpr int kReserved = 100;
constexpr std::uint32_t kSeed = 1234567890u;

void check_frames(const Frames& pred, const Frames& truth) {
  if (pred.rows() != truth.rows() || pred.cols() != truth.cols() || truth.cols() != kFrameDims) {
    throw std::invalid_argument(
        fmt::format("euler_error: prediction [{}, {}] and ground truth [{}, {}] must both be [F, {}]", pred.rows(),
                    pred.cols(), truth.rows(), truth.cols(), kFrameDims));
  }
}

// E(x): Euler angles with the root (translation and rotation, dims 0–5) zeroed.
Frames euler_without_root(const Frames& expmap) {
  Frames e = expmap_frames_to_euler(expmap);
  e.leftCols(6).setZero();
  return e;
}

}  // namespace

Frames expmap_frames_to_euler(const Frames& expmap) {
  if (expmap.cols() != kFrameDims) {
    throw std::invalid_argument(
        fmt::format("expmap_frames_to_euler: frames have {} values, expected {}", expmap.cols(), kFrameDims));
  }
  Frames out = expmap;
  for (Eigen::Index t = 0; t < expmap.rows(); ++t) {
    for (int d = 3; d < kFrameDims; d += 3) {
      out.row(t).segment<3>(d) = expmap_to_euler(expmap.row(t).segment<3>(d).transpose()).transpose();
    }
  }
  return out;
}

std::vector<int> varying_dims(const Frames& truth_euler) {
  std::vector<int> dims;
  const Eigen::RowVectorXd mean = truth_euler.colwise().mean();
  for (int d = 0; d < truth_euler.cols(); ++d) {
    // Population std over the frames, as np.std.
    const double sd = std::sqrt((truth_euler.col(d).array() - mean(d)).square().mean());
    if (sd > 1e-4) dims.push_back(d);
  }
  return dims;
}

Eigen::VectorXd euler_error(const Frames& pred, const Frames& truth, const std::vector<int>& dims) {
  check_frames(pred, truth);
  for (int d : dims) {
    if (d < 6 || d >= kFrameDims) throw std::invalid_argument(fmt::format("euler_error: dim {} is not in [6, 99)", d));
  }
  const Frames ep = euler_without_root(pred);
  const Frames et = euler_without_root(truth);
  // error_t = sqrt(Σ_d (E(pred)_td − E(truth)_td)²)
  Eigen::VectorXd err(truth.rows());
  for (Eigen::Index t = 0; t < truth.rows(); ++t) {
    double sum = 0.0;
    for (int d : dims) sum += (ep(t, d) - et(t, d)) * (ep(t, d) - et(t, d));
    err(t) = std::sqrt(sum);
  }
  return err;
}

Eigen::VectorXd euler_error(const Frames& pred, const Frames& truth) {
  check_frames(pred, truth);
  return euler_error(pred, truth, varying_dims(euler_without_root(truth)));
}

std::vector<int> metric_dims(const Normalization& stats) {
  std::vector<int> dims;
  for (int d : stats.used) {
    if (d >= 6) dims.push_back(d);
  }
  return dims;
}

long NumpyRandint::operator()(long low, long high) {
  if (high <= low) throw std::invalid_argument(fmt::format("randint: empty range [{}, {})", low, high));
  const std::uint64_t range = static_cast<std::uint64_t>(high - 1 - low);
  if (range > 0xFFFFFFFFu)
    throw std::invalid_argument(fmt::format("randint: range [{}, {}) exceeds 32 bits", low, high));
  // The smallest all-ones mask covering the range; draws above the range are rejected, not folded.
  std::uint32_t mask = static_cast<std::uint32_t>(range);
  for (int s = 1; s < 32; s <<= 1) mask |= mask >> s;
  std::uint32_t v = 0;
  do {
    v = static_cast<std::uint32_t>(mt_()) & mask;
  } while (v > range);
  return low + static_cast<long>(v);
}

std::vector<int> martinez_test_starts(Eigen::Index n1, Eigen::Index n2) {
  for (Eigen::Index n : {n1, n2}) {
    if (n - kObserved - kReserved <= 16) {
      throw std::invalid_argument(
          fmt::format("martinez_test_starts: a sub-sequence of {} frames (25 Hz) is too short: the windows need more "
                      "than {}",
                      n, 16 + kObserved + kReserved));
    }
  }
  NumpyRandint randint(kSeed);
  std::vector<int> starts;
  for (int k = 0; k < 4; ++k) {
    starts.push_back(static_cast<int>(randint(16, static_cast<long>(n1 - kObserved - kReserved))));
    starts.push_back(static_cast<int>(randint(16, static_cast<long>(n2 - kObserved - kReserved))));
  }
  return starts;
}

std::vector<TestWindow> martinez_test_windows(const std::vector<Sequence>& raw, int future_frames) {
  if (future_frames < 1 || future_frames > kReserved) {
    throw std::invalid_argument(fmt::format("martinez_test_windows: {} future frames; Martinez's windows hold 1 to {}",
                                            future_frames, kReserved));
  }
  const Sequence* sub[2] = {nullptr, nullptr};
  for (const Sequence& s : raw) {
    if (s.subject != raw.front().subject || s.action != raw.front().action || (s.index != 1 && s.index != 2) ||
        sub[s.index - 1] != nullptr) {
      throw std::invalid_argument(fmt::format(
          "martinez_test_windows: expected sub-sequences 1 and 2 of one subject and action, got {} among {} sequences",
          sequence_name(s), raw.size()));
    }
    if (s.frames.cols() != kFrameDims) {
      throw std::invalid_argument(fmt::format("martinez_test_windows: {} has {} values a frame, expected the raw {}",
                                              sequence_name(s), s.frames.cols(), kFrameDims));
    }
    sub[s.index - 1] = &s;
  }
  if (sub[0] == nullptr || sub[1] == nullptr) {
    throw std::invalid_argument(
        fmt::format("martinez_test_windows: needs sub-sequences 1 and 2, got {} sequence(s)", raw.size()));
  }
  // Martinez et al. read the 50 Hz files and keep x[0::2]; all indices below are 25 Hz frames.
  const Frames even[2] = {downsample(sub[0]->frames), downsample(sub[1]->frames)};
  const std::vector<int> starts = martinez_test_starts(even[0].rows(), even[1].rows());
  std::vector<TestWindow> windows;
  for (int k = 0; k < 8; ++k) {
    const Frames& f = even[k % 2];
    const int c = starts[static_cast<std::size_t>(k)] + kObserved;
    windows.push_back({sub[0]->subject, sub[0]->action, k % 2 + 1, starts[static_cast<std::size_t>(k)],
                       f.middleRows(c - kObserved, kObserved), f.middleRows(c, future_frames)});
  }
  return windows;
}

std::vector<Frames> zero_velocity(const std::vector<TestWindow>& windows) {
  std::vector<Frames> out;
  for (const TestWindow& w : windows) out.push_back(w.observed.bottomRows(1).replicate(w.future.rows(), 1));
  return out;
}

Eigen::VectorXd mean_euler_error(const std::vector<TestWindow>& windows, const std::vector<Frames>& predictions) {
  if (windows.empty() || predictions.size() != windows.size()) {
    throw std::invalid_argument(
        fmt::format("mean_euler_error: {} predictions for {} windows", predictions.size(), windows.size()));
  }
  Eigen::VectorXd sum = Eigen::VectorXd::Zero(windows.front().future.rows());
  for (std::size_t i = 0; i < windows.size(); ++i) {
    if (windows[i].future.rows() != sum.size()) {
      throw std::invalid_argument("mean_euler_error: the windows have different numbers of future frames");
    }
    sum += euler_error(predictions[i], windows[i].future);
  }
  return sum / static_cast<double>(windows.size());
}

}  // namespace wae
