#include "wae/recognition/confusion.hpp"

#include <algorithm>
#include <limits>
#include <stdexcept>

#include <fmt/format.h>

namespace wae {

double Confusion::accuracy() const {
  return total() > 0 ? double(counts.trace()) / double(total()) : std::numeric_limits<double>::quiet_NaN();
}

double Confusion::recall(int action) const {
  const long n = counts.row(action).sum();
  return n > 0 ? double(counts(action, action)) / double(n) : std::numeric_limits<double>::quiet_NaN();
}

std::vector<std::pair<int, int>> Confusion::worst(std::size_t n) const {
  std::vector<std::pair<int, int>> cells;
  for (int i = 0; i < counts.rows(); ++i)
    for (int j = 0; j < counts.cols(); ++j)
      if (i != j && counts(i, j) > 0) cells.emplace_back(i, j);
  std::stable_sort(cells.begin(), cells.end(),
                   [&](auto a, auto b) { return counts(a.first, a.second) > counts(b.first, b.second); });
  if (cells.size() > n) cells.resize(n);
  return cells;
}

Confusion confusion(const std::vector<int>& truth, const std::vector<int>& labels, std::vector<std::string> actions) {
  if (truth.size() != labels.size())
    throw std::invalid_argument(fmt::format("confusion: {} true labels against {} given", truth.size(), labels.size()));
  const int C = int(actions.size());
  Confusion c{std::move(actions), Eigen::MatrixXi::Zero(C, C)};
  for (std::size_t n = 0; n < truth.size(); ++n) {
    if (truth[n] < 0 || truth[n] >= C || labels[n] < 0 || labels[n] >= C)
      throw std::invalid_argument(
          fmt::format("confusion: entry {} ({} labelled {}) is not one of the {} actions", n, truth[n], labels[n], C));
    ++c.counts(truth[n], labels[n]);
  }
  return c;
}

}  // namespace wae
