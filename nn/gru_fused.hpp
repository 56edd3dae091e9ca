#pragma once
// Fused GRU ops: one GRU step (gru_cell) or a whole sequence (gru_sequence) as ONE node of the
// tape, with the backward through time written by hand. The GRU composed from autodiff
// primitives (nn/gru.hpp) is their reference; these are the ones to train with: one product
// for the input projections of all frames, one product per frame for the recurrence, and the
// weight gradients as products over all frames at once.
//
// Shapes: B batch, T frames, I input features, H hidden units.
//   x [B, I], h [B, H];  a sequence X [T·B, I] is time-major: rows t·B … t·B + B − 1 are frame t.
//   W_ih [3H, I], W_hh [3H, H] (row blocks r, z, n, as torch.nn.GRU);  b_ih, b_hh [1, 3H].
//
//   ad::Tape<float> tape;
//   auto X = tape.constant(clips);                                     // [T·B, I]
//   auto states = nn::gru_sequence(X, h0, w_ih, w_hh, b_ih, b_hh, B);  // [T·B, H]
//   auto last = ad::slice_rows(states, (T - 1) * B, B);                // h_T [B, H]
//   auto h1 = nn::gru_cell(y0, last, w_ih2, w_hh2, b_ih2, b_hh2);      // one step [B, H]
//
// One step, with a = x W_ihᵀ + b_ih and g = h W_hhᵀ + b_hh split in thirds (·_r | ·_z | ·_n):
//   r = σ(a_r + g_r),  z = σ(a_z + g_z),  n = tanh(a_n + r ⊙ g_n),  h' = (1 − z) ⊙ n + z ⊙ h
// Its backward, from dh' (d loss / d h'), through the gates' pre-activations:
//   ∂n = dh' ⊙ (1 − z) ⊙ (1 − n²),  ∂z = dh' ⊙ (h − n) ⊙ z(1 − z),  ∂r = ∂n ⊙ g_n ⊙ r(1 − r)
//   da = [∂r, ∂z, ∂n],  dg = [∂r, ∂z, ∂n ⊙ r]
//   dh += dh' ⊙ z + dg W_hh;  dx += da W_ih;  dW_ih += daᵀ x;  dW_hh += dgᵀ h;
//   db_ih += Σ_rows da;  db_hh += Σ_rows dg
// Through time, dh' of frame t is the upstream gradient of state t plus the dh of frame t + 1.

#include <algorithm>
#include <array>
#include <stdexcept>
#include <string>
#include <utility>

#include "autodiff/huge_pages.hpp"
#include "autodiff/tape.hpp"
#include "nn/frames_product.hpp"
#include "nn/gru.hpp"
#include "nn/packed_product.hpp"
#include "nn/thread_parts.hpp"

namespace nn {

using ad::Index;
using ad::Tensor;

namespace detail {

// The inputs of a GRU node, by name, in the order both ops record them.
struct GruInputs {
  Index x, h, w_ih, w_hh, b_ih, b_hh;
};

template <typename T>
GruInputs gru_inputs(const ad::Node<T>& n) {
  return {n.inputs[0], n.inputs[1], n.inputs[2], n.inputs[3], n.inputs[4], n.inputs[5]};
}

// h [B, H], W_ih [3H, I], W_hh [3H, H], b_ih and b_hh [1, 3H], or a throw naming the op.
template <typename T>
void check_gru_weights(const char* op, Index B, Index I, const ad::Var<T>& h, const ad::Var<T>& w_ih,
                       const ad::Var<T>& w_hh, const ad::Var<T>& b_ih, const ad::Var<T>& b_hh,
                       bool bias_ih_per_row = false) {
  const Index H = h.cols();
  auto expect = [&](const char* name, const ad::Var<T>& v, Index rows, Index cols, const char* symbolic) {
    if (v.rows() != rows || v.cols() != cols)
      throw std::invalid_argument(fmt::format("{}: {} has shape {}, expected {} = {} (B = {}, I = {}, H = {})", op,
                                              name, ad::shape_str(v.value()), symbolic, ad::shape_str(rows, cols), B, I,
                                              H));
  };
  if (H == 0 || I == 0)
    throw std::invalid_argument(fmt::format("{}: h has shape {} and the input {} features: I and H must be positive",
                                            op, ad::shape_str(h.value()), I));
  expect("h", h, B, H, "[B, H]");
  expect("weight_ih", w_ih, 3 * H, I, "[3H, I]");
  expect("weight_hh", w_hh, 3 * H, H, "[3H, H]");
  if (bias_ih_per_row && b_ih.rows() == B && B > 1)
    expect("bias_ih", b_ih, B, 3 * H, "[1, 3H] or [B, 3H]");
  else
    expect("bias_ih", b_ih, 1, 3 * H, bias_ih_per_row ? "[1, 3H] or [B, 3H]" : "[1, 3H]");
  expect("bias_hh", b_hh, 1, 3 * H, "[1, 3H]");
}

// The same with x [B, I] (or X [T·B, I]) given.
template <typename T>
void check_gru_shapes(const char* op, Index B, const ad::Var<T>& x, const ad::Var<T>& h, const ad::Var<T>& w_ih,
                      const ad::Var<T>& w_hh, const ad::Var<T>& b_ih, const ad::Var<T>& b_hh) {
  check_gru_weights(op, B, x.cols(), h, w_ih, w_hh, b_ih, b_hh);
}

// The gates of one step, for the units u of H. rzn [B, 3H] holds a on entry and r | z | n on return
// (in u's columns); g [B, 3H], h and h_next [B, H].
// r = σ(a_r + g_r),  z = σ(a_z + g_z),  n = tanh(a_n + r ⊙ g_n),  h' = n + z ⊙ (h − n)
template <typename T>
void gru_gates(Rows<T> rzn, ConstRows<T> g, ConstRows<T> h, Rows<T> h_next, Index H, Range u) {
  const Index j = u.begin, w = u.count;
  auto r = rzn.middleCols(j, w).array();
  auto z = rzn.middleCols(H + j, w).array();
  auto n = rzn.middleCols(2 * H + j, w).array();
  r = (r + g.middleCols(j, w).array()).logistic();  // Eigen's logistic: vectorized, no overflow
  z = (z + g.middleCols(H + j, w).array()).logistic();
  n = (n + r * g.middleCols(2 * H + j, w).array()).tanh();
  h_next.middleCols(j, w).array() = n + z * (h.middleCols(j, w).array() - n);
}

// The gradients at the gates' pre-activations of one step, for the units u, from dh' [B, H]:
// da_n = dh' ⊙ (1 − z) ⊙ (1 − n²);  dg = [da_n ⊙ g_n ⊙ r(1 − r),  dh' ⊙ (h − n) ⊙ z(1 − z),  da_n ⊙ r]
// (da, the input side, is dg with da_n in place of its last third.) rzn and g are the forward's
// [B, 3H], h its input state [B, H]; dg [B, 3H] and da_n [B, H] get u's columns.
template <typename T>
void gru_gates_backward(ConstRows<T> dh_next, ConstRows<T> rzn, ConstRows<T> g, ConstRows<T> h, Rows<T> dg,
                        Rows<T> da_n, Index H, Range u) {
  const Index j = u.begin, w = u.count;
  const auto r = rzn.middleCols(j, w).array();
  const auto z = rzn.middleCols(H + j, w).array();
  const auto n = rzn.middleCols(2 * H + j, w).array();
  const auto dh = dh_next.middleCols(j, w).array();
  auto dan = da_n.middleCols(j, w).array();
  dan = dh * (T(1) - z) * (T(1) - n.square());
  dg.middleCols(j, w).array() = dan * g.middleCols(2 * H + j, w).array() * r * (T(1) - r);
  dg.middleCols(H + j, w).array() = dh * (h.middleCols(j, w).array() - n) * z * (T(1) - z);
  dg.middleCols(2 * H + j, w).array() = dan * r;
}

// g [B, 3H]: the columns of the thread's units in each third += x · W_cᵀ, for the thread's part of
// a GRU weight shared in its three thirds (weight_part with groups = 3), x packed once for all three.
template <typename T>
void add_gate_products(const Tensor<T>& packed, const WeightPart& w, const T* x, Index n, Rows<T> g) {
  const Range u = w.rows;
  for (Index c = 0; c < 3; ++c)
    add_packed_product<T>(packed.data() + w.offset, w.blocking, c, x, n,
                          g.middleCols(c * (g.cols() / 3) + u.begin, u.count));
}

// The bias's columns of the units u, in each third of g [B, 3H]: where the gate products add.
template <typename T>
void set_gate_bias(Rows<T> g, const Tensor<T>& bias, Range u) {
  const Index H = g.cols() / 3;
  for (Index c = 0; c < 3; ++c)
    g.middleCols(c * H + u.begin, u.count).rowwise() = bias.row(0).segment(c * H + u.begin, u.count);
}

// The same with a bias [1, 3H] shared by the rows or [B, 3H] of each row's own, g holding the rows
// `rows` of the batch.
template <typename T>
void set_gate_bias(Rows<T> g, const Tensor<T>& bias, Range u, Range rows) {
  if (bias.rows() == 1) return set_gate_bias<T>(g, bias, u);
  const Index H = g.cols() / 3;
  for (Index c = 0; c < 3; ++c)
    g.middleCols(c * H + u.begin, u.count) = bias.block(rows.begin, c * H + u.begin, rows.count, u.count);
}

// A weight a recurrence multiplies every frame: A [groups·R, K] (pack_weight_part's R), packed in
// `packed` by the team's threads.
template <typename T>
struct FrameWeight {
  const T* A;
  Index R;
  Tensor<T>* packed;
};

// The scaffold of every fused recurrence (the sequence's and the decoder's, forward and backward):
// on recurrence_threads(H) threads, each takes its parts of the weights (parts(team), weight_part's,
// one a weight), first their room (where an allocation may throw), then packs them; once every
// weight is whole, body(sync, share, parts) runs the frames, `share` the thread's rows and units of
// a frame of B rows (frame_share).
template <typename T, int Order, std::size_t N, typename Parts, typename Body>
void with_frame_weights(Index B, Index H, const std::array<FrameWeight<T>, N>& weights, Parts&& parts, Body&& body) {
  in_parallel(
      recurrence_threads(H),
      [&](const Team& team) {
        const std::array<WeightPart, N> w = parts(team);
        for (std::size_t k = 0; k < N; ++k) reserve_weight_part<T>(w[k], team, B, *weights[k].packed);
      },
      [&](const Team& team, const Barrier& sync) {
        const std::array<WeightPart, N> w = parts(team);
        for (std::size_t k = 0; k < N; ++k)
          pack_weight_part<T, Order>(weights[k].A, weights[k].R, w[k], team, *weights[k].packed);
        sync();  // shared weights are whole
        body(sync, frame_share<T>(team, B, H), w);
      });
}

// out [1, C] += Σ_rows M [R, C], a bias's gradient over all frames: each thread adds up the rows
// of its own columns. Every column is summed in row order whatever the threads. (Eigen's
// colwise().sum() of a row-major matrix took 6× as long at [1600, 3072].)
template <typename T>
void add_column_sums(ConstRows<T> M, Rows<T> out) {
  constexpr Index kAlign = 16;
  // Parts of at least 64 columns, and a matrix under 2¹⁶ entries is not worth a second thread.
  const Index min_part = M.size() >= (Index(1) << 16) ? 4 * kAlign : M.cols();
  for_each_part(split_for_threads(M.cols(), kAlign, min_part), [&](Index c0, Index w) {
    auto o = out.middleCols(c0, w);
    for (Index r = 0; r < M.rows(); ++r) o += M.row(r).segment(c0, w);
  });
}

// The input side of every frame at once, da = [dg_r, dg_z, da_n] over all rows:
// dW_ih += daᵀ X;  db_ih += Σ_rows da;  dX += da W_ih
template <typename T>
void gru_input_backward(ad::Tape<T>& t, const GruInputs& in, ConstRows<T> dg, ConstRows<T> da_n) {
  const Index H = da_n.cols();
  if (Tensor<T>* dW = t.grad_of(in.w_ih)) {
    const Tensor<T>& X = t.value(in.x);
    add_frames_product<T>(dg.leftCols(2 * H), X, dW->topRows(2 * H));
    add_frames_product<T>(da_n, X, dW->bottomRows(H));
  }
  if (Tensor<T>* db = t.grad_of(in.b_ih)) {
    add_column_sums<T>(dg.leftCols(2 * H), db->leftCols(2 * H));
    add_column_sums<T>(da_n, db->rightCols(H));
  }
  if (Tensor<T>* dX = t.grad_of(in.x)) {
    const Tensor<T>& W = t.value(in.w_ih);
    dX->noalias() += dg.leftCols(2 * H) * W.topRows(2 * H);
    dX->noalias() += da_n * W.bottomRows(H);
  }
}

// What a GRU node keeps in `saved` for its backward: r | z | n and g. Its `scratch`: the
// forward's W_hh packed for the products, the backward's W_hhᵀ likewise, and its gradients,
// each in a slot of its own, so that every slot keeps one size from step to step.
enum GruSaved : size_t { kRzn, kG, kGruSavedCount };

// The composed ops one gru_cell stands for (nn/gru.hpp's gru_update), as the tape's pictures name them.
inline constexpr const char* kGruCellParts =
    "x·W_ihᵀ + b_ih, h·W_hhᵀ + b_hh (matmul_nt, add), r and z (slice_cols, add, sigmoid), "
    "n = tanh(· + r ∘ ·), h' = n + z ∘ (h − n) (mul, sub, add)";
enum GruScratch : size_t { kPackedW, kPackedWt, kDg, kDaN, kDh, kCarry, kGruScratchCount };

// One step's backward (see the header): dh' is the node's gradient.
template <typename T>
void gru_cell_backward(ad::Tape<T>& t, const ad::Node<T>& node) {
  const GruInputs in = gru_inputs(node);
  const Tensor<T>& rzn = node.saved[kRzn];
  const Tensor<T>& g = node.saved[kG];
  const Tensor<T>& h = t.value(in.h);
  const Index B = h.rows(), H = h.cols();
  Tensor<T>& dg = node.scratch[kDg];
  Tensor<T>& da_n = node.scratch[kDaN];
  dg.resize(B, 3 * H);
  da_n.resize(B, H);
  gru_gates_backward<T>(node.grad, rzn, g, h, dg, da_n, H, Range{0, H});
  // dh += dh' ⊙ z + dg W_hh
  if (Tensor<T>* dh = t.grad_of(in.h)) {
    *dh += node.grad.cwiseProduct(rzn.middleCols(H, H));
    dh->noalias() += dg * t.value(in.w_hh);
  }
  if (Tensor<T>* dW = t.grad_of(in.w_hh)) add_frames_product<T>(dg, h, *dW);
  if (Tensor<T>* db = t.grad_of(in.b_hh)) add_column_sums<T>(dg, *db);
  gru_input_backward<T>(t, in, dg, da_n);
}

// Backward through time: frames T − 1 … 0, each step's dh' the upstream gradient of its state
// plus the carry dh from the step after it, each thread with its share, its rows or its units
// (nn/thread_parts.hpp); then the weight gradients over all frames at once.
template <typename T>
void gru_sequence_backward(ad::Tape<T>& t, const ad::Node<T>& node) {
  const GruInputs in = gru_inputs(node);
  const Tensor<T>& states = node.value;  // [T·B, H]
  const Tensor<T>& d_states = node.grad;
  const Tensor<T>& rzn = node.saved[kRzn];
  const Tensor<T>& G = node.saved[kG];
  const Tensor<T>& h0 = t.value(in.h);
  const Index B = node.i, H = h0.cols(), TB = states.rows(), frames = TB / B;
  // carry += dg W_hh = dg · (W_hhᵀ)ᵀ: W_hhᵀ [H, 3H] is W_hh's storage read column-major, and a
  // thread's units are its rows
  Tensor<T>& W_hhT_packed = node.scratch[kPackedWt];
  const T* const W_hh = t.value(in.w_hh).data();
  Tensor<T>& dg = node.scratch[kDg];        // [T·B, 3H], every frame's, for the weight products
  Tensor<T>& da_n = node.scratch[kDaN];     // [T·B, H]
  Tensor<T>& dh = node.scratch[kDh];        // [B, H], the current frame's dh'
  Tensor<T>& carry = node.scratch[kCarry];  // [B, H], dh of the previous state
  ad::resize_streamed(dg, TB, 3 * H);
  ad::resize_streamed(da_n, TB, H);
  dh.resize(B, H);
  carry.setZero(B, H);
  Tensor<T>* dh0 = t.grad_of(in.h);
  with_frame_weights<T, Eigen::ColMajor, 1>(
      B, H, {FrameWeight<T>{W_hh, H, &W_hhT_packed}},
      [&](const Team& team) {
        return std::array{weight_part<T>(team, frame_share<T>(team, B, H).by_units, H, 3 * H, B)};
      },
      [&](const Barrier& sync, const FrameShare& share, const std::array<WeightPart, 1>& parts) {
        const WeightPart& w = parts[0];
        const Range r = share.rows, u = share.units;
        auto dh_p = dh.middleRows(r.begin, r.count);
        auto dh_u = dh_p.middleCols(u.begin, u.count);
        auto carry_u = carry.block(r.begin, u.begin, r.count, u.count);
        for (Index f = frames - 1; f >= 0; --f) {
          const Index row = f * B + r.begin;
          auto dg_f = dg.middleRows(row, r.count);
          dh_u = d_states.block(row, u.begin, r.count, u.count) + carry_u;
          gru_gates_backward<T>(dh_p, rzn.middleRows(row, r.count), G.middleRows(row, r.count),
                                f > 0 ? states.middleRows(row - B, r.count) : h0.middleRows(r.begin, r.count), dg_f,
                                da_n.middleRows(row, r.count), H, u);
          if (f == 0 && !dh0) break;   // the last carry would only feed h0's gradient
          if (share.by_units) sync();  // dg_f is whole
          // carry = dh' ⊙ z + dg W_hh, the share's columns
          carry_u = dh_u.cwiseProduct(rzn.block(row, H + u.begin, r.count, u.count));
          add_packed_product<T>(W_hhT_packed.data() + w.offset, w.blocking, 0, PackedRows<T>::pack(w.blocking, dg_f),
                                r.count, carry_u);
        }
      });
  if (dh0) *dh0 += carry;
  // dW_hh += Σ_f dg_fᵀ h_{f−1}: frame 0 reads h0, the others the states before them.
  if (Tensor<T>* dW = t.grad_of(in.w_hh)) {
    add_frames_product<T>(dg.topRows(B), h0, *dW);
    if (frames > 1) add_frames_product<T>(dg.bottomRows(TB - B), states.topRows(TB - B), *dW);
  }
  if (Tensor<T>* db = t.grad_of(in.b_hh)) add_column_sums<T>(dg, *db);
  gru_input_backward<T>(t, in, dg, da_n);
}

}  // namespace detail

// One GRU step (torch.nn.GRUCell): x [B, I], h [B, H] → h' [B, H]. Used by the self-feeding decoder.
// Saves r | z | n and g = h W_hhᵀ + b_hh for its backward.
template <typename T>
ad::Var<T> gru_cell(ad::Var<T> x, ad::Var<T> h, ad::Var<T> w_ih, ad::Var<T> w_hh, ad::Var<T> b_ih, ad::Var<T> b_hh) {
  const Index B = h.rows(), H = h.cols();
  if (x.rows() != B)
    throw std::invalid_argument(fmt::format("gru_cell: x has shape {} and h has shape {}: their batches differ",
                                            ad::shape_str(x.value()), ad::shape_str(h.value())));
  detail::check_gru_shapes("gru_cell", B, x, h, w_ih, w_hh, b_ih, b_hh);
  ad::Tape<T>& tape = x.tape();
  ad::Node<T>& y = tape.record("gru_cell", {x, h, w_ih, w_hh, b_ih, b_hh}, &detail::gru_cell_backward<T>);
  y.parts = detail::kGruCellParts;
  y.saved.resize(detail::kGruSavedCount);
  y.scratch.resize(detail::kGruScratchCount);
  Tensor<T>& rzn = y.saved[detail::kRzn];
  Tensor<T>& g = y.saved[detail::kG];
  // a = x W_ihᵀ + b_ih (in rzn, until the gates overwrite it);  g = h W_hhᵀ + b_hh
  rzn.resize(B, 3 * H);
  rzn.rowwise() = b_ih.value().row(0);
  rzn.noalias() += x.value() * w_ih.value().transpose();
  g.resize(B, 3 * H);
  g.rowwise() = b_hh.value().row(0);
  g.noalias() += h.value() * w_hh.value().transpose();
  y.value.resize(B, H);
  detail::gru_gates<T>(rzn, g, h.value(), y.value, H, detail::Range{0, H});
  return tape.finish(y);
}

// A whole sequence (torch.nn.GRU, one layer): X [T·B, I] time-major, h0 [B, H] → every state
// [T·B, H] in the same layout (h_T is its last B rows). Saves every frame's r | z | n and g, or,
// when no gradient will be asked of it, one frame of g (r | z | n holds every frame's input product
// anyway, computed in one product before the recurrence).
template <typename T>
ad::Var<T> gru_sequence(ad::Var<T> X, ad::Var<T> h0, ad::Var<T> w_ih, ad::Var<T> w_hh, ad::Var<T> b_ih, ad::Var<T> b_hh,
                        Index batch) {
  const Index B = batch, H = h0.cols(), TB = X.rows();
  if (B <= 0 || TB == 0 || TB % B != 0)
    throw std::invalid_argument(
        fmt::format("gru_sequence: X has shape {}, which is not [T·B, I] for T ≥ 1 frames of batch B = {}",
                    ad::shape_str(X.value()), B));
  detail::check_gru_shapes("gru_sequence", B, X, h0, w_ih, w_hh, b_ih, b_hh);
  const Index frames = TB / B;
  ad::Tape<T>& tape = X.tape();
  ad::Node<T>& y = tape.record("gru_sequence", {X, h0, w_ih, w_hh, b_ih, b_hh}, &detail::gru_sequence_backward<T>);
  y.parts = "X·W_ihᵀ + b_ih for every frame, then a gru_cell a frame";
  y.i = B;
  y.saved.resize(detail::kGruSavedCount);
  y.scratch.resize(detail::kGruScratchCount);
  Tensor<T>& rzn = y.saved[detail::kRzn];  // [T·B, 3H]
  Tensor<T>& G = y.saved[detail::kG];      // [T·B, 3H]
  Tensor<T>& states = y.value;             // [T·B, H]
  // A = X W_ihᵀ + b_ih for all frames in one product (in rzn, until the gates overwrite it)
  ad::resize_streamed(rzn, TB, 3 * H);
  rzn.rowwise() = b_ih.value().row(0);
  rzn.noalias() += X.value() * w_ih.value().transpose();
  const bool keep = y.requires_grad;
  ad::resize_streamed(G, keep ? TB : B, 3 * H);
  ad::resize_streamed(states, TB, H);
  Tensor<T>& W_hh_packed = y.scratch[detail::kPackedW];
  const T* const W_hh = w_hh.value().data();
  const Tensor<T>& h0v = h0.value();
  const Tensor<T>& b = b_hh.value();
  // Each thread makes its share's gates of every frame: its units' (from its rows of W_hh's thirds
  // r, z, n) or its rows' (nn/thread_parts.hpp).
  detail::with_frame_weights<T, Eigen::RowMajor, 1>(
      B, H, {detail::FrameWeight<T>{W_hh, H, &W_hh_packed}},
      [&](const detail::Team& team) {
        return std::array{detail::weight_part<T>(team, detail::frame_share<T>(team, B, H).by_units, H, H, B, 3)};
      },
      [&](const detail::Barrier& sync, const detail::FrameShare& share,
          const std::array<detail::WeightPart, 1>& parts) {
        const detail::WeightPart& w = parts[0];
        const detail::Range r = share.rows;
        for (Index f = 0; f < frames; ++f) {
          const Index row = f * B + r.begin;
          auto g = G.middleRows((keep ? f * B : 0) + r.begin, r.count);
          const auto h = (f > 0 ? std::as_const(states) : h0v).middleRows(f > 0 ? row - B : r.begin, r.count);
          // g_f = h_{f−1} W_hhᵀ + b_hh;  h_f = the gates of frame f
          detail::set_gate_bias<T>(g, b, share.units);
          detail::add_gate_products<T>(W_hh_packed, w, detail::PackedRows<T>::pack(w.blocking, h), r.count, g);
          detail::gru_gates<T>(rzn.middleRows(row, r.count), g, h, states.middleRows(row, r.count), H, share.units);
          if (share.by_units) sync();  // h_f is whole
        }
      });
  return tape.finish(y);
}

// The layers of nn/gru.hpp as one node each, the same numbers as their composed forward().
template <typename T>
ad::Var<T> gru_cell(const GRUCell<T>& cell, ad::Var<T> x, ad::Var<T> h) {
  // Each parameter must be placed on x's tape (Parameter::var); asked in order, so that an error
  // names the first, as the layer's forward does.
  const ad::Tape<T>& tape = x.tape();
  const ad::Var<T> W_ih = cell.weight_ih.var(tape), W_hh = cell.weight_hh.var(tape);
  const ad::Var<T> b_ih = cell.bias_ih.var(tape), b_hh = cell.bias_hh.var(tape);
  return gru_cell(x, h, W_ih, W_hh, b_ih, b_hh);
}

template <typename T>
GRUOutput<T> gru_sequence(const GRU<T>& gru, ad::Var<T> X, ad::Var<T> h0, Index batch) {
  const ad::Tape<T>& tape = X.tape();
  const ad::Var<T> W_ih = gru.weight_ih.var(tape), W_hh = gru.weight_hh.var(tape);
  const ad::Var<T> b_ih = gru.bias_ih.var(tape), b_hh = gru.bias_hh.var(tape);
  const ad::Var<T> states = gru_sequence(X, h0, W_ih, W_hh, b_ih, b_hh, batch);
  const Index frames = X.rows() / batch;  // whole: gru_sequence checked it
  return {states, frames == 1 ? states : ad::slice_rows(states, (frames - 1) * batch, batch)};
}

}  // namespace nn
