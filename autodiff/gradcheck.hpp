#pragma once
// gradcheck: verifies the tape's gradients of any function of tensors against forward mode.
//
//   auto f = [](auto& tape, const auto& x) { return ad::sum(ad::tanh(ad::matmul(x[0], x[1]))); };
//   ad::GradcheckReport r = ad::gradcheck(f, {A, B});
//   if (!r.ok()) std::cerr << r.summary();
//
// f must be generic in the scalar type: it is called with a Tape<double> and with a
// Tape<ceres::Jet<double, 4>>. For each input x_i, with a random upstream gradient v:
//   1. forward mode: Jets seeded with random directions u_k give J·u_k exactly (no step size);
//   2. reverse mode: the tape, seeded with v, gives Jᵀ·v;
//   3. ⟨v, J·u_k⟩ must equal ⟨Jᵀ·v, u_k⟩ (the adjoint identity) to a relative `tolerance`.
// On small shapes the full Jacobian is also built both ways and compared entry by entry, and
// central finite differences serve as a third, looser witness.

#include <algorithm>
#include <cmath>
#include <random>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include <ceres/jet.h>

#include "autodiff/random.hpp"
#include "autodiff/tape.hpp"

namespace ad {

struct GradcheckOptions {
  unsigned seed = 1;
  int rounds = 2;                     // directions per input: 4 per round
  Index jacobian_max_entries = 4096;  // build the full Jacobian when outputs × input entries ≤ this
  double fd_step = 1e-6;              // relative to max(1, ‖x_i‖∞)
  double tolerance = 1e-10;           // Jets against the tape, and the full Jacobian
  double fd_tolerance = 1e-5;         // finite differences against the tape
};

// The worst disagreement seen for one input; the "expected" side is forward mode.
struct InputCheck {
  double jet_error = 0;  // max over directions of |⟨v,Ju⟩ − ⟨Jᵀv,u⟩| / max(|⟨v,Ju⟩|, |⟨Jᵀv,u⟩|)
  double jet_expected = 0, jet_actual = 0;
  double jacobian_error = -1;  // max entry difference / max |J| (−1: too large to build)
  double fd_error = 0;         // as jet_error, with finite differences in place of Jets (and a floor
                               // at the quotient's rounding noise)
  double fd_expected = 0, fd_actual = 0;
};

struct GradcheckReport {
  std::vector<InputCheck> inputs;
  double value_error = 0;     // forward values in double against the Jets' real parts
  std::set<std::string> ops;  // the ops recorded on the tape
  GradcheckOptions options;

  double worst_jet() const { return worst(&InputCheck::jet_error); }
  double worst_jacobian() const { return worst(&InputCheck::jacobian_error); }
  double worst_fd() const { return worst(&InputCheck::fd_error); }
  bool ok() const {
    return value_error <= options.tolerance && worst_jet() <= options.tolerance &&
           worst_jacobian() <= options.tolerance && worst_fd() <= options.fd_tolerance;
  }
  std::string summary() const {
    std::string s;
    for (size_t i = 0; i < inputs.size(); ++i) {
      const InputCheck& c = inputs[i];
      s += fmt::format(
          "input {}: jet {:.3g} (forward {:.17g}, reverse {:.17g}, difference {:.3g}); jacobian {}; "
          "finite difference {:.3g} (fd {:.12g}, reverse {:.12g})\n",
          i, c.jet_error, c.jet_expected, c.jet_actual, c.jet_expected - c.jet_actual,
          c.jacobian_error < 0 ? std::string("not built") : fmt::format("{:.3g}", c.jacobian_error), c.fd_error,
          c.fd_expected, c.fd_actual);
    }
    if (value_error > 0) s += fmt::format("forward values: double against Jet differ by {:.3g}\n", value_error);
    return s;
  }

 private:
  double worst(double InputCheck::*field) const {
    double w = 0;
    for (const InputCheck& c : inputs) w = std::max(w, c.*field);
    return w;
  }
};

namespace detail {

using Jet = ceres::Jet<double, 4>;

inline double relative_error(double expected, double actual) {
  const double scale = std::max(std::abs(expected), std::abs(actual));
  return scale == 0 ? 0 : std::abs(expected - actual) / scale;
}

template <typename S, typename F>
Var<S> run(const F& f, Tape<S>& tape, const std::vector<Tensor<S>>& xs, bool requires_grad) {
  std::vector<Var<S>> vars;
  for (const Tensor<S>& x : xs) vars.push_back(tape.leaf(x, requires_grad));
  const std::vector<Var<S>>& inputs = vars;
  return f(tape, inputs);
}

inline Tensor<double> random_like(Index rows, Index cols, std::mt19937_64& rng) {
  Tensor<double> t(rows, cols);
  for (Index k = 0; k < t.size(); ++k) t.data()[k] = standard_normal(rng);
  return t;
}

// Jets with real parts xs and, on input `which`, the derivative parts dirs[0..3] (the others 0).
inline std::vector<Tensor<Jet>> seed_jets(const std::vector<Tensor<double>>& xs, size_t which,
                                          const std::vector<Tensor<double>>& dirs) {
  std::vector<Tensor<Jet>> js;
  for (size_t m = 0; m < xs.size(); ++m) {
    Tensor<Jet> j = xs[m].cast<Jet>();
    if (m == which)
      for (Index e = 0; e < j.size(); ++e)
        for (size_t k = 0; k < dirs.size(); ++k) j.data()[e].v[k] = dirs[k].data()[e];
    js.push_back(std::move(j));
  }
  return js;
}

}  // namespace detail

template <typename F>
GradcheckReport gradcheck(const F& f, const std::vector<Tensor<double>>& xs, const GradcheckOptions& options = {}) {
  using detail::Jet;
  constexpr int K = 4;
  std::mt19937_64 rng(options.seed);
  GradcheckReport report;
  report.options = options;

  // Reverse mode: Jᵀ·v for a random upstream gradient v.
  Tape<double> tape;
  const Var<double> y = detail::run(f, tape, xs, true);
  for (Index k = 0; k < tape.size(); ++k) report.ops.insert(tape.node(k).op);
  const Index M = y.value().size();
  const Tensor<double> v = detail::random_like(y.rows(), y.cols(), rng);
  tape.backward(y, v);
  std::vector<Tensor<double>> vjp;
  for (size_t i = 0; i < xs.size(); ++i) vjp.push_back(tape.grad(static_cast<Index>(i)));

  const double y_scale = std::max(1.0, y.value().cwiseAbs().maxCoeff());
  for (size_t i = 0; i < xs.size(); ++i) {
    InputCheck check;
    const Index N = xs[i].size();
    // Forward mode against reverse mode, in random directions.
    for (int round = 0; round < options.rounds; ++round) {
      std::vector<Tensor<double>> dirs;
      for (int k = 0; k < K; ++k) dirs.push_back(detail::random_like(xs[i].rows(), xs[i].cols(), rng));
      Tape<Jet> jtape;
      const Var<Jet> yj = detail::run(f, jtape, detail::seed_jets(xs, i, dirs), false);
      for (Index e = 0; e < M; ++e)
        report.value_error =
            std::max(report.value_error, std::abs(yj.value().data()[e].a - y.value().data()[e]) / y_scale);
      for (int k = 0; k < K; ++k) {
        double forward = 0;
        for (Index e = 0; e < M; ++e) forward += v.data()[e] * yj.value().data()[e].v[k];
        const double reverse = vjp[i].cwiseProduct(dirs[k]).sum();
        const double err = detail::relative_error(forward, reverse);
        if (err >= check.jet_error) {
          check.jet_error = err;
          check.jet_expected = forward;
          check.jet_actual = reverse;
        }
      }
      // Central finite differences along the first direction.
      const double h = options.fd_step * std::max(1.0, xs[i].cwiseAbs().maxCoeff());
      std::vector<Tensor<double>> plus = xs, minus = xs;
      plus[i] += h * dirs[0];
      minus[i] -= h * dirs[0];
      Tape<double> tp, tm;
      const Tensor<double>& yp = detail::run(f, tp, plus, false).value();
      const Tensor<double>& ym = detail::run(f, tm, minus, false).value();
      const double fd = v.cwiseProduct(yp - ym).sum() / (2 * h);
      const double reverse = vjp[i].cwiseProduct(dirs[0]).sum();
      // A difference quotient cannot resolve less than its own rounding noise, ~ε·Σ|v ⊙ y| / h.
      const double resolution = 1e-15 * v.cwiseProduct(yp).cwiseAbs().sum() / h;
      const double err = std::abs(fd - reverse) / std::max({std::abs(fd), std::abs(reverse), resolution});
      if (err >= check.fd_error) {
        check.fd_error = err;
        check.fd_expected = fd;
        check.fd_actual = reverse;
      }
    }
    // The full Jacobian, both ways, on small shapes.
    if (M * N <= options.jacobian_max_entries) {
      Tensor<double> forward(M, N), reverse(M, N);
      for (Index e0 = 0; e0 < N; e0 += K) {
        std::vector<Tensor<double>> dirs;
        for (Index e = e0; e < e0 + K; ++e) {
          Tensor<double> d = Tensor<double>::Zero(xs[i].rows(), xs[i].cols());
          if (e < N) d.data()[e] = 1;
          dirs.push_back(d);
        }
        Tape<Jet> jtape;
        const Var<Jet> yj = detail::run(f, jtape, detail::seed_jets(xs, i, dirs), false);
        for (Index e = e0; e < std::min(N, e0 + K); ++e)
          for (Index o = 0; o < M; ++o) forward(o, e) = yj.value().data()[o].v[e - e0];
      }
      for (Index o = 0; o < M; ++o) {
        Tensor<double> seed = Tensor<double>::Zero(y.rows(), y.cols());
        seed.data()[o] = 1;
        tape.backward(y, seed);
        const Tensor<double>& g = tape.grad(static_cast<Index>(i));
        for (Index e = 0; e < N; ++e) reverse(o, e) = g.data()[e];
      }
      const double scale = forward.cwiseAbs().maxCoeff();
      const double diff = (forward - reverse).cwiseAbs().maxCoeff();
      check.jacobian_error = scale == 0 ? diff : diff / scale;
    }
    report.inputs.push_back(check);
  }
  return report;
}

}  // namespace ad
