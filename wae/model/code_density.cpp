#include "wae/model/code_density.hpp"

#include <stdexcept>

#include <fmt/format.h>
#include <Eigen/Cholesky>

#include "wae/model/trained_model.hpp"

namespace wae {

ad::Tensor<float> CodeDensity::sample(long n, std::mt19937_64& rng, double temperature) const {
  const Eigen::MatrixXd eps = prior_samples(n, mean.cols(), rng, temperature).cast<double>();
  // Rows: z = μ + ε Lᵀ has covariance L Lᵀ = Σ.
  return ((eps * lower.transpose()).rowwise() + mean).cast<float>();
}

CodeDensity fit_code_density(const ad::Tensor<float>& codes) {
  const Eigen::Index N = codes.rows(), Z = codes.cols();
  if (N <= Z)
    throw std::invalid_argument(
        fmt::format("fit_code_density: {} codes of {} dims; a covariance needs more codes than dims", N, Z));
  if (!codes.allFinite()) throw std::invalid_argument("fit_code_density: a code is not finite");
  const Eigen::MatrixXd c = codes.cast<double>();
  CodeDensity d;
  d.mean = c.colwise().mean();
  const Eigen::MatrixXd centered = c.rowwise() - d.mean;
  Eigen::MatrixXd cov = centered.transpose() * centered / double(N - 1);
  cov.diagonal().array() += 1e-6 * cov.diagonal().mean() + 1e-12;
  Eigen::LLT<Eigen::MatrixXd> llt(cov);
  if (llt.info() != Eigen::Success)
    throw std::runtime_error("fit_code_density: the codes' covariance is not positive definite");
  d.lower = llt.matrixL();
  return d;
}

}  // namespace wae
