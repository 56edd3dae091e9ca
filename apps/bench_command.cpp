// motion-wae bench: the time of one training step (forward, backward, clipping, Adam) of the model
// at a given size, its peak memory, and its arithmetic rate as a fraction of the machine's FMA peak
// (nn/fma_peak.hpp) and of Eigen's square product, both measured in the same run, with the read
// bandwidth of memory and of the cache (nn/read_bandwidth.hpp), the roofline's other ceilings.
// bench/compare.sh sets it side by side with PyTorch.

#include <sys/resource.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <memory>
#include <random>
#include <vector>

#include <fmt/format.h>
#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "apps/commands.hpp"
#include "nn/fma_peak.hpp"
#include "nn/io/atomic_file.hpp"
#include "nn/packed_product.hpp"
#include "nn/read_bandwidth.hpp"
#include "wae/model/code_fit.hpp"
#include "wae/model/trained_model.hpp"

namespace app {

namespace {

using Clock = std::chrono::steady_clock;

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

double peak_rss_mb() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return double(u.ru_maxrss) / 1024.0;  // Linux reports KiB
}

// Floating-point operations of one training step, counting the matrix products only (they are all
// but a few percent of the work). Forward, per frame and clip: the encoder's GRU takes 2·3H·(D + H),
// the decoder's the same plus 2·H·D for its readout; z and h₀ take 2·H·Z each per clip. The backward
// pass does two products per forward product (one for the input's gradient, one for the weight's),
// so a step is three times the forward count.
double step_flop(const wae::ModelConfig& c, long batch) {
  const double B = double(batch), T = double(c.frames), D = double(c.dims), H = double(c.hidden), Z = double(c.latent);
  const double gru = 2.0 * 3.0 * H * (D + H);
  const double forward = B * T * (2.0 * gru + 2.0 * H * D) + B * 2.0 * (2.0 * H * Z);
  return 3.0 * forward;
}

// The machine's matrix-product rate: Eigen's float GEMM on square n × n operands (the shape it runs
// fastest), the best of `repeats` products after one warm-up (a ceiling: what the machine can do
// when nothing else in the shared machine gets in the way).
double gemm_gflops(long n, int repeats) {
  using Matrix = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
  const Matrix a = Matrix::Random(n, n), b = Matrix::Random(n, n);
  Matrix c(n, n);
  c.noalias() = a * b;
  std::vector<double> seconds;
  for (int r = 0; r < repeats; ++r) {
    const auto t0 = Clock::now();
    c.noalias() = a * b;
    seconds.push_back(std::chrono::duration<double>(Clock::now() - t0).count());
  }
  if (!std::isfinite(c(0, 0))) throw std::runtime_error("bench: the GEMM ceiling produced a non-finite value");
  return 2.0 * double(n) * double(n) * double(n) / *std::min_element(seconds.begin(), seconds.end()) / 1e9;
}

}  // namespace

void add_bench_options(CLI::App& cmd, BenchArgs& a) {
  add_data_options(cmd, a.data);
  add_model_options(cmd, a.config);
  cmd.add_option("--batch", a.batch, "clips a batch")->check(CLI::Range(2L, 1L << 20))->capture_default_str();
  cmd.add_option("--steps", a.steps, "timed training steps")->check(CLI::Range(1L, 1L << 20))->capture_default_str();
  cmd.add_option("--warmup", a.warmup, "untimed steps first (buffers grow to size)")
      ->check(at_least(0))
      ->capture_default_str();
  cmd.add_option("--threads", a.threads, "threads for the matrix products (0: the default)")
      ->check(at_least(0))
      ->capture_default_str();
  cmd.add_option("--gemm-size", a.gemm_size, "n of the n × n × n product that sets the ceiling")
      ->check(CLI::Range(64L, 8192L))
      ->capture_default_str();
  cmd.add_option("--kernel", a.kernel,
                 "the float products' kernel: eigen (Eigen's gebp) or tile (ours, AVX-512; default: MWAE_KERNEL's, "
                 "else tile where the build has AVX-512)")
      ->check(CLI::IsMember({"eigen", "tile"}));
  cmd.add_option("--out", a.out, "output folder (bench.json)")->capture_default_str();
  cmd.add_option("--seed", a.seed, "random seed")->capture_default_str();
  cmd.add_flag("--json", a.json, "print the results as one JSON object on the last line");
  cmd.add_flag("--inference", a.inference,
               "time the model's inference instead: decoding 1,000 prior samples (sample), encoding and decoding 256 "
               "clips (reconstruct, evaluate), and iterations of predict's code fit (120 windows × 4 starts)");
  cmd.add_option("--fit-iterations", a.fit_iterations, "with --inference: timed iterations of the code fit")
      ->check(CLI::Range(1L, 10000L))
      ->capture_default_str();
}

namespace {

// Seconds of `work()`, the median of `repeats` runs after one untimed run.
template <typename F>
double median_seconds(int repeats, F work) {
  work();
  std::vector<double> s;
  for (int r = 0; r < repeats; ++r) {
    const auto t0 = Clock::now();
    work();
    s.push_back(std::chrono::duration<double>(Clock::now() - t0).count());
  }
  return median(s);
}

// The model's part of the inference commands, on a fresh model of the given size (the time does not
// depend on the weights' values): what bench/torch_wae.py --inference does in PyTorch.
int run_inference_bench(const BenchArgs& a, const wae::MotionData& data, const wae::ModelConfig& config) {
  std::mt19937_64 rng(a.seed);
  const wae::TrainedModel m{config, data.stats, data.actions, std::make_unique<wae::SequentialWAE<float>>(config, rng)};
  const long T = config.frames, D = config.dims, K = T * 4 / 5;  // predict's 40 seen frames of 50
  fmt::print("bench: inference of H {} Z {} T {} D {}, {} thread(s)\n", config.hidden, config.latent, T, D,
             Eigen::nbThreads());
  const ad::Tensor<float> codes = wae::prior_samples(1000, config.latent, rng);
  const double decode_s = median_seconds(3, [&] { m.decode_normalized(codes); });
  std::vector<wae::Frames> clips;
  for (int k = 0; k < 256; ++k) clips.push_back(wae::Frames::Random(T, D));
  const double reconstruct_s = median_seconds(3, [&] { m.decode_normalized(m.encode(clips)); });
  // predict: every window of the 15 actions × 8 Martinez windows, each with 4 starts, in one fit.
  std::vector<wae::Frames> windows(clips.begin(), clips.begin() + 120), seen;
  for (std::size_t k = 0; k < windows.size(); ++k) {
    wae::Frames mask = wae::Frames::Zero(T, D);
    mask.topRows(K).setOnes();
    seen.push_back(mask);
  }
  const ad::Tensor<float> starts = wae::prior_samples(120 * 4, config.latent, rng);
  wae::CodeFitOptions fit;
  fit.iterations = int(a.fit_iterations);
  const double fit_s = median_seconds(1, [&] { wae::fit_codes(m, windows, seen, starts, fit); });
  const double per_iteration_ms = 1e3 * fit_s / double(a.fit_iterations);
  fmt::print("{:<36}{:>12.1f}\n{:<36}{:>12.1f}\n{:<36}{:>12.1f}\n{:<36}{:>12.1f}\n", "decode 1000 codes, ms",
             1e3 * decode_s, "encode and decode 256 clips, ms", 1e3 * reconstruct_s,
             "code fit, ms an iteration (480 codes)", per_iteration_ms, "code fit, predict's 200 iterations, s",
             per_iteration_ms * 200 / 1e3);
  const nlohmann::json j = {{"framework", "motion-wae"},
                            {"mode", "inference"},
                            {"hidden", config.hidden},
                            {"latent", config.latent},
                            {"frames", T},
                            {"dims", D},
                            {"threads", Eigen::nbThreads()},
                            {"decode_1000_ms", 1e3 * decode_s},
                            {"reconstruct_256_ms", 1e3 * reconstruct_s},
                            {"fit_iteration_ms", per_iteration_ms},
                            {"fit_codes", 480},
                            {"fit_iterations", a.fit_iterations}};
  std::filesystem::create_directories(a.out);
  const std::string path = (std::filesystem::path(a.out) / "bench_inference.json").string();
  io::write_file_atomically(path, j.dump(2) + "\n");
  fmt::print("results in {}\n", path);
  if (a.json) fmt::print("{}\n", j.dump());
  return 0;
}

}  // namespace

int run_bench(const BenchArgs& a) {
  set_threads(a.threads);
  namespace pp = nn::detail;
  if (!a.kernel.empty()) {
    const pp::Kernel want = a.kernel == "tile" ? pp::Kernel::tile : pp::Kernel::eigen;
    if (pp::set_product_kernel(want) != want)
      throw std::runtime_error("--kernel tile: this build has no AVX-512 (MWAE_NATIVE=OFF or another processor)");
  }
  const std::string kernel = pp::kernel_name(pp::product_kernel());
  const wae::MotionData data = load_data(a.data);
  wae::ModelConfig config = a.config;
  config.dims = data.stats.dims();
  if (a.inference) {
    if (nn::launched_as_one_of_many())
      throw std::runtime_error("bench --inference runs as one process, not under mpirun");
    return run_inference_bench(a, data, config);
  }
  wae::TrainOptions options;
  options.batch = a.batch;
  options.seed = a.seed;
  // Under mpirun, one rank of a data-parallel step (docs/distributed.md); rank 0 reports.
  nn::Communicator& ranks = nn::Communicator::world();
  wae::Trainer trainer(config, options, data, ranks);

  if (ranks.is_root())
    fmt::print(
        "bench: training step of H {} Z {} T {} D {}, batch {}, {} parameters, {} process(es) × {} thread(s), {}, "
        "kernel {}\n",
        config.hidden, config.latent, config.frames, config.dims, a.batch, trainer.model().parameter_count(),
        ranks.size(), Eigen::nbThreads(), config.fused ? "fused GRU" : "composed GRU", kernel);
  for (long s = 0; s < a.warmup; ++s) trainer.step();
  std::vector<double> ms, exchange_ms, forward_ms, backward_ms, update_ms;
  for (long s = 0; s < a.steps; ++s) {
    const auto t0 = Clock::now();
    const wae::StepLosses l = trainer.step();
    ms.push_back(std::chrono::duration<double, std::milli>(Clock::now() - t0).count());
    exchange_ms.push_back(1e3 * l.exchange_seconds);
    forward_ms.push_back(1e3 * l.forward_seconds);
    backward_ms.push_back(1e3 * l.backward_seconds);
    update_ms.push_back(1e3 * l.update_seconds);
  }
  if (!ranks.is_root()) return 0;
  const double rss = peak_rss_mb();  // before the ceiling's operands exist
  const double step_ms = median(ms);
  const double flop = step_flop(config, a.batch);
  const double rate = flop / (step_ms * 1e-3) / 1e9;
  const double ceiling = gemm_gflops(a.gemm_size, 10);

  // The peak on as many threads as the products ran on, and on one (what a core can do).
  const nn::FmaPeak peak = nn::measure_fma_peak(Eigen::nbThreads()), core = nn::measure_fma_peak(1);
  // The roofline's other ceilings, on the same threads: memory (an array far beyond any cache) and
  // an 8 MiB array, which the last-level cache holds as it holds a frame's packed weight (H 1024:
  // 12 MB) from one frame to the next.
  const nn::ReadBandwidth memory = nn::measure_read_bandwidth(Eigen::nbThreads(), std::size_t(256) << 20),
                          cache = nn::measure_read_bandwidth(Eigen::nbThreads(), std::size_t(8) << 20);

  fmt::print("{:<28}{:>12.2f}\n{:<28}{:>12.2f}\n{:<28}{:>12.1f}\n{:<28}{:>12.2f}\n{:<28}{:>12.1f}\n",
             "ms a step (median)", step_ms, "ms a step (min)", *std::min_element(ms.begin(), ms.end()),
             "peak resident MiB", rss, "GFLOP a step", flop / 1e9, "GFLOP/s", rate);
  fmt::print(
      "{:<28}{:>12.1f}\n{:<28}{:>12.1f}\n{:<28}{:>11.0f}%\n{:<28}{:>12.1f}\n{:<28}{:>11.0f}%\n{:<28}{:>11.0f}%\n",
      fmt::format("FMA peak, {} thread(s)", peak.threads), peak.gflops,
      fmt::format("FMA peak, 1 thread ({})", core.isa), core.gflops, "step, of the peak", 100.0 * rate / peak.gflops,
      fmt::format("GEMM {}³ GFLOP/s", a.gemm_size), ceiling, "GEMM, of the peak", 100.0 * ceiling / peak.gflops,
      "step, of the GEMM", 100.0 * rate / ceiling);
  fmt::print("{:<28}{:>12.1f}\n{:<28}{:>12.1f}\n{:<28}{:>12.1f}\n", "read GB/s, memory (256 MiB)", memory.gbps,
             "read GB/s, cache (8 MiB)", cache.gbps, "ridge, FLOP a memory byte", peak.gflops / memory.gbps);
  fmt::print("{:<28}{:>12.2f}\n{:<28}{:>12.2f}\n{:<28}{:>12.2f}\n{:<28}{:>12.2f}\n", "ms exchanging (median)",
             median(exchange_ms), "ms forward (median)", median(forward_ms), "ms backward (median)",
             median(backward_ms), "ms update (median)", median(update_ms));

  const nlohmann::json j = {
      {"framework", "motion-wae"},
      {"hidden", config.hidden},
      {"latent", config.latent},
      {"frames", config.frames},
      {"dims", config.dims},
      {"batch", a.batch},
      {"parameters", trainer.model().parameter_count()},
      {"fused", config.fused},
      {"kernel", kernel},
      {"threads", Eigen::nbThreads()},
      {"processes", ranks.size()},
      {"exchange_ms_per_step_median", median(exchange_ms)},
      // the step's phases (wae::StepLosses): the rest of a step is drawing the batch
      {"phase_ms_median",
       {{"forward", median(forward_ms)}, {"backward", median(backward_ms)}, {"update", median(update_ms)}}},
      {"steps", a.steps},
      {"ms_per_step_median", step_ms},
      {"ms_per_step_min", *std::min_element(ms.begin(), ms.end())},
      {"ms_per_step", ms},
      {"peak_rss_mb", rss},
      {"gflop_per_step", flop / 1e9},
      {"gflops", rate},
      {"gemm_size", a.gemm_size},
      {"gemm_ceiling_gflops", ceiling},
      {"ceiling_fraction", rate / ceiling},
      // the machine's FMA peak on the products' threads and on one, and the
      // fractions of it the step and Eigen's square product reach
      {"peak_gflops", peak.gflops},
      {"peak_gflops_one_thread", core.gflops},
      {"peak_isa", core.isa},
      {"peak_fraction", rate / peak.gflops},
      {"gemm_peak_fraction", ceiling / peak.gflops},
      // the read bandwidth on the same threads, from memory and from the cache (nn/read_bandwidth.hpp)
      {"memory_gbps", memory.gbps},
      {"cache_gbps", cache.gbps}};
  std::filesystem::create_directories(a.out);
  const std::string path = (std::filesystem::path(a.out) / "bench.json").string();
  io::write_file_atomically(path, j.dump(2) + "\n");
  fmt::print("results in {}\n", path);
  if (a.json) fmt::print("{}\n", j.dump());
  return 0;
}

}  // namespace app
