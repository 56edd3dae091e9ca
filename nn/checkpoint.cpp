#include "nn/checkpoint.hpp"

#include <algorithm>
#include <charconv>
#include <limits>
#include <locale>
#include <set>
#include <sstream>
#include <stdexcept>

#include <fmt/format.h>

namespace nn {

namespace {

constexpr std::size_t kMaxListed = 8;  // problems listed in one error; the rest are counted

const std::string& metadata_value(const SafetensorsFile& file, const std::string& key) {
  const auto it = file.metadata().find(key);
  if (it == file.metadata().end())
    throw std::runtime_error(fmt::format(
        "{}: not a training checkpoint: its metadata has no '{}' (a parameters-only file loads with load_parameters)",
        file.path(), key));
  return it->second;
}

}  // namespace

void check_checkpoint_tensors(const SafetensorsFile& file,
                              const std::vector<std::pair<std::string, std::vector<std::int64_t>>>& expected,
                              const std::vector<std::string>& skipped_prefixes) {
  std::vector<std::string> problems;
  std::set<std::string> wanted;
  for (const auto& [name, shape] : expected) {
    wanted.insert(name);
    const TensorInfo* t = file.find(name);
    if (!t)
      problems.push_back(fmt::format("tensor '{}' {} is missing", name, shape_text(shape)));
    else if (t->shape != shape)
      problems.push_back(fmt::format("tensor '{}' has shape {} in the file, the model expects {}", name,
                                     shape_text(t->shape), shape_text(shape)));
  }
  for (const TensorInfo& t : file.tensors()) {
    const bool skipped = std::any_of(skipped_prefixes.begin(), skipped_prefixes.end(), [&](const std::string& prefix) {
      return t.name.compare(0, prefix.size(), prefix) == 0;
    });
    if (!skipped && !wanted.count(t.name))
      problems.push_back(fmt::format("tensor '{}' {} is not in the model", t.name, shape_text(t.shape)));
  }
  if (problems.empty()) return;
  std::string message = fmt::format("{}: does not fit the model:", file.path());
  for (std::size_t k = 0; k < problems.size() && k < kMaxListed; ++k) message += "\n  " + problems[k];
  if (problems.size() > kMaxListed) message += fmt::format("\n  ... and {} more", problems.size() - kMaxListed);
  throw std::runtime_error(message);
}

void check_parameter_shape(const std::string& name, const std::vector<std::int64_t>& shape, std::int64_t size) {
  // The product, stopped once it exceeds `size` (so it never overflows).
  bool fits = size >= 0, has_zero = false;
  for (std::int64_t d : shape) {
    fits = fits && d >= 0;
    has_zero = has_zero || d == 0;
  }
  std::int64_t product = has_zero ? 0 : 1;
  for (std::int64_t d : shape)
    if (fits && !has_zero) {
      if (product > size / d)
        fits = false;
      else
        product *= d;
    }
  if (!fits || product != size)
    throw std::invalid_argument(
        fmt::format("parameter '{}': its torch shape {} does not hold its {} values", name, shape_text(shape), size));
}

void check_user_metadata(const std::map<std::string, std::string>& metadata) {
  for (const char* key : {"step", "rng"})
    if (metadata.count(key))
      throw std::invalid_argument(fmt::format("save_checkpoint: the metadata key '{}' is the checkpoint's own", key));
}

std::string rng_state_text(const std::mt19937_64& rng) {
  std::ostringstream out;
  out.imbue(std::locale::classic());  // no digit grouping, whatever the global locale
  out << rng;
  return out.str();
}

std::mt19937_64 checkpoint_rng(const SafetensorsFile& file) {
  std::istringstream in(metadata_value(file, "rng"));
  in.imbue(std::locale::classic());
  std::mt19937_64 rng;
  in >> rng;
  if (in.fail() || !(in >> std::ws).eof())
    throw std::runtime_error(
        fmt::format("{}: metadata 'rng' is not the state of a std::mt19937_64 (312 integers)", file.path()));
  return rng;
}

long checkpoint_step(const SafetensorsFile& file) {
  const std::string& text = metadata_value(file, "step");
  long step = -1;
  const auto [end, error] = std::from_chars(text.data(), text.data() + text.size(), step);
  if (error != std::errc() || end != text.data() + text.size() || step < 0)
    throw std::runtime_error(fmt::format("{}: metadata 'step' is '{}', not a non-negative integer", file.path(), text));
  return step;
}

}  // namespace nn
