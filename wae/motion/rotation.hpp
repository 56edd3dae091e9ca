#pragma once
// Rotations for the Human3.6M joint angles: exponential map ⇄ rotation matrix, matrix → Euler.
//
// An exponential map r ∈ R³ is axis × angle (radians): θ = ‖r‖, k = r/θ. Its matrix is Rodrigues'
// R = I + sin θ K + (1 − cos θ) K², K = [k]× (the cross-product matrix). H3.6M stores one such
// triple per joint (docs/data.md §4); the skeleton composes them as row vectors (p · R), and the
// Euler-angle metric converts them with SRNN's RotMat2Euler.
//
// Worked example:
//   Eigen::Vector3d r(0, 0, 1.5707963267948966);  // a quarter turn about z
//   Eigen::Matrix3d R = wae::expmap_to_matrix(r);  // [[0,-1,0],[1,0,0],[0,0,1]]
//   wae::matrix_to_expmap(R);                  // (0, 0, π/2) again
//   wae::matrix_to_euler(R);                   // (0, 0, -π/2): E3 = atan2(R01, R00)
//
// Everything is double: the metric is compared to three decimals and FK is accumulated over
// 32 joints, so float round-off has no place here.

#include <Eigen/Core>
#include <algorithm>
#include <cmath>

namespace wae {

// [k]×, so that [k]× v = k × v.
inline Eigen::Matrix3d cross_matrix(const Eigen::Vector3d& k) {
  Eigen::Matrix3d K;
  K << 0, -k.z(), k.y(),  //
      k.z(), 0, -k.x(),   //
      -k.y(), k.x(), 0;
  return K;
}

// R = I + sin θ K + (1 − cos θ) K², θ = ‖r‖, K = [r/θ]×.
// Near θ = 0 the series I + [r]× + ½[r]×² is used instead: it is exact to O(θ³) and avoids r/θ.
inline Eigen::Matrix3d expmap_to_matrix(const Eigen::Vector3d& r) {
  const double theta = r.norm();
  if (theta < 1e-8) {
    const Eigen::Matrix3d W = cross_matrix(r);
    return Eigen::Matrix3d::Identity() + W + 0.5 * W * W;
  }
  const Eigen::Matrix3d K = cross_matrix(r / theta);
  return Eigen::Matrix3d::Identity() + std::sin(theta) * K + (1.0 - std::cos(theta)) * K * K;
}

// The inverse of expmap_to_matrix, with θ ∈ [0, π]:
//   sin θ · k = vee(R − Rᵀ)/2,  cos θ = (tr R − 1)/2,  θ = atan2(‖sin θ · k‖, cos θ).
// For θ > π/2 the antisymmetric part loses k as sin θ → 0, so k is read from the symmetric part
// instead, (R + Rᵀ)/2 − cos θ · I = (1 − cos θ) k kᵀ, whose largest column is well conditioned;
// its sign is taken from sin θ · k. At exactly θ = π both signs are the same rotation.
// R must be a rotation (orthonormal, det 1); this is not checked.
inline Eigen::Vector3d matrix_to_expmap(const Eigen::Matrix3d& R) {
  const Eigen::Vector3d s(0.5 * (R(2, 1) - R(1, 2)), 0.5 * (R(0, 2) - R(2, 0)), 0.5 * (R(1, 0) - R(0, 1)));
  const double c = std::clamp(0.5 * (R.trace() - 1.0), -1.0, 1.0);
  const double sin_theta = s.norm();
  const double theta = std::atan2(sin_theta, c);
  if (c >= 0.0) {
    // θ / sin θ → 1 as θ → 0; below 1e-8 the ratio is 1 to double precision.
    const double scale = theta < 1e-8 ? 1.0 : theta / sin_theta;
    return scale * s;
  }
  const Eigen::Matrix3d B = 0.5 * (R + R.transpose()) - c * Eigen::Matrix3d::Identity();
  Eigen::Index j = 0;
  B.diagonal().maxCoeff(&j);
  Eigen::Vector3d k = B.col(j).normalized();
  if (k.dot(s) < 0.0) k = -k;
  return theta * k;
}

// SRNN's RotMat2Euler (as Martinez et al.'s data_utils.rotmat2euler), returned as (E1, E2, E3):
//   E2 = −asin R₀₂,  E1 = atan2(R₁₂/cos E2, R₂₂/cos E2),  E3 = atan2(R₀₁/cos E2, R₀₀/cos E2);
// in gimbal lock (R₀₂ = ±1 exactly, as SRNN tests it) E3 = 0, δ = atan2(R₀₁, R₀₂) and
//   R₀₂ = −1: E2 = π/2,  E1 = E3 + δ;     R₀₂ = +1: E2 = −π/2,  E1 = −E3 + δ.
// A product of rotations can round R₀₂ a few ulps past ±1, where asin is NaN: it is clamped
// first, so such a matrix takes the gimbal branch it is next to.
inline Eigen::Vector3d matrix_to_euler(const Eigen::Matrix3d& R) {
  constexpr double half_pi = 1.57079632679489661923;
  const double r02 = std::clamp(R(0, 2), -1.0, 1.0);
  if (r02 == 1.0 || r02 == -1.0) {
    const double e3 = 0.0;
    const double delta = std::atan2(R(0, 1), r02);
    if (r02 == -1.0) return Eigen::Vector3d(e3 + delta, half_pi, e3);
    return Eigen::Vector3d(-e3 + delta, -half_pi, e3);
  }
  const double e2 = -std::asin(r02);
  const double c2 = std::cos(e2);
  const double e1 = std::atan2(R(1, 2) / c2, R(2, 2) / c2);
  const double e3 = std::atan2(R(0, 1) / c2, R(0, 0) / c2);
  return Eigen::Vector3d(e1, e2, e3);
}

// The composition the Euler metric applies to each joint triple.
inline Eigen::Vector3d expmap_to_euler(const Eigen::Vector3d& r) { return matrix_to_euler(expmap_to_matrix(r)); }

}  // namespace wae
