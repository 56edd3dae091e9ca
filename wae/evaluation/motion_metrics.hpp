#pragma once
// Metrics of generated motion, for `motion-wae evaluate` (docs/results.md explains them).
//
// Shapes: clips [T, D] of normalized joint angles, D/3 joints of 3 dims each.
//   joint_distance(a, b)  the reconstruction metric of training: the mean over frames and joints of
//                         the Euclidean distance between a's and b's joint triples
//   diversity(clips)      the mean joint_distance over all pairs of clips: 0 when every sample is the
//                         same motion (a collapsed generator), comparable with that of real clips
//   clip_features(clip)   [4D]: per dim, its mean over the clip, its std, its mean |velocity| and
//                         its mean |acceleration| (frame-to-frame differences at 25 Hz): the pose,
//                         how far it moves, how fast and how smoothly. T ≥ 3.
//   feature_matrix(clips) [N, 4D]: one clip's features a row
//   frechet_distance      between Gaussians fitted to two sets of features,
//                         ‖μ₁ − μ₂‖² + tr(Σ₁ + Σ₂ − 2 (Σ₁^½ Σ₂ Σ₁^½)^½): 0 for identical statistics
//   frechet_parts         the same distance in three parts that say where two sets differ: the
//                         means', the total spread's and the spread's shape (FrechetParts)
//   feature_offsets       which single features set generated clips apart from real ones: per
//                         feature, (μ_gen − μ_real)/σ_real and σ_gen/σ_real, the largest |shift| first

#include <string>
#include <vector>

#include <Eigen/Core>

#include "wae/motion/h36m.hpp"

namespace wae {

double joint_distance(const Frames& a, const Frames& b);
double diversity(const std::vector<Frames>& clips);
Eigen::RowVectorXd clip_features(const Frames& clip);
// Throws naming both widths when the clips are not all as wide as the first, and when there is none.
Eigen::MatrixXd feature_matrix(const std::vector<Frames>& clips);
// Rows of a and b are feature vectors (at least 2 of each, the same width).
double frechet_distance(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b);
// Of the clips' features; throws naming both widths when a's clips and b's differ in width.
double frechet_distance(const std::vector<Frames>& a, const std::vector<Frames>& b);

// frechet_distance = mean + spread + shape, each ≥ 0:
//   mean    ‖μ₁ − μ₂‖²
//   spread  (√tr Σ₁ − √tr Σ₂)²: the total variances alone, as if the two spreads had one shape
//   shape   the covariance term's rest, tr(Σ₁ + Σ₂ − 2 (Σ₁^½ Σ₂ Σ₁^½)^½) − spread: ≥ 0 because
//           tr (Σ₁^½ Σ₂ Σ₁^½)^½ ≤ √(tr Σ₁ tr Σ₂) (Cauchy–Schwarz), 0 when Σ₂ = c² Σ₁; a set spread as
//           much as the other in total but along other directions scores here.
struct FrechetParts {
  double mean = 0, spread = 0, shape = 0;
  double total() const { return mean + spread + shape; }
};
FrechetParts frechet_parts(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b);

// clip_features' 4D names for clips of the raw dims `used` (Normalization::used): "pose of
// LeftUpLeg x (dim 21)", "speed of …", the joint and axis of each exponential-map dim.
std::vector<std::string> clip_feature_names(const std::vector<int>& used);

// One feature's offset: the generated clips' mean minus the real ones', in units of the real
// clips' std (a shift of 1 puts the average generated clip a whole real spread away), and the
// ratio of the stds.
struct FeatureOffset {
  std::string feature;
  double shift = 0, spread = 0;
};
// The `count` features of largest |shift| (rows of generated and real are feature vectors, as many
// columns as names); features with no spread among the real clips are left out.
std::vector<FeatureOffset> feature_offsets(const Eigen::MatrixXd& generated, const Eigen::MatrixXd& real,
                                           const std::vector<std::string>& names, size_t count);

}  // namespace wae
