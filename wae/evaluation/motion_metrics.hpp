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

}  // namespace wae
