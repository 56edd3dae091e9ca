#pragma once
// A Gaussian fitted to the codes of the training clips: a second way to draw codes for the decoder,
// beside the prior N(0, I) that the MMD penalty asks the codes to fill. When the codes do not fill
// the prior (evaluate's code MMD measures how far they are), prior draws land where the decoder has
// seen no code; draws of this fit land where the codes are. It is "ex-post density estimation"
// (Ghosh et al. 2020, "From variational to deterministic autoencoders"), the simplest such density.
//
//   wae::CodeDensity fit = wae::fit_code_density(m.encode(training_clips));   // codes [N, Z]
//   ad::Tensor<float> z = fit.sample(16, rng);                                 // [16, Z]

#include <random>

#include <Eigen/Core>

#include "autodiff/tensor.hpp"

namespace wae {

struct CodeDensity {
  Eigen::RowVectorXd mean;  // [1, Z]
  Eigen::MatrixXd lower;    // [Z, Z]: the covariance's Cholesky factor L (Σ = L Lᵀ)

  // [n, Z] draws μ + L ε, ε ~ N(0, t² I) drawn as wae::prior_samples draws it (t: its temperature)
  ad::Tensor<float> sample(long n, std::mt19937_64& rng, double temperature = 1) const;
};

// The mean and covariance (divided by N − 1) of codes [N, Z], N > Z. A ridge of 1e-6 of the
// average variance keeps the factor defined when a code dim never moves. Throws on too few codes
// or a non-finite code.
CodeDensity fit_code_density(const ad::Tensor<float>& codes);

}  // namespace wae
