#include "wae/evaluation/power_spectrum.hpp"

#include <cmath>
#include <limits>
#include <stdexcept>

#include <fmt/format.h>

#include "wae/motion/pi.hpp"

namespace wae {

Eigen::MatrixXd power_spectrum(const std::vector<Frames>& clips) {
  if (clips.empty()) throw std::invalid_argument("power_spectrum: no clips");
  const Eigen::Index T = clips[0].rows(), D = clips[0].cols(), F = T / 2;
  if (T < 2) throw std::invalid_argument(fmt::format("power_spectrum: clips of {} frames (at least 2)", T));
  // The DFT's basis, cos and sin of 2π f t / T: [F, T] each. T is a clip's length (50), so the
  // direct sum costs no more than a library's FFT would save.
  Eigen::MatrixXd cosine(F, T), sine(F, T);
  for (Eigen::Index f = 0; f < F; ++f)
    for (Eigen::Index t = 0; t < T; ++t) {
      const double angle = 2 * kPi * double(f + 1) * double(t) / double(T);
      cosine(f, t) = std::cos(angle), sine(f, t) = std::sin(angle);
    }
  Eigen::MatrixXd power = Eigen::MatrixXd::Zero(D, F);
  for (size_t k = 0; k < clips.size(); ++k) {
    const Frames& c = clips[k];
    if (c.rows() != T || c.cols() != D)
      throw std::invalid_argument(
          fmt::format("power_spectrum: clip {} is [{}, {}], clip 0 [{}, {}]", k, c.rows(), c.cols(), T, D));
    const Eigen::MatrixXd centred = c.rowwise() - c.colwise().mean();  // [T, D]
    const Eigen::MatrixXd re = cosine * centred, im = sine * centred;  // [F, D]
    power += (re.array().square() + im.array().square()).matrix().transpose();
  }
  return power / double(clips.size());
}

double spectrum_kl(const Eigen::MatrixXd& p, const Eigen::MatrixXd& q) {
  if (p.rows() != q.rows() || p.cols() != q.cols())
    throw std::invalid_argument(
        fmt::format("spectrum_kl: spectra [{}, {}] and [{}, {}] differ", p.rows(), p.cols(), q.rows(), q.cols()));
  double sum = 0;
  long dims = 0;
  for (Eigen::Index d = 0; d < p.rows(); ++d) {
    const double p_total = p.row(d).sum(), q_total = q.row(d).sum();
    if (!(p_total > 0) || !(q_total > 0)) continue;
    double kl = 0;
    for (Eigen::Index f = 0; f < p.cols(); ++f) {
      const double pf = p(d, f) / p_total, qf = q(d, f) / q_total;
      if (pf > 0) kl += pf * std::log(pf / qf);  // qf = 0 where pf > 0: infinite, as it should be
    }
    sum += kl, ++dims;
  }
  return dims == 0 ? std::numeric_limits<double>::quiet_NaN() : sum / double(dims);
}

}  // namespace wae
