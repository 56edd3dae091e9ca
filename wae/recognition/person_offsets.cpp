#include "wae/recognition/person_offsets.hpp"

#include <algorithm>
#include <stdexcept>

#include <fmt/format.h>

#include "autodiff/random.hpp"

namespace wae {

PersonOffsets::PersonOffsets(const std::vector<Sequence>& sequences, const std::vector<int>& labels) {
  if (sequences.size() != labels.size())
    throw std::invalid_argument(
        fmt::format("PersonOffsets: {} sequences but {} labels", sequences.size(), labels.size()));
  std::map<std::pair<Person, int>, long> frames;
  for (std::size_t n = 0; n < sequences.size(); ++n) {
    const Sequence& s = sequences[n];
    if (s.frames.cols() != sequences.front().frames.cols())
      throw std::invalid_argument(fmt::format("PersonOffsets: {} has {} dims, {} has {}", s.path, s.frames.cols(),
                                              sequences.front().path, sequences.front().frames.cols()));
    const Key key{{s.subject, s.mirrored}, labels[n]};
    keys_.push_back(key);
    const auto at = std::make_pair(key.person, key.label);
    auto [sum, fresh] = means_.try_emplace(at, Eigen::RowVectorXd::Zero(s.frames.cols()));
    if (fresh) people_[key.label].push_back(key.person);
    sum->second += s.frames.colwise().sum();
    frames[at] += s.frames.rows();
  }
  for (auto& [at, mean] : means_)
    if (frames[at] > 0) mean /= double(frames[at]);
}

Eigen::RowVectorXd PersonOffsets::draw(int sequence, std::mt19937_64& rng) const {
  const Key& key = keys_.at(std::size_t(sequence));
  const std::vector<Person>& people = people_.at(key.label);
  const Eigen::RowVectorXd& own = means_.at({key.person, key.label});
  if (people.size() < 2) return Eigen::RowVectorXd::Zero(own.size());
  // One of the others: draw among size − 1 places and step over the person's own.
  const auto self = std::size_t(std::find(people.begin(), people.end(), key.person) - people.begin());
  std::size_t k = std::size_t(ad::uniform_index(rng, people.size() - 1));
  if (k >= self) ++k;
  return means_.at({people[k], key.label}) - own;
}

}  // namespace wae
