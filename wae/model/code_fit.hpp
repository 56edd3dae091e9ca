#pragma once
// Fitting a code to what is seen of a clip. The trained model is frozen (its weights are constants
// of the tape, so no gradient is computed for them) and the code z is the only leaf: Adam descends
// the reconstruction distance over the seen frames and joints, through the whole self-feeding
// decoder, optionally plus the prior's −log density. Prediction sees a clip's first frames,
// completion all of it but some joints or a gap, denoising all of it through noise; the decoder
// then fills in the rest from its manifold.
//
// Shapes: N clips [T, D] normalized, forward time; S starts a clip, B = N·S codes fitted in one
// decoder pass (start s of clip n is row n·S + s); Z latent.
//
//   seen-frame loss, per start b of clip n (J = D/3 joints, w = 1 where joint g of frame t is seen):
//     L_b = (1/Σ w) Σ_{t,g} w_{t,g} ‖y_{T−1−t,g}(z_b) − x_{t,g}‖₂   (+ prior_weight · ½‖z_b‖²)
//   the decoder emits the clip reversed (output t is frame T−1−t): a clip's first K frames are
//   its *last* K outputs, so predicting the future asks the decoder to end where the clip begins.
//
//   wae::CodeFit fit = wae::fit_codes(m, clips, seen, starts, {});   // fit.z [N, Z]
//   std::vector<wae::Frames> filled = m.decode_normalized(fit.z);

#include <random>
#include <vector>

#include "autodiff/autodiff.hpp"
#include "wae/model/trained_model.hpp"

namespace wae {

// Each row's and joint's share of L_b, w/Σw · ‖y − x‖₂: Y, target [T·B, D] time-major (target
// reversed like Y), weight [T·B, D/3] = w / Σ w of the row's clip → [T·B, D/3]. Its sum is Σ_b L_b
// without the prior term; its gradient reaches z through Y.
template <typename T>
ad::Var<T> seen_joint_errors(ad::Var<T> Y, ad::Var<T> target, ad::Var<T> weight) {
  return ad::mul(ad::groupwise_norm(Y - target, 3), weight);
}

struct CodeFitOptions {
  int iterations = 200;
  double lr = 0.05;         // Adam's, on z (the codes are O(1): a step of 0.05 moves one a little)
  double prior_weight = 0;  // the weight of ½‖z‖², N(0, I)'s −log density up to a constant
};

struct CodeFit {
  ad::Tensor<float> z;               // [N, Z] the best start's code of each clip
  std::vector<int> start;            // [N] which start won (0 … S − 1)
  std::vector<double> loss;          // [N] its L_b (with the prior term) after the last iteration
  std::vector<double> seen_error;    // [N] its seen-frame distance alone (L_b without the prior term)
  std::vector<double> start_losses;  // [B] every start's L_b, row n·S + s
};

// The starts the commands use, [N·S, Z]: row n·S is the encoder's code of given[n] (the clip with
// its unknown part filled by some guess), rows n·S + 1 … n·S + S − 1 are draws of the prior.
// labels: the clips' actions for a conditional model ([N, A], TrainedModel::labels), here and below.
ad::Tensor<float> encoder_and_prior_starts(const TrainedModel& m, const std::vector<Frames>& given, long starts,
                                           std::mt19937_64& rng, const ad::Tensor<float>& labels = {});

// clips, seen: N clips [T, D] (normalized, forward time) and their 0/1 masks of the same shape,
// whole joints at a time (a joint's three dims all seen or all not); starts [N·S, Z]. Throws,
// naming the clip, frame and joint, on a mask that splits a joint, a clip with nothing seen, or
// shapes that do not fit the model.
CodeFit fit_codes(const TrainedModel& m, const std::vector<Frames>& clips, const std::vector<Frames>& seen,
                  const ad::Tensor<float>& starts, const CodeFitOptions& options, const ad::Tensor<float>& labels = {});

}  // namespace wae
