#pragma once
// How a set of clips moves, frequency by frequency (Hernandez et al. 2019 judge generated motion by
// it): a decoder that smooths its motions has too little power at the high frequencies, whatever
// its poses.
//
// Shapes: clips [T, D], all of one shape; spectra [D, F] with F = ⌊T/2⌋ frequencies f = 1 … F
// (f cycles per clip; the clip's mean, f = 0, is left out).
//   P_d(f)  = mean over clips of |Σ_t (x_td − x̄_d) e^(−2πi f t / T)|²     (power_spectrum)
//   p_d(f)  = P_d(f) / Σ_f' P_d(f')                                          each dim's distribution
//   KL(p‖q) = mean over d of Σ_f p_d(f) log(p_d(f) / q_d(f))                 (spectrum_kl)
// A dim without power (a constant) has no distribution: it is left out of the mean, and the KL is
// NaN when no dim has power in both sets.
//
//   Eigen::MatrixXd real = wae::power_spectrum(real_clips), fake = wae::power_spectrum(samples);
//   double kl = wae::spectrum_kl(real, fake);   // 0 when the two move with the same rhythm

#include <vector>

#include <Eigen/Core>

#include "wae/motion/frames.hpp"

namespace wae {

// Throws when there is no clip, a clip has fewer than 2 frames, or the clips differ in shape.
Eigen::MatrixXd power_spectrum(const std::vector<Frames>& clips);
// Throws naming both shapes when p and q differ.
double spectrum_kl(const Eigen::MatrixXd& p, const Eigen::MatrixXd& q);

}  // namespace wae
