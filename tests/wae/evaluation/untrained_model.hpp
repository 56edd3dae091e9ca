#pragma once
// A small untrained model for the protocols' tests (prediction, completion): what they check holds
// for any model, so its weights are random. Its data: two raw sequences of `frames` frames whose
// twelve dims 6..17 swing (the rest still), the statistics fitted on them.

#include <cmath>
#include <memory>
#include <random>
#include <vector>

#include "wae/model/trained_model.hpp"

namespace wae_test {

inline std::vector<wae::Sequence> swinging_sequences(int frames) {
  std::vector<wae::Sequence> train(2);
  for (int s = 0; s < 2; ++s) {
    train[size_t(s)].subject = 1, train[size_t(s)].action = "walking", train[size_t(s)].index = s + 1;
    train[size_t(s)].frames = wae::Frames::Zero(frames, wae::kFrameDims);
    for (int t = 0; t < frames; ++t)
      for (int d = 6; d < 18; ++d) train[size_t(s)].frames(t, d) = 0.4 * std::sin(0.2 * t + d + s);
  }
  return train;
}

// H 6, Z 2, T frames a clip.
inline wae::TrainedModel untrained_model(const std::vector<wae::Sequence>& train, long T) {
  wae::TrainedModel m;
  m.stats = wae::Normalization::fit(train);
  m.config.dims = m.stats.dims(), m.config.hidden = 6, m.config.latent = 2, m.config.frames = T;
  std::mt19937_64 rng(3);
  m.model = std::make_unique<wae::SequentialWAE<float>>(m.config, rng);
  return m;
}

}  // namespace wae_test
