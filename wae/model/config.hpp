#pragma once
// The model's configuration: every choice docs/model.md leaves open, with the recipe that measured
// best as default (docs/results.md: H 256 and the residual decoder where the literature has 1024
// and none; within an hour on two cores, steps matter more than width). It travels with the
// weights, as JSON in the checkpoint's metadata.

#include <cmath>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

namespace wae {

struct ModelConfig {
  long dims = 54;                 // D: the normalized joint-angle dims kept by the preprocessing
  long hidden = 256;              // H: GRU units (Martinez et al. and the authors' code: 1024)
  long latent = 64;               // Z
  long frames = 50;               // T: 2 s at 25 Hz
  bool residual = true;           // y_t = Linear(h_t) + y_{t−1} (Martinez et al.'s residual form; the seed: false)
  double mmd_weight = 0.1;        // λ (the authors' released configuration)
  bool fused = true;              // fused GRU ops; false runs the composed reference (same numbers)
  double dropout = 0;             // p, in training only: on the encoder's input and the decoder's h_0 (model.hpp)
  double velocity_weight = 0;     // β of the velocity term (model.hpp velocity_loss); 0: the seed's loss
  double speed_match_weight = 0;  // the weight of the speed-matching term (model.hpp speed_match_loss)
  double accel_match_weight = 0;  // the weight of the acceleration-matching term (model.hpp accel_match_loss)
  double sample_moments = 0;      // the weight of the prior samples' moment term (model.hpp sample_moments_loss)
  double sample_mmd = 0;          // the weight of the prior samples' feature MMD (model.hpp moments_mmd_loss)
  double sample_covariance = 0;   // the weight of their second-moment term (model.hpp moments_covariance_loss)
  // The samples' terms compare features in units (a mean and std per feature) of the training set's
  // clips, fixed for the run (trainer.hpp sample_units); false: of each batch's real clips, about
  // whose own mean they are tighter than an independent set of B (their variance by (B − 1)/B),
  // which pays samples to shrink. Unconditional models only (the trainer checks).
  bool sample_units_from_training = false;
  double position_weight = 0;     // the weight of the joint-position term (position_loss.hpp); the anchor's: 5
  double latent_consistency = 0;  // the weight of mean |E(D(z)) − z| over B·Z (model.hpp); the anchor's: 0.001
  // A second decoder of the other form (residual when the first is not) from the same code, trained
  // with the same terms; the commands decode with the first (model.hpp). The anchor's: both.
  bool dual_decoder = false;
  double adversarial_weight = 0;  // the weight of the critic's LSGAN term (critic.hpp); the anchor's: 0.001
  // The critic also judges the decodings of the batch's prior draws (the anchor's: reconstructions only)
  bool adversarial_samples = false;
  // A > 0: conditioned on the clip's action, a one-hot of A (the checkpoint's action names, in
  // order) into the encoder's every input frame and the decoders' h_0 (model.hpp). 0: unconditional.
  long actions = 0;
  // With actions > 0: the decoders' GRU cells read c beside y_{t−1} at every frame, not only in h_0,
  // so that the condition cannot fade over the frames (model.hpp).
  bool condition_every_step = false;
  // w > 0 (with actions > 0): the weight of the MMD within each action (mmd.hpp mmd_within_actions),
  // beside mmd_weight's of all the codes, so that each action's codes must fill the prior on their
  // own and z holds no action. 0: the MMD of all the codes alone.
  double conditional_mmd = 0;
  // A linear map of the whole clip beside the GRUs, on either side (model.hpp): the encoder's z
  // gains W_in·vec(x), each decoder's clip gains W_out·z laid out as frames. With both, the model
  // holds PCA with the same Z as a special case (which reconstructs better than the GRUs alone:
  // docs/results.md), and the GRUs model what a linear map misses.
  bool linear_encoder = false;
  bool linear_decoder = false;
};

// The loss terms' weights by field name: each finite and ≥ 0 in a configuration of this program
// (checked where one is read, config_from_json, and where one is used, the trainer).
inline std::vector<std::pair<const char*, double>> loss_weights(const ModelConfig& c) {
  return {{"mmd_weight", c.mmd_weight},
          {"velocity_weight", c.velocity_weight},
          {"speed_match_weight", c.speed_match_weight},
          {"accel_match_weight", c.accel_match_weight},
          {"sample_moments", c.sample_moments},
          {"sample_mmd", c.sample_mmd},
          {"sample_covariance", c.sample_covariance},
          {"position_weight", c.position_weight},
          {"latent_consistency", c.latent_consistency},
          {"adversarial_weight", c.adversarial_weight},
          {"conditional_mmd", c.conditional_mmd}};
}

inline nlohmann::json to_json(const ModelConfig& c) {
  return {{"dims", c.dims},
          {"hidden", c.hidden},
          {"latent", c.latent},
          {"frames", c.frames},
          {"residual", c.residual},
          {"mmd_weight", c.mmd_weight},
          {"fused", c.fused},
          {"dropout", c.dropout},
          {"velocity_weight", c.velocity_weight},
          {"speed_match_weight", c.speed_match_weight},
          {"accel_match_weight", c.accel_match_weight},
          {"sample_moments", c.sample_moments},
          {"sample_mmd", c.sample_mmd},
          {"sample_covariance", c.sample_covariance},
          {"sample_units_from_training", c.sample_units_from_training},
          {"position_weight", c.position_weight},
          {"latent_consistency", c.latent_consistency},
          {"dual_decoder", c.dual_decoder},
          {"adversarial_weight", c.adversarial_weight},
          {"adversarial_samples", c.adversarial_samples},
          {"actions", c.actions},
          {"conditional_mmd", c.conditional_mmd},
          {"condition_every_step", c.condition_every_step},
          {"linear_encoder", c.linear_encoder},
          {"linear_decoder", c.linear_decoder}};
}

// Reads a configuration written by to_json; a missing or mistyped field, or a value no model of
// this program has, throws with its name. The sizes must be whole JSON numbers of at most 2²⁰ (a
// float beyond long's range would not convert), so that a checkpoint's metadata cannot ask for a
// model of any size before its tensors are read; the weights finite and ≥ 0, dropout in [0, 1).
inline ModelConfig config_from_json(const nlohmann::json& j) {
  ModelConfig c;
  auto get = [&](const char* key, auto& field) {
    if (!j.contains(key)) throw std::runtime_error(std::string("model config: missing field '") + key + "'");
    const nlohmann::json& value = j.at(key);
    using Field = std::decay_t<decltype(field)>;
    const bool fits = std::is_same_v<Field, bool>   ? value.is_boolean()
                      : std::is_same_v<Field, long> ? value.is_number_integer()
                                                    : value.is_number();
    if (!fits) throw std::runtime_error(std::string("model config: field '") + key + "' has the wrong type");
    value.get_to(field);
  };
  auto check = [](const char* key, bool ok, const std::string& value) {
    if (!ok) throw std::runtime_error(std::string("model config: field '") + key + "' = " + value + " is out of range");
  };
  for (auto [key, size] :
       {std::pair{"dims", &c.dims}, {"hidden", &c.hidden}, {"latent", &c.latent}, {"frames", &c.frames}}) {
    get(key, *size);
    check(key, *size >= 1 && *size <= (1L << 20), std::to_string(*size));
  }
  if (j.contains("actions")) {  // absent before the condition existed: 0
    get("actions", c.actions);
    check("actions", c.actions >= 0 && c.actions <= (1L << 20), std::to_string(c.actions));
  }
  get("residual", c.residual);
  get("mmd_weight", c.mmd_weight);
  if (j.contains("fused")) get("fused", c.fused);
  if (j.contains("dropout")) get("dropout", c.dropout);                          // absent before dropout existed: 0
  if (j.contains("velocity_weight")) get("velocity_weight", c.velocity_weight);  // likewise
  if (j.contains("speed_match_weight")) get("speed_match_weight", c.speed_match_weight);  // likewise
  if (j.contains("accel_match_weight")) get("accel_match_weight", c.accel_match_weight);  // likewise
  if (j.contains("sample_moments")) get("sample_moments", c.sample_moments);              // likewise
  if (j.contains("sample_mmd")) get("sample_mmd", c.sample_mmd);                          // likewise
  if (j.contains("sample_covariance")) get("sample_covariance", c.sample_covariance);     // likewise
  if (j.contains("sample_units_from_training"))                                           // likewise
    get("sample_units_from_training", c.sample_units_from_training);
  if (j.contains("position_weight")) get("position_weight", c.position_weight);                 // likewise
  if (j.contains("latent_consistency")) get("latent_consistency", c.latent_consistency);        // likewise
  if (j.contains("dual_decoder")) get("dual_decoder", c.dual_decoder);                          // likewise
  if (j.contains("adversarial_weight")) get("adversarial_weight", c.adversarial_weight);        // likewise
  if (j.contains("adversarial_samples")) get("adversarial_samples", c.adversarial_samples);     // likewise
  if (j.contains("conditional_mmd")) get("conditional_mmd", c.conditional_mmd);                 // likewise
  if (j.contains("condition_every_step")) get("condition_every_step", c.condition_every_step);  // likewise
  if (j.contains("linear_encoder")) get("linear_encoder", c.linear_encoder);                    // likewise
  if (j.contains("linear_decoder")) get("linear_decoder", c.linear_decoder);                    // likewise
  for (const auto& [key, weight] : loss_weights(c))
    check(key, std::isfinite(weight) && weight >= 0, std::to_string(weight));
  check("dropout", c.dropout >= 0 && c.dropout < 1, std::to_string(c.dropout));
  return c;
}

}  // namespace wae
