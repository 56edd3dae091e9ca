// Rotations: Rodrigues' matrix is a rotation, the exponential map round-trips (including near 0 and
// near π), known rotations give their known matrices and SRNN's Euler angles.
#include "wae/motion/rotation.hpp"
#include "wae/motion/pi.hpp"

#include <gtest/gtest.h>

#include <Eigen/LU>
#include <cmath>
#include <random>

namespace {

using wae::kPi;

double max_abs(const Eigen::Matrix3d& m) { return m.cwiseAbs().maxCoeff(); }

Eigen::Vector3d random_axis(std::mt19937_64& rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  return Eigen::Vector3d(n(rng), n(rng), n(rng)).normalized();
}

// Two exponential maps name the same rotation when their matrices agree.
void expect_same_rotation(const Eigen::Vector3d& a, const Eigen::Vector3d& b, double tol) {
  EXPECT_LT(max_abs(wae::expmap_to_matrix(a) - wae::expmap_to_matrix(b)), tol)
      << "a = " << a.transpose() << ", b = " << b.transpose();
}

TEST(Rotation, ExpmapGivesOrthonormalDeterminantOne) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> angle(0.0, 3.0 * kPi);
  for (int i = 0; i < 1000; ++i) {
    const Eigen::Vector3d r = angle(rng) * random_axis(rng);
    const Eigen::Matrix3d R = wae::expmap_to_matrix(r);
    EXPECT_LT(max_abs(R * R.transpose() - Eigen::Matrix3d::Identity()), 1e-14) << r.transpose();
    EXPECT_NEAR(R.determinant(), 1.0, 1e-14) << r.transpose();
  }
}

TEST(Rotation, ZeroIsIdentityAndTinyAnglesAreFirstOrder) {
  EXPECT_EQ(wae::expmap_to_matrix(Eigen::Vector3d::Zero()), Eigen::Matrix3d::Identity());
  const Eigen::Vector3d r(1e-10, -2e-10, 3e-10);
  const Eigen::Matrix3d R = wae::expmap_to_matrix(r);
  EXPECT_LT(max_abs(R - Eigen::Matrix3d::Identity() - wae::cross_matrix(r)), 1e-19);
  EXPECT_LT((wae::matrix_to_expmap(R) - r).norm(), 1e-22);
}

TEST(Rotation, KnownRotations) {
  // A quarter turn about z maps x to y (column vectors: R e_x = e_y).
  Eigen::Matrix3d Rz;
  Rz << 0, -1, 0, 1, 0, 0, 0, 0, 1;
  EXPECT_LT(max_abs(wae::expmap_to_matrix(Eigen::Vector3d(0, 0, kPi / 2)) - Rz), 1e-15);
  // A half turn about x.
  Eigen::Matrix3d Rx;
  Rx << 1, 0, 0, 0, -1, 0, 0, 0, -1;
  EXPECT_LT(max_abs(wae::expmap_to_matrix(Eigen::Vector3d(kPi, 0, 0)) - Rx), 1e-15);
  // 120° about (1,1,1)/√3 permutes the axes: x → y → z → x.
  Eigen::Matrix3d P;
  P << 0, 0, 1, 1, 0, 0, 0, 1, 0;
  const Eigen::Vector3d axis = Eigen::Vector3d(1, 1, 1).normalized();
  EXPECT_LT(max_abs(wae::expmap_to_matrix(2 * kPi / 3 * axis) - P), 1e-15);
  EXPECT_LT((wae::matrix_to_expmap(P) - 2 * kPi / 3 * axis).norm(), 1e-14);
  // A full turn is the identity.
  EXPECT_LT(max_abs(wae::expmap_to_matrix(2 * kPi * axis) - Eigen::Matrix3d::Identity()), 1e-14);
}

TEST(Rotation, RoundTripAcrossAllAngles) {
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> angle(0.0, kPi);
  for (int i = 0; i < 2000; ++i) {
    const Eigen::Vector3d r = angle(rng) * random_axis(rng);
    const Eigen::Vector3d back = wae::matrix_to_expmap(wae::expmap_to_matrix(r));
    EXPECT_LT((back - r).norm(), 1e-12) << r.transpose();
  }
}

TEST(Rotation, RoundTripNearZeroAndNearPi) {
  std::mt19937_64 rng(13);
  for (double theta : {1e-12, 1e-9, 1e-7, 1e-5, 1e-3}) {
    const Eigen::Vector3d r = theta * random_axis(rng);
    const Eigen::Vector3d back = wae::matrix_to_expmap(wae::expmap_to_matrix(r));
    EXPECT_LT((back - r).norm(), 1e-15 * std::max(1.0, theta * 1e3)) << "theta " << theta;
  }
  for (double gap : {1e-3, 1e-5, 1e-7}) {
    const Eigen::Vector3d r = (kPi - gap) * random_axis(rng);
    const Eigen::Vector3d back = wae::matrix_to_expmap(wae::expmap_to_matrix(r));
    // The axis sign is recoverable as long as sin θ is above round-off.
    EXPECT_LT((back - r).norm(), 1e-8) << "gap " << gap;
  }
  // At exactly π, r and −r are the same rotation; either answer is right.
  const Eigen::Vector3d r = kPi * random_axis(rng);
  const Eigen::Vector3d back = wae::matrix_to_expmap(wae::expmap_to_matrix(r));
  EXPECT_NEAR(back.norm(), kPi, 1e-12);
  expect_same_rotation(back, r, 1e-14);
  // Angles above π come back as the equivalent rotation with θ ≤ π.
  const Eigen::Vector3d big = 4.0 * random_axis(rng);
  const Eigen::Vector3d small = wae::matrix_to_expmap(wae::expmap_to_matrix(big));
  EXPECT_NEAR(small.norm(), 2 * kPi - 4.0, 1e-12);
  expect_same_rotation(small, big, 1e-14);
}

// The matrices SRNN's formula inverts: R = (Rz(c)·Ry(b)·Rx(a))ᵀ has R₀₂ = −sin b,
// R₁₂ = sin a cos b, R₂₂ = cos a cos b, R₀₁ = cos b sin c, R₀₀ = cos b cos c, so away from
// gimbal lock (|b| < π/2) the angles (a, b, c) must come back.
Eigen::Matrix3d euler_to_matrix(double a, double b, double c) {
  const Eigen::Matrix3d Rx = wae::expmap_to_matrix(Eigen::Vector3d(a, 0, 0));
  const Eigen::Matrix3d Ry = wae::expmap_to_matrix(Eigen::Vector3d(0, b, 0));
  const Eigen::Matrix3d Rz = wae::expmap_to_matrix(Eigen::Vector3d(0, 0, c));
  return (Rz * Ry * Rx).transpose();
}

TEST(Rotation, EulerInvertsItsConvention) {
  std::mt19937_64 rng(17);
  std::uniform_real_distribution<double> wide(-kPi + 1e-3, kPi - 1e-3);
  std::uniform_real_distribution<double> half(-kPi / 2 + 1e-3, kPi / 2 - 1e-3);
  for (int i = 0; i < 1000; ++i) {
    const double a = wide(rng), b = half(rng), c = wide(rng);
    const Eigen::Matrix3d R = euler_to_matrix(a, b, c);
    EXPECT_NEAR(R(0, 2), -std::sin(b), 1e-14);
    EXPECT_NEAR(R(1, 2), std::sin(a) * std::cos(b), 1e-14);
    EXPECT_NEAR(R(2, 2), std::cos(a) * std::cos(b), 1e-14);
    EXPECT_NEAR(R(0, 1), std::cos(b) * std::sin(c), 1e-14);
    EXPECT_NEAR(R(0, 0), std::cos(b) * std::cos(c), 1e-14);
    const Eigen::Vector3d e = wae::matrix_to_euler(R);
    EXPECT_NEAR(e(0), a, 1e-10);
    EXPECT_NEAR(e(1), b, 1e-10);
    EXPECT_NEAR(e(2), c, 1e-10);
  }
}

TEST(Rotation, EulerKnownValues) {
  EXPECT_EQ(wae::matrix_to_euler(Eigen::Matrix3d::Identity()), Eigen::Vector3d::Zero());
  // Quarter turn about z (expmap convention): R01 = −1, R00 = 0 → E3 = −π/2.
  const Eigen::Vector3d e = wae::expmap_to_euler(Eigen::Vector3d(0, 0, kPi / 2));
  EXPECT_NEAR(e(0), 0.0, 1e-15);
  EXPECT_NEAR(e(1), 0.0, 1e-15);
  EXPECT_NEAR(e(2), -kPi / 2, 1e-15);
  // A rotation about x alone leaves E2 = E3 = 0: the zero dims of 1-DOF joints stay zero.
  const Eigen::Vector3d ex = wae::expmap_to_euler(Eigen::Vector3d(0.7, 0, 0));
  EXPECT_NEAR(ex(0), -0.7, 1e-15);
  EXPECT_EQ(ex(1), 0.0);
  EXPECT_EQ(ex(2), 0.0);
}

TEST(Rotation, EulerGimbalCases) {
  // R02 exactly −1: E2 = π/2, E3 = 0, E1 = atan2(R01, R02).
  Eigen::Matrix3d R;
  R << 0, 0, -1, 0, 1, 0, 1, 0, 0;
  Eigen::Vector3d e = wae::matrix_to_euler(R);
  EXPECT_EQ(e(1), kPi / 2);
  EXPECT_EQ(e(2), 0.0);
  EXPECT_DOUBLE_EQ(e(0), std::atan2(0.0, -1.0));
  // R02 exactly +1 (a rotation's row 0 is then (0, 0, 1), so δ = atan2(0, 1) = 0).
  const double s = std::sin(0.3), c = std::cos(0.3);
  R << 0, 0, 1, s, c, 0, -c, s, 0;
  e = wae::matrix_to_euler(R);
  EXPECT_EQ(e(1), -kPi / 2);
  EXPECT_EQ(e(2), 0.0);
  EXPECT_DOUBLE_EQ(e(0), std::atan2(0.0, 1.0));
  // Gimbal results are finite (no 0/0 from the general branch).
  EXPECT_TRUE(e.allFinite());
}

TEST(Rotation, EulerOfAnEntryRoundedPastOne) {
  // A product of rotations can leave R02 a few ulps outside [−1, 1]; asin would give NaN there.
  // Such a matrix is the gimbal case next to it: the same angles as with R02 = ±1 exactly.
  const double s = std::sin(0.3), c = std::cos(0.3);
  for (const double sign : {1.0, -1.0}) {
    double past = sign;
    for (int ulp = 0; ulp < 3; ++ulp) past = std::nextafter(past, 2.0 * sign);
    Eigen::Matrix3d R, exact;
    exact << 0, 0, sign, s, c, 0, -sign * c, sign * s, 0;
    R = exact;
    R(0, 2) = past;
    const Eigen::Vector3d e = wae::matrix_to_euler(R);
    ASSERT_TRUE(e.allFinite()) << "R02 = " << past;
    EXPECT_EQ(e, wae::matrix_to_euler(exact)) << "R02 = " << past;
    EXPECT_EQ(e(1), -sign * kPi / 2);
  }
}

}  // namespace
