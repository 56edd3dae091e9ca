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
//   b_ih may also be [B, 3H], a bias of each clip's own: an input the same at every frame, such as a
//   condition c read at every step, enters the input gates as the constant c W_cᵀ + b_ih.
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
//   db_out += Σ E;  db_hh += Σ dG;  db_ih += Σ dA  (a per-clip b_ih [B, 3H]: Σ over frames, row by row)

#include <array>

#include "nn/gru_fused.hpp"

namespace nn {

namespace detail {

// What a decoder node keeps in `saved` for its backward: the forward's gates, g and states.
// Its `scratch`: the packed weights and the backward's gradients, each in a slot of its own so
// that every slot keeps one size from step to step.
enum DecoderSaved : size_t { kDecRzn, kDecG, kDecStates, kDecSavedCount };  // [T·B, 3H], [T·B, 3H], [T·B, H]
enum DecoderScratch : size_t {
  kDecPackedWih,
  kDecPackedWhh,
  kDecPackedWout,  // forward's packed weights
  kDecPackedWihT,
  kDecPackedWhhT,
  kDecPackedWoutT,  // backward's packed weights
  kDecE,
  kDecDa,
  kDecDg,
  kDecDh,
  kDecCarry,
  kDecDx,
  kDecScratchCount  // backward's gradients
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
  // The products read W_out, W_hh, W_ih transposed: each is its own storage read column-major. A
  // thread's units are the rows of W_outᵀ and W_hhᵀ it multiplies, its outputs those of W_ihᵀ.
  Tensor<T>& WoutT = node.scratch[kDecPackedWoutT];
  Tensor<T>& WhhT = node.scratch[kDecPackedWhhT];
  Tensor<T>& WihT = node.scratch[kDecPackedWihT];
  const T *const w_out = t.value(in.w_out).data(), *const w_hh = t.value(in.w_hh).data(),
                 *const w_ih = t.value(in.w_ih).data();
  // A thread's parts: its units' rows of W_outᵀ [H, D] and W_hhᵀ [H, 3H], its outputs' of W_ihᵀ [D, 3H]
  // (all of them when the threads share the batch)
  const auto parts = [&](const Team& team) {
    const bool by_units = frame_share<T>(team, B, H).by_units;
    return std::array{weight_part<T>(team, by_units, H, D, B), weight_part<T>(team, by_units, H, 3 * H, B),
                      weight_part<T>(team, by_units, D, 3 * H, B)};
  };
  Tensor<T>& E = node.scratch[kDecE];          // [T·B, D]
  Tensor<T>& dA = node.scratch[kDecDa];        // [T·B, 3H], the input side: [dg_r, dg_z, da_n]
  Tensor<T>& dG = node.scratch[kDecDg];        // [T·B, 3H], the hidden side
  Tensor<T>& dh = node.scratch[kDecDh];        // [B, H]
  Tensor<T>& carry = node.scratch[kDecCarry];  // [B, H]
  Tensor<T>& dx = node.scratch[kDecDx];        // [B, D]
  ad::resize_streamed(E, TB, D);
  ad::resize_streamed(dA, TB, 3 * H);
  ad::resize_streamed(dG, TB, 3 * H);
  dh.resize(B, H);
  carry.setZero(B, H);
  dx.setZero(B, D);
  // Each thread runs its share back through every frame: its units and outputs, meeting the others
  // when e_t, then dA_t and dG_t, are whole, or its rows (nn/thread_parts.hpp).
  with_frame_weights<T, Eigen::ColMajor, 3>(
      B, H, {FrameWeight<T>{w_out, H, &WoutT}, FrameWeight<T>{w_hh, H, &WhhT}, FrameWeight<T>{w_ih, D, &WihT}}, parts,
      [&](const Barrier& sync, const FrameShare& share, const std::array<WeightPart, 3>& w) {
        const auto& [wo, wh, wi] = w;
        const Range r = share.rows, u = wh.rows, o = wi.rows;
        const Index n = r.count;
        auto dh_p = dh.middleRows(r.begin, n);
        auto dh_u = dh_p.middleCols(u.begin, u.count);
        auto carry_u = carry.block(r.begin, u.begin, n, u.count);
        auto dx_o = dx.block(r.begin, o.begin, n, o.count);
        for (Index f = frames - 1; f >= 0; --f) {
          const Index row = f * B + r.begin;
          auto e = E.middleRows(row, n);
          auto da = dA.middleRows(row, n);
          auto dg = dG.middleRows(row, n);
          e.middleCols(o.begin, o.count) = dY.block(row, o.begin, n, o.count) + dx_o;
          if (share.by_units) sync();  // e is whole
          // dh' = c + e W_out;  then the gates' gradients, and da = [dg_r, dg_z, da_n]
          dh_u = carry_u;
          add_packed_product<T>(WoutT.data() + wo.offset, wo.blocking, 0, PackedRows<T>::pack(wo.blocking, e), n, dh_u);
          gru_gates_backward<T>(dh_p, rzn.middleRows(row, n), G.middleRows(row, n),
                                f > 0 ? S.middleRows(row - B, n) : h0.middleRows(r.begin, n), dg, da.rightCols(H), H,
                                u);
          for (Index c = 0; c < 2; ++c)
            da.middleCols(c * H + u.begin, u.count) = dg.middleCols(c * H + u.begin, u.count);
          if (share.by_units) sync();  // da and dg are whole
          if (f > 0) {                 // frame 0's input is the constant y_0 = 0
            if (residual)
              dx_o = e.middleCols(o.begin, o.count);
            else
              dx_o.setZero();
            add_packed_product<T>(WihT.data() + wi.offset, wi.blocking, 0, PackedRows<T>::pack(wi.blocking, da), n,
                                  dx_o);
          }
          carry_u = dh_u.cwiseProduct(rzn.block(row, H + u.begin, n, u.count));
          add_packed_product<T>(WhhT.data() + wh.offset, wh.blocking, 0, PackedRows<T>::pack(wh.blocking, dg), n,
                                carry_u);
        }
      });
  if (Tensor<T>* d = t.grad_of(in.h0)) *d += carry;
  if (Tensor<T>* d = t.grad_of(in.w_out)) add_frames_product<T>(E, S, *d);
  if (Tensor<T>* d = t.grad_of(in.b_out)) add_column_sums<T>(E, *d);
  if (Tensor<T>* d = t.grad_of(in.w_hh)) {
    add_frames_product<T>(dG.topRows(B), h0, *d);
    if (frames > 1) add_frames_product<T>(dG.bottomRows(TB - B), S.topRows(TB - B), *d);
  }
  if (Tensor<T>* d = t.grad_of(in.b_hh)) add_column_sums<T>(dG, *d);
  if (Tensor<T>* d = t.grad_of(in.w_ih); d && frames > 1)
    add_frames_product<T>(dA.bottomRows(TB - B), Y.topRows(TB - B), *d);
  if (Tensor<T>* d = t.grad_of(in.b_ih)) {
    if (d->rows() == 1)
      add_column_sums<T>(dA, *d);
    else
      for (Index f = 0; f < frames; ++f) *d += dA.middleRows(f * B, B);
  }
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
  detail::check_gru_weights("gru_decoder", B, D, h0, w_ih, w_hh, b_ih, b_hh, /*bias_ih_per_row=*/true);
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
  ad::resize_streamed(rzn, keep ? TB : B, 3 * H);
  ad::resize_streamed(G, keep ? TB : B, 3 * H);
  ad::resize_streamed(S, keep ? TB : 2 * B, H);
  ad::resize_streamed(Y, TB, D);
  // The rows of frame f's gates and state, and of the state before it (f ≥ 1), in those buffers.
  const auto gate_row = [&](Index f) { return keep ? f * B : 0; };
  const auto state_row = [&](Index f) { return keep ? f * B : (f % 2) * B; };
  Tensor<T>& Wih = y.scratch[detail::kDecPackedWih];
  Tensor<T>& Whh = y.scratch[detail::kDecPackedWhh];
  Tensor<T>& Wout = y.scratch[detail::kDecPackedWout];
  const T *const W_ih = w_ih.value().data(), *const W_hh = w_hh.value().data(), *const W_out = w_out.value().data();
  // A thread's parts: its units' rows of W_ih's and W_hh's thirds r, z, n, its outputs' of W_out
  // (all of them when the threads share the batch)
  const auto parts = [&](const detail::Team& team) {
    const bool by_units = detail::frame_share<T>(team, B, H).by_units;
    return std::array{detail::weight_part<T>(team, by_units, H, D, B, 3),
                      detail::weight_part<T>(team, by_units, H, H, B, 3),
                      detail::weight_part<T>(team, by_units, D, H, B)};
  };
  const Tensor<T>& h0v = h0.value();
  // Each thread makes its share's gates, then its part of the outputs, of every frame: its units' and
  // outputs', meeting the others when h_t, then y_t, are whole, or its rows' (nn/thread_parts.hpp).
  detail::with_frame_weights<T, Eigen::RowMajor, 3>(
      B, H,
      {detail::FrameWeight<T>{W_ih, H, &Wih}, detail::FrameWeight<T>{W_hh, H, &Whh},
       detail::FrameWeight<T>{W_out, D, &Wout}},
      parts,
      [&](const detail::Barrier& sync, const detail::FrameShare& share, const std::array<detail::WeightPart, 3>& w) {
        const auto& [wi, wh, wo] = w;
        const detail::Range r = share.rows, u = wh.rows, o = wo.rows;
        const Index n = r.count;
        for (Index f = 0; f < frames; ++f) {
          const Index row = f * B + r.begin;
          auto a = rzn.middleRows(gate_row(f) + r.begin, n);
          auto g = G.middleRows(gate_row(f) + r.begin, n);
          auto h = S.middleRows(state_row(f) + r.begin, n);
          auto y_o = Y.block(row, o.begin, n, o.count);
          const auto h_prev = (f > 0 ? std::as_const(S) : h0v).middleRows((f > 0 ? state_row(f - 1) : 0) + r.begin, n);
          // a = y_{t−1} W_ihᵀ + b_ih (just b_ih for y_0 = 0);  g = h_{t−1} W_hhᵀ + b_hh;  then the gates
          detail::set_gate_bias<T>(a, b_ih.value(), u, r);
          detail::set_gate_bias<T>(g, b_hh.value(), u);
          if (f > 0)
            detail::add_gate_products<T>(Wih, wi, detail::PackedRows<T>::pack(wi.blocking, Y.middleRows(row - B, n)), n,
                                         a);
          detail::add_gate_products<T>(Whh, wh, detail::PackedRows<T>::pack(wh.blocking, h_prev), n, g);
          detail::gru_gates<T>(a, g, h_prev, h, H, u);
          if (share.by_units) sync();  // h_t is whole
          // y_t = h_t W_outᵀ + b_out (+ y_{t−1})
          y_o.rowwise() = b_out.value().row(0).segment(o.begin, o.count);
          detail::add_packed_product<T>(Wout.data() + wo.offset, wo.blocking, 0,
                                        detail::PackedRows<T>::pack(wo.blocking, h), n, y_o);
          if (residual && f > 0) y_o += Y.block(row - B, o.begin, n, o.count);
          if (share.by_units) sync();  // y_t is whole
        }
      });
  return tape.finish(y);
}

}  // namespace nn
