#pragma once
// GRU: the gated recurrent unit of torch.nn.GRUCell (one step) and torch.nn.GRU (one layer over a
// sequence), composed from autodiff primitives so that every gate is visible as in the equations.
//
// Shapes: B batch, T frames, I input features, H hidden units.
//   GRUCell:  x [B, I], h [B, H]  →  h' [B, H]
//   GRU:      X [T·B, I] time-major (rows t·B … t·B + B − 1 are frame t), h0 [B, H]
//             →  states [T·B, H] (h_1 … h_T, same layout), last = h_T [B, H]
// Parameters, named and laid out as torch's (GRU adds the suffix "_l0"):
//   weight_ih [3H, I], weight_hh [3H, H], bias_ih [1, 3H] (torch {3H}), bias_hh [1, 3H];
//   the row blocks of the weights (column blocks of the projections) are the gates r, z, n.
//
// The equations (torch's; note b_hn sits inside the reset gate's product):
//   r  = σ(W_ir x + b_ir + W_hr h + b_hr)
//   z  = σ(W_iz x + b_iz + W_hz h + b_hz)
//   n  = tanh(W_in x + b_in + r ⊙ (W_hn h + b_hn))
//   h' = (1 − z) ⊙ n + z ⊙ h
//
// A worked example, a 50-frame encoder over a batch of 32 clips of 54 features:
//   std::mt19937_64 rng(1);
//   nn::GRU<float> encoder(54, 256, rng);               // all parameters ~ U(−1/16, 1/16)
//   ad::Tape<float> tape;
//   encoder.place_on(tape);
//   auto out = encoder.forward(tape.constant(X), tape.constant(H0), 32);   // X [50·32, 54]
//   out.last;                                            // h_50 [32, 256]
//
// This composed GRU is the readable reference, and needs nothing else of nn/: the fused ops of
// nn/gru_fused.hpp compute the same as one node each (nn::gru_cell(cell, x, h),
// nn::gru_sequence(gru, X, h0, B)), and the caller's configuration chooses.

#include <cmath>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "autodiff/ops/arithmetic.hpp"
#include "autodiff/ops/matmul.hpp"
#include "autodiff/ops/shape.hpp"
#include "autodiff/ops/unary.hpp"
#include "nn/init.hpp"
#include "nn/parameter.hpp"

namespace nn {

// One GRU step from the two projections gi = x W_ihᵀ + b_ih and gh = h W_hhᵀ + b_hh, both [B, 3H]
// with column blocks r, z, n, and the previous state h [B, H]  →  h' [B, H].
template <typename T>
ad::Var<T> gru_update(ad::Var<T> gi, ad::Var<T> gh, ad::Var<T> h) {
  const Index H = h.cols();
  auto block = [H](ad::Var<T> g, Index k) { return ad::slice_cols(g, k * H, H); };
  // r = σ(W_ir x + b_ir + W_hr h + b_hr)
  const ad::Var<T> r = ad::sigmoid(block(gi, 0) + block(gh, 0));
  // z = σ(W_iz x + b_iz + W_hz h + b_hz)
  const ad::Var<T> z = ad::sigmoid(block(gi, 1) + block(gh, 1));
  // n = tanh(W_in x + b_in + r ⊙ (W_hn h + b_hn))
  const ad::Var<T> n = ad::tanh(block(gi, 2) + ad::mul(r, block(gh, 2)));
  // h' = (1 − z) ⊙ n + z ⊙ h, written n + z ⊙ (h − n): the same sum with two ops fewer
  return n + ad::mul(z, h - n);
}

// Makes the four GRU parameters, all ~ U(−1/√H, 1/√H), drawn in torch's order: weight_ih,
// weight_hh, bias_ih, bias_hh. Shared by the cell and the sequence layer, which differ in names only.
template <typename T>
void init_gru(const char* layer, const std::string& suffix, Index input, Index hidden, std::mt19937_64& rng,
              Parameter<T>& weight_ih, Parameter<T>& weight_hh, Parameter<T>& bias_ih, Parameter<T>& bias_hh) {
  if (input <= 0 || hidden <= 0)
    throw std::invalid_argument(
        fmt::format("{}: sizes input = {}, hidden = {} must be positive", layer, input, hidden));
  const double k = 1.0 / std::sqrt(double(hidden));
  weight_ih = Parameter<T>(uniform<T>(3 * hidden, input, k, rng), {3 * hidden, input}, "weight_ih" + suffix);
  weight_hh = Parameter<T>(uniform<T>(3 * hidden, hidden, k, rng), {3 * hidden, hidden}, "weight_hh" + suffix);
  bias_ih = Parameter<T>(uniform<T>(1, 3 * hidden, k, rng), {3 * hidden}, "bias_ih" + suffix);
  bias_hh = Parameter<T>(uniform<T>(1, 3 * hidden, k, rng), {3 * hidden}, "bias_hh" + suffix);
}

template <typename T>
class GRUCell : public Module<T> {
 public:
  GRUCell(Index input, Index hidden, std::mt19937_64& rng) {
    init_gru("GRUCell", "", input, hidden, rng, weight_ih, weight_hh, bias_ih, bias_hh);
  }

  Parameter<T> weight_ih, weight_hh, bias_ih, bias_hh;  // [3H, I], [3H, H], [1, 3H], [1, 3H]

  Index input_size() const { return weight_ih.value.cols(); }
  Index hidden_size() const { return weight_hh.value.cols(); }

  // h' = GRU(x, h)   x [B, I], h [B, H] → h' [B, H]
  ad::Var<T> forward(ad::Var<T> x, ad::Var<T> h) const {
    const ad::Tape<T>& tape = x.tape();  // each parameter must be placed on it (Parameter::var)
    const ad::Var<T> W_ih = weight_ih.var(tape), W_hh = weight_hh.var(tape);
    const ad::Var<T> b_ih = bias_ih.var(tape), b_hh = bias_hh.var(tape);
    if (x.cols() != input_size() || h.cols() != hidden_size() || x.rows() != h.rows())
      throw std::invalid_argument(fmt::format("GRUCell({} → {}): inputs x {} and h {}, expected [B, {}] and [B, {}]",
                                              input_size(), hidden_size(), ad::shape_str(x.value()),
                                              ad::shape_str(h.value()), input_size(), hidden_size()));
    // gi = x W_ihᵀ + b_ih,  gh = h W_hhᵀ + b_hh   [B, 3H]
    const ad::Var<T> gi = ad::matmul_nt(x, W_ih) + b_ih;
    const ad::Var<T> gh = ad::matmul_nt(h, W_hh) + b_hh;
    return gru_update(gi, gh, h);
  }

  void collect(const std::string& prefix, ConstNamedParameters<T>& out) const override {
    out.emplace_back(prefix + "weight_ih", &weight_ih);
    out.emplace_back(prefix + "weight_hh", &weight_hh);
    out.emplace_back(prefix + "bias_ih", &bias_ih);
    out.emplace_back(prefix + "bias_hh", &bias_hh);
  }
};

template <typename T>
struct GRUOutput {
  ad::Var<T> states;  // h_1 … h_T  [T·B, H], time-major
  ad::Var<T> last;    // h_T        [B, H]
};

template <typename T>
class GRU : public Module<T> {
 public:
  GRU(Index input, Index hidden, std::mt19937_64& rng) {
    init_gru("GRU", "_l0", input, hidden, rng, weight_ih, weight_hh, bias_ih, bias_hh);
  }

  Parameter<T> weight_ih, weight_hh, bias_ih, bias_hh;  // torch's weight_ih_l0, weight_hh_l0, bias_ih_l0, bias_hh_l0

  Index input_size() const { return weight_ih.value.cols(); }
  Index hidden_size() const { return weight_hh.value.cols(); }

  // h_t = GRU(x_t, h_{t−1}) for t = 1 … T   X [T·B, I], h0 [B, H] → states [T·B, H], last [B, H].
  GRUOutput<T> forward(ad::Var<T> X, ad::Var<T> h0, Index batch) const {
    const ad::Tape<T>& tape = X.tape();  // each parameter must be placed on it (Parameter::var)
    const ad::Var<T> W_ih = weight_ih.var(tape), W_hh = weight_hh.var(tape);
    const ad::Var<T> b_ih = bias_ih.var(tape), b_hh = bias_hh.var(tape);
    const Index I = input_size(), H = hidden_size();
    if (batch <= 0 || X.rows() == 0 || X.rows() % batch != 0 || X.cols() != I)
      throw std::invalid_argument(fmt::format("GRU({} → {}): input X has shape {}, expected [T·{}, {}] with T ≥ 1", I,
                                              H, ad::shape_str(X.value()), batch, I));
    if (h0.rows() != batch || h0.cols() != H)
      throw std::invalid_argument(fmt::format("GRU({} → {}): initial state h0 has shape {}, expected {}", I, H,
                                              ad::shape_str(h0.value()), ad::shape_str(batch, H)));
    const Index frames = X.rows() / batch;
    // The input projections of all frames at once, one product instead of T:
    // Gi = X W_ihᵀ + b_ih   [T·B, 3H]
    const ad::Var<T> Gi = ad::matmul_nt(X, W_ih) + b_ih;
    std::vector<ad::Var<T>> states;
    states.reserve(static_cast<size_t>(frames));
    ad::Var<T> h = h0;
    for (Index t = 0; t < frames; ++t) {
      // gh = h_{t−1} W_hhᵀ + b_hh   [B, 3H]: the part that must wait for the previous step
      const ad::Var<T> gh = ad::matmul_nt(h, W_hh) + b_hh;
      h = gru_update(ad::slice_rows(Gi, t * batch, batch), gh, h);
      states.push_back(h);
    }
    return {frames == 1 ? h : ad::concat_rows(states), h};
  }

  void collect(const std::string& prefix, ConstNamedParameters<T>& out) const override {
    out.emplace_back(prefix + "weight_ih_l0", &weight_ih);
    out.emplace_back(prefix + "weight_hh_l0", &weight_hh);
    out.emplace_back(prefix + "bias_ih_l0", &bias_ih);
    out.emplace_back(prefix + "bias_hh_l0", &bias_hh);
  }
};

}  // namespace nn
