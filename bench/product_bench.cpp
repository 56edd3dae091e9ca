// The products a training step is made of, at H = 1024 (B 32): one frame's recurrence with a
// packed weight (nn/packed_product.hpp) against Eigen's own product of the same shapes, and the
// square product that `motion-wae bench` takes for the machine's ceiling (Eigen's 1024³). Their GFLOP/s side by
// side say how far the per-frame products sit below the ceiling.
//
//   build/bench/product_bench --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
//
// Args: N rows of x, K, R (C [N, R] += x [N, K] · Aᵀ).

#include <benchmark/benchmark.h>

#include "nn/batch_parts.hpp"
#include "nn/packed_product.hpp"

namespace {

using ad::Index;
using ad::Tensor;

void count_flops(benchmark::State& state, Index N, Index K, Index R) {
  state.counters["GFLOP/s"] =
      benchmark::Counter(2.0 * double(N) * K * R * 1e-9, benchmark::Counter::kIsIterationInvariantRate);
}

// As the fused ops run it: the batch cut into one part per thread (nn/batch_parts.hpp), each
// part's rows against the whole packed weight.
void PackedFrame(benchmark::State& state) {
  const Index N = state.range(0), K = state.range(1), R = state.range(2);
  const Tensor<float> A = Tensor<float>::Random(R, K), x = Tensor<float>::Random(N, K);
  Tensor<float> C = Tensor<float>::Zero(N, R), packed;
  nn::detail::pack_weight<float, Eigen::RowMajor>(A.data(), R, K, N, packed);
  const nn::detail::BatchParts parts = nn::detail::batch_parts(N);
  for (auto _ : state) {
    nn::detail::for_each_part(parts, [&](Index b0, Index n) {
      nn::detail::add_product<float>(packed, R, K, N, x.middleRows(b0, n), C.middleRows(b0, n));
    });
    benchmark::DoNotOptimize(C.data());
  }
  count_flops(state, N, K, R);
  state.counters["parts"] = double(parts.count);
}

void EigenFrame(benchmark::State& state) {
  const Index N = state.range(0), K = state.range(1), R = state.range(2);
  const Tensor<float> A = Tensor<float>::Random(R, K), x = Tensor<float>::Random(N, K);
  Tensor<float> C = Tensor<float>::Zero(N, R);
  for (auto _ : state) {
    C.noalias() += x * A.transpose();
    benchmark::DoNotOptimize(C.data());
  }
  count_flops(state, N, K, R);
}

// Packing the weight, once per sweep.
void PackWeight(benchmark::State& state) {
  const Index N = state.range(0), K = state.range(1), R = state.range(2);
  const Tensor<float> A = Tensor<float>::Random(R, K);
  Tensor<float> packed;
  for (auto _ : state) {
    nn::detail::pack_weight<float, Eigen::RowMajor>(A.data(), R, K, N, packed);
    benchmark::DoNotOptimize(packed.data());
  }
}

BENCHMARK(PackedFrame)->Args({32, 1024, 3072})->Args({32, 3072, 1024})->Args({1024, 1024, 1024})->UseRealTime();
BENCHMARK(EigenFrame)->Args({32, 1024, 3072})->Args({32, 3072, 1024})->Args({1024, 1024, 1024})->UseRealTime();
BENCHMARK(PackWeight)->Args({32, 1024, 3072})->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
