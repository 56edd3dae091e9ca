// motion-wae tape: the graph of one training step, to look at. A tiny model (H 8, T 3, the
// composed GRU ops) is drawn whole, as Graphviz DOT and JSON; a full-size one (H 256, T 50, batch
// 32) is summed up by op, with the fused GRU ops and with the composed ones side by side.

#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "apps/commands.hpp"
#include "autodiff/tape_graph.hpp"
#include "nn/io/atomic_file.hpp"

namespace app {

namespace {

namespace fs = std::filesystem;

constexpr long kFullBatch = 32;  // the full-size step's clips, as train's default

wae::TrainOptions options_of(long batch, std::uint64_t seed) {
  wae::TrainOptions options;
  options.batch = batch;
  options.seed = seed;
  return options;
}

// The parameters' leaves on the trainer's tape, by their dotted names.
ad::NodeNames parameter_names(wae::Trainer& trainer) {
  ad::NodeNames names;
  for (const auto& [name, p] : static_cast<const wae::SequentialWAE<float>&>(trainer.model()).parameters())
    names[p->var(trainer.tape()).id()] = name;
  return names;
}

}  // namespace

void add_tape_options(CLI::App& cmd, TapeArgs& a) {
  add_data_options(cmd, a.data);
  cmd.add_option("--out", a.out, "output folder (step.dot, step.json, summary.json)")->capture_default_str();
  cmd.add_option("--seed", a.seed, "random seed")->capture_default_str();
  cmd.add_option("--hidden", a.full_hidden, "H of the full-size model summed up")
      ->check(at_least(1))
      ->capture_default_str();
}

int run_tape(const TapeArgs& a) {
  fs::create_directories(a.out);
  wae::ModelConfig tiny;
  tiny.hidden = 8;
  tiny.latent = 4;
  tiny.frames = 3;
  tiny.fused = false;  // the composed ops: every product, gate and sum its own node
  const wae::MotionData data = load_data(a.data);
  tiny.dims = data.stats.dims();
  wae::Trainer small(tiny, options_of(2, a.seed), data);
  small.step();  // the trainer keeps the step's tape
  const ad::NodeNames names = parameter_names(small);
  const std::string dot = (fs::path(a.out) / "step.dot").string(), json = (fs::path(a.out) / "step.json").string();
  io::write_file_atomically(dot, ad::tape_dot(small.tape(), names));
  io::write_file_atomically(json, ad::tape_json(small.tape(), names).dump(1) + "\n");
  fmt::print("one training step of H {} Z {} T {} D {}, batch 2, composed GRU: {} nodes\n", tiny.hidden, tiny.latent,
             tiny.frames, tiny.dims, small.tape().size());
  fmt::print("graph       {} (render: dot -Tsvg {} -o step.svg)\n            {}\n", dot, dot, json);

  wae::ModelConfig full;
  full.hidden = a.full_hidden;
  full.dims = data.stats.dims();
  std::map<bool, ad::TapeSummary> summary;
  for (bool fused : {true, false}) {
    full.fused = fused;
    wae::Trainer trainer(full, options_of(kFullBatch, a.seed), data);
    trainer.step();
    summary[fused] = ad::tape_summary(trainer.tape());
  }
  fmt::print("\none training step of H {} Z {} T {} D {}, batch {}, by op:\n", full.hidden, full.latent, full.frames,
             full.dims, kFullBatch);
  fmt::print("{:<16} {:>14} {:>14} {:>14} {:>14}\n", "", "fused nodes", "fused memory", "composed nodes",
             "composed memory");
  const auto find = [&](bool fused, const std::string& op) -> const ad::OpSummary* {
    for (const ad::OpSummary& o : summary[fused].ops)
      if (o.op == op) return &o;
    return nullptr;
  };
  const auto cells = [](const ad::OpSummary* o) {
    return o ? fmt::format("{:>14} {:>14}", o->nodes, ad::format_bytes(o->bytes.total()))
             : fmt::format("{:>14} {:>14}", "", "");
  };
  std::vector<std::string> order;  // the composed step's ops, most memory first, then the fused ops alone
  for (const ad::OpSummary& o : summary[false].ops) order.push_back(o.op);
  for (const ad::OpSummary& o : summary[true].ops)
    if (!find(false, o.op)) order.push_back(o.op);
  for (const std::string& op : order) fmt::print("{:<16} {} {}\n", op, cells(find(true, op)), cells(find(false, op)));
  fmt::print("{:<16} {:>14} {:>14} {:>14} {:>14}\n", "all", summary[true].nodes,
             ad::format_bytes(summary[true].bytes.total()), summary[false].nodes,
             ad::format_bytes(summary[false].bytes.total()));

  nlohmann::json j = {{"fused", ad::summary_json(summary[true])},
                      {"composed", ad::summary_json(summary[false])},
                      {"hidden", full.hidden},
                      {"frames", full.frames},
                      {"batch", kFullBatch}};
  const std::string path = (fs::path(a.out) / "summary.json").string();
  io::write_file_atomically(path, j.dump(2) + "\n");
  fmt::print("summary     {}\n", path);
  return 0;
}

}  // namespace app
