// The GRU layer's training cost: forward and backward of a whole sequence at the model's sizes
// (docs/model.md §6: B 32, T 50, I = D 54, H 256 and 1024, float), composed from autodiff primitives
// (nn::GRU) against the fused op (nn::gru_sequence); and the decoder's way, 50 chained cells
// (nn::GRUCell against nn::gru_cell).
//
//   build/bench/gru_bench --benchmark_filter='Sequence'
//
// Where Debian's oneDNN is found at configure time (libdnnl-dev), OneDnnSequence runs its GRU at
// the same shapes beside ours, a cross-check (issue 31): `--benchmark_filter='FusedSeq|OneDnn'`.
//
// Each iteration is one training step of the layer: tape.clear(), the parameters placed on the
// tape, forward, backward from a fixed random upstream gradient of every state; one untimed step
// first, so that the tape's memory is in place (as in training, from the second step on). The counter
// GFLOP/s counts the products' multiply-adds ×2 (forward, plus twice that for backward).

#include <benchmark/benchmark.h>

#include <cstring>

#include <random>
#include <vector>

#include "autodiff/autodiff.hpp"
#include "nn/gru.hpp"
#include "nn/gru_fused.hpp"

#ifdef MWAE_HAVE_DNNL
#include <oneapi/dnnl/dnnl.hpp>
#endif

namespace {

using ad::Index;
using ad::Tensor;

constexpr Index kBatch = 32, kFrames = 50, kInput = 54;

Tensor<float> normal(Index rows, Index cols, std::mt19937_64& rng) {
  std::normal_distribution<float> n;
  Tensor<float> t(rows, cols);
  for (Index e = 0; e < t.size(); ++e) t.data()[e] = n(rng);
  return t;
}

// One layer's data: X [T·B, I], h0 [B, H], the upstream gradient V [T·B, H].
struct Layer {
  explicit Layer(Index hidden)
      : rng(1),
        gru(kInput, hidden, rng),
        X(normal(kFrames * kBatch, kInput, rng)),
        h0(Tensor<float>::Zero(kBatch, hidden)),
        V(normal(kFrames * kBatch, hidden, rng)) {}
  std::mt19937_64 rng;
  nn::GRU<float> gru;
  Tensor<float> X, h0, V;
};

// Forward 2·T·B·3H·(I + H) flops; backward twice that (the data's and the weights' gradients).
void count_flops(benchmark::State& state, Index hidden) {
  const double forward = 2.0 * kFrames * kBatch * 3 * hidden * double(kInput + hidden);
  state.counters["GFLOP/s"] = benchmark::Counter(3 * forward * 1e-9, benchmark::Counter::kIsIterationInvariantRate);
}

void ComposedSequence(benchmark::State& state) {
  Layer layer(state.range(0));
  ad::Tape<float> tape;
  auto step = [&] {
    tape.clear();
    layer.gru.place_on(tape);
    auto out = layer.gru.forward(tape.constant(layer.X), tape.constant(layer.h0), kBatch);
    tape.backward(out.states, layer.V);
    benchmark::DoNotOptimize(layer.gru.weight_hh.var(tape).grad().data());
  };
  step();
  for (auto _ : state) step();
  count_flops(state, state.range(0));
}

void FusedSequence(benchmark::State& state) {
  Layer layer(state.range(0));
  ad::Tape<float> tape;
  nn::GRU<float>& g = layer.gru;
  auto step = [&] {
    tape.clear();
    g.place_on(tape);
    auto states = nn::gru_sequence(tape.constant(layer.X), tape.constant(layer.h0), g.weight_ih.var(tape),
                                   g.weight_hh.var(tape), g.bias_ih.var(tape), g.bias_hh.var(tape), kBatch);
    tape.backward(states, layer.V);
    benchmark::DoNotOptimize(g.weight_hh.var(tape).grad().data());
  };
  step();
  for (auto _ : state) step();
  count_flops(state, state.range(0));
}

#ifdef MWAE_HAVE_DNNL
// oneDNN's GRU of PyTorch's equations (lbr_gru: linear before reset), a cross-check of our fused
// layer at the same shapes, threads and float: forward_training, then backward from the same
// upstream gradient of every state. Each step also pays what a training step of it would: the
// weights reordered into each primitive's chosen layout (they change every step), and the weights'
// gradients back into the user's.
void OneDnnSequence(benchmark::State& state) {
  using dnnl::memory;
  using tag = memory::format_tag;
  const memory::dim T = kFrames, N = kBatch, C = kInput, H = state.range(0);
  dnnl::engine engine(dnnl::engine::kind::cpu, 0);
  dnnl::stream stream(engine);
  const auto f32 = memory::data_type::f32;
  const memory::desc src_layer({T, N, C}, f32, tag::tnc), src_iter({1, 1, N, H}, f32, tag::ldnc),
      user_weights_layer({1, 1, C, 3, H}, f32, tag::ldigo), user_weights_iter({1, 1, H, 3, H}, f32, tag::ldigo),
      bias({1, 1, 4, H}, f32, tag::ldgo), dst_layer({T, N, H}, f32, tag::tnc), dst_iter({1, 1, N, H}, f32, tag::ldnc),
      any_layer({1, 1, C, 3, H}, f32, tag::any), any_iter({1, 1, H, 3, H}, f32, tag::any);
  const auto direction = dnnl::rnn_direction::unidirectional_left2right;
  const dnnl::lbr_gru_forward::primitive_desc forward_pd(
      dnnl::lbr_gru_forward::desc(dnnl::prop_kind::forward_training, direction, src_layer, src_iter, any_layer,
                                  any_iter, bias, dst_layer, dst_iter),
      engine);
  const dnnl::lbr_gru_backward::primitive_desc backward_pd(
      dnnl::lbr_gru_backward::desc(dnnl::prop_kind::backward, direction, src_layer, src_iter, any_layer, any_iter, bias,
                                   dst_layer, dst_iter, src_layer, src_iter, any_layer, any_iter, bias, dst_layer,
                                   dst_iter),
      engine, forward_pd);
  std::mt19937_64 rng(1);
  const auto filled = [&](const memory::desc& d) {
    memory m(d, engine);
    std::normal_distribution<float> n(0.0f, 0.05f);
    float* p = static_cast<float*>(m.get_data_handle());
    for (size_t k = 0; k < d.get_size() / sizeof(float); ++k) p[k] = n(rng);
    return m;
  };
  memory x = filled(src_layer), h0 = filled(src_iter), w_layer = filled(user_weights_layer),
         w_iter = filled(user_weights_iter), b = filled(bias), upstream = filled(dst_layer),
         upstream_iter(dst_iter, engine), y(dst_layer, engine), h_last(dst_iter, engine),
         workspace(forward_pd.workspace_desc(), engine), dx(src_layer, engine), dh0(src_iter, engine), db(bias, engine),
         dw_layer(user_weights_layer, engine), dw_iter(user_weights_iter, engine);
  std::memset(upstream_iter.get_data_handle(), 0, dst_iter.get_size());
  memory fw_layer(forward_pd.weights_layer_desc(), engine), fw_iter(forward_pd.weights_iter_desc(), engine),
      bw_layer(backward_pd.weights_layer_desc(), engine), bw_iter(backward_pd.weights_iter_desc(), engine),
      bdw_layer(backward_pd.diff_weights_layer_desc(), engine), bdw_iter(backward_pd.diff_weights_iter_desc(), engine);
  const dnnl::lbr_gru_forward forward(forward_pd);
  const dnnl::lbr_gru_backward backward(backward_pd);
  const auto reorder = [&](memory& from, memory& to) { dnnl::reorder(from, to).execute(stream, from, to); };
  auto step = [&] {
    reorder(w_layer, fw_layer), reorder(w_iter, fw_iter), reorder(w_layer, bw_layer), reorder(w_iter, bw_iter);
    forward.execute(stream, {{DNNL_ARG_SRC_LAYER, x},
                             {DNNL_ARG_SRC_ITER, h0},
                             {DNNL_ARG_WEIGHTS_LAYER, fw_layer},
                             {DNNL_ARG_WEIGHTS_ITER, fw_iter},
                             {DNNL_ARG_BIAS, b},
                             {DNNL_ARG_DST_LAYER, y},
                             {DNNL_ARG_DST_ITER, h_last},
                             {DNNL_ARG_WORKSPACE, workspace}});
    std::memset(bdw_layer.get_data_handle(), 0, backward_pd.diff_weights_layer_desc().get_size());
    std::memset(bdw_iter.get_data_handle(), 0, backward_pd.diff_weights_iter_desc().get_size());
    std::memset(db.get_data_handle(), 0, bias.get_size());
    backward.execute(stream, {{DNNL_ARG_SRC_LAYER, x},
                              {DNNL_ARG_SRC_ITER, h0},
                              {DNNL_ARG_WEIGHTS_LAYER, bw_layer},
                              {DNNL_ARG_WEIGHTS_ITER, bw_iter},
                              {DNNL_ARG_BIAS, b},
                              {DNNL_ARG_DST_LAYER, y},
                              {DNNL_ARG_DST_ITER, h_last},
                              {DNNL_ARG_WORKSPACE, workspace},
                              {DNNL_ARG_DIFF_DST_LAYER, upstream},
                              {DNNL_ARG_DIFF_DST_ITER, upstream_iter},
                              {DNNL_ARG_DIFF_SRC_LAYER, dx},
                              {DNNL_ARG_DIFF_SRC_ITER, dh0},
                              {DNNL_ARG_DIFF_WEIGHTS_LAYER, bdw_layer},
                              {DNNL_ARG_DIFF_WEIGHTS_ITER, bdw_iter},
                              {DNNL_ARG_DIFF_BIAS, db}});
    reorder(bdw_layer, dw_layer), reorder(bdw_iter, dw_iter);
    stream.wait();
    benchmark::DoNotOptimize(dw_iter.get_data_handle());
  };
  step();
  for (auto _ : state) step();
  count_flops(state, H);
}
BENCHMARK(OneDnnSequence)->Arg(256)->Arg(1024)->Unit(benchmark::kMillisecond)->UseRealTime();
#endif

// The decoder's recurrence: T cells chained (inputs here from X; the model feeds back its output).
template <bool kFused>
void Cells(benchmark::State& state) {
  Layer layer(state.range(0));
  nn::GRUCell<float> cell(kInput, state.range(0), layer.rng);
  ad::Tape<float> tape;
  std::vector<ad::Var<float>> states;
  auto step = [&] {
    tape.clear();
    cell.place_on(tape);
    auto X = tape.constant(layer.X);
    auto h = tape.constant(layer.h0);
    states.clear();
    for (Index f = 0; f < kFrames; ++f) {
      auto x = ad::slice_rows(X, f * kBatch, kBatch);
      h = kFused ? nn::gru_cell(cell, x, h) : cell.forward(x, h);
      states.push_back(h);
    }
    tape.backward(ad::concat_rows(states), layer.V);
    benchmark::DoNotOptimize(cell.weight_hh.var(tape).grad().data());
  };
  step();
  for (auto _ : state) step();
  count_flops(state, state.range(0));
}
void ComposedCells(benchmark::State& state) { Cells<false>(state); }
void FusedCells(benchmark::State& state) { Cells<true>(state); }

BENCHMARK(ComposedSequence)->Arg(256)->Arg(1024)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(FusedSequence)->Arg(256)->Arg(1024)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(ComposedCells)->Arg(256)->Arg(1024)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(FusedCells)->Arg(256)->Arg(1024)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
