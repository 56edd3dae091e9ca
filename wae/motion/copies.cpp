#include "wae/motion/copies.hpp"

#include <fmt/format.h>

namespace wae {

std::vector<std::string> drop_copies(std::vector<Sequence>& from, const std::vector<Sequence>& of) {
  std::vector<std::string> dropped;
  std::vector<Sequence> kept;
  kept.reserve(from.size());
  for (Sequence& s : from) {
    const Sequence* original = nullptr;
    for (const Sequence& o : of) {
      if (o.frames.rows() == s.frames.rows() && o.frames.cols() == s.frames.cols() && o.frames == s.frames) {
        original = &o;
        break;
      }
    }
    if (original == nullptr) {
      kept.push_back(std::move(s));
    } else {
      dropped.push_back(fmt::format("{} (the frames of {})", sequence_name(s), sequence_name(*original)));
    }
  }
  from = std::move(kept);
  return dropped;
}

}  // namespace wae
