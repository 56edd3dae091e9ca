#include "wae/evaluation/action_evaluation.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include <fmt/format.h>

#include "wae/evaluation/motion_metrics.hpp"
#include "wae/model/action_codes.hpp"
#include "wae/recognition/recognizer_training.hpp"

namespace wae {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// Clips in the model's normalization → the recognizer's.
std::vector<Frames> for_recognizer(const std::vector<Frames>& clips, const Normalization& model,
                                   const Normalization& recognizer) {
  std::vector<Frames> out;
  out.reserve(clips.size());
  for (const Frames& c : clips) out.push_back(recognizer.normalize(model.unnormalize(c)));
  return out;
}

// What one repetition measured of one set; labels asked for (empty: none asked).
struct Repetition {
  std::vector<double> accuracy, fid, diversity, multimodality;
  std::vector<std::vector<double>> by_action;  // [action][repetition]
};

// The share of the clips asked for each action (`label_of[a]`, the recognizer's label) that it
// gives that label: NaN for an action none was asked for.
std::vector<double> recall(const std::vector<int>& labels, const std::vector<int>& asked,
                           const std::vector<int>& label_of) {
  std::vector<double> out;
  for (int l : label_of) {
    long n = 0, right = 0;
    for (std::size_t k = 0; k < asked.size(); ++k)
      if (asked[k] == l) ++n, right += labels[k] == l;
    out.push_back(n > 0 ? double(right) / double(n) : kNaN);
  }
  return out;
}

// One set's features f [N, F] and the recognizer's labels of them; asked: the recognizer's labels of
// the actions asked for (empty: none asked, and no labels needed); label_of: the recognizer's label
// of each scored action.
void measure(Repetition& r, const Eigen::MatrixXd& f, const std::vector<int>& labels, const std::vector<int>& asked,
             const std::vector<int>& label_of, const Eigen::MatrixXd& training_features,
             const ActionEvaluationOptions& o, std::mt19937_64& rng) {
  r.fid.push_back(frechet_distance(f, training_features));
  r.diversity.push_back(feature_diversity(f, o.diversity_pairs, rng));
  if (asked.empty()) return;
  r.accuracy.push_back(label_accuracy(labels, asked));
  r.multimodality.push_back(feature_multimodality(f, asked, o.multimodality_pairs, rng));
  r.by_action.resize(label_of.size());
  const std::vector<double> by_action = recall(labels, asked, label_of);
  for (std::size_t a = 0; a < label_of.size(); ++a) r.by_action[a].push_back(by_action[a]);
}

void measure(Repetition& r, const TrainedRecognizer& recognizer, const std::vector<Frames>& clips,
             const std::vector<int>& asked, const std::vector<int>& label_of, const Eigen::MatrixXd& training_features,
             const ActionEvaluationOptions& o, std::mt19937_64& rng) {
  measure(r, recognizer.features(clips), asked.empty() ? std::vector<int>{} : recognizer.classify(clips), asked,
          label_of, training_features, o, rng);
}

ActionScores summary(const Repetition& r) {
  const auto interval = [](const std::vector<double>& v) {
    return v.empty() ? Interval{kNaN, kNaN} : mean_interval(v);
  };
  ActionScores s{interval(r.accuracy), interval(r.fid), interval(r.diversity), interval(r.multimodality), {}};
  for (const std::vector<double>& a : r.by_action) s.accuracy_by_action.push_back(interval(a).mean);
  return s;
}

}  // namespace

ActionEvaluation evaluate_actions(const TrainedModel& m, const TrainedRecognizer& recognizer, const MotionData& data,
                                  const ActionEvaluationOptions& o) {
  const long T = m.config.frames;
  if (recognizer.config.frames != T)
    throw std::invalid_argument(
        fmt::format("evaluate_actions: the recognizer reads clips of {} frames, the model "
                    "makes clips of {}",
                    recognizer.config.frames, T));
  if (o.repetitions < 1 || o.per_action < 2)
    throw std::invalid_argument(fmt::format("evaluate_actions: repetitions = {} and per_action = {}: need ≥ 1 and ≥ 2",
                                            o.repetitions, o.per_action));
  const ActionCodes codes = fit_action_codes(m, data.train, o.stride);
  ActionEvaluation e;
  e.conditional = m.conditional();
  e.fitted_codes = !m.conditional() || o.fitted_codes;
  e.temperature = o.temperature;
  std::vector<std::vector<Frames>> held_out;  // [action] the held-out grid clips, the recognizer's units
  for (const std::string& action : recognizer.actions) {
    if (std::find(codes.actions.begin(), codes.actions.end(), action) == codes.actions.end()) continue;
    std::vector<Sequence> of_action;
    for (const Sequence& s : data.test)
      if (s.action == action) of_action.push_back(s);
    const LabelledClips clips = labelled_clips(of_action, {action}, int(T), int(T));
    if (clips.clips.size() < 2) continue;
    e.actions.push_back(action);
    held_out.push_back(for_recognizer(clips.clips, m.stats, recognizer.stats));
  }
  if (e.actions.empty())
    throw std::invalid_argument(
        fmt::format("evaluate_actions: no action of the recognizer ({}) has held-out clips "
                    "and training codes of the model",
                    fmt::join(recognizer.actions, ", ")));
  std::vector<Frames> training;
  std::vector<std::vector<long>> training_of(e.actions.size());  // [action] its training clips
  for (const Sequence& s : data.train) {
    const auto a = std::find(e.actions.begin(), e.actions.end(), s.action) - e.actions.begin();
    for (long start = 0; start + T <= s.frames.rows(); start += o.stride) {
      if (a < long(e.actions.size())) training_of[std::size_t(a)].push_back(long(training.size()));
      training.push_back(s.frames.middleRows(start, T));
    }
  }
  e.training_clips = long(training.size());
  training = for_recognizer(training, m.stats, recognizer.stats);
  const Eigen::MatrixXd training_features = recognizer.features(training);
  const std::vector<int> training_labels = recognizer.classify(training);
  training = {};

  const int A = int(e.actions.size());
  std::vector<int> label_of, asked, every_label;
  for (int a = 0; a < A; ++a) {
    label_of.push_back(recognizer.label_of(e.actions[a]));
    asked.insert(asked.end(), std::size_t(o.per_action), label_of.back());
  }
  // The recognizer's recall of each action on every held-out clip, without the repetitions' draws.
  std::vector<Frames> every;
  for (int a = 0; a < A; ++a) {
    every.insert(every.end(), held_out[a].begin(), held_out[a].end());
    every_label.insert(every_label.end(), held_out[a].size(), label_of[a]);
  }
  e.real_recall = recall(recognizer.classify(every), every_label, label_of);
  every = {};
  std::mt19937_64 rng(o.seed);
  std::mt19937_64 training_rng(o.seed + 1);  // its own, so that the other sets' draws stay as they were
  Repetition real, trained_on, samples, prior;
  for (int rep = 0; rep < o.repetitions; ++rep) {
    std::vector<Frames> real_clips, sample_clips;
    Eigen::MatrixXd trained_features(A * o.per_action, training_features.cols());
    std::vector<int> trained_labels;
    for (int a = 0; a < A; ++a) {
      std::uniform_int_distribution<std::size_t> pick(0, held_out[a].size() - 1);
      for (long k = 0; k < o.per_action; ++k) real_clips.push_back(held_out[a][pick(rng)]);
      std::uniform_int_distribution<std::size_t> pick_trained(0, training_of[a].size() - 1);
      for (long k = 0; k < o.per_action; ++k) {
        const long c = training_of[a][pick_trained(training_rng)];
        trained_features.row(a * o.per_action + k) = training_features.row(c);
        trained_labels.push_back(training_labels[std::size_t(c)]);
      }
      // A conditional model's answer: prior draws under the action's label (or, with fitted_codes,
      // draws of the Gaussian fitted to its codes of the action); another's: always the latter.
      const ad::Tensor<float> z = e.fitted_codes ? codes.sample(e.actions[a], o.per_action, rng, o.temperature)
                                                 : prior_samples(o.per_action, m.config.latent, rng, o.temperature);
      for (Frames& c : m.decode_normalized(z, m.labels(std::vector<std::string>(size_t(o.per_action), e.actions[a]))))
        sample_clips.push_back(recognizer.stats.normalize(m.stats.unnormalize(c)));
    }
    measure(real, recognizer, real_clips, asked, label_of, training_features, o, rng);
    measure(trained_on, trained_features, trained_labels, asked, label_of, training_features, o, training_rng);
    measure(samples, recognizer, sample_clips, asked, label_of, training_features, o, rng);
    // The prior's draws, a conditional model's under the actions asked for (then these are the
    // samples again, of other draws).
    std::vector<std::string> asked_actions;
    for (int a = 0; a < A; ++a) asked_actions.insert(asked_actions.end(), size_t(o.per_action), e.actions[a]);
    const std::vector<Frames> prior_clips =
        for_recognizer(m.decode_normalized(prior_samples(long(asked.size()), m.config.latent, rng, o.temperature),
                                           m.labels(asked_actions)),
                       m.stats, recognizer.stats);
    measure(prior, recognizer, prior_clips, {}, label_of, training_features, o, rng);
  }
  e.real = summary(real), e.training = summary(trained_on), e.samples = summary(samples), e.prior = summary(prior);
  return e;
}

std::string samples_from(const ActionEvaluation& e) {
  if (!e.conditional) return "a Gaussian fitted to the action's codes";
  return e.fitted_codes ? "a Gaussian fitted to the action's codes, under its label"
                        : "prior draws under the action's label";
}

nlohmann::json to_json(const ActionEvaluation& e) {
  const auto number = [](double v) { return std::isnan(v) ? nlohmann::json(nullptr) : nlohmann::json(v); };
  const auto interval = [&](const Interval& i) {
    return nlohmann::json{{"mean", number(i.mean)}, {"interval", number(i.half_width)}};
  };
  const auto scores = [&](const ActionScores& s) {
    nlohmann::json by_action = nlohmann::json::object();
    for (std::size_t a = 0; a < s.accuracy_by_action.size(); ++a)
      by_action[e.actions[a]] = number(s.accuracy_by_action[a]);
    return nlohmann::json{{"accuracy", interval(s.accuracy)},
                          {"fid", interval(s.fid)},
                          {"diversity", interval(s.diversity)},
                          {"multimodality", interval(s.multimodality)},
                          {"accuracy_by_action", by_action}};
  };
  nlohmann::json recall = nlohmann::json::object();
  for (std::size_t a = 0; a < e.real_recall.size(); ++a) recall[e.actions[a]] = number(e.real_recall[a]);
  return {{"actions", e.actions},
          {"training_clips", e.training_clips},
          {"temperature", e.temperature},
          {"samples_from", samples_from(e)},
          {"real_held_out", scores(e.real)},
          {"real_held_out_recall", recall},
          {"real_training", scores(e.training)},
          {"samples", scores(e.samples)},
          {"prior", scores(e.prior)}};
}

}  // namespace wae
