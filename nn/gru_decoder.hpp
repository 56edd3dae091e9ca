#pragma once
// The self-feeding GRU decoder as ONE node of the tape: every frame's GRU step and linear readout,
// each frame's output fed back as the next frame's input, with the backward through time written
// by hand. Composed from gru_cell and Linear it is T cells and T readouts whose weights are
// repacked by every product and whose weight gradients are T rank-B updates; here the three
// weights are packed once per sweep and their gradients are one product over all frames each.
//
// Shapes: B batch, T frames, D outputs (= the inputs), H hidden units.
//   h0 [B, H];  W_ih [3H, D], W_hh [3H, H], b_ih, b_hh [1, 3H] (torch.nn.GRUCell);
//   W_out [D, H], b_out [1, D] (torch.nn.Linear)  →  Y [T·B, D], time-major: rows t·B … are y_{t+1}.
//
//   auto Y = nn::gru_decoder(h0, w_ih, w_hh, b_ih, b_hh, w_out, b_out, /*frames=*/50, /*residual=*/false);
//
// Forward, from y_0 = 0:  h_t = GRUCell(y_{t−1}, h_{t−1}),  y_t = h_t W_outᵀ + b_out (+ y_{t−1} if residual)
// Backward, t = T … 1, with e_t the whole gradient of y_t (its upstream dY_t and what it fed on):
//   e_t = dY_t + dx_{t+1}                       (dx_{T+1} = 0)
//   dh'_t = e_t W_out + c_t                     (c_t: h_t's gradient through step t + 1; c_T = 0)
//   da_t, dg_t from dh'_t as in gru_cell (nn/gru_fused.hpp)
//   dx_t = da_t W_ih (+ e_t if residual);  c_{t−1} = dh'_t ⊙ z_t + dg_t W_hh;  dh_0 += c_0
// and over all frames at once, with E, dA, dG the rows of every frame:
//   dW_out += Eᵀ [h_1 … h_T];  dW_hh += dGᵀ [h_0 … h_{T−1}];  dW_ih += dAᵀ [y_0 … y_{T−1}];
//   db_out += Σ E;  db_hh += Σ dG;  db_ih += Σ dA

#include "nn/gru_fused.hpp"

namespace nn {

namespace detail {

// What a decoder node keeps in `saved` for its backward: the forward's gates, g and states.
// Its `scratch`: the packed weights and the backward's gradients, each in a slot of its own so
// that every slot keeps one size from step to step.
enum DecoderSaved : size_t { kDecRzn, kDecG, kDecStates, kDecSavedCount };  // [T·B, 3H], [T·B, 3H], [T·B, H]
enum DecoderScratch : size_t {
  kDecPackedWih, kDecPackedWhh, kDecPackedWout,       // forward's packed weights
  kDecPackedWihT, kDecPackedWhhT, kDecPackedWoutT,    // backward's packed weights
  kDecE, kDecDa, kDecDg, kDecDh, kDecCarry, kDecDx, kDecScratchCount  // backward's gradients
};

struct DecoderInputs {
  Index h0, w_ih, w_hh, b_ih, b_hh, w_out, b_out;
};

template <typename T>
DecoderInputs decoder_inputs(const ad::Node<T>& n) {
  return {n.inputs[0], n.inputs[1], n.inputs[2], n.inputs[3], n.inputs[4], n.inputs[5], n.inputs[6]};
}

template <typename T>
void gru_decoder_backward(ad::Tape<T>& t, const ad::Node<T>& node) {
  const DecoderInputs in = decoder_inputs(node);
  const Tensor<T>& Y = node.value;
  const Tensor<T>& dY = node.grad;
  const Tensor<T>& rzn = node.saved[kDecRzn];
  const Tensor<T>& G = node.saved[kDecG];
  const Tensor<T>& S = node.saved[kDecStates];
  const Tensor<T>& h0 = t.value(in.h0);
  const Index B = h0.rows(), H = h0.cols(), D = Y.cols(), TB = Y.rows(), frames = TB / B;
  const bool residual = node.j != 0;
  // The products read W_out, W_hh, W_ih transposed: each is its own storage read column-major.
  Tensor<T>& WoutT = node.scratch[kDecPackedWoutT];
  Tensor<T>& WhhT = node.scratch[kDecPackedWhhT];
  Tensor<T>& WihT = node.scratch[kDecPackedWihT];
  pack_weight<T, Eigen::ColMajor>(t.value(in.w_out).data(), H, D, B, WoutT);
  pack_weight<T, Eigen::ColMajor>(t.value(in.w_hh).data(), H, 3 * H, B, WhhT);
  pack_weight<T, Eigen::ColMajor>(t.value(in.w_ih).data(), D, 3 * H, B, WihT);
  Tensor<T>& E = node.scratch[kDecE];       // [T·B, D]
  Tensor<T>& dA = node.scratch[kDecDa];     // [T·B, 3H], the input side: [dg_r, dg_z, da_n]
  Tensor<T>& dG = node.scratch[kDecDg];     // [T·B, 3H], the hidden side
  Tensor<T>& dh = node.scratch[kDecDh];     // [B, H]
  Tensor<T>& carry = node.scratch[kDecCarry];  // [B, H]
  Tensor<T>& dx = node.scratch[kDecDx];     // [B, D]
  E.resize(TB, D);
  dA.resize(TB, 3 * H);
  dG.resize(TB, 3 * H);
  dh.resize(B, H);
  carry.setZero(B, H);
  dx.setZero(B, D);
  // Each part of the batch runs its rows back through every frame (nn/batch_parts.hpp).
  for_each_part(batch_parts<T>(B), [&](Index b0, Index n) {
    auto dh_p = dh.middleRows(b0, n);
    auto carry_p = carry.middleRows(b0, n);
    auto dx_p = dx.middleRows(b0, n);
    for (Index f = frames - 1; f >= 0; --f) {
      const Index row = f * B + b0;
      auto e = E.middleRows(row, n);
      auto da = dA.middleRows(row, n);
      auto dg = dG.middleRows(row, n);
      auto rzn_f = rzn.middleRows(row, n);
      e = dY.middleRows(row, n) + dx_p;
      dh_p = carry_p;
      add_product<T>(WoutT, H, D, B, e, dh_p);
      gru_gates_backward<T>(dh_p, rzn_f, G.middleRows(row, n).rightCols(H),
                            f > 0 ? S.middleRows(row - B, n) : h0.middleRows(b0, n), dg, da.rightCols(H));
      da.leftCols(2 * H) = dg.leftCols(2 * H);
      if (f > 0) {  // frame 0's input is the constant y_0 = 0
        if (residual) dx_p = e;
        else dx_p.setZero();
        add_product<T>(WihT, D, 3 * H, B, da, dx_p);
      }
      carry_p = dh_p.cwiseProduct(rzn_f.middleCols(H, H));
      add_product<T>(WhhT, H, 3 * H, B, dg, carry_p);
    }
  });
  if (Tensor<T>* d = t.grad_of(in.h0)) *d += carry;
  if (Tensor<T>* d = t.grad_of(in.w_out)) d->noalias() += E.transpose() * S;
  if (Tensor<T>* d = t.grad_of(in.b_out)) add_column_sums<T>(E, *d);
  if (Tensor<T>* d = t.grad_of(in.w_hh)) {
    d->noalias() += dG.topRows(B).transpose() * h0;
    if (frames > 1) d->noalias() += dG.bottomRows(TB - B).transpose() * S.topRows(TB - B);
  }
  if (Tensor<T>* d = t.grad_of(in.b_hh)) add_column_sums<T>(dG, *d);
  if (Tensor<T>* d = t.grad_of(in.w_ih); d && frames > 1)
    d->noalias() += dA.bottomRows(TB - B).transpose() * Y.topRows(TB - B);
  if (Tensor<T>* d = t.grad_of(in.b_ih)) add_column_sums<T>(dA, *d);
}

}  // namespace detail

// The decoder of the header: h0 [B, H] → Y [T·B, D]. Saves every frame's r | z | n, g and h when a
// gradient will be asked of it; without one (a NoGrad scope, or constant inputs) nothing reads them
// again, so it keeps one frame of gates and two of states, this frame's and the last: decoding
// 1,000 codes of 50 frames at H = 256 then touches 2 MB rather than 360 MB.
template <typename T>
ad::Var<T> gru_decoder(ad::Var<T> h0, ad::Var<T> w_ih, ad::Var<T> w_hh, ad::Var<T> b_ih, ad::Var<T> b_hh,
                       ad::Var<T> w_out, ad::Var<T> b_out, Index frames, bool residual) {
  const Index B = h0.rows(), H = h0.cols(), D = w_out.rows();
  if (frames <= 0) throw std::invalid_argument(fmt::format("gru_decoder: frames = {} must be positive", frames));
  detail::check_gru_weights("gru_decoder", B, D, h0, w_ih, w_hh, b_ih, b_hh);
  if (w_out.cols() != H || b_out.rows() != 1 || b_out.cols() != D)
    throw std::invalid_argument(fmt::format(
        "gru_decoder: weight_out has shape {} and bias_out {}, expected [D, H] = {} and [1, D] = {}",
        ad::shape_str(w_out.value()), ad::shape_str(b_out.value()), ad::shape_str(D, H), ad::shape_str(1, D)));
  const Index TB = frames * B;
  ad::Tape<T>& tape = h0.tape();
  ad::Node<T>& y =
      tape.record("gru_decoder", {h0, w_ih, w_hh, b_ih, b_hh, w_out, b_out}, &detail::gru_decoder_backward<T>);
  y.parts = "a frame: gru_cell on the last output y, then y = h·W_outᵀ + b_out (+ y, residual)";
  y.j = residual ? 1 : 0;
  y.saved.resize(detail::kDecSavedCount);
  y.scratch.resize(detail::kDecScratchCount);
  Tensor<T>& rzn = y.saved[detail::kDecRzn];
  Tensor<T>& G = y.saved[detail::kDecG];
  Tensor<T>& S = y.saved[detail::kDecStates];
  Tensor<T>& Y = y.value;
  const bool keep = y.requires_grad;
  rzn.resize(keep ? TB : B, 3 * H);
  G.resize(keep ? TB : B, 3 * H);
  S.resize(keep ? TB : 2 * B, H);
  Y.resize(TB, D);
  // The rows of frame f's gates and state, and of the state before it (f ≥ 1), in those buffers.
  const auto gate_row = [&](Index f) { return keep ? f * B : 0; };
  const auto state_row = [&](Index f) { return keep ? f * B : (f % 2) * B; };
  Tensor<T>& Wih = y.scratch[detail::kDecPackedWih];
  Tensor<T>& Whh = y.scratch[detail::kDecPackedWhh];
  Tensor<T>& Wout = y.scratch[detail::kDecPackedWout];
  detail::pack_weight<T, Eigen::RowMajor>(w_ih.value().data(), 3 * H, D, B, Wih);
  detail::pack_weight<T, Eigen::RowMajor>(w_hh.value().data(), 3 * H, H, B, Whh);
  detail::pack_weight<T, Eigen::RowMajor>(w_out.value().data(), D, H, B, Wout);
  const Tensor<T>& h0v = h0.value();
  // Each part of the batch runs its rows through every frame (nn/batch_parts.hpp).
  detail::for_each_part(detail::batch_parts<T>(B), [&](Index b0, Index n) {
    for (Index f = 0; f < frames; ++f) {
      const Index row = f * B + b0;
      auto a = rzn.middleRows(gate_row(f) + b0, n);
      auto g = G.middleRows(gate_row(f) + b0, n);
      auto h = S.middleRows(state_row(f) + b0, n);
      auto y_f = Y.middleRows(row, n);
      const auto h_prev = (f > 0 ? std::as_const(S) : h0v).middleRows(f > 0 ? state_row(f - 1) + b0 : b0, n);
      // a = y_{t−1} W_ihᵀ + b_ih (just b_ih for y_0 = 0);  g = h_{t−1} W_hhᵀ + b_hh;  then the gates
      a.rowwise() = b_ih.value().row(0);
      g.rowwise() = b_hh.value().row(0);
      if (f > 0) detail::add_product<T>(Wih, 3 * H, D, B, Y.middleRows(row - B, n), a);
      detail::add_product<T>(Whh, 3 * H, H, B, h_prev, g);
      detail::gru_gates<T>(a, g, h_prev, h);
      // y_t = h_t W_outᵀ + b_out (+ y_{t−1})
      y_f.rowwise() = b_out.value().row(0);
      detail::add_product<T>(Wout, D, H, B, h, y_f);
      if (residual && f > 0) y_f += Y.middleRows(row - B, n);
    }
  });
  return tape.finish(y);
}

}  // namespace nn
