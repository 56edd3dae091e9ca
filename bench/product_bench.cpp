// The products a training step is made of, at H = 1024 (B 8 and 32) and 256: one frame's recurrence
// with a packed weight (nn/packed_product.hpp), shared among the threads by the weight's rows as
// the fused ops do (with Eigen's kernel and with ours, nn/tile_kernel.hpp) and by the batch's rows,
// against Eigen's own product of the same shapes. Each reports its GFLOP/s and its fraction of the
// machine's FMA peak on as many threads (nn/fma_peak.hpp, "of peak").
//
//   build/bench/product_bench --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
//
// Args: N rows of x, K, R (C [N, R] += x [N, K] · Aᵀ); and the weights' gradients over all frames
// (nn/frames_product.hpp). With Debian's oneDNN at configure time, its matmul beside them (OneDnnFrame).

#include <benchmark/benchmark.h>

#include <map>

#include "nn/fma_peak.hpp"
#include "nn/frames_product.hpp"
#include "nn/packed_product.hpp"
#include "nn/thread_parts.hpp"

#ifdef MWAE_HAVE_DNNL
#include <oneapi/dnnl/dnnl.hpp>
#endif

namespace {

using ad::Index;
using ad::Tensor;

// The machine's FMA peak on as many threads as a benchmark's parts (nn/fma_peak.hpp), measured once.
double peak_gflops(Index threads) {
  static std::map<Index, double> peaks;
  if (!peaks.count(threads)) peaks[threads] = nn::measure_fma_peak(int(threads)).gflops;
  return peaks[threads];
}

void count_flops(benchmark::State& state, Index N, Index K, Index R, Index threads = 1) {
  const double gflop = 2.0 * double(N) * K * R * 1e-9;
  state.counters["GFLOP/s"] = benchmark::Counter(gflop, benchmark::Counter::kIsIterationInvariantRate);
  state.counters["of peak"] =
      benchmark::Counter(gflop / peak_gflops(threads), benchmark::Counter::kIsIterationInvariantRate);
}

// As the fused ops run it (nn/thread_parts.hpp): the weight's rows cut into one part per thread,
// each thread packing its rows once, then at every frame the whole x, and multiplying the two; with
// Eigen's kernel or ours (nn/tile_kernel.hpp).
template <nn::detail::Kernel kernel>
void UnitSplitFrame(benchmark::State& state) {
  const Index N = state.range(0), K = state.range(1), R = state.range(2);
  const nn::detail::Kernel before = nn::detail::product_kernel();
  if (nn::detail::set_product_kernel(kernel) != kernel) {
    state.SkipWithError("this build has no AVX-512");
    return;
  }
  const Tensor<float> A = Tensor<float>::Random(R, K), x = Tensor<float>::Random(N, K);
  Tensor<float> C = Tensor<float>::Zero(N, R), packed;
  const Index threads = nn::detail::recurrence_threads(R);
  const auto prepare = [&](const nn::detail::Team& team) {
    nn::detail::reserve_weight_part<float>(nn::detail::weight_part<float>(team, true, R, K, N), team, N, packed);
  };
  nn::detail::in_parallel(threads, prepare, [&](const nn::detail::Team& team, const nn::detail::Barrier&) {
    const nn::detail::WeightPart w = nn::detail::weight_part<float>(team, true, R, K, N);
    nn::detail::pack_weight_part<float, Eigen::RowMajor>(A.data(), R, w, team, packed);
  });
  for (auto _ : state) {
    nn::detail::in_parallel(
        threads, [](const nn::detail::Team&) {},
        [&](const nn::detail::Team& team, const nn::detail::Barrier&) {
          const nn::detail::WeightPart w = nn::detail::weight_part<float>(team, true, R, K, N);
          nn::detail::add_packed_product<float>(packed.data() + w.offset, w.blocking, 0,
                                                nn::detail::PackedRows<float>::pack(w.blocking, x), N,
                                                C.middleCols(w.rows.begin, w.rows.count));
        });
    benchmark::DoNotOptimize(C.data());
  }
  nn::detail::set_product_kernel(before);
  count_flops(state, N, K, R, threads);
  state.counters["parts"] = double(threads);
}

// The other way to share a frame: the batch's rows cut into parts, each part against the whole
// weight. Every thread then reads all of it, and a batch of fewer than 2 nr rows a thread cannot be
// cut, which is why the fused ops cut a small batch by units (docs/performance.md, "Sharing a frame").
void BatchSplitFrame(benchmark::State& state) {
  const Index N = state.range(0), K = state.range(1), R = state.range(2);
  const Tensor<float> A = Tensor<float>::Random(R, K), x = Tensor<float>::Random(N, K);
  Tensor<float> C = Tensor<float>::Zero(N, R);
  const nn::detail::WeightPart w = nn::detail::weight_part<float>(nn::detail::Team{0, 1}, true, R, K, N);
  Tensor<float> packed(w.total, 1);
  nn::detail::pack_weight_part<float, Eigen::RowMajor>(A.data(), R, w, nn::detail::Team{0, 1}, packed);
  const Index nr = Eigen::internal::gebp_traits<float, float>::nr;
  const nn::detail::Parts parts = nn::detail::split_for_threads(N, nr, 2 * nr);
  for (auto _ : state) {
    nn::detail::for_each_part(parts, [&](Index b0, Index n) {
      nn::detail::add_packed_product<float>(packed.data(), w.blocking, 0,
                                            nn::detail::PackedRows<float>::pack(w.blocking, x.middleRows(b0, n)), n,
                                            C.middleRows(b0, n));
    });
    benchmark::DoNotOptimize(C.data());
  }
  count_flops(state, N, K, R, parts.count);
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
  count_flops(state, N, K, R, Eigen::nbThreads());
}

// Packing the weight, once per sweep.
void PackWeight(benchmark::State& state) {
  const Index N = state.range(0), K = state.range(1), R = state.range(2);
  const Tensor<float> A = Tensor<float>::Random(R, K);
  const nn::detail::WeightPart w = nn::detail::weight_part<float>(nn::detail::Team{0, 1}, true, R, K, N);
  Tensor<float> packed(w.total, 1);
  for (auto _ : state) {
    nn::detail::pack_weight_part<float, Eigen::RowMajor>(A.data(), R, w, nn::detail::Team{0, 1}, packed);
    benchmark::DoNotOptimize(packed.data());
  }
}

// A weight's gradient over all frames, dW [R, N] += dGᵀ S with the T·B rows as the depth
// (nn/frames_product.hpp), with Eigen's product or our kernel. Args: K (T·B), R, N.
template <nn::detail::Kernel kernel>
void FramesProduct(benchmark::State& state) {
  const Index K = state.range(0), R = state.range(1), N = state.range(2);
  const nn::detail::Kernel before = nn::detail::product_kernel();
  if (nn::detail::set_product_kernel(kernel) != kernel) {
    state.SkipWithError("this build has no AVX-512");
    return;
  }
  const Tensor<float> G = Tensor<float>::Random(K, R), S = Tensor<float>::Random(K, N);
  Tensor<float> W = Tensor<float>::Zero(R, N);
  for (auto _ : state) {
    nn::detail::add_frames_product<float>(G, S, W);
    benchmark::DoNotOptimize(W.data());
  }
  nn::detail::set_product_kernel(before);
  count_flops(state, K, R, N, Eigen::nbThreads());
}

#ifdef MWAE_HAVE_DNNL
// oneDNN's matmul of a frame, C [N, R] = x [N, K] · Aᵀ, with A in the layout its primitive chose
// (format_tag::any, reordered once, as our weight is packed once a sweep), a cross-check of
// UnitSplitFrame at the same shapes. Args as above.
void OneDnnFrame(benchmark::State& state) {
  using dnnl::memory;
  using tag = memory::format_tag;
  const memory::dim N = state.range(0), K = state.range(1), R = state.range(2);
  dnnl::engine engine(dnnl::engine::kind::cpu, 0);
  dnnl::stream stream(engine);
  const auto f32 = memory::data_type::f32;
  const memory::desc x_desc({N, K}, f32, tag::ab), a_desc({K, R}, f32, tag::ba), c_desc({N, R}, f32, tag::ab);
  const dnnl::matmul::primitive_desc pd(dnnl::matmul::desc(x_desc, memory::desc({K, R}, f32, tag::any), c_desc),
                                        engine);
  const Tensor<float> A = Tensor<float>::Random(R, K), x = Tensor<float>::Random(N, K);
  Tensor<float> C = Tensor<float>::Zero(N, R);
  memory user_a(a_desc, engine, const_cast<float*>(A.data())), packed(pd.weights_desc(), engine);
  dnnl::reorder(user_a, packed).execute(stream, user_a, packed);
  memory xm(x_desc, engine, const_cast<float*>(x.data())), cm(c_desc, engine, C.data());
  const dnnl::matmul matmul(pd);
  for (auto _ : state) {
    matmul.execute(stream, {{DNNL_ARG_SRC, xm}, {DNNL_ARG_WEIGHTS, packed}, {DNNL_ARG_DST, cm}});
    stream.wait();
    benchmark::DoNotOptimize(C.data());
  }
  count_flops(state, N, K, R, Eigen::nbThreads());
}
BENCHMARK(OneDnnFrame)->Args({8, 1024, 3072})->Args({32, 1024, 3072})->Args({32, 256, 768})->UseRealTime();
#endif

BENCHMARK_TEMPLATE(FramesProduct, nn::detail::Kernel::eigen)
    ->Args({1568, 3072, 1024})
    ->Args({1568, 768, 256})
    ->Args({1568, 3072, 54})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK_TEMPLATE(FramesProduct, nn::detail::Kernel::tile)
    ->Args({1568, 3072, 1024})
    ->Args({1568, 768, 256})
    ->Args({1568, 3072, 54})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

BENCHMARK_TEMPLATE(UnitSplitFrame, nn::detail::Kernel::eigen)
    ->Args({8, 1024, 3072})
    ->Args({32, 1024, 3072})
    ->Args({32, 3072, 1024})
    ->Args({32, 256, 768})
    ->Args({1024, 1024, 1024})
    ->UseRealTime();
BENCHMARK_TEMPLATE(UnitSplitFrame, nn::detail::Kernel::tile)
    ->Args({8, 1024, 3072})
    ->Args({32, 1024, 3072})
    ->Args({32, 3072, 1024})
    ->Args({32, 256, 768})
    ->Args({1024, 1024, 1024})
    ->UseRealTime();
BENCHMARK(BatchSplitFrame)
    ->Args({8, 1024, 3072})
    ->Args({32, 1024, 3072})
    ->Args({32, 3072, 1024})
    ->Args({32, 256, 768})
    ->Args({1024, 1024, 1024})
    ->UseRealTime();
BENCHMARK(EigenFrame)
    ->Args({8, 1024, 3072})
    ->Args({32, 1024, 3072})
    ->Args({32, 3072, 1024})
    ->Args({1024, 1024, 1024})
    ->UseRealTime();
BENCHMARK(PackWeight)->Args({32, 1024, 3072})->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
