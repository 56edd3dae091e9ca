#include "wae/evaluation/prediction.hpp"

#include <random>
#include <stdexcept>

#include <fmt/format.h>

namespace wae {

const Eigen::VectorXd& MethodErrors::of(const std::string& method) const {
  if (method == "zero_velocity") return zero_velocity;
  if (method == "model") return model;
  if (method == "anchored") return anchored;
  throw std::invalid_argument(fmt::format("prediction: no method '{}' (zero_velocity, model, anchored)", method));
}

WorstWindow PredictedCase::worst(const std::string& method) const {
  const Eigen::VectorXd& e = last_frame.of(method);
  WorstWindow w;
  if (e.size() == 0) return w;
  Eigen::Index k = 0;
  w.error = e.maxCoeff(&k);
  w.index = long(k);
  w.zero_velocity = last_frame.zero_velocity(k);
  return w;
}

Frames anchored_reading(const Frames& decoded, const Frames& last_seen, long observed, double motion_scale) {
  const long T = decoded.rows(), K = observed;
  if (K < 1 || K >= T || last_seen.rows() != 1 || last_seen.cols() != decoded.cols())
    throw std::invalid_argument(
        fmt::format("anchored_reading: {} observed of {} frames, last seen frame [{}, {}] for "
                    "{} dims",
                    K, T, last_seen.rows(), last_seen.cols(), decoded.cols()));
  const Frames motion = decoded.bottomRows(T - K).rowwise() - decoded.row(K - 1);
  return (motion_scale * motion).rowwise() + last_seen.row(0);
}

PredictionResult predict_windows(const TrainedModel& m, const std::vector<PredictionCase>& cases,
                                 const PredictionOptions& o) {
  const long T = m.config.frames, K = o.observed, F = T - K;
  if (K < 1 || K >= T)
    throw std::invalid_argument(
        fmt::format("PredictionOptions::observed = {}: must be in [1, {}) of the model's {} frames", K, T, T));
  if (o.starts < 1)
    throw std::invalid_argument(fmt::format("PredictionOptions::starts = {}: must be at least 1", o.starts));
  // Every window of every case in one fit: its seen frames (the rest masked out), and as the
  // encoder's start the seen frames with the last one held.
  std::vector<Frames> clips, seen, padded;
  std::vector<std::string> actions;  // a conditional model's labels: each window's action
  for (const PredictionCase& c : cases)
    for (const TestWindow& w : c.windows) {
      if (w.observed.rows() < K || w.future.rows() < F)
        throw std::invalid_argument(
            fmt::format("prediction: a window of {} has {} observed and {} future frames; "
                        "PredictionOptions::observed = {} needs {} and {}",
                        c.name, w.observed.rows(), w.future.rows(), K, K, F));
      const Frames observed = m.stats.normalize(w.observed.bottomRows(K));
      Frames clip = Frames::Zero(T, m.config.dims), mask = clip;
      clip.topRows(K) = observed;
      mask.topRows(K).setOnes();
      clips.push_back(clip);
      seen.push_back(mask);
      actions.push_back(w.action);
      clip.bottomRows(F) = observed.bottomRows(1).replicate(F, 1);
      padded.push_back(clip);
    }
  if (clips.empty()) throw std::invalid_argument("prediction: no case has a window");
  std::mt19937_64 rng(o.seed);
  const ad::Tensor<float> labels = m.labels(actions);
  const CodeFit fit =
      fit_codes(m, clips, seen, encoder_and_prior_starts(m, padded, o.starts, rng, labels), o.fit, labels);
  const std::vector<Frames> decoded = m.decode_normalized(fit.z, labels);

  PredictionResult r;
  r.observed = K, r.predicted = F;
  r.mean = {Eigen::VectorXd::Zero(F), Eigen::VectorXd::Zero(F), Eigen::VectorXd::Zero(F)};
  size_t n = 0;
  for (const PredictionCase& c : cases) {
    PredictedCase p;
    p.name = c.name;
    const long W = long(c.windows.size());
    p.last_frame = {Eigen::VectorXd(W), Eigen::VectorXd(W), Eigen::VectorXd(W)};
    std::vector<TestWindow> windows = c.windows;
    for (TestWindow& w : windows) w.future = w.future.topRows(F);
    const std::vector<Frames> still = zero_velocity(windows);
    for (long k = 0; k < W; ++k, ++n) {
      const Frames& y = decoded[n];
      p.model.push_back(m.stats.unnormalize(y.bottomRows(F)));
      p.anchored.push_back(m.stats.unnormalize(anchored_reading(y, clips[n].row(K - 1), K, o.motion_scale)));
      p.seen_error.push_back(fit.seen_error[n]);
      p.start.push_back(fit.start[n]);
      const Frames& truth = windows[size_t(k)].future;
      p.last_frame.zero_velocity(k) = euler_error(still[size_t(k)], truth)(F - 1);
      p.last_frame.model(k) = euler_error(p.model.back(), truth)(F - 1);
      p.last_frame.anchored(k) = euler_error(p.anchored.back(), truth)(F - 1);
    }
    if (W > 0) {
      p.error = {mean_euler_error(windows, still), mean_euler_error(windows, p.model),
                 mean_euler_error(windows, p.anchored)};
      r.mean.zero_velocity += p.error.zero_velocity, r.mean.model += p.error.model, r.mean.anchored += p.error.anchored;
    }
    r.cases.push_back(std::move(p));
  }
  long with_windows = 0;
  for (const PredictionCase& c : cases) with_windows += c.windows.empty() ? 0 : 1;
  r.mean.zero_velocity /= double(with_windows), r.mean.model /= double(with_windows),
      r.mean.anchored /= double(with_windows);
  for (double e : fit.seen_error) r.seen_error += e / double(fit.seen_error.size());
  return r;
}

}  // namespace wae
