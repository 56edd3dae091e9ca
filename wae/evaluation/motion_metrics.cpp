#include "wae/evaluation/motion_metrics.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include <fmt/format.h>
#include <Eigen/Eigenvalues>

#include "wae/motion/frames.hpp"
#include "wae/motion/skeleton.hpp"

namespace wae {

double joint_distance(const Frames& a, const Frames& b) {
  if (a.rows() != b.rows() || a.cols() != b.cols() || a.cols() % 3 != 0 || a.size() == 0)
    throw std::invalid_argument(fmt::format("joint_distance: clips [{}, {}] and [{}, {}] must share a shape [T, 3J]",
                                            a.rows(), a.cols(), b.rows(), b.cols()));
  double sum = 0;
  for (Eigen::Index t = 0; t < a.rows(); ++t)
    for (Eigen::Index g = 0; g < a.cols(); g += 3) sum += (a.row(t).segment(g, 3) - b.row(t).segment(g, 3)).norm();
  return sum / double(a.rows() * (a.cols() / 3));
}

double diversity(const std::vector<Frames>& clips) {
  if (clips.size() < 2) throw std::invalid_argument("diversity: needs at least 2 clips");
  double sum = 0;
  long pairs = 0;
  for (size_t i = 0; i < clips.size(); ++i)
    for (size_t j = i + 1; j < clips.size(); ++j, ++pairs) sum += joint_distance(clips[i], clips[j]);
  return sum / double(pairs);
}

Eigen::RowVectorXd clip_features(const Frames& clip) {
  if (clip.rows() < 3 || clip.cols() == 0)
    throw std::invalid_argument(
        fmt::format("clip_features: a clip of [{}, {}]: needs at least 3 frames (for an acceleration) and 1 dim",
                    clip.rows(), clip.cols()));
  const Eigen::Index T = clip.rows();
  const Eigen::RowVectorXd mean = clip.colwise().mean();
  const Eigen::RowVectorXd std = ((clip.rowwise() - mean).array().square().colwise().mean()).sqrt();
  const Frames velocity = clip.bottomRows(T - 1) - clip.topRows(T - 1);
  const Frames acceleration = velocity.bottomRows(T - 2) - velocity.topRows(T - 2);
  Eigen::RowVectorXd f(4 * clip.cols());
  f << mean, std, velocity.cwiseAbs().colwise().mean(), acceleration.cwiseAbs().colwise().mean();
  return f;
}

Eigen::MatrixXd feature_matrix(const std::vector<Frames>& clips) {
  if (clips.empty()) throw std::invalid_argument("feature_matrix: no clips");
  const Eigen::Index width = clips[0].cols();
  Eigen::MatrixXd f(Eigen::Index(clips.size()), 4 * width);
  for (size_t k = 0; k < clips.size(); ++k) {
    if (clips[k].cols() != width)
      throw std::invalid_argument(
          fmt::format("feature_matrix: clip {} has {} dims, clip 0 has {} dims", k, clips[k].cols(), width));
    f.row(Eigen::Index(k)) = clip_features(clips[k]);
  }
  return f;
}

std::vector<std::string> clip_feature_names(const std::vector<int>& used) {
  const auto& skeleton = h36m_skeleton();
  std::vector<std::string> dims;
  for (int d : used) {
    if (d < 0 || d >= kFrameDims)
      throw std::invalid_argument(fmt::format("clip_feature_names: dim {} of a frame of {}", d, kFrameDims));
    dims.push_back(d < 3 ? fmt::format("root position {} (dim {})", "xyz"[d], d)
                         : fmt::format("{} {} (dim {})", skeleton[size_t((d - 3) / 3)].name, "xyz"[(d - 3) % 3], d));
  }
  std::vector<std::string> names;
  for (const char* kind : {"pose", "spread", "speed", "acceleration"})
    for (const std::string& dim : dims) names.push_back(fmt::format("{} of {}", kind, dim));
  return names;
}

std::vector<FeatureOffset> feature_offsets(const Eigen::MatrixXd& generated, const Eigen::MatrixXd& real,
                                           const std::vector<std::string>& names, size_t count) {
  if (generated.cols() != real.cols() || real.cols() != Eigen::Index(names.size()))
    throw std::invalid_argument(
        fmt::format("feature_offsets: {} and {} features for {} names", generated.cols(), real.cols(), names.size()));
  if (generated.rows() < 2 || real.rows() < 2)
    throw std::invalid_argument(fmt::format("feature_offsets: {} generated and {} real clips (2 each at least)",
                                            generated.rows(), real.rows()));
  const auto stds = [](const Eigen::MatrixXd& x) {
    const Eigen::RowVectorXd mean = x.colwise().mean();
    return Eigen::RowVectorXd(((x.rowwise() - mean).array().square().colwise().sum() / double(x.rows() - 1)).sqrt());
  };
  const Eigen::RowVectorXd shift = (generated.colwise().mean() - real.colwise().mean()).array() / stds(real).array(),
                           spread = stds(generated).array() / stds(real).array();
  std::vector<FeatureOffset> out;
  for (Eigen::Index f = 0; f < real.cols(); ++f)
    if (std::isfinite(shift(f))) out.push_back({names[size_t(f)], shift(f), spread(f)});
  std::stable_sort(out.begin(), out.end(), [](const FeatureOffset& a, const FeatureOffset& b) {
    return std::abs(a.shift) > std::abs(b.shift);
  });
  if (out.size() > count) out.resize(count);
  return out;
}

namespace {

// The symmetric square root of a symmetric positive semi-definite matrix (negative rounding → 0).
Eigen::MatrixXd sqrt_psd(const Eigen::MatrixXd& m) {
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(m);
  return eig.eigenvectors() * eig.eigenvalues().cwiseMax(0.0).cwiseSqrt().asDiagonal() * eig.eigenvectors().transpose();
}

}  // namespace

FrechetParts frechet_parts(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
  if (a.rows() < 2 || b.rows() < 2 || a.cols() != b.cols())
    throw std::invalid_argument(
        fmt::format("frechet_distance: feature sets [{}, {}] and [{}, {}]: need ≥ 2 rows each, equal width", a.rows(),
                    a.cols(), b.rows(), b.cols()));
  const Eigen::RowVectorXd ma = a.colwise().mean(), mb = b.colwise().mean();
  const Eigen::MatrixXd ca = a.rowwise() - ma, cb = b.rowwise() - mb;
  const Eigen::MatrixXd sa = ca.transpose() * ca / double(a.rows() - 1);
  const Eigen::MatrixXd sb = cb.transpose() * cb / double(b.rows() - 1);
  // tr((Σa Σb)^½) = tr((Σa^½ Σb Σa^½)^½): the second is a symmetric PSD root, stable to compute
  const Eigen::MatrixXd ra = sqrt_psd(sa);
  const double cross = sqrt_psd(ra * sb * ra).trace();
  const double covariance = sa.trace() + sb.trace() - 2 * cross;
  const double spread = std::pow(std::sqrt(sa.trace()) - std::sqrt(sb.trace()), 2);
  // the square roots' rounding can leave a shape of −1e-15 where it is 0
  return {(ma - mb).squaredNorm(), spread, std::max(covariance - spread, 0.0)};
}

double frechet_distance(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) { return frechet_parts(a, b).total(); }

double frechet_distance(const std::vector<Frames>& a, const std::vector<Frames>& b) {
  if (!a.empty() && !b.empty() && a[0].cols() != b[0].cols())
    throw std::invalid_argument(fmt::format(
        "frechet_distance: the first set's clips have {} dims, the second's {} dims", a[0].cols(), b[0].cols()));
  return frechet_distance(feature_matrix(a), feature_matrix(b));
}

}  // namespace wae
