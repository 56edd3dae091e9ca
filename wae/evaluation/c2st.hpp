#pragma once
// The classifier two-sample test (C2ST; Lopez-Paz & Oquab 2017): are two sets of feature rows drawn
// from one distribution? Train a classifier to tell them apart and measure its accuracy on rows it
// was not trained on. 0.5 means it cannot (as far as this classifier sees), 1 that every held-out
// row is told apart. `motion-wae evaluate` uses it on per-clip features of generated and real motion.
//
// Shapes: a [Na, F], b [Nb, F]: one observation a row, F features.
//
// The classifier is L2-regularized logistic regression, p(b | x) = σ(x·w + c), trained full-batch
// with Adam on this library's tape, from zero weights (the loss is convex: the optimum does not
// depend on the start). Before fitting, each fold standardizes every feature with the mean and std of
// its training rows only (a constant feature is left centred, not divided). The larger set is
// thinned to the smaller's size, rows evenly spread, so that chance is exactly 0.5. Each set's rows
// are shuffled (by `seed`) and dealt to k folds in turn; every fold is scored by the classifier
// trained on the other k − 1; the accuracy is the mean over all held-out rows.
//
// Read it with its noise: under the null, the accuracy of 2n held-out rows has std ≈ 0.5/√(2n)
// (0.05 for n = 50), so compare it with a real-vs-real reference computed the same way.
//
//   wae::C2stResult r = wae::classifier_two_sample_test(features_of_samples, features_of_real_clips);
//   r.accuracy   // in [0, 1]; ≈ 0.5 when the samples pass for real

#include <cstdint>
#include <vector>

#include <Eigen/Core>

namespace wae {

struct C2stOptions {
  int folds = 5;
  int steps = 300;   // full-batch Adam steps a fold
  double lr = 0.05;  // Adam's learning rate
  double l2 = 1e-2;  // λ of the penalty (λ/2)‖w‖² (not on the bias): separable sets keep finite weights
  std::uint64_t seed = 1;
};

struct C2stResult {
  double accuracy = 0;                // over every held-out row
  std::vector<double> fold_accuracy;  // each fold's own
  long rows_each = 0;                 // rows of each set used (the smaller set's count)
};

// Throws when the widths differ (naming both), when a set has fewer rows than folds, when a value
// is not finite, or when an option is out of range (folds < 2, steps < 1, lr ≤ 0, l2 < 0).
C2stResult classifier_two_sample_test(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b,
                                      const C2stOptions& options = {});

}  // namespace wae
