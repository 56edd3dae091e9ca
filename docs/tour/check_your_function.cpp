// docs/tour/check_your_function.cpp: a function of your own, checked with ad::gradcheck, and its
// report read. Here: a motion's smoothness penalty plus its cosine similarity to a reference.
//   check_your_function             the gradient agrees: exit 0
//   check_your_function --detached  a norm taken off the tape, a classic bug: caught, exit 1
#include <cstdio>
#include <cstring>

#include "autodiff/autodiff.hpp"
#include "autodiff/gradcheck.hpp"
#include "autodiff/random.hpp"

// Written once, generic in the scalar S: double on the tape, ceres::Jet in forward mode.
template <typename S>
ad::Var<S> my_loss(ad::Var<S> X, ad::Var<S> R, bool detached) {
  const ad::Index T = X.rows();
  auto steps = ad::slice_rows(X, 1, T - 1) - ad::slice_rows(X, 0, T - 1);  // x_{t+1} − x_t
  auto smoothness = ad::mean(ad::square(steps));
  auto norm_x = ad::sqrt(ad::sum(ad::square(X)));
  if (detached) norm_x = X.tape().constant(norm_x.value());  // the bug: the norm no longer depends on X
  auto cosine = ad::div(ad::sum(ad::mul(X, R)), ad::mul(norm_x, ad::sqrt(ad::sum(ad::square(R)))));
  return smoothness - cosine;
}

int main(int argc, char** argv) {
  const bool detached = argc == 2 && std::strcmp(argv[1], "--detached") == 0;
  std::mt19937_64 rng(5);
  auto random = [&](ad::Index rows, ad::Index cols) {
    ad::Tensor<double> m(rows, cols);
    for (ad::Index k = 0; k < m.size(); ++k) m.data()[k] = ad::standard_normal(rng);
    return m;
  };
  const ad::Tensor<double> X = random(8, 3), R = random(8, 3);  // 8 frames of 3 values, and a reference
  auto f = [detached](auto& /*tape*/, const auto& x) { return my_loss(x[0], x[1], detached); };
  const ad::GradcheckReport r = ad::gradcheck(f, {X, R});

  // Reading the report: per input, three witnesses of the same gradient.
  //   jet          forward mode (exact) against the tape: rounding only, ~1e-15 (tolerance 1e-10)
  //   jacobian     every entry of J built both ways, relative to its largest entry (same tolerance)
  //   finite diff  central differences, a looser third opinion (tolerance 1e-5)
  std::printf("%s", r.summary().c_str());
  std::printf("ops on the tape:");
  for (const std::string& op : r.ops) std::printf(" %s", op.c_str());
  std::printf("\nworst: jet %.2g, jacobian %.2g, finite difference %.2g -> %s\n", r.worst_jet(), r.worst_jacobian(),
              r.worst_fd(), r.ok() ? "the gradient agrees" : "the gradient is WRONG");
  return r.ok() ? 0 : 1;
}
