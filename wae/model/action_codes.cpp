#include "wae/model/action_codes.hpp"

#include <algorithm>
#include <stdexcept>

#include <fmt/format.h>

namespace wae {

ad::Tensor<float> ActionCodes::sample(const std::string& action, long n, std::mt19937_64& rng,
                                      double temperature) const {
  const auto it = std::find(actions.begin(), actions.end(), action);
  if (it == actions.end())
    throw std::invalid_argument(
        fmt::format("no codes of action '{}'; the model's training clips give: {}", action, fmt::join(actions, ", ")));
  return densities[std::size_t(it - actions.begin())].sample(n, rng, temperature);
}

ActionCodes fit_action_codes(const TrainedModel& m, const std::vector<Sequence>& training, int stride) {
  if (stride < 1) throw std::invalid_argument(fmt::format("fit_action_codes: stride = {} must be positive", stride));
  const long T = m.config.frames;
  ActionCodes out;
  std::vector<std::string> too_few;
  for (const std::string& action : m.actions) {
    std::vector<Frames> clips;
    for (const Sequence& s : training)
      if (s.action == action)
        for (long start = 0; start + T <= s.frames.rows(); start += stride)
          clips.push_back(s.frames.middleRows(start, T));
    if (long(clips.size()) <= m.config.latent) {
      too_few.push_back(fmt::format("{} ({} clips)", action, clips.size()));
      continue;
    }
    out.actions.push_back(action);
    out.densities.push_back(
        fit_code_density(m.encode(clips, m.labels(std::vector<std::string>(clips.size(), action)))));
    out.clips.push_back(long(clips.size()));
  }
  if (out.actions.empty())
    throw std::invalid_argument(
        fmt::format("fit_action_codes: no action has more training clips than the code's {} "
                    "dims: {}",
                    m.config.latent, fmt::join(too_few, ", ")));
  return out;
}

}  // namespace wae
