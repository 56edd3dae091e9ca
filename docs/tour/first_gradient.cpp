// docs/tour/first_gradient.cpp: one value, three ops, one gradient.
#include <cstdio>

#include "autodiff/autodiff.hpp"

int main() {
  ad::Tape<double> tape;
  ad::Tensor<double> x0(1, 1);
  x0(0, 0) = 2.0;
  auto x = tape.leaf(x0);             // a leaf: the tape keeps its gradient
  auto y = ad::mul(x, x) + 3.0 * x;   // recorded: mul, scale, add
  tape.backward(y);                   // dy/dy = 1, then each node's rule, newest first
  const double dy_dx = x.grad()(0, 0);
  std::printf("y = %g, dy/dx = %g (by hand: 2x + 3 = %g)\n", y.value()(0, 0), dy_dx, 2 * 2.0 + 3);
  return dy_dx == 7.0 ? 0 : 1;
}
