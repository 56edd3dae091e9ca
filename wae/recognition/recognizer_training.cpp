#include "wae/recognition/recognizer_training.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <stdexcept>

#include <fmt/format.h>

#include "autodiff/random.hpp"
#include "nn/adam.hpp"
#include "nn/clip.hpp"
#include "wae/recognition/confusion.hpp"
#include "wae/recognition/person_offsets.hpp"

namespace wae {

namespace {

int label_in(const std::vector<std::string>& actions, const Sequence& s) {
  const auto it = std::find(actions.begin(), actions.end(), s.action);
  if (it == actions.end())
    throw std::invalid_argument(fmt::format("recognizer: {} is of action '{}', which is not among its {}", s.path,
                                            s.action, fmt::join(actions, ", ")));
  return int(it - actions.begin());
}

}  // namespace

LabelledClips labelled_clips(const std::vector<Sequence>& sequences, const std::vector<std::string>& actions,
                             int frames, int stride) {
  if (frames < 1 || stride < 1)
    throw std::invalid_argument(
        fmt::format("labelled_clips: frames = {}, stride = {} must be positive", frames, stride));
  LabelledClips out;
  for (const Sequence& s : sequences) {
    const int label = label_in(actions, s);
    for (long start = 0; start + frames <= s.frames.rows(); start += stride) {
      out.clips.push_back(s.frames.middleRows(start, frames));
      out.labels.push_back(label);
    }
  }
  return out;
}

TrainedRecognizer train_recognizer(const MotionData& data, const RecognizerConfig& config,
                                   const RecognizerOptions& options,
                                   const std::function<void(const RecognizerStep&)>& report) {
  if (data.actions.size() < 2)
    throw std::invalid_argument(
        fmt::format("recognizer: needs at least two actions to tell apart, got {}", fmt::join(data.actions, ", ")));
  if (options.batch < 1 || options.steps < 1 || options.validate_every < 1)
    throw std::invalid_argument(fmt::format("recognizer: batch = {}, steps = {}, validate_every = {} must be positive",
                                            options.batch, options.steps, options.validate_every));
  if (!(options.dropout >= 0 && options.dropout < 1))
    throw std::invalid_argument(fmt::format("recognizer: dropout = {} must be in [0, 1)", options.dropout));
  if (!(options.speed_min > 0 && options.speed_min <= options.speed_max && std::isfinite(options.speed_max)))
    throw std::invalid_argument(
        fmt::format("recognizer: speeds [{}, {}] must be positive and in order", options.speed_min, options.speed_max));
  if (!(options.weight_decay >= 0 && std::isfinite(options.weight_decay)))
    throw std::invalid_argument(fmt::format("recognizer: weight decay = {} must be ≥ 0", options.weight_decay));
  if (!(options.person_offsets >= 0 && options.person_offsets <= 1))
    throw std::invalid_argument(
        fmt::format("recognizer: person offsets = {} must be a share in [0, 1]", options.person_offsets));
  std::mt19937_64 rng(options.seed);
  TrainedRecognizer r = make_recognizer(config, data.actions, data.stats, rng);
  const ClipSampler sampler(data.train, int(config.frames));
  std::vector<int> sequence_labels;
  for (const Sequence& s : sampler.sequences()) sequence_labels.push_back(label_in(r.actions, s));
  const PersonOffsets offsets(sampler.sequences(), sequence_labels);
  const LabelledClips validation = labelled_clips(data.validation, r.actions, int(config.frames), options.stride);

  nn::NamedParameters<float> params = r.model->parameters();
  nn::Adam<float>::Options adam_options;
  adam_options.lr = options.lr;
  adam_options.weight_decay = options.weight_decay;
  adam_options.decoupled = true;  // with weight_decay 0 the same bits as Adam
  nn::Adam<float> adam(params, adam_options);
  std::vector<ad::Tensor<float>> best;
  double best_accuracy = -1;

  const long T = config.frames, B = options.batch;
  ad::Tensor<float> X(T * B, config.dims), unused(T * B, config.dims);
  std::vector<Clip> clips(B);
  std::vector<ad::Index> labels(B);
  std::vector<double> speeds;
  ad::Tape<float> tape;
  for (long step = 1; step <= options.steps; ++step) {
    for (long b = 0; b < B; ++b) {
      clips[b] = sampler.draw(rng);
      labels[b] = sequence_labels[clips[b].sequence];
    }
    speeds.clear();
    if (options.speed_min != 1 || options.speed_max != 1)
      for (long b = 0; b < B; ++b) speeds.push_back(ad::uniform_real(rng, options.speed_min, options.speed_max));
    sampler.fill(clips, X, unused, speeds);
    if (options.person_offsets > 0)
      for (long b = 0; b < B; ++b)
        if (ad::uniform01(rng) < options.person_offsets) {
          const Eigen::RowVectorXf offset = offsets.draw(clips[b].sequence, rng).cast<float>();
          for (long t = 0; t < T; ++t) X.row(t * B + b) += offset;
        }
    r.hide(X);
    tape.clear();
    r.model->place_on(tape);
    const ad::Var<float> loss = ad::mean(
        ad::softmax_cross_entropy(r.model->forward(tape.constant(X), B, &rng, options.dropout).logits, labels));
    tape.backward(loss);
    r.model->zero_grad();
    r.model->take_grads();
    if (options.clip > 0) nn::clip_grad_norm(params, options.clip);
    adam.step();

    RecognizerStep s{step, loss.value()(0, 0), std::numeric_limits<double>::quiet_NaN()};
    if (!std::isfinite(s.loss))
      throw std::runtime_error(fmt::format("recognizer: step {}: the loss is not finite ({})", step, s.loss));
    if (!validation.clips.empty() && (step % options.validate_every == 0 || step == options.steps)) {
      s.accuracy = confusion(validation.labels, r.classify(validation.clips), r.actions).accuracy();
      if (s.accuracy > best_accuracy) {
        best_accuracy = s.accuracy;
        best.clear();
        for (auto& [name, p] : params) best.push_back(p->value);
      }
    }
    if (report) report(s);
  }
  if (!best.empty())
    for (std::size_t k = 0; k < params.size(); ++k) params[k].second->value = best[k];
  return r;
}

}  // namespace wae
