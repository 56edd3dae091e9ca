#include "wae/evaluation/action_measures.hpp"

#include <cmath>
#include <stdexcept>

#include <fmt/format.h>

namespace wae {

namespace {

// The mean distance of `pairs` pairs of rows drawn from `rows` (indices into features).
double mean_pair_distance(const Eigen::MatrixXd& features, const std::vector<long>& rows, long pairs,
                          std::mt19937_64& rng) {
  std::uniform_int_distribution<std::size_t> pick(0, rows.size() - 1);
  double sum = 0;
  for (long p = 0; p < pairs; ++p) {
    const long i = rows[pick(rng)], j = rows[pick(rng)];
    sum += (features.row(i) - features.row(j)).norm();
  }
  return sum / double(pairs);
}

}  // namespace

double feature_diversity(const Eigen::MatrixXd& features, long pairs, std::mt19937_64& rng) {
  if (features.rows() < 2 || pairs < 1)
    throw std::invalid_argument(
        fmt::format("feature_diversity: {} clips and {} pairs; needs 2 clips and a pair", features.rows(), pairs));
  std::vector<long> rows(features.rows());
  for (long n = 0; n < features.rows(); ++n) rows[n] = n;
  return mean_pair_distance(features, rows, pairs, rng);
}

double feature_multimodality(const Eigen::MatrixXd& features, const std::vector<int>& labels, long pairs,
                             std::mt19937_64& rng) {
  if (long(labels.size()) != features.rows() || pairs < 1)
    throw std::invalid_argument(
        fmt::format("feature_multimodality: {} labels for {} clips, {} pairs", labels.size(), features.rows(), pairs));
  int actions = 0;
  for (int l : labels) actions = std::max(actions, l + 1);
  double sum = 0;
  int measured = 0;
  for (int a = 0; a < actions; ++a) {
    std::vector<long> rows;
    for (long n = 0; n < features.rows(); ++n)
      if (labels[n] == a) rows.push_back(n);
    if (rows.size() < 2) continue;
    sum += mean_pair_distance(features, rows, pairs, rng);
    ++measured;
  }
  if (measured == 0) throw std::invalid_argument("feature_multimodality: no action has 2 clips");
  return sum / measured;
}

double label_accuracy(const std::vector<int>& labels, const std::vector<int>& asked) {
  if (labels.size() != asked.size() || labels.empty())
    throw std::invalid_argument(
        fmt::format("label_accuracy: {} labels for {} clips asked", labels.size(), asked.size()));
  long right = 0;
  for (std::size_t n = 0; n < labels.size(); ++n) right += labels[n] == asked[n];
  return double(right) / double(labels.size());
}

Interval mean_interval(const std::vector<double>& values) {
  if (values.empty()) throw std::invalid_argument("mean_interval: no values");
  const double R = double(values.size());
  double mean = 0;
  for (double v : values) mean += v / R;
  double square = 0;
  for (double v : values) square += (v - mean) * (v - mean);
  return {mean, 1.96 * std::sqrt(square / R) / std::sqrt(R)};  // np.std's σ, over R as ACTOR's
}

}  // namespace wae
