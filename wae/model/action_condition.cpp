#include "wae/model/action_condition.hpp"

#include <algorithm>
#include <stdexcept>

#include <fmt/format.h>
#include <fmt/ranges.h>

namespace wae {

ad::Tensor<float> one_hot_actions(const std::vector<std::string>& names, const std::vector<std::string>& actions) {
  ad::Tensor<float> out = ad::Tensor<float>::Zero(ad::Index(names.size()), ad::Index(actions.size()));
  for (size_t n = 0; n < names.size(); ++n) {
    const auto it = std::find(actions.begin(), actions.end(), names[n]);
    if (it == actions.end())
      throw std::invalid_argument(
          fmt::format("'{}' is not one of the model's actions: {}", names[n], fmt::join(actions, ", ")));
    out(ad::Index(n), ad::Index(it - actions.begin())) = 1;
  }
  return out;
}

std::vector<std::string> in_turn(const std::vector<std::string>& names, long n) {
  std::vector<std::string> out;
  for (long k = 0; k < n && !names.empty(); ++k) out.push_back(names[size_t(k) % names.size()]);
  return out;
}

std::vector<std::string> actions_of(const ClipSampler& sampler, const std::vector<Clip>& clips) {
  std::vector<std::string> out;
  out.reserve(clips.size());
  for (const Clip& c : clips) out.push_back(sampler.sequences().at(size_t(c.sequence)).action);
  return out;
}

}  // namespace wae
