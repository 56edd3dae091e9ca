#pragma once
// The model's configuration: every choice docs/model.md leaves open, with the literature's value as
// default. It travels with the weights, as JSON in the checkpoint's metadata.

#include <string>

#include <nlohmann/json.hpp>

namespace wae {

struct ModelConfig {
  long dims = 54;            // D: the normalized joint-angle dims kept by the preprocessing
  long hidden = 1024;        // H: GRU units (Martinez et al.; the authors' code)
  long latent = 64;          // Z
  long frames = 50;          // T: 2 s at 25 Hz
  bool residual = false;     // y_t = Linear(h_t) + y_{t−1} (Martinez et al.'s residual form)
  double mmd_weight = 0.1;   // λ (the authors' released configuration)
  bool fused = true;         // fused GRU ops; false runs the composed reference (same numbers)
  double dropout = 0;        // p, in training only: on the encoder's input and the decoder's h_0 (model.hpp)
  double velocity_weight = 0;  // β of the velocity term (model.hpp velocity_loss); 0: the seed's loss
};

inline nlohmann::json to_json(const ModelConfig& c) {
  return {{"dims", c.dims},     {"hidden", c.hidden},         {"latent", c.latent}, {"frames", c.frames},
          {"residual", c.residual}, {"mmd_weight", c.mmd_weight}, {"fused", c.fused},
          {"dropout", c.dropout}, {"velocity_weight", c.velocity_weight}};
}

// Reads a configuration written by to_json; a missing or mistyped field throws with its name.
inline ModelConfig config_from_json(const nlohmann::json& j) {
  ModelConfig c;
  auto get = [&](const char* key, auto& field) {
    if (!j.contains(key)) throw std::runtime_error(std::string("model config: missing field '") + key + "'");
    try {
      j.at(key).get_to(field);
    } catch (const nlohmann::json::exception&) {
      throw std::runtime_error(std::string("model config: field '") + key + "' has the wrong type");
    }
  };
  get("dims", c.dims);
  get("hidden", c.hidden);
  get("latent", c.latent);
  get("frames", c.frames);
  get("residual", c.residual);
  get("mmd_weight", c.mmd_weight);
  if (j.contains("fused")) get("fused", c.fused);
  if (j.contains("dropout")) get("dropout", c.dropout);  // absent before dropout existed: 0
  if (j.contains("velocity_weight")) get("velocity_weight", c.velocity_weight);  // likewise
  return c;
}

}  // namespace wae
