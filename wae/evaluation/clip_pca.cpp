#include "wae/evaluation/clip_pca.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include <fmt/format.h>
#include <Eigen/Dense>

namespace wae {

namespace {

// A clip as one row: frame after frame.
Eigen::RowVectorXd flat(const Frames& clip) { return Eigen::Map<const Eigen::RowVectorXd>(clip.data(), clip.size()); }

Eigenpairs dense_top(const Eigen::MatrixXd& C, long k) {
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> solver(C);
  if (solver.info() != Eigen::Success) throw std::runtime_error("top_eigenpairs: the eigensolver did not converge");
  // Eigen sorts increasing: the last k, reversed.
  return {solver.eigenvectors().rightCols(k).rowwise().reverse(), solver.eigenvalues().tail(k).reverse()};
}

}  // namespace

Eigenpairs top_eigenpairs(const Eigen::MatrixXd& C, long k) {
  const long n = long(C.rows());
  if (C.cols() != n || k < 1 || k > n)
    throw std::invalid_argument(fmt::format("top_eigenpairs: {} pairs of a [{}, {}] matrix", k, C.rows(), C.cols()));
  const long block = std::min(n, 2 * k + 16);  // oversampled: the top k converge at rate λ_{block+1}/λ_k
  if (n <= 4 * block) return dense_top(C, k);
  std::mt19937_64 rng(1);
  std::normal_distribution<double> normal;
  const auto orthonormal = [&](const Eigen::MatrixXd& A) -> Eigen::MatrixXd {
    return Eigen::HouseholderQR<Eigen::MatrixXd>(A).householderQ() * Eigen::MatrixXd::Identity(n, block);
  };
  Eigen::MatrixXd Q = orthonormal(Eigen::MatrixXd::NullaryExpr(n, block, [&] { return normal(rng); }));
  Eigen::VectorXd previous = Eigen::VectorXd::Constant(k, -1);
  // Eigenvalues converge twice as fast as their vectors: a few sweeps more once they have settled.
  int settled = 0;
  for (int sweep = 0; sweep < 500 && settled < 5; ++sweep) {
    const Eigen::MatrixXd CQ = C * Q;  // the one product of a sweep
    // Rayleigh-Ritz: the eigenpairs of C restricted to span(Q), then Q ← orth(C·Q·V).
    const Eigen::MatrixXd small = Q.transpose() * CQ;
    const Eigenpairs ritz = dense_top(0.5 * (small + small.transpose()), block);
    const Eigen::VectorXd values = ritz.values.head(k);
    const double change = ((values - previous).array().abs() / values.array().abs().max(1e-300)).maxCoeff();
    previous = values;
    settled = change <= 1e-12 ? settled + 1 : 0;
    if (settled == 5) return {(Q * ritz.vectors).leftCols(k), values};
    Q = orthonormal(CQ * ritz.vectors);
  }
  // A spectrum flat around λ_k settles slowly; span(Q) is then as good a fit as any of its rotations.
  const Eigen::MatrixXd small = Q.transpose() * C * Q;
  const Eigenpairs ritz = dense_top(0.5 * (small + small.transpose()), block);
  return {(Q * ritz.vectors).leftCols(k), ritz.values.head(k)};
}

ClipPca fit_clip_pca(const std::vector<Frames>& clips, long components) {
  if (clips.size() < 2) throw std::invalid_argument("fit_clip_pca: needs at least 2 clips");
  ClipPca p;
  p.frames = long(clips[0].rows()), p.dims = long(clips[0].cols());
  const long n = long(clips.size()), width = p.frames * p.dims;
  if (components < 1 || components > std::min(n - 1, width))
    throw std::invalid_argument(fmt::format("fit_clip_pca: {} components of {} clips of {} numbers (at most {})",
                                            components, n, width, std::min(n - 1, width)));
  Eigen::MatrixXd X(n, width);
  for (long i = 0; i < n; ++i) {
    const Frames& c = clips[size_t(i)];
    if (c.rows() != p.frames || c.cols() != p.dims)
      throw std::invalid_argument(
          fmt::format("fit_clip_pca: clip {} is [{}, {}], clip 0 [{}, {}]", i, c.rows(), c.cols(), p.frames, p.dims));
    X.row(i) = flat(c);
  }
  p.mean = X.colwise().mean();
  X.rowwise() -= p.mean;
  const Eigen::MatrixXd covariance = (X.transpose() * X) / double(n - 1);
  const Eigenpairs top = top_eigenpairs(covariance, components);
  p.components = top.vectors.transpose();
  p.variance = top.values.cwiseMax(0.0);  // rounding can leave a zero eigenvalue a hair below 0
  return p;
}

Eigen::MatrixXd ClipPca::encode(const std::vector<Frames>& clips) const {
  Eigen::MatrixXd X(long(clips.size()), mean.size());
  for (size_t i = 0; i < clips.size(); ++i) {
    if (clips[i].rows() != frames || clips[i].cols() != dims)
      throw std::invalid_argument(fmt::format("ClipPca::encode: clip {} is [{}, {}], the fit's [{}, {}]", i,
                                              clips[i].rows(), clips[i].cols(), frames, dims));
    X.row(long(i)) = flat(clips[i]) - mean;
  }
  return X * components.transpose();
}

std::vector<Frames> ClipPca::decode(const Eigen::MatrixXd& codes) const {
  if (codes.cols() != size())
    throw std::invalid_argument(
        fmt::format("ClipPca::decode: codes of {} numbers, the fit keeps {}", codes.cols(), size()));
  const Eigen::MatrixXd X = (codes * components).rowwise() + mean;
  std::vector<Frames> out;
  for (long i = 0; i < X.rows(); ++i) out.push_back(Eigen::Map<const Frames>(X.row(i).eval().data(), frames, dims));
  return out;
}

std::vector<Frames> ClipPca::sample(long n, std::mt19937_64& rng) const {
  std::normal_distribution<double> normal;
  Eigen::MatrixXd codes(n, size());
  for (long i = 0; i < n; ++i)
    for (long k = 0; k < size(); ++k) codes(i, k) = std::sqrt(variance(k)) * normal(rng);
  return decode(codes);
}

ClipPca ClipPca::with_components(long k) const {
  if (k < 1 || k > size())
    throw std::invalid_argument(fmt::format("ClipPca::with_components: {} of {} components", k, size()));
  ClipPca p = *this;
  p.components = components.topRows(k);
  p.variance = variance.head(k);
  return p;
}

}  // namespace wae
