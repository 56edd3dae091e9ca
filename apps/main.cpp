// motion-wae: train, sample, reconstruct, interpolate, analogy, evaluate, predict, complete, denoise,
// view, tape, recognizer, bench, demo.
//   motion-wae <command> --help   lists a command's options and their defaults.

#include <csignal>
#include <cstdio>
#include <exception>

#ifdef __GLIBC__
#include <malloc.h>
#endif

#include <fmt/format.h>

#include <CLI/CLI.hpp>
#include <Eigen/Core>

#include "apps/commands.hpp"
#include "apps/flag_names.hpp"
#include "nn/distributed/communicator.hpp"
#include "nn/packed_product.hpp"

namespace app {

void set_threads(int threads) {
  if (threads > 0) Eigen::setNbThreads(threads);
}

// Eigen's products allocate their packing buffers (up to a few MB) at every call. By default glibc
// maps the larger ones fresh and trims freed memory back to the system, so every training step
// page-faults those buffers in again: about 200 faults and 9% of a step at H = 256 on this VM.
// Keeping them in the heap makes a repeated step fault nothing (perf stat -e page-faults).
void keep_freed_memory() {
#ifdef __GLIBC__
  mallopt(M_MMAP_THRESHOLD, 32 << 20);
  mallopt(M_TRIM_THRESHOLD, 1 << 30);
#endif
}

}  // namespace app

int main(int argc, char** argv) {
  app::keep_freed_memory();
  // A write beyond the file-size limit (ulimit -f) then fails as a full disk does, and is reported
  // naming its file, instead of killing the program mid-write.
  std::signal(SIGXFSZ, SIG_IGN);
  CLI::App cli{"motion-wae: a sequential Wasserstein autoencoder for human motion"};
  cli.require_subcommand(1);

  app::TrainArgs train;
  app::add_train_options(*cli.add_subcommand("train", "train a model (synthetic motions unless --data)"), train);

  app::GenerateArgs sample, reconstruct, interpolate;
  CLI::App* sample_cmd = cli.add_subcommand("sample", "decode random points of the prior into motions");
  app::add_generate_options(*sample_cmd, sample, "out/sample");
  sample_cmd->add_option("--count", sample.count, "motions to sample")->check(app::at_least(1))->capture_default_str();
  sample_cmd->add_option("--action", sample.action,
                         "samples of one action: draws of a Gaussian fitted to the codes of its training clips (read "
                         "from --data)");
  sample_cmd->add_flag("--fitted-codes", sample.fitted_codes,
                       "with --action, a conditional model too decodes draws of a Gaussian fitted to the codes of the "
                       "action's training clips (under its label), not prior draws");
  sample_cmd
      ->add_option("--temperature", sample.temperature,
                   "the spread of the draws: N(0, t² I) (and the fitted Gaussian's about its mean, t² Σ); below 1, "
                   "fewer unusual samples for less variety")
      ->check(app::more_than(0))
      ->capture_default_str();
  app::add_data_options(*sample_cmd, sample.data);

  reconstruct.count = 4;
  CLI::App* reconstruct_cmd = cli.add_subcommand("reconstruct", "encode and decode clips of the test subjects");
  app::add_generate_options(*reconstruct_cmd, reconstruct, "out/reconstruct");
  app::add_data_options(*reconstruct_cmd, reconstruct.data);
  reconstruct_cmd->add_option("--count", reconstruct.count, "random clips (without --clips)")
      ->check(app::at_least(1))
      ->capture_default_str();
  reconstruct_cmd->add_option("--clips", reconstruct.clips, "clips SEQUENCE:START,... of the test sequences");

  CLI::App* interpolate_cmd = cli.add_subcommand("interpolate", "decode the way between the codes of two clips");
  app::add_generate_options(*interpolate_cmd, interpolate, "out/interpolate");
  app::add_data_options(*interpolate_cmd, interpolate.data);
  interpolate_cmd->add_option("--clips", interpolate.clips, "two clips SEQUENCE:START,SEQUENCE:START (default random)");
  interpolate_cmd->add_option("--steps", interpolate.steps, "codes along the way, ends included")
      ->check(CLI::Range(2L, 1000L))
      ->capture_default_str();

  app::GenerateArgs analogy;
  CLI::App* analogy_cmd = cli.add_subcommand("analogy", "decode z_C + (z_B - z_A): C changed as B differs from A");
  app::add_generate_options(*analogy_cmd, analogy, "out/analogy");
  app::add_data_options(*analogy_cmd, analogy.data);
  for (int k = 0; k < 3; ++k)
    analogy_cmd
        ->add_option(std::string("--") + "abc"[k], analogy.analogy[k],
                     "a clip SUBJECT/ACTION_TAKE:START (25 Hz frames)")
        ->capture_default_str();

  app::EvaluateArgs evaluate;
  app::add_evaluate_options(*cli.add_subcommand("evaluate", "score a model on held-out subjects and its samples"),
                            evaluate);
  app::PredictArgs predict;
  app::add_predict_options(
      *cli.add_subcommand("predict", "continue the test subjects' motion: fit a code to the frames seen"), predict);
  app::RepairArgs complete, denoise;
  complete.out = "out/complete";
  CLI::App* complete_cmd =
      cli.add_subcommand("complete", "fill missing joints or frames of held-out clips from the manifold");
  app::add_repair_options(*complete_cmd, complete);
  complete_cmd->add_option("--joints", complete.joints, "missing joints: legs, arms, or joint names (LeftLeg,...)");
  complete_cmd->add_option("--gap", complete.gap, "missing frames START,LENGTH");
  complete_cmd
      ->add_option("--rounds", complete.rounds,
                   "rounds of encoding and decoding that fill the missing part "
                   "before the fit (0: the fit starts from the baseline)")
      ->check(CLI::Range(0L, 10000L))
      ->capture_default_str();
  denoise.out = "out/denoise";
  CLI::App* denoise_cmd =
      cli.add_subcommand("denoise", "project held-out clips under Gaussian noise onto the manifold");
  app::add_repair_options(*denoise_cmd, denoise);
  denoise_cmd->add_option("--sigmas", denoise.sigmas, "noise standard deviations (normalized units), comma-separated")
      ->capture_default_str();
  app::ViewArgs view;
  app::add_view_options(*cli.add_subcommand("view", "write view.html: a page that plays a folder's BVH files in 3D"),
                        view);
  app::TapeArgs tape;
  app::add_tape_options(
      *cli.add_subcommand("tape", "write the graph of one training step (DOT, JSON) and its memory by op"), tape);
  app::RecognizerArgs recognizer;
  app::add_recognizer_options(*cli.add_subcommand("recognizer", "the action recognizer that judges samples"),
                              recognizer);
  app::BenchArgs bench;
  app::add_bench_options(
      *cli.add_subcommand("bench", "time a training step against this machine's matrix-product ceiling"), bench);
  app::DemoArgs demo;
  app::add_demo_options(
      *cli.add_subcommand("demo", "train on the synthetic motions, then sample, reconstruct, evaluate"), demo);

  try {
    cli.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return cli.exit(e);
  }
  try {
    // An unknown MWAE_KERNEL is an error here, before any thread of the products reads it.
    nn::detail::product_kernel();
    // mpirun -np N: a run of N ranks shares one training (docs/distributed.md); the other commands
    // would each do all the work and write the same files.
    if (nn::launched_as_one_of_many() && !cli.got_subcommand("train") && !cli.got_subcommand("bench"))
      throw std::runtime_error(
          fmt::format("{}: only train and bench run as several processes (mpirun -np N); run it "
                      "as one process",
                      cli.get_subcommands().front()->get_name()));
    if (cli.got_subcommand("train")) return app::run_train(train);
    if (cli.got_subcommand("sample")) return app::run_sample(sample);
    if (cli.got_subcommand("reconstruct")) return app::run_reconstruct(reconstruct);
    if (cli.got_subcommand("interpolate")) return app::run_interpolate(interpolate);
    if (cli.got_subcommand("analogy")) return app::run_analogy(analogy);
    if (cli.got_subcommand("evaluate")) return app::run_evaluate(evaluate);
    if (cli.got_subcommand("predict")) return app::run_predict(predict);
    if (cli.got_subcommand("complete")) return app::run_complete(complete);
    if (cli.got_subcommand("denoise")) return app::run_denoise(denoise);
    if (cli.got_subcommand("view")) return app::run_view(view);
    if (cli.got_subcommand("tape")) return app::run_tape(tape);
    if (cli.got_subcommand("recognizer")) return app::run_recognizer(recognizer);
    if (cli.got_subcommand("bench")) return app::run_bench(bench);
    if (cli.got_subcommand("demo")) return app::run_demo(demo);
  } catch (const CLI::ParseError& e) {
    return cli.exit(e);
  } catch (const std::exception& e) {
    // One rank's error ends every rank: the others would wait for it in their next message.
    if (nn::Communicator* ranks = nn::Communicator::several()) {
      fmt::print(stderr, "error ({}): {}\n", ranks->name(), app::with_flags(e.what()));
      std::fflush(stderr);
      ranks->abort(1);
    }
    fmt::print(stderr, "error: {}\n", app::with_flags(e.what()));
    return 1;
  }
  return 0;
}
