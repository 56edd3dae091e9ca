#include "wae/recognition/trained_recognizer.hpp"

#include <algorithm>
#include <stdexcept>

#include <fmt/format.h>

#include "nn/checkpoint.hpp"
#include "nn/safetensors.hpp"

namespace wae {

nlohmann::json to_json(const RecognizerConfig& c) {
  return {{"dims", c.dims}, {"hidden", c.hidden}, {"features", c.features}, {"frames", c.frames}, {"root", c.root}};
}

RecognizerConfig recognizer_config_from_json(const nlohmann::json& j) {
  RecognizerConfig c;
  for (auto [key, field] :
       {std::pair{"dims", &c.dims}, {"hidden", &c.hidden}, {"features", &c.features}, {"frames", &c.frames}}) {
    if (!j.contains(key)) throw std::runtime_error(fmt::format("recognizer config: missing field '{}'", key));
    if (!j.at(key).is_number_integer())
      throw std::runtime_error(fmt::format("recognizer config: field '{}' is not a whole number", key));
    *field = j.at(key).get<long>();
    if (*field < 1 || *field > (1L << 20))
      throw std::runtime_error(fmt::format("recognizer config: field '{}' = {} is out of range", key, *field));
  }
  if (!j.contains("root") || !j.at("root").is_boolean())
    throw std::runtime_error("recognizer config: field 'root' is missing or not true/false");
  c.root = j.at("root").get<bool>();
  return c;
}

TrainedRecognizer make_recognizer(const RecognizerConfig& config, std::vector<std::string> actions, Normalization stats,
                                  std::mt19937_64& rng) {
  if (stats.dims() != config.dims)
    throw std::invalid_argument(
        fmt::format("recognizer: {} dims, but the normalization keeps {}", config.dims, stats.dims()));
  TrainedRecognizer r;
  r.config = config;
  r.actions = std::move(actions);
  r.stats = std::move(stats);
  r.model = std::make_unique<ActionRecognizer<float>>(config.dims, config.hidden, config.features,
                                                      ad::Index(r.actions.size()), rng);
  return r;
}

namespace {

// The recognizer's forward over `clips`, in chunks of up to 256 clips a tape: (features, logits).
std::pair<Eigen::MatrixXd, Eigen::MatrixXd> run(const TrainedRecognizer& r, const std::vector<Frames>& clips) {
  const long N = long(clips.size()), D = r.config.dims;
  Eigen::MatrixXd features(N, r.config.features), logits(N, long(r.actions.size()));
  if (N == 0) return {features, logits};
  const long T = clips.front().rows();
  for (long n = 0; n < N; ++n)
    if (clips[n].rows() != T || T < 1 || clips[n].cols() != D)
      throw std::invalid_argument(
          fmt::format("recognizer: clip {} is [{}, {}]; it takes clips of {} dims, all of "
                      "one length ([{}, {}] as clip 0)",
                      n, clips[n].rows(), clips[n].cols(), D, T, D));
  constexpr long kChunk = 256;
  ad::Tape<float> tape;
  for (long first = 0; first < N; first += kChunk) {
    const long B = std::min(kChunk, N - first);
    ad::Tensor<float> X(T * B, D);
    for (long b = 0; b < B; ++b)
      for (long t = 0; t < T; ++t) X.row(t * B + b) = clips[first + b].row(t).cast<float>();
    r.hide(X);
    tape.clear();
    ad::NoGrad<float> no_grad(tape);
    r.model->place_on(tape, /*requires_grad=*/false);
    const auto out = r.model->forward(tape.constant(X), B);
    features.middleRows(first, B) = out.features.value().cast<double>();
    logits.middleRows(first, B) = out.logits.value().cast<double>();
  }
  return {features, logits};
}

}  // namespace

Eigen::MatrixXd TrainedRecognizer::features(const std::vector<Frames>& clips) const { return run(*this, clips).first; }

std::vector<int> TrainedRecognizer::classify(const std::vector<Frames>& clips) const {
  const Eigen::MatrixXd logits = run(*this, clips).second;
  std::vector<int> labels(clips.size());
  for (long n = 0; n < logits.rows(); ++n) logits.row(n).maxCoeff(&labels[n]);
  return labels;
}

int TrainedRecognizer::label_of(const std::string& action) const {
  const auto it = std::find(actions.begin(), actions.end(), action);
  if (it == actions.end())
    throw std::invalid_argument(
        fmt::format("the recognizer knows no action '{}'; it knows: {}", action, fmt::join(actions, ", ")));
  return int(it - actions.begin());
}

void TrainedRecognizer::hide(ad::Tensor<float>& X) const {
  if (config.root) return;
  for (int k = 0; k < stats.dims(); ++k)
    if (stats.used[std::size_t(k)] < 6) X.col(k).setZero();
}

void save_recognizer(const std::string& path, const TrainedRecognizer& r) {
  nn::save_parameters(path, *r.model,
                      {{"recognizer", to_json(r.config).dump()},
                       {"actions", nlohmann::json(r.actions).dump()},
                       {"normalization", r.stats.to_json()}});
}

TrainedRecognizer load_recognizer(const std::string& path) {
  const nn::SafetensorsFile file = nn::read_safetensors(path);
  const auto meta = file.metadata();
  auto field = [&](const char* key) -> const std::string& {
    const auto it = meta.find(key);
    if (it == meta.end())
      throw std::runtime_error(fmt::format("{}: not a motion-wae recognizer: its metadata has no '{}'", path, key));
    return it->second;
  };
  RecognizerConfig config;
  std::vector<std::string> actions;
  Normalization stats;
  try {
    config = recognizer_config_from_json(nlohmann::json::parse(field("recognizer")));
    actions = nlohmann::json::parse(field("actions")).get<std::vector<std::string>>();
    stats = Normalization::from_json(field("normalization"));
  } catch (const nlohmann::json::exception& e) {
    throw std::runtime_error(fmt::format("{}: malformed metadata: {}", path, e.what()));
  } catch (const std::runtime_error& e) {
    throw std::runtime_error(fmt::format("{}: {}", path, e.what()));
  }
  if (actions.size() < 2) throw std::runtime_error(fmt::format("{}: metadata 'actions' lists fewer than 2", path));
  if (stats.dims() != config.dims)
    throw std::runtime_error(
        fmt::format("{}: the recognizer has {} dims but its normalization keeps {}", path, config.dims, stats.dims()));
  // The metadata's sizes held against the file's tensors before a model of those sizes is made.
  const long H = config.hidden, F = config.features, D = config.dims, C = long(actions.size());
  const std::vector<std::pair<std::string, std::vector<std::int64_t>>> pins = {
      {"encoder.weight_ih_l0", {3 * H, D}}, {"to_features.weight", {F, H}}, {"classify.weight", {C, F}}};
  for (const auto& [name, shape] : pins) {
    const nn::TensorInfo* t = file.find(name);
    if (!t || t->shape != shape)
      throw std::runtime_error(fmt::format("{}: its tensors do not fit its metadata: '{}' is {}, the metadata needs {}",
                                           path, name, t ? nn::shape_text(t->shape) : "missing",
                                           nn::shape_text(shape)));
  }
  std::mt19937_64 unused(0);
  TrainedRecognizer r = make_recognizer(config, std::move(actions), std::move(stats), unused);
  nn::load_parameters(path, *r.model);
  return r;
}

}  // namespace wae
