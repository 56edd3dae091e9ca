#pragma once
// The measures of action-conditioned generators as ACTOR (Petrovich et al., ICCV 2021) and
// Action2Motion (Guo et al. 2020) compute them, on the features of an action recognizer
// (wae/recognition): rows of F [N, F'] are clips' features, labels[n] the action of clip n.
//
//   FID             frechet_distance(generated features, real training features) (motion_metrics.hpp)
//   accuracy        the share of generated clips the recognizer labels with the action asked for
//   diversity       the mean distance ‖f_i − f_j‖ over `pairs` random pairs of clips (ACTOR: 200)
//   multimodality   per action, the mean distance over `pairs` random pairs of clips of that action
//                   (ACTOR: 20), averaged over the actions
//
// Each is a random quantity; ACTOR repeats the whole measurement 20 times and reports the mean with
// a 95 % interval, mean ± 1.96 σ / √R (σ the repetitions' standard deviation over R, numpy's np.std
// as ACTOR's evaluation calls it).

#include <random>
#include <vector>

#include <Eigen/Core>

namespace wae {

// Pairs (i, j) are drawn as two independent uniform draws of rows (ACTOR draws two index lists).
// Throws when F has fewer than 2 rows.
double feature_diversity(const Eigen::MatrixXd& features, long pairs, std::mt19937_64& rng);
// Actions with fewer than 2 clips are skipped; throws when none has 2, or labels and rows differ.
double feature_multimodality(const Eigen::MatrixXd& features, const std::vector<int>& labels, long pairs,
                             std::mt19937_64& rng);
// The share of n with labels[n] == asked[n]; throws when the lengths differ or there are none.
double label_accuracy(const std::vector<int>& labels, const std::vector<int>& asked);

struct Interval {
  double mean = 0;
  double half_width = 0;  // 1.96 σ / √R
};
// Throws when there is no value.
Interval mean_interval(const std::vector<double>& values);

}  // namespace wae
