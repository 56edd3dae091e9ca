#include "wae/model/trained_model.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include <fmt/format.h>
#include <fmt/ranges.h>
#include <nlohmann/json.hpp>

#include "autodiff/autodiff.hpp"
#include "autodiff/random.hpp"
#include "nn/checkpoint.hpp"
#include "nn/safetensors.hpp"
#include "wae/model/action_condition.hpp"

namespace wae {

TrainedModel load_trained_model(const std::string& path) {
  const nn::SafetensorsFile file = nn::read_safetensors(path);
  const auto meta = file.metadata();
  auto field = [&](const char* key) -> const std::string& {
    auto it = meta.find(key);
    if (it == meta.end())
      throw std::runtime_error(fmt::format("{}: not a motion-wae model: its metadata has no '{}'", path, key));
    return it->second;
  };
  const std::string &config = field("config"), &actions = field("actions"), &normalization = field("normalization");
  TrainedModel m;
  try {
    m.config = config_from_json(nlohmann::json::parse(config));
    m.actions = nlohmann::json::parse(actions).get<std::vector<std::string>>();
    if (const auto it = meta.find("mirrored"); it != meta.end())
      m.mirrored = nlohmann::json::parse(it->second).get<bool>();
  } catch (const nlohmann::json::exception& e) {
    throw std::runtime_error(fmt::format("{}: malformed metadata: {}", path, e.what()));
  } catch (const std::runtime_error& e) {
    throw std::runtime_error(fmt::format("{}: {}", path, e.what()));
  }
  try {
    m.stats = Normalization::from_json(normalization);
  } catch (const std::runtime_error& e) {
    throw std::runtime_error(fmt::format("{}: metadata 'normalization': {}", path, e.what()));
  }
  if (m.conditional() && m.config.actions != long(m.actions.size()))
    throw std::runtime_error(fmt::format("{}: the model is conditioned on {} actions but its metadata names {}", path,
                                         m.config.actions, m.actions.size()));
  if (m.stats.dims() != m.config.dims)
    throw std::runtime_error(
        fmt::format("{}: the model has {} dims but its normalization keeps {}", path, m.config.dims, m.stats.dims()));
  // The metadata's sizes are held against the file's own tensors before a model of those sizes is
  // allocated, so that metadata cannot ask for gigabytes: these three tensors pin H, Z and D.
  const long H = m.config.hidden, Z = m.config.latent, D = m.config.dims;
  const std::vector<std::pair<std::string, std::vector<std::int64_t>>> pins = {
      {"encoder.weight_ih_l0", {3 * H, D + m.config.actions}},
      {"encoder.weight_hh_l0", {3 * H, H}},
      {"to_latent.weight", {Z, H}}};
  for (const auto& [name, shape] : pins) {
    const nn::TensorInfo* t = file.find(name);
    if (!t || t->shape != shape)
      throw std::runtime_error(
          fmt::format("{}: its tensors do not fit its configuration (hidden {}, latent {}, dims {}): "
                      "'{}' is {}, the configuration needs {}",
                      path, H, Z, D, name, t ? nn::shape_text(t->shape) : "missing", nn::shape_text(shape)));
  }
  std::mt19937_64 unused(0);
  m.model = std::make_unique<SequentialWAE<float>>(m.config, unused);
  nn::load_parameters(path, *m.model);
  return m;
}

ad::Tensor<float> TrainedModel::labels(const std::vector<std::string>& names) const {
  if (!conditional()) return ad::Tensor<float>(ad::Index(names.size()), 0);
  return one_hot_actions(names, actions);
}

namespace {

// The labels as the model takes them: none for an unconditional model, [B, A] for another.
ad::Var<float> condition(ad::Tape<float>& tape, const TrainedModel& m, const ad::Tensor<float>& labels, long B,
                         const char* what) {
  if (!m.conditional()) {
    if (labels.cols() != 0)
      throw std::invalid_argument(
          fmt::format("{}: labels of {} columns given to a model without a condition", what, labels.cols()));
    return {};
  }
  if (labels.rows() != B || labels.cols() != m.config.actions)
    throw std::invalid_argument(
        fmt::format("{}: the model is conditioned on the action ({}); it needs labels [{}, {}], "
                    "given [{}, {}]",
                    what, fmt::join(m.actions, ", "), B, m.config.actions, labels.rows(), labels.cols()));
  return tape.constant(labels);
}

}  // namespace

ad::Tensor<float> TrainedModel::encode(const std::vector<Frames>& clips, const ad::Tensor<float>& labels) const {
  const long T = config.frames, D = config.dims, B = long(clips.size());
  ad::Tensor<float> X(T * B, D);
  for (long b = 0; b < B; ++b) {
    if (clips[b].rows() != T || clips[b].cols() != D)
      throw std::invalid_argument(fmt::format("encode: clip {} is [{}, {}], the model takes [{}, {}]", b,
                                              clips[b].rows(), clips[b].cols(), T, D));
    for (long t = 0; t < T; ++t) X.row(t * B + b) = clips[b].row(t).cast<float>();
  }
  ad::Tape<float> tape;
  ad::NoGrad<float> no_grad(tape);
  model->place_on(tape);
  return model->encode(tape.constant(X), B, {}, condition(tape, *this, labels, B, "encode")).value();
}

std::vector<Frames> TrainedModel::decode_normalized(const ad::Tensor<float>& z, const ad::Tensor<float>& labels) const {
  const long T = config.frames, B = long(z.rows());
  if (z.cols() != config.latent)
    throw std::invalid_argument(
        fmt::format("decode: codes have {} dims, the model's latent has {}", z.cols(), config.latent));
  ad::Tape<float> tape;
  ad::NoGrad<float> no_grad(tape);
  model->place_on(tape);
  const ad::Var<float> code = model->decoder_input(tape.constant(z), condition(tape, *this, labels, B, "decode"));
  const ad::Tensor<float> Y = model->decode(code, T).value();  // [T·B, D], reversed time
  std::vector<Frames> clips;
  for (long b = 0; b < B; ++b) {
    Frames clip(T, config.dims);
    for (long t = 0; t < T; ++t) clip.row(T - 1 - t) = Y.row(t * B + b).cast<double>();
    clips.push_back(std::move(clip));
  }
  return clips;
}

std::vector<Frames> TrainedModel::decode(const ad::Tensor<float>& z, const ad::Tensor<float>& labels) const {
  std::vector<Frames> motions;
  for (const Frames& clip : decode_normalized(z, labels)) motions.push_back(stats.unnormalize(clip));
  return motions;
}

ad::Tensor<float> prior_samples(long n, long latent, std::mt19937_64& rng, double temperature) {
  if (!(std::isfinite(temperature) && temperature > 0))
    throw std::invalid_argument(fmt::format("prior_samples: temperature {} is not a positive number", temperature));
  ad::Tensor<float> z(n, latent);
  for (ad::Index k = 0; k < z.size(); ++k) z.data()[k] = float(temperature * ad::standard_normal(rng));
  return z;
}

Eigen::RowVectorXf lerp(const Eigen::RowVectorXf& a, const Eigen::RowVectorXf& b, double alpha) {
  return a + float(alpha) * (b - a);
}

// Along the great circle through a/‖a‖ and b/‖b‖, with the norm going linearly from ‖a‖ to ‖b‖:
// random codes of N(0, I) live near a sphere, and the straight line between two cuts inside it.
Eigen::RowVectorXf slerp(const Eigen::RowVectorXf& a, const Eigen::RowVectorXf& b, double alpha) {
  const double na = a.norm(), nb = b.norm();
  if (na == 0 || nb == 0) return lerp(a, b, alpha);
  const double cos_omega = std::clamp(double(a.dot(b)) / (na * nb), -1.0, 1.0);
  const double omega = std::acos(cos_omega);
  if (omega < 1e-6) return lerp(a, b, alpha);
  const Eigen::RowVectorXd ua = a.cast<double>() / na, ub = b.cast<double>() / nb;
  const Eigen::RowVectorXd dir = (std::sin((1 - alpha) * omega) * ua + std::sin(alpha * omega) * ub) / std::sin(omega);
  return (((1 - alpha) * na + alpha * nb) * dir).cast<float>();
}

}  // namespace wae
