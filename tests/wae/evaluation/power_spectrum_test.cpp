// The power spectrum of clips and the KL divergence of two spectra, on hand-computed sinusoids.

#include <gtest/gtest.h>

#include <cmath>

#include "tests/expect_error.hpp"
#include "wae/evaluation/power_spectrum.hpp"
#include "wae/motion/pi.hpp"

namespace {

// T = 8 frames of one dim: a·cos(2π t/8) + b·cos(2π 2t/8), plus an offset that the spectrum ignores.
wae::Frames waves(double a, double b) {
  wae::Frames clip(8, 1);
  for (int t = 0; t < 8; ++t)
    clip(t, 0) = 3 + a * std::cos(2 * wae::kPi * t / 8) + b * std::cos(2 * wae::kPi * 2 * t / 8);
  return clip;
}

TEST(PowerSpectrum, ACosineOnABinHasPowerThere) {
  // |Σ_t a cos(2π f t/T) e^(−2πi f t/T)|² = (a T/2)²: 16 at f = 1 for a = 1, 4 at f = 2 for b = 0.5.
  const Eigen::MatrixXd p = wae::power_spectrum({waves(1, 0.5)});
  ASSERT_EQ(p.rows(), 1);
  ASSERT_EQ(p.cols(), 4);
  EXPECT_NEAR(p(0, 0), 16, 1e-9);
  EXPECT_NEAR(p(0, 1), 4, 1e-9);
  EXPECT_NEAR(p(0, 2), 0, 1e-9);
  EXPECT_NEAR(p(0, 3), 0, 1e-9);
  // The mean over clips: (16 + 0)/2 at f = 1.
  EXPECT_NEAR(wae::power_spectrum({waves(1, 0), waves(0, 1)})(0, 0), 8, 1e-9);
}

TEST(PowerSpectrum, KlOfTwoSpectra) {
  const Eigen::MatrixXd p = wae::power_spectrum({waves(1, 0.5)}), q = wae::power_spectrum({waves(1, 1)});
  // p = (0.8, 0.2), q = (0.5, 0.5): 0.8 ln 1.6 + 0.2 ln 0.4.
  EXPECT_NEAR(wae::spectrum_kl(p, q), 0.8 * std::log(1.6) + 0.2 * std::log(0.4), 1e-9);
  EXPECT_NEAR(wae::spectrum_kl(p, p), 0, 1e-12);
  // A still dim has no distribution and is left out; with none left, NaN.
  Eigen::MatrixXd still = Eigen::MatrixXd::Zero(1, 4);
  EXPECT_TRUE(std::isnan(wae::spectrum_kl(p, still)));
  Eigen::MatrixXd two(2, 4), two_q(2, 4);
  two << p, still;
  two_q << q, q;
  EXPECT_NEAR(wae::spectrum_kl(two, two_q), wae::spectrum_kl(p, q), 1e-12);
}

TEST(PowerSpectrum, ErrorsNameTheShapes) {
  expect_error([] { wae::power_spectrum({}); }, "no clips");
  expect_error([] { wae::power_spectrum({waves(1, 0), wae::Frames::Zero(7, 1)}); }, "clip 1 is [7, 1], clip 0 [8, 1]");
  expect_error([] { wae::spectrum_kl(Eigen::MatrixXd::Zero(1, 4), Eigen::MatrixXd::Zero(2, 4)); }, "[1, 4] and [2, 4]");
}

}  // namespace
