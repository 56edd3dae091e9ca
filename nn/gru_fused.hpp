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
#include <stdexcept>
#include <string>
#include <utility>

#include "autodiff/tape.hpp"
#include "nn/batch_parts.hpp"
#include "nn/packed_product.hpp"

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
                       const ad::Var<T>& w_hh, const ad::Var<T>& b_ih, const ad::Var<T>& b_hh) {
  const Index H = h.cols();
  auto expect = [&](const char* name, const ad::Var<T>& v, Index rows, Index cols, const char* symbolic) {
    if (v.rows() != rows || v.cols() != cols)
      throw std::invalid_argument(fmt::format("{}: {} has shape {}, expected {} = {} (B = {}, I = {}, H = {})", op,
                                              name, ad::shape_str(v.value()), symbolic, ad::shape_str(rows, cols),
                                              B, I, H));
  };
  if (H == 0 || I == 0)
    throw std::invalid_argument(fmt::format("{}: h has shape {} and the input {} features: I and H must be positive",
                                            op, ad::shape_str(h.value()), I));
  expect("h", h, B, H, "[B, H]");
  expect("weight_ih", w_ih, 3 * H, I, "[3H, I]");
  expect("weight_hh", w_hh, 3 * H, H, "[3H, H]");
  expect("bias_ih", b_ih, 1, 3 * H, "[1, 3H]");
  expect("bias_hh", b_hh, 1, 3 * H, "[1, 3H]");
}

// The same with x [B, I] (or X [T·B, I]) given.
template <typename T>
void check_gru_shapes(const char* op, Index B, const ad::Var<T>& x, const ad::Var<T>& h, const ad::Var<T>& w_ih,
                      const ad::Var<T>& w_hh, const ad::Var<T>& b_ih, const ad::Var<T>& b_hh) {
  check_gru_weights(op, B, x.cols(), h, w_ih, w_hh, b_ih, b_hh);
}

// The gates of one step. rzn [B, 3H] holds a on entry and r | z | n on return; g [B, 3H].
// r = σ(a_r + g_r),  z = σ(a_z + g_z),  n = tanh(a_n + r ⊙ g_n),  h' = n + z ⊙ (h − n)
template <typename T>
void gru_gates(Rows<T> rzn, ConstRows<T> g, ConstRows<T> h, Rows<T> h_next) {
  const Index H = h.cols();
  auto r = rzn.leftCols(H).array();
  auto z = rzn.middleCols(H, H).array();
  auto n = rzn.rightCols(H).array();
  r = (r + g.leftCols(H).array()).logistic();  // Eigen's logistic: vectorized, no overflow
  z = (z + g.middleCols(H, H).array()).logistic();
  n = (n + r * g.rightCols(H).array()).tanh();
  h_next.array() = n + z * (h.array() - n);
}

// The gradients at the gates' pre-activations of one step, from dh' [B, H]:
// da_n = dh' ⊙ (1 − z) ⊙ (1 − n²);  dg = [da_n ⊙ g_n ⊙ r(1 − r),  dh' ⊙ (h − n) ⊙ z(1 − z),  da_n ⊙ r]
// (da, the input side, is dg with da_n in place of its last third.)
template <typename T>
void gru_gates_backward(ConstRows<T> dh_next, ConstRows<T> rzn, ConstRows<T> g_n, ConstRows<T> h, Rows<T> dg,
                        Rows<T> da_n) {
  const Index H = h.cols();
  const auto r = rzn.leftCols(H).array();
  const auto z = rzn.middleCols(H, H).array();
  const auto n = rzn.rightCols(H).array();
  const auto dh = dh_next.array();
  da_n.array() = dh * (T(1) - z) * (T(1) - n.square());
  dg.leftCols(H).array() = da_n.array() * g_n.array() * r * (T(1) - r);
  dg.middleCols(H, H).array() = dh * (h.array() - n) * z * (T(1) - z);
  dg.rightCols(H).array() = da_n.array() * r;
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
    dW->topRows(2 * H).noalias() += dg.leftCols(2 * H).transpose() * X;
    dW->bottomRows(H).noalias() += da_n.transpose() * X;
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
  gru_gates_backward<T>(node.grad, rzn, g.rightCols(H), h, dg, da_n);
  // dh += dh' ⊙ z + dg W_hh
  if (Tensor<T>* dh = t.grad_of(in.h)) {
    *dh += node.grad.cwiseProduct(rzn.middleCols(H, H));
    dh->noalias() += dg * t.value(in.w_hh);
  }
  if (Tensor<T>* dW = t.grad_of(in.w_hh)) dW->noalias() += dg.transpose() * h;
  if (Tensor<T>* db = t.grad_of(in.b_hh)) add_column_sums<T>(dg, *db);
  gru_input_backward<T>(t, in, dg, da_n);
}

// Backward through time: frames T − 1 … 0, each step's dh' the upstream gradient of its state
// plus the carry dh from the step after it, each part of the batch on its own thread; then the
// weight gradients over all frames at once.
template <typename T>
void gru_sequence_backward(ad::Tape<T>& t, const ad::Node<T>& node) {
  const GruInputs in = gru_inputs(node);
  const Tensor<T>& states = node.value;  // [T·B, H]
  const Tensor<T>& d_states = node.grad;
  const Tensor<T>& rzn = node.saved[kRzn];
  const Tensor<T>& G = node.saved[kG];
  const Tensor<T>& h0 = t.value(in.h);
  const Index B = node.i, H = h0.cols(), TB = states.rows(), frames = TB / B;
  // carry += dg W_hh = dg · (W_hhᵀ)ᵀ: W_hhᵀ [H, 3H] is W_hh's storage read column-major
  Tensor<T>& W_hhT_packed = node.scratch[kPackedWt];
  pack_weight<T, Eigen::ColMajor>(t.value(in.w_hh).data(), H, 3 * H, B, W_hhT_packed);
  Tensor<T>& dg = node.scratch[kDg];        // [T·B, 3H], every frame's, for the weight products
  Tensor<T>& da_n = node.scratch[kDaN];     // [T·B, H]
  Tensor<T>& dh = node.scratch[kDh];        // [B, H], the current frame's dh'
  Tensor<T>& carry = node.scratch[kCarry];  // [B, H], dh of the previous state
  dg.resize(TB, 3 * H);
  da_n.resize(TB, H);
  dh.resize(B, H);
  carry.setZero(B, H);
  Tensor<T>* dh0 = t.grad_of(in.h);
  for_each_part(batch_parts<T>(B), [&](Index b0, Index n) {
    auto dh_p = dh.middleRows(b0, n);
    auto carry_p = carry.middleRows(b0, n);
    for (Index f = frames - 1; f >= 0; --f) {
      const Index row = f * B + b0;
      dh_p = d_states.middleRows(row, n) + carry_p;
      auto dg_f = dg.middleRows(row, n);
      auto rzn_f = rzn.middleRows(row, n);
      gru_gates_backward<T>(dh_p, rzn_f, G.middleRows(row, n).rightCols(H),
                            f > 0 ? states.middleRows(row - B, n) : h0.middleRows(b0, n), dg_f,
                            da_n.middleRows(row, n));
      if (f == 0 && !dh0) break;  // the last carry would only feed h0's gradient
      // carry = dh' ⊙ z + dg W_hh
      carry_p = dh_p.cwiseProduct(rzn_f.middleCols(H, H));
      add_product<T>(W_hhT_packed, H, 3 * H, B, dg_f, carry_p);
    }
  });
  if (dh0) *dh0 += carry;
  // dW_hh += Σ_f dg_fᵀ h_{f−1}: frame 0 reads h0, the others the states before them.
  if (Tensor<T>* dW = t.grad_of(in.w_hh)) {
    dW->noalias() += dg.topRows(B).transpose() * h0;
    if (frames > 1) dW->noalias() += dg.bottomRows(TB - B).transpose() * states.topRows(TB - B);
  }
  if (Tensor<T>* db = t.grad_of(in.b_hh)) add_column_sums<T>(dg, *db);
  gru_input_backward<T>(t, in, dg, da_n);
}

}  // namespace detail

// One GRU step (torch.nn.GRUCell): x [B, I], h [B, H] → h' [B, H]. Used by the self-feeding decoder.
// Saves r | z | n and g = h W_hhᵀ + b_hh for its backward.
template <typename T>
ad::Var<T> gru_cell(ad::Var<T> x, ad::Var<T> h, ad::Var<T> w_ih, ad::Var<T> w_hh, ad::Var<T> b_ih,
                    ad::Var<T> b_hh) {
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
  detail::gru_gates<T>(rzn, g, h.value(), y.value);
  return tape.finish(y);
}

// A whole sequence (torch.nn.GRU, one layer): X [T·B, I] time-major, h0 [B, H] → every state
// [T·B, H] in the same layout (h_T is its last B rows). Saves every frame's r | z | n and g, or,
// when no gradient will be asked of it, one frame of g (r | z | n holds every frame's input product
// anyway, computed in one product before the recurrence).
template <typename T>
ad::Var<T> gru_sequence(ad::Var<T> X, ad::Var<T> h0, ad::Var<T> w_ih, ad::Var<T> w_hh, ad::Var<T> b_ih,
                        ad::Var<T> b_hh, Index batch) {
  const Index B = batch, H = h0.cols(), TB = X.rows();
  if (B <= 0 || TB == 0 || TB % B != 0)
    throw std::invalid_argument(fmt::format(
        "gru_sequence: X has shape {}, which is not [T·B, I] for T ≥ 1 frames of batch B = {}",
        ad::shape_str(X.value()), B));
  detail::check_gru_shapes("gru_sequence", B, X, h0, w_ih, w_hh, b_ih, b_hh);
  const Index frames = TB / B;
  ad::Tape<T>& tape = X.tape();
  ad::Node<T>& y =
      tape.record("gru_sequence", {X, h0, w_ih, w_hh, b_ih, b_hh}, &detail::gru_sequence_backward<T>);
  y.parts = "X·W_ihᵀ + b_ih for every frame, then a gru_cell a frame";
  y.i = B;
  y.saved.resize(detail::kGruSavedCount);
  y.scratch.resize(detail::kGruScratchCount);
  Tensor<T>& rzn = y.saved[detail::kRzn];  // [T·B, 3H]
  Tensor<T>& G = y.saved[detail::kG];      // [T·B, 3H]
  Tensor<T>& states = y.value;             // [T·B, H]
  // A = X W_ihᵀ + b_ih for all frames in one product (in rzn, until the gates overwrite it)
  rzn.resize(TB, 3 * H);
  rzn.rowwise() = b_ih.value().row(0);
  rzn.noalias() += X.value() * w_ih.value().transpose();
  const bool keep = y.requires_grad;
  G.resize(keep ? TB : B, 3 * H);
  states.resize(TB, H);
  Tensor<T>& W_hh_packed = y.scratch[detail::kPackedW];
  detail::pack_weight<T, Eigen::RowMajor>(w_hh.value().data(), 3 * H, H, B, W_hh_packed);
  const Tensor<T>& h0v = h0.value();
  const Tensor<T>& b = b_hh.value();
  detail::for_each_part(detail::batch_parts<T>(B), [&](Index b0, Index n) {
    for (Index f = 0; f < frames; ++f) {
      const Index row = f * B + b0;
      auto g = G.middleRows(keep ? row : b0, n);
      const auto h = (f > 0 ? std::as_const(states) : h0v).middleRows(f > 0 ? row - B : b0, n);
      // g_f = h_{f−1} W_hhᵀ + b_hh;  h_f = the gates of frame f
      g.rowwise() = b.row(0);
      detail::add_product<T>(W_hh_packed, 3 * H, H, B, h, g);
      detail::gru_gates<T>(rzn.middleRows(row, n), g, h, states.middleRows(row, n));
    }
  });
  return tape.finish(y);
}

}  // namespace nn
