#include "wae/model/autoencoder_fill.hpp"

#include <stdexcept>

#include <fmt/format.h>

namespace wae {

std::vector<Frames> autoencoder_fill(const TrainedModel& m, std::vector<Frames> given, const std::vector<Frames>& seen,
                                     int rounds, const ad::Tensor<float>& labels) {
  if (rounds < 0) throw std::invalid_argument(fmt::format("autoencoder_fill: {} rounds", rounds));
  if (seen.size() != given.size())
    throw std::invalid_argument(fmt::format("autoencoder_fill: {} masks for {} clips", seen.size(), given.size()));
  for (size_t n = 0; n < given.size(); ++n)
    if (given[n].rows() != m.config.frames || given[n].cols() != m.config.dims || seen[n].rows() != given[n].rows() ||
        seen[n].cols() != given[n].cols())
      throw std::invalid_argument(fmt::format(
          "autoencoder_fill: clip {} is [{}, {}] with a [{}, {}] mask; the model "
          "takes [{}, {}]",
          n, given[n].rows(), given[n].cols(), seen[n].rows(), seen[n].cols(), m.config.frames, m.config.dims));
  for (int r = 0; r < rounds && !given.empty(); ++r) {
    const std::vector<Frames> decoded = m.decode_normalized(m.encode(given, labels), labels);
    for (size_t n = 0; n < given.size(); ++n)
      given[n] = given[n].cwiseProduct(seen[n]) +
                 decoded[n].cwiseProduct(Frames::Ones(seen[n].rows(), seen[n].cols()) - seen[n]);
  }
  return given;
}

}  // namespace wae
