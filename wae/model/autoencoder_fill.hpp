#pragma once
// Filling the unseen part of clips with the autoencoder itself, no gradient: start from a guess
// (the mean pose on missing joints, linear interpolation over a gap), encode and decode it, keep
// the decoding where the clip is unseen and the clip where it is seen, and repeat, looking for a
// fixed point of x = seen ⊙ x + (1 − seen) ⊙ decode(encode(x)): a clip the model reproduces whose
// seen part is the given one. It is the classic way of imputing with an autoencoder and costs
// `rounds` encoder and decoder passes. It needs an encoder that maps a part-guessed clip near the
// whole one; ours, trained on whole clips, drifts away after a few rounds (docs/applications.md §3).
//
//   std::vector<wae::Frames> filled = wae::autoencoder_fill(m, guesses, seen, 10);

#include <vector>

#include "wae/model/trained_model.hpp"

namespace wae {

// given, seen: N clips [T, D] (normalized, forward time) and masks of the same shape (1 where seen,
// 0 where the clip is to be filled). Returns the N filled clips after `rounds` ≥ 0 rounds (0: the
// guesses as given); the seen entries are the given ones exactly. Throws std::invalid_argument on
// shapes that do not fit the model or each other. labels: a conditional model's, [N, A].
std::vector<Frames> autoencoder_fill(const TrainedModel& m, std::vector<Frames> given, const std::vector<Frames>& seen,
                                     int rounds, const ad::Tensor<float>& labels = {});

}  // namespace wae
