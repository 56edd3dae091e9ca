// Martinez et al.'s preprocessing; see normalization.hpp.
#include "wae/motion/normalization.hpp"

#include <fmt/format.h>

#include <cmath>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <type_traits>

namespace wae {

namespace {

std::string sizes(const Normalization& n) {
  return fmt::format("mean [{}], std [{}], used {}, ignored {}", n.mean.size(), n.std.size(), n.used.size(),
                     n.ignored.size());
}

template <typename V>
V field(const nlohmann::json& j, const char* name) {
  if (!j.contains(name)) throw std::runtime_error(fmt::format("normalization JSON: field '{}' is missing", name));
  // nlohmann converts a float to int by a cast, undefined beyond int's range (found by fuzzing):
  // the indices must be whole numbers, in range, before they are converted.
  if constexpr (std::is_same_v<V, std::vector<int>>) {
    const nlohmann::json& list = j.at(name);
    for (std::size_t k = 0; list.is_array() && k < list.size(); ++k)
      if (!list[k].is_number_integer() || list[k].get<long long>() < 0 || list[k].get<long long>() > 1 << 20)
        throw std::runtime_error(
            fmt::format("normalization JSON: {}[{}] = {} is not a dimension index", name, k, list[k].dump()));
  }
  try {
    return j.at(name).get<V>();
  } catch (const nlohmann::json::exception& e) {
    throw std::runtime_error(
        fmt::format("normalization JSON: field '{}' is not a list of numbers ({})", name, e.what()));
  }
}

}  // namespace

Normalization Normalization::fit(const std::vector<Sequence>& sequences, double min_std) {
  Eigen::Index n = 0;
  const Eigen::Index values = sequences.empty() ? 0 : sequences.front().frames.cols();
  for (const Sequence& s : sequences) {
    if (s.frames.cols() != values) {
      throw std::invalid_argument(fmt::format("Normalization::fit: {} has {} values a frame, {} has {}",
                                              sequence_name(s), s.frames.cols(), sequence_name(sequences.front()),
                                              values));
    }
    n += s.frames.rows();
  }
  if (n == 0) throw std::invalid_argument("Normalization::fit: no frames to take statistics from");

  // Two passes (mean, then squared deviations): the one-pass Σx² − N·mean² cancels on dims whose
  // spread is far below their mean, and 1e-4 is the threshold that decides which dims exist.
  Normalization out;
  out.mean = Eigen::RowVectorXd::Zero(values);
  for (const Sequence& s : sequences) out.mean += s.frames.colwise().sum();
  out.mean /= static_cast<double>(n);
  Eigen::RowVectorXd sq = Eigen::RowVectorXd::Zero(values);
  for (const Sequence& s : sequences) sq += (s.frames.rowwise() - out.mean).array().square().matrix().colwise().sum();
  // Population std (divide by N), as numpy's np.std in Martinez et al.'s code.
  out.std = (sq / static_cast<double>(n)).array().sqrt().matrix();
  for (int d = 0; d < values; ++d) {
    if (out.std(d) < min_std) {
      out.std(d) = 1.0;
      out.ignored.push_back(d);
    } else {
      out.used.push_back(d);
    }
  }
  return out;
}

Frames Normalization::normalize(const Frames& raw) const {
  if (raw.cols() != values()) {
    throw std::invalid_argument(
        fmt::format("Normalization::normalize: frames have {} values, the statistics {}", raw.cols(), values()));
  }
  Frames out(raw.rows(), dims());
  // x̂_d = (x_d − mean_d) / std_d for the used dims d only.
  for (int k = 0; k < dims(); ++k) {
    const int d = used[static_cast<std::size_t>(k)];
    out.col(k) = (raw.col(d).array() - mean(d)) / std(d);
  }
  return out;
}

Frames Normalization::unnormalize(const Frames& normalized) const {
  if (normalized.cols() != dims()) {
    throw std::invalid_argument(fmt::format("Normalization::unnormalize: frames have {} dims, the statistics use {}",
                                            normalized.cols(), dims()));
  }
  // x_d = x̂_d · std_d + mean_d on the used dims; an ignored dim is its mean.
  Frames out = mean.replicate(normalized.rows(), 1);
  for (int k = 0; k < dims(); ++k) {
    const int d = used[static_cast<std::size_t>(k)];
    out.col(d) = normalized.col(k).array() * std(d) + mean(d);
  }
  return out;
}

std::string Normalization::to_json() const {
  nlohmann::json j;
  j["mean"] = std::vector<double>(mean.data(), mean.data() + mean.size());
  j["std"] = std::vector<double>(std.data(), std.data() + std.size());
  j["used"] = used;
  j["ignored"] = ignored;
  return j.dump();
}

Normalization Normalization::from_json(const std::string& text) {
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(text);
  } catch (const nlohmann::json::exception& e) {  // parse_error, or out_of_range for a number beyond double
    throw std::runtime_error(fmt::format("normalization JSON does not parse: {}", e.what()));
  }
  if (!j.is_object()) throw std::runtime_error("normalization JSON: expected an object");
  const auto mean = field<std::vector<double>>(j, "mean");
  const auto sd = field<std::vector<double>>(j, "std");
  Normalization out;
  out.mean = Eigen::Map<const Eigen::RowVectorXd>(mean.data(), static_cast<Eigen::Index>(mean.size()));
  out.std = Eigen::Map<const Eigen::RowVectorXd>(sd.data(), static_cast<Eigen::Index>(sd.size()));
  out.used = field<std::vector<int>>(j, "used");
  out.ignored = field<std::vector<int>>(j, "ignored");

  const std::size_t values = mean.size();
  if (values == 0 || sd.size() != values || out.used.size() + out.ignored.size() != values) {
    throw std::runtime_error(fmt::format("normalization JSON: sizes disagree ({})", sizes(out)));
  }
  for (std::size_t d = 0; d < values; ++d) {
    if (!std::isfinite(mean[d])) throw std::runtime_error(fmt::format("normalization JSON: mean[{}] is not finite", d));
    if (!std::isfinite(sd[d]) || !(sd[d] > 0.0)) {
      throw std::runtime_error(fmt::format("normalization JSON: std[{}] = {} is not a positive number", d, sd[d]));
    }
  }
  // used and ignored must be ascending and together name every dim exactly once.
  std::vector<int> seen(values, 0);
  for (const auto* list : {&out.used, &out.ignored}) {
    const char* name = list == &out.used ? "used" : "ignored";
    for (std::size_t i = 0; i < list->size(); ++i) {
      const int d = (*list)[i];
      if (d < 0 || static_cast<std::size_t>(d) >= values || (i > 0 && d <= (*list)[i - 1])) {
        throw std::runtime_error(fmt::format(
            "normalization JSON: '{}' must be ascending dims in [0, {}); entry {} is {}", name, values, i, d));
      }
      ++seen[static_cast<std::size_t>(d)];
    }
  }
  for (std::size_t d = 0; d < values; ++d) {
    if (seen[d] != 1) {
      throw std::runtime_error(fmt::format(
          "normalization JSON: dim {} appears {} times in 'used' and 'ignored' (expected once)", d, seen[d]));
    }
  }
  for (int d : out.ignored) {
    if (out.std(d) != 1.0) {
      throw std::runtime_error(fmt::format("normalization JSON: ignored dim {} has std {}, expected 1", d, out.std(d)));
    }
  }
  return out;
}

Frames downsample(const Frames& frames) {
  const Eigen::Index n = (frames.rows() + 1) / 2;
  Frames out(n, frames.cols());
  for (Eigen::Index t = 0; t < n; ++t) out.row(t) = frames.row(2 * t);
  return out;
}

std::vector<Sequence> preprocess(const std::vector<Sequence>& raw, const Normalization& stats) {
  std::vector<Sequence> out;
  out.reserve(raw.size());
  for (const Sequence& s : raw) {
    if (s.frames.cols() != stats.values()) {
      throw std::invalid_argument(fmt::format("preprocess: {} has {} values a frame, the statistics {}",
                                              sequence_name(s), s.frames.cols(), stats.values()));
    }
    Sequence p = s;
    p.frames = stats.normalize(downsample(s.frames));
    out.push_back(std::move(p));
  }
  return out;
}

}  // namespace wae
