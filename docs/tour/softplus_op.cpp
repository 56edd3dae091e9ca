// docs/tour/softplus_op.cpp: a new op, its derivative beside it, and its check against Jets.
//   softplus_op           checks the op and exits 0 when its gradient is right
//   softplus_op --broken  checks a wrong derivative, and exits 1 as the check catches it
#include <cmath>
#include <cstdio>
#include <cstring>

#include "autodiff/autodiff.hpp"
#include "autodiff/gradcheck.hpp"
#include "autodiff/random.hpp"

bool g_broken = false;  // set by --broken: the tour's deliberate mistake

// y = log(1 + eˣ);  dx += dy ⊙ σ(x)
template <typename T>
ad::Var<T> softplus(ad::Var<T> x) {
  ad::Node<T>& y = x.tape().record("softplus", {x}, [](ad::Tape<T>& t, const ad::Node<T>& n) {
    const ad::Tensor<T>& xv = t.value(n.a());
    t.accumulate(n.a(), n.grad.binaryExpr(xv, [](const T& g, const T& v) {
      using std::exp;
      const T slope = g_broken ? T(1) / (T(1) + exp(v)) : T(1) / (T(1) + exp(-v));  // broken: σ(−x)
      return g * slope;
    }));
  });
  y.value = x.value().unaryExpr([](const T& v) {
    using std::exp;
    using std::log;
    return log(T(1) + exp(v));
  });
  return x.tape().finish(y);
}

int main(int argc, char** argv) {
  g_broken = argc == 2 && std::strcmp(argv[1], "--broken") == 0;
  std::mt19937_64 rng(1);
  ad::Tensor<double> x(3, 4);
  for (ad::Index k = 0; k < x.size(); ++k) x.data()[k] = ad::uniform_real(rng, -2, 2);
  // f is generic in the scalar: the tape runs it in double, forward mode with Jets
  auto f = [](auto& /*tape*/, const auto& in) { return softplus(in[0]); };
  const ad::GradcheckReport r = ad::gradcheck(f, {x});
  std::printf("%s%s\n", r.summary().c_str(), r.ok() ? "softplus: the gradient agrees" : "softplus: WRONG gradient");
  return r.ok() ? 0 : 1;
}
