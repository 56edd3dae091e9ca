#pragma once
// A confusion matrix: how often clips of each true action were labelled as each action.

#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>

namespace wae {

struct Confusion {
  std::vector<std::string> actions;
  Eigen::MatrixXi counts;  // [C, C]: row the true action, column the label given

  long total() const { return counts.sum(); }
  double accuracy() const;          // the diagonal's share of all clips (NaN when there are none)
  double recall(int action) const;  // the share of that action's clips labelled as it (NaN: none)
  // The largest off-diagonal cells, most first, up to n: (true, labelled) pairs.
  std::vector<std::pair<int, int>> worst(std::size_t n) const;
};

// truth and labels of equal length, each entry in [0, actions.size()); throws naming the first
// entry out of range.
Confusion confusion(const std::vector<int>& truth, const std::vector<int>& labels, std::vector<std::string> actions);

}  // namespace wae
