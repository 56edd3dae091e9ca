// docs/tour/reverse_loop.cpp: what the tape holds, and the order backward visits it.
//   reverse_loop [--dot FILE]   also writes the tape as Graphviz DOT
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>

#include "autodiff/autodiff.hpp"
#include "autodiff/tape_graph.hpp"

int main(int argc, char** argv) {
  ad::Tape<double> tape;
  ad::Tensor<double> a0(1, 1), b0(1, 1);
  a0(0, 0) = 0.5, b0(0, 0) = -1.5;
  auto a = tape.leaf(a0), b = tape.leaf(b0);
  auto z = ad::tanh(ad::mul(a, b) + a);  // z = tanh(ab + a)
  tape.backward(z);

  // The nodes in the order they were recorded, which is already a topological order.
  const std::vector<ad::Index> turns = ad::backward_turns(tape);
  for (ad::Index k = 0; k < tape.size(); ++k) {
    const ad::Node<double>& n = tape.node(k);
    std::printf("node %ld  %-5s inputs", long(k), n.op);
    for (ad::Index i : n.inputs) std::printf(" %ld", long(i));
    std::printf(turns[k] ? "  backward turn %ld\n" : "\n", long(turns[k]));
  }
  // The chain rule by hand: dz/da = (1 − z²)(b + 1), dz/db = (1 − z²) a.
  const double zv = z.value()(0, 0), dz_da = (1 - zv * zv) * (b0(0, 0) + 1), dz_db = (1 - zv * zv) * a0(0, 0);
  std::printf("dz/da = %.15f (by hand %.15f)\ndz/db = %.15f (by hand %.15f)\n", a.grad()(0, 0), dz_da,
              b.grad()(0, 0), dz_db);
  if (argc == 3 && std::strcmp(argv[1], "--dot") == 0) std::ofstream(argv[2]) << ad::tape_dot(tape, {{a.id(), "a"}, {b.id(), "b"}});
  const bool agree = std::abs(a.grad()(0, 0) - dz_da) < 1e-15 && std::abs(b.grad()(0, 0) - dz_db) < 1e-15;
  return agree ? 0 : 1;
}
