#pragma once
// The linear baseline of `motion-wae evaluate`: principal component analysis of whole clips. A clip
// [T, D] is one vector of T·D numbers; PCA keeps the K directions of the training clips' largest
// variance, so K numbers a clip, as the model keeps Z. If the GRU autoencoder reconstructs held-out
// clips no better than PCA with as many numbers, it has learned no more than a linear projection.
//
// Shapes: clips [T, D] (normalized), N clips; codes [N, K].
//   fit:         μ the mean clip, W [K, T·D] the top K eigenvectors of the clips' covariance (rows,
//                orthonormal), λ [K] their eigenvalues (each code's variance over the training clips)
//   encode:      c = (x − μ)·Wᵀ
//   decode:      x̂ = μ + c·W          (reconstruct = decode(encode(x)): the best rank-K fit)
//   sample:      c_k ~ N(0, λ_k) independently (the PCA codes are uncorrelated), then decode: the
//                Gaussian of the training clips' codes, the linear counterpart of the prior's samples
//
//   wae::ClipPca pca = wae::fit_clip_pca(training_clips, 64);
//   std::vector<wae::Frames> back = pca.reconstruct(held_out_clips);
//   pca.with_components(32).reconstruct(held_out_clips);     // the first 32 of the same fit

#include <random>
#include <vector>

#include <Eigen/Core>

#include "wae/motion/frames.hpp"

namespace wae {

struct ClipPca {
  long frames = 0, dims = 0;   // T, D of the clips
  Eigen::RowVectorXd mean;     // μ [T·D]
  Eigen::MatrixXd components;  // W [K, T·D], by decreasing variance
  Eigen::VectorXd variance;    // λ [K]

  long size() const { return long(components.rows()); }  // K
  Eigen::MatrixXd encode(const std::vector<Frames>& clips) const;
  std::vector<Frames> decode(const Eigen::MatrixXd& codes) const;
  std::vector<Frames> reconstruct(const std::vector<Frames>& clips) const { return decode(encode(clips)); }
  std::vector<Frames> sample(long n, std::mt19937_64& rng) const;
  // The first k components alone (k ≤ size()): PCA with k numbers, without fitting again.
  ClipPca with_components(long k) const;
};

// Throws when there are fewer than two clips, when they differ in shape (naming both), or when
// components is not in [1, min(N − 1, T·D)].
ClipPca fit_clip_pca(const std::vector<Frames>& clips, long components);

// The top k eigenpairs of a symmetric positive semi-definite matrix C [n, n], by decreasing
// eigenvalue: vectors [n, k] (columns, orthonormal), values [k]. A dense eigensolver when n is small;
// otherwise subspace iteration with Rayleigh-Ritz, run until each of the top k values has agreed
// with the previous sweep's to 1e-12 (relative) five sweeps in a row: the whole 2,700-dim covariance
// of 50-frame clips costs an eigensolver about 15 s, its top 128 pairs about 1 s this way.
struct Eigenpairs {
  Eigen::MatrixXd vectors;
  Eigen::VectorXd values;
};
Eigenpairs top_eigenpairs(const Eigen::MatrixXd& C, long k);

}  // namespace wae
