#pragma once
// Codes that decode to one action, from a model trained without the action as a condition: draws
// of a Gaussian fitted to the codes of that action's training clips (code_density.hpp). This is how
// `sample --action` answers an unconditional model, and the baseline a conditional model must beat.
//
//   wae::ActionCodes codes = wae::fit_action_codes(m, data.train, /*stride=*/25);
//   ad::Tensor<float> z = codes.sample("walking", 16, rng);   // [16, Z]
//   std::vector<wae::Frames> walks = m.decode(z);

#include <random>
#include <string>
#include <vector>

#include "wae/model/code_density.hpp"
#include "wae/model/trained_model.hpp"
#include "wae/motion/h36m.hpp"

namespace wae {

struct ActionCodes {
  std::vector<std::string> actions;  // those with more training clips than code dims, in the model's order
  std::vector<CodeDensity> densities;
  std::vector<long> clips;  // how many clips each density was fitted on

  // [n, Z] (at a temperature, as CodeDensity::sample); throws listing the fitted actions when
  // `action` is not among them.
  ad::Tensor<float> sample(const std::string& action, long n, std::mt19937_64& rng, double temperature = 1) const;
};

// Encodes the clips of T frames starting every `stride` frames of each of the model's actions in
// `training` (the sequences in the model's normalization) and fits one density an action. An action
// with no more clips than the code has dims is left out (a covariance needs more); throws when every
// action is.
ActionCodes fit_action_codes(const TrainedModel& model, const std::vector<Sequence>& training, int stride);

}  // namespace wae
