#pragma once
// A trained action recognizer as the commands use it: its sizes, the actions it tells apart, the
// statistics it normalizes clips with (its own, fitted on its training clips), and the weights;
// saved as safetensors with those three in the metadata.
//
//   wae::TrainedRecognizer r = wae::load_recognizer("out/recognizer/recognizer.safetensors");
//   std::vector<int> labels = r.classify(clips);         // clips [T, D], normalized with r.stats
//   Eigen::MatrixXd f = r.features(clips);               // [N, F]

#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "wae/motion/frames.hpp"
#include "wae/motion/normalization.hpp"
#include "wae/recognition/recognizer.hpp"

namespace wae {

struct RecognizerConfig {
  long dims = 54;      // D
  long hidden = 128;   // H (Action2Motion's recognizer: 128)
  long features = 30;  // F (theirs: 30)
  long frames = 50;    // T of the clips it was trained on
  // Whether it sees the root's position and orientation (the first six of the 99 values). Without
  // them it would judge the body's motion alone, not where in the room a person stood or which way
  // they faced; measured on S6, it then recognizes fewer clips (accuracy 0.29–0.32 against
  // 0.34–0.38 with them, docs/results.md): the pelvis's height tells sitting from standing.
  bool root = true;
};

nlohmann::json to_json(const RecognizerConfig& c);
// Throws naming the field when one is missing, not a whole number, or outside [1, 2²⁰].
RecognizerConfig recognizer_config_from_json(const nlohmann::json& j);

struct TrainedRecognizer {
  RecognizerConfig config;
  std::vector<std::string> actions;  // label k is actions[k]
  Normalization stats;
  std::unique_ptr<ActionRecognizer<float>> model;

  // Clips [T, D] (any T ≥ 1, normalized with `stats`) → features [N, F] / labels, N = clips.size().
  // Throws naming the clip whose shape is wrong.
  Eigen::MatrixXd features(const std::vector<Frames>& clips) const;
  std::vector<int> classify(const std::vector<Frames>& clips) const;
  // The label of `action`; throws listing the recognizer's actions when it has none of that name.
  int label_of(const std::string& action) const;
  // Zeroes the columns of X [T·B, D] that the recognizer does not see (config.root); every input of
  // the model passes through it, in training and after.
  void hide(ad::Tensor<float>& X) const;
};

// A fresh recognizer of `config` for `actions`, its weights drawn from `rng`.
TrainedRecognizer make_recognizer(const RecognizerConfig& config, std::vector<std::string> actions, Normalization stats,
                                  std::mt19937_64& rng);

// Atomically (a temporary file, then rename).
void save_recognizer(const std::string& path, const TrainedRecognizer& recognizer);
// Throws naming the file and the field when the metadata is missing or malformed, or the tensors
// disagree with it.
TrainedRecognizer load_recognizer(const std::string& path);

}  // namespace wae
