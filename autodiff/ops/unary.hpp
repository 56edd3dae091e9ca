#pragma once
// Elementwise functions y = f(x), x and y of the same shape [R, C].
// Each saves what its derivative needs: the output for sigmoid, tanh, exp and sqrt, the input
// (already on the tape) for the others.

#include <cmath>

#include "autodiff/tape.hpp"

namespace ad {

// Applies a scalar function to every entry; `using std::f` lets ADL pick ceres' Jet overloads.
template <typename T, typename F>
Var<T> unary(const char* op, Var<T> x, typename Node<T>::Backward backward, F f, double c = 0) {
  Node<T>& y = x.tape().record(op, {x}, backward);
  y.c = c;
  y.value = x.value().unaryExpr(f);
  return x.tape().finish(y);
}

// y = σ(x) = 1 / (1 + e^−x);  dx += dy ⊙ y ⊙ (1 − y)
template <typename T>
Var<T> sigmoid(Var<T> x) {
  return unary(
      "sigmoid", x,
      [](Tape<T>& t, const Node<T>& n) {
        t.accumulate(n.a(), n.grad.cwiseProduct(n.value.cwiseProduct((T(1) - n.value.array()).matrix())));
      },
      [](const T& v) {  // never exponentiates a large positive number
        using std::exp;
        return v >= T(0) ? T(1) / (T(1) + exp(-v)) : exp(v) / (T(1) + exp(v));
      });
}

// y = tanh(x);  dx += dy ⊙ (1 − y²)
template <typename T>
Var<T> tanh(Var<T> x) {
  return unary(
      "tanh", x,
      [](Tape<T>& t, const Node<T>& n) {
        t.accumulate(n.a(), n.grad.cwiseProduct((T(1) - n.value.array().square()).matrix()));
      },
      [](const T& v) {
        using std::tanh;
        return tanh(v);
      });
}

// y = max(x, 0);  dx += dy ⊙ [x > 0]
template <typename T>
Var<T> relu(Var<T> x) {
  return unary(
      "relu", x,
      [](Tape<T>& t, const Node<T>& n) {
        const Tensor<T>& x = t.value(n.a());
        t.accumulate(n.a(), n.grad.binaryExpr(x, [](const T& g, const T& v) { return v > T(0) ? g : T(0); }));
      },
      [](const T& v) { return v > T(0) ? v : T(0); });
}

// y = |x|;  dx += dy ⊙ sign(x)   (the L1 distance's building block; 0 at the kink)
template <typename T>
Var<T> abs(Var<T> x) {
  return unary(
      "abs", x,
      [](Tape<T>& t, const Node<T>& n) {
        const Tensor<T>& x = t.value(n.a());
        t.accumulate(n.a(), n.grad.binaryExpr(x, [](const T& g, const T& v) {
          return v > T(0) ? g : v < T(0) ? T(-g) : T(0);
        }));
      },
      [](const T& v) { return v < T(0) ? T(-v) : v; });
}

// y = e^x;  dx += dy ⊙ y
template <typename T>
Var<T> exp(Var<T> x) {
  return unary(
      "exp", x, [](Tape<T>& t, const Node<T>& n) { t.accumulate(n.a(), n.grad.cwiseProduct(n.value)); },
      [](const T& v) {
        using std::exp;
        return exp(v);
      });
}

// y = ln x;  dx += dy / x
template <typename T>
Var<T> log(Var<T> x) {
  return unary(
      "log", x, [](Tape<T>& t, const Node<T>& n) { t.accumulate(n.a(), n.grad.cwiseQuotient(t.value(n.a()))); },
      [](const T& v) {
        using std::log;
        return log(v);
      });
}

// y = √x;  dx += dy / (2y)
template <typename T>
Var<T> sqrt(Var<T> x) {
  return unary(
      "sqrt", x,
      [](Tape<T>& t, const Node<T>& n) { t.accumulate(n.a(), (n.grad.array() / (T(2) * n.value.array())).matrix()); },
      [](const T& v) {
        using std::sqrt;
        return sqrt(v);
      });
}

// y = x²;  dx += 2 dy ⊙ x
template <typename T>
Var<T> square(Var<T> x) {
  return unary(
      "square", x,
      [](Tape<T>& t, const Node<T>& n) { t.accumulate(n.a(), T(2) * n.grad.cwiseProduct(t.value(n.a()))); },
      [](const T& v) { return v * v; });
}

// y = x^p for a constant p;  dx += dy ⊙ p·x^(p−1)
template <typename T>
Var<T> pow(Var<T> x, double p) {
  Node<T>& y = x.tape().record("pow", {x}, [](Tape<T>& t, const Node<T>& n) {
    const double p = n.c;
    t.accumulate(n.a(), n.grad.binaryExpr(t.value(n.a()), [p](const T& g, const T& v) {
      using std::pow;
      return g * T(p) * T(pow(v, p - 1));
    }));
  });
  y.c = p;
  y.value = x.value().unaryExpr([p](const T& v) {
    using std::pow;
    return T(pow(v, p));
  });
  return x.tape().finish(y);
}

}  // namespace ad
