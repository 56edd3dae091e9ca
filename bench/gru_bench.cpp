// The GRU layer's training cost: forward and backward of a whole sequence at the model's sizes
// (docs/model.md §6: B 32, T 50, I = D 54, H 256 and 1024, float), composed from autodiff primitives
// (nn::GRU) against the fused op (nn::gru_sequence); and the decoder's way, 50 chained cells
// (nn::GRUCell against nn::gru_cell).
//
//   build/bench/gru_bench --benchmark_filter='Sequence'
//
// Each iteration is one training step of the layer: tape.clear(), the parameters placed on the
// tape, forward, backward from a fixed random upstream gradient of every state; one untimed step
// first, so that the tape's memory is in place (as in training, from the second step on). The counter
// GFLOP/s counts the products' multiply-adds ×2 (forward, plus twice that for backward).

#include <benchmark/benchmark.h>

#include <random>
#include <vector>

#include "autodiff/autodiff.hpp"
#include "nn/gru.hpp"
#include "nn/gru_fused.hpp"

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
