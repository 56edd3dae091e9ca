#pragma once
// An action recognizer: a GRU classifier of the action a clip shows. It is the instrument that
// judges generated motion as Action2Motion (Guo et al. 2020) and ACTOR (Petrovich et al. 2021) do:
// the share of samples it labels with the action asked for, and the Fréchet distance between its
// features of samples and of real clips. Their recognizer is a GRU too; this one is one layer.
//
// Shapes: B clips, T frames, D normalized dims, H GRU units, F features, C actions.
//   X [T·B, D] time-major, forward time  →  GRU  →  h̄ = (1/T) Σ_t h_t [B, H]
//   features = tanh(h̄ W_fᵀ + b_f)     [B, F]   (what the Fréchet distance and diversity use)
//   (the mean state rather than the last: 0.40 against 0.38 of S6's clips recognized)
//   (in training, dropout on the clip and on the features may be asked for: the training people are
//   few, and a GRU learns to tell their takes apart long before it learns their actions)
//   logits   = features W_cᵀ + b_c    [B, C]   (trained with softmax cross-entropy)
//
//   std::mt19937_64 rng(1);
//   wae::ActionRecognizer<float> r(54, 128, 30, 15, rng);
//   ad::Tape<float> tape;
//   r.place_on(tape);
//   auto out = r.forward(tape.constant(X), 32);   // out.logits [32, 15]

#include <random>
#include <stdexcept>
#include <string>

#include <fmt/format.h>

#include "autodiff/autodiff.hpp"
#include "nn/gru.hpp"
#include "nn/gru_fused.hpp"
#include "nn/linear.hpp"
#include "nn/sequence.hpp"

namespace wae {

template <typename T>
class ActionRecognizer : public nn::Module<T> {
 public:
  ActionRecognizer(ad::Index dims, ad::Index hidden, ad::Index features, ad::Index actions, std::mt19937_64& rng)
      : encoder(checked(dims, hidden, features, actions), hidden, rng),
        to_features(hidden, features, rng),
        classify(features, actions, rng) {}

  nn::GRU<T> encoder;
  nn::Linear<T> to_features;
  nn::Linear<T> classify;

  struct Output {
    ad::Var<T> features;  // [B, F]
    ad::Var<T> logits;    // [B, C]
  };

  // With `masks`, a training pass: dropout p on the clip and on the features.
  Output forward(ad::Var<T> X, ad::Index batch, std::mt19937_64* masks = nullptr, double p = 0) const {
    const auto drop = [&](ad::Var<T> x) { return masks && p > 0 ? ad::dropout(x, p, *masks, true) : x; };
    const auto h0 = X.tape().constant(ad::Tensor<T>::Zero(batch, encoder.hidden_size()));
    const ad::Var<T> states = nn::gru_sequence(encoder, drop(X), h0, batch).states;
    Output out;
    out.features = ad::tanh(to_features.forward(nn::mean_over_time(states, batch)));
    out.logits = classify.forward(drop(out.features));
    return out;
  }

  void collect(const std::string& prefix, nn::ConstNamedParameters<T>& out) const override {
    encoder.collect(prefix + "encoder.", out);
    to_features.collect(prefix + "to_features.", out);
    classify.collect(prefix + "classify.", out);
  }

 private:
  static ad::Index checked(ad::Index dims, ad::Index hidden, ad::Index features, ad::Index actions) {
    if (dims <= 0 || hidden <= 0 || features <= 0 || actions < 2)
      throw std::invalid_argument(
          fmt::format("ActionRecognizer: dims = {}, hidden = {}, features = {} must be "
                      "positive and actions = {} at least 2",
                      dims, hidden, features, actions));
    return dims;
  }
};

}  // namespace wae
