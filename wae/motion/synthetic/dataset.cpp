// The synthetic data set on disk: each sequence's seeds, the H3.6M text format, the folder of files.

#include <fmt/format.h>

#include <algorithm>
#include <filesystem>
#include <stdexcept>

#include "nn/io/atomic_file.hpp"
#include "wae/motion/synthetic.hpp"
#include "wae/motion/synthetic/random.hpp"

namespace wae {

namespace {

// 7 decimals, as the captured files; exact zeros as "0.0000000".
void append_value(std::string& out, double x) {
  if (x == 0.0) {
    out += "0.0000000";
    return;
  }
  out += fmt::format("{:.7f}", x);
}

}  // namespace

std::string format_expmap_text(const Frames& frames) {
  if (frames.cols() != kFrameDims)
    throw std::invalid_argument(fmt::format("format_expmap_text: frames must be [T, {}], got [{}, {}]", kFrameDims,
                                            frames.rows(), frames.cols()));
  if (!frames.allFinite()) throw std::invalid_argument("format_expmap_text: frames hold a NaN or an infinity");
  std::string out;
  out.reserve(static_cast<std::size_t>(frames.rows()) * 700);
  for (Eigen::Index t = 0; t < frames.rows(); ++t) {
    for (int d = 0; d < kFrameDims; ++d) {
      if (d > 0) out += ',';
      append_value(out, frames(t, d));
    }
    out += '\n';
  }
  return out;
}

void write_expmap_file(const std::string& path, const Frames& frames) {
  io::write_file_atomically(path, format_expmap_text(frames));
}

Frames synthetic_sequence(const SyntheticOptions& options, int subject, const std::string& action, int k) {
  using synthetic::mix;
  const std::uint64_t person = mix(options.seed, static_cast<std::uint64_t>(subject));
  std::mt19937_64 style_rng(person);
  const MotionStyle style = random_style(style_rng);
  std::mt19937_64 rng(mix(mix(person, synthetic::hash_string(action)), static_cast<std::uint64_t>(k)));
  return synthesize(action, action == "walking" ? options.walking_seconds : options.other_seconds, rng, style);
}

void write_synthetic_dataset(const std::string& dir, const SyntheticOptions& options) {
  if (options.sequences < 1)
    throw std::invalid_argument(
        fmt::format("write_synthetic_dataset: sequences must be >= 1, got {}", options.sequences));
  if (options.subjects.empty() || options.actions.empty())
    throw std::invalid_argument("write_synthetic_dataset: no subjects or no actions");
  for (int s : options.subjects)
    if (s < 0) throw std::invalid_argument(fmt::format("write_synthetic_dataset: subject {} is negative", s));
  for (const std::string& a : options.actions)
    if (std::find(synthetic_actions().begin(), synthetic_actions().end(), a) == synthetic_actions().end())
      throw std::invalid_argument(
          fmt::format("write_synthetic_dataset: unknown action '{}'; the synthetic actions are: {}", a,
                      fmt::join(synthetic_actions(), ", ")));
  for (int subject : options.subjects) {
    const std::filesystem::path folder = std::filesystem::path(dir) / fmt::format("S{}", subject);
    std::error_code ec;
    std::filesystem::create_directories(folder, ec);
    if (ec)
      throw std::runtime_error(
          fmt::format("write_synthetic_dataset: cannot create {}: {}", folder.string(), ec.message()));
    for (const std::string& action : options.actions)
      for (int k = 1; k <= options.sequences; ++k)
        write_expmap_file((folder / fmt::format("{}_{}.txt", action, k)).string(),
                          synthetic_sequence(options, subject, action, k));
  }
}

}  // namespace wae
