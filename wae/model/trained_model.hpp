#pragma once
// A trained model as the commands use it: loaded from a checkpoint with its configuration and data
// statistics, encoding clips to codes and decoding codes to motions a person can watch.
//
// Shapes: N motions, T frames, D normalized dims, Z latent; motions come out as [T, 99] exp-map
// frames at 25 Hz, in forward time order (the decoder's reversed output turned back).
//
//   wae::TrainedModel m = wae::load_trained_model("run/final.safetensors");
//   ad::Tensor<float> z = wae::prior_samples(16, m.config.latent, rng);   // [16, Z]
//   std::vector<wae::Frames> motions = m.decode(z);                      // 16 × [T, 99]
//
// A conditional model (config.actions > 0) takes each clip's action with its clip or code: labels
// [N, A], one-hot rows (or blends of them) from labels({"walking", …}); an unconditional one takes
// none, or labels [N, 0], which labels() gives it, so that callers need not ask which it is.

#include <memory>
#include <random>
#include <string>
#include <vector>

#include "wae/model/config.hpp"
#include "wae/model/model.hpp"
#include "wae/motion/normalization.hpp"

namespace wae {

struct TrainedModel {
  ModelConfig config;
  Normalization stats;
  std::vector<std::string> actions;  // what it was trained on
  std::unique_ptr<SequentialWAE<float>> model;
  bool mirrored = false;  // trained on mirror images too (absent from older checkpoints: false)

  bool conditional() const { return config.actions > 0; }
  // [N, A] one-hots of the named actions for a conditional model, [N, 0] for another; throws
  // listing the model's actions when a name is not among them.
  ad::Tensor<float> labels(const std::vector<std::string>& names) const;

  // Clips [T, D] normalized (forward time) → codes [N, Z]
  ad::Tensor<float> encode(const std::vector<Frames>& clips, const ad::Tensor<float>& labels = {}) const;
  // Codes [N, Z] → N motions, each [T, 99] raw exp-map frames in forward time
  std::vector<Frames> decode(const ad::Tensor<float>& z, const ad::Tensor<float>& labels = {}) const;
  // Codes [N, Z] → N clips, each [T, D] normalized, forward time
  std::vector<Frames> decode_normalized(const ad::Tensor<float>& z, const ad::Tensor<float>& labels = {}) const;
};

// Reads a checkpoint written by Trainer::save (or a weights file with the same metadata); throws
// naming the file and the field when the metadata is missing or malformed.
TrainedModel load_trained_model(const std::string& path);

// [n, Z] draws of N(0, t² I): the prior at t = 1. A temperature t < 1 keeps the draws nearer the
// middle of the manifold, where more codes were trained (Kingma & Dhariwal's "temperature"): fewer
// unusual samples for less variety. The same rng gives the same draws scaled by t.
ad::Tensor<float> prior_samples(long n, long latent, std::mt19937_64& rng, double temperature = 1);

// z_a + α(z_b − z_a), and the great-circle path between them (norms interpolated linearly)
Eigen::RowVectorXf lerp(const Eigen::RowVectorXf& a, const Eigen::RowVectorXf& b, double alpha);
Eigen::RowVectorXf slerp(const Eigen::RowVectorXf& a, const Eigen::RowVectorXf& b, double alpha);

}  // namespace wae
