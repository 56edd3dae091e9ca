#include "wae/evaluation/completion.hpp"

#include <algorithm>
#include <random>
#include <set>
#include <stdexcept>

#include <fmt/format.h>
#include <fmt/ranges.h>

#include "autodiff/random.hpp"
#include "wae/model/autoencoder_fill.hpp"
#include "wae/motion/skeleton.hpp"

namespace wae {

double masked_joint_error(const Frames& y, const Frames& x, const Frames& where) {
  if (y.rows() != x.rows() || y.cols() != x.cols() || where.rows() != x.rows() || where.cols() != x.cols() ||
      x.cols() % 3 != 0)
    throw std::invalid_argument(
        fmt::format("masked_joint_error: clips [{}, {}] and [{}, {}], mask [{}, {}]: "
                    "expected one shape of whole joints",
                    y.rows(), y.cols(), x.rows(), x.cols(), where.rows(), where.cols()));
  double sum = 0, n = 0;
  for (Eigen::Index t = 0; t < x.rows(); ++t)
    for (Eigen::Index g = 0; g < x.cols() / 3; ++g)
      if (where(t, 3 * g) == 1) {
        sum += (y.row(t).segment(3 * g, 3) - x.row(t).segment(3 * g, 3)).norm();
        n += 1;
      }
  return n > 0 ? sum / n : 0;
}

namespace {

// The presets' joints, by their names in the skeleton (wae/motion/skeleton.cpp).
bool in_preset(const std::string& preset, const std::string& joint) {
  static const std::set<std::string> legs = {"LeftUpLeg",        "LeftLeg",          "LeftFoot", "LeftToeBase",
                                             "LeftToeBase_Site", "RightUpLeg",       "RightLeg", "RightFoot",
                                             "RightToeBase",     "RightToeBase_Site"};
  static const std::set<std::string> arms = {"LeftShoulder",   "LeftArm",
                                             "LeftForeArm",    "LeftHand",
                                             "LeftHandThumb",  "LeftHandThumb_Site",
                                             "L_Wrist_End",    "L_Wrist_End_Site",
                                             "RightShoulder",  "RightArm",
                                             "RightForeArm",   "RightHand",
                                             "RightHandThumb", "RightHandThumb_Site",
                                             "R_Wrist_End",    "R_Wrist_End_Site"};
  return (preset == "legs" && legs.count(joint)) || (preset == "arms" && arms.count(joint));
}

}  // namespace

std::vector<int> joint_groups(const Normalization& stats, const std::vector<std::string>& items) {
  const auto& skeleton = h36m_skeleton();
  std::vector<int> groups;
  for (const std::string& item : items) {
    bool found = false;
    for (int g = 0; g < stats.dims() / 3; ++g) {
      const int raw = stats.used[size_t(3 * g)];
      if (raw < 3) continue;  // the root's position
      const std::string& name = skeleton[size_t((raw - 3) / 3)].name;
      if (item == name || in_preset(item, name)) {
        groups.push_back(g);
        found = true;
      }
    }
    if (!found)
      throw std::invalid_argument(
          fmt::format("'{}' is not legs, arms or the name of a joint the model keeps "
                      "(as in docs/data.md, e.g. LeftLeg)",
                      item));
  }
  std::sort(groups.begin(), groups.end());
  groups.erase(std::unique(groups.begin(), groups.end()), groups.end());
  return groups;
}

std::string Hidden::describe() const {
  if (gap()) return fmt::format("frames {}..{} of {}", gap_start, gap_start + gap_length - 1, missing.rows());
  return fmt::format("{} of {} dims", missing.row(0).sum(), missing.cols());
}

Hidden hide_joints(const Normalization& stats, long frames, const std::vector<std::string>& items) {
  const std::vector<int> groups = joint_groups(stats, items);
  if (long(groups.size()) == stats.dims() / 3)
    throw std::invalid_argument(
        fmt::format("'{}' hides every joint: nothing is left to fit to", fmt::join(items, ",")));
  Hidden h;
  h.missing = Frames::Zero(frames, stats.dims());
  for (int g : groups) h.missing.middleCols(3 * g, 3).setOnes();
  return h;
}

Hidden hide_gap(long frames, long dims, long start, long length) {
  if (start < 1 || length < 1 || start > frames - 2 || length > frames - 1 - start)
    throw std::invalid_argument(
        fmt::format("a gap of {} frames from frame {} must lie inside the clip's 0..{} with a "
                    "frame seen on either side",
                    length, start, frames - 1));
  Hidden h;
  h.missing = Frames::Zero(frames, dims);
  h.missing.middleRows(start, length).setOnes();
  h.gap_start = start, h.gap_length = length;
  return h;
}

Frames baseline_fill(const Hidden& h, const Frames& x) {
  Frames b = x.cwiseProduct(Frames::Ones(x.rows(), x.cols()) - h.missing);
  for (long t = h.gap_start; t < h.gap_start + h.gap_length; ++t) {
    const double alpha = double(t - h.gap_start + 1) / double(h.gap_length + 1);
    b.row(t) = (1 - alpha) * x.row(h.gap_start - 1) + alpha * x.row(h.gap_start + h.gap_length);
  }
  return b;
}

CompletionScores complete_clips(const TrainedModel& m, const std::vector<Frames>& truth, const Hidden& h,
                                const CompletionOptions& o, const ad::Tensor<float>& labels) {
  const Frames seen_mask = Frames::Ones(h.missing.rows(), h.missing.cols()) - h.missing;
  CompletionScores s;
  const std::vector<Frames> seen(truth.size(), seen_mask);
  for (const Frames& x : truth) s.baseline_clips.push_back(baseline_fill(h, x));
  const std::vector<Frames> encoder = m.decode_normalized(m.encode(s.baseline_clips, labels), labels);
  const std::vector<Frames> filled = autoencoder_fill(m, s.baseline_clips, seen, int(o.rounds), labels);
  std::mt19937_64 rng(o.seed);
  const CodeFit fit =
      fit_codes(m, filled, seen, encoder_and_prior_starts(m, filled, o.starts, rng, labels), o.fit, labels);
  const std::vector<Frames> decoded = m.decode_normalized(fit.z, labels);
  const double N = double(truth.size());
  for (size_t k = 0; k < truth.size(); ++k) {
    s.repaired.push_back(truth[k].cwiseProduct(seen_mask) + decoded[k].cwiseProduct(h.missing));
    s.baseline += masked_joint_error(s.baseline_clips[k], truth[k], h.missing) / N;
    s.encoder += masked_joint_error(encoder[k], truth[k], h.missing) / N;
    s.autoencoder += masked_joint_error(filled[k], truth[k], h.missing) / N;
    s.fit += masked_joint_error(decoded[k], truth[k], h.missing) / N;
    if (h.gap())
      s.anchored +=
          masked_joint_error(s.baseline_clips[k] + decoded[k] - baseline_fill(h, decoded[k]), truth[k], h.missing) / N;
  }
  return s;
}

DenoisingScores denoise_clips(const TrainedModel& m, const std::vector<Frames>& truth, double sigma,
                              std::mt19937_64& noise, const CompletionOptions& o, const ad::Tensor<float>& labels) {
  if (!(sigma >= 0) || !std::isfinite(sigma))
    throw std::invalid_argument(fmt::format("denoise: sigma = {} is not a standard deviation", sigma));
  DenoisingScores s;
  for (const Frames& x : truth) {
    Frames y = x;
    for (Eigen::Index k = 0; k < y.size(); ++k) y.data()[k] += sigma * ad::standard_normal(noise);
    s.noisy_clips.push_back(y);
  }
  if (truth.empty()) return s;
  const Frames all = Frames::Ones(truth[0].rows(), truth[0].cols());
  const std::vector<Frames> seen(truth.size(), all);
  const std::vector<Frames> encoder = m.decode_normalized(m.encode(s.noisy_clips, labels), labels);
  std::mt19937_64 starts(o.seed);
  const CodeFit fit = fit_codes(m, s.noisy_clips, seen,
                                encoder_and_prior_starts(m, s.noisy_clips, o.starts, starts, labels), o.fit, labels);
  s.decoded = m.decode_normalized(fit.z, labels);
  const double N = double(truth.size());
  for (size_t k = 0; k < truth.size(); ++k) {
    s.noisy += masked_joint_error(s.noisy_clips[k], truth[k], all) / N;
    s.encoder += masked_joint_error(encoder[k], truth[k], all) / N;
    s.fit += masked_joint_error(s.decoded[k], truth[k], all) / N;
  }
  return s;
}

}  // namespace wae
