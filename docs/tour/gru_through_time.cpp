// docs/tour/gru_through_time.cpp: backpropagation through time, checked. A GRU reads 6 frames; the
// gradient of its last state reaches back through every frame to h0 and to every weight.
//   gru_through_time [--dot FILE]   also writes the tape of 2 frames of the composed GRU
#include <cstdio>
#include <cstring>
#include <fstream>

#include "autodiff/autodiff.hpp"
#include "autodiff/gradcheck.hpp"
#include "autodiff/random.hpp"
#include "autodiff/tape_graph.hpp"
#include "nn/gru.hpp"
#include "nn/gru_fused.hpp"

int main(int argc, char** argv) {
  const ad::Index T = 6, B = 2, I = 3, H = 4;
  std::mt19937_64 rng(3);
  auto random = [&](ad::Index rows, ad::Index cols) {
    ad::Tensor<double> m(rows, cols);
    for (ad::Index k = 0; k < m.size(); ++k) m.data()[k] = ad::standard_normal(rng);
    return m;
  };
  nn::GRU<double> reference(I, H, rng);
  std::vector<ad::Tensor<double>> inputs = {random(T * B, I), random(B, H)};  // X [T·B, I], h0 [B, H]
  for (auto& [name, p] : reference.parameters()) inputs.push_back(p->value);  // then the four weights

  bool all_agree = true;
  for (bool fused : {false, true}) {  // the composed gates, and the one fused op that replaces them
    auto f = [&](auto& tape, const auto& x) {
      using S = typename std::decay_t<decltype(tape)>::Scalar;  // double, then ceres::Jet
      std::mt19937_64 unused(0);
      nn::GRU<S> gru(I, H, unused);
      std::size_t k = 2;
      for (auto& [name, p] : gru.parameters()) p->place_as(x[k++]);  // the checked inputs are its weights
      return (fused ? nn::gru_sequence(gru, x[0], x[1], B) : gru.forward(x[0], x[1], B)).last;  // h_T [B, H]
    };
    const ad::GradcheckReport r = ad::gradcheck(f, inputs);
    std::printf("%-8s GRU over %ld frames: %zu kinds of op on the tape; worst jet %.2g, Jacobian %.2g, finite difference %.2g: %s\n",
                fused ? "fused" : "composed", long(T), r.ops.size(), r.worst_jet(), r.worst_jacobian(), r.worst_fd(),
                r.ok() ? "agree" : "DISAGREE");
    all_agree = all_agree && r.ok();
  }
  if (argc == 3 && std::strcmp(argv[1], "--dot") == 0) {  // the picture: 2 frames, every gate a node
    ad::Tape<double> tape;
    reference.place_on(tape);
    auto X = tape.constant(inputs[0].topRows(2 * B)), h0 = tape.constant(inputs[1]);
    tape.backward(ad::sum(reference.forward(X, h0, B).last));
    ad::NodeNames names = {{X.id(), "X"}, {h0.id(), "h0"}};
    for (auto& [name, p] : reference.parameters()) names[p->var(tape).id()] = name;
    std::ofstream(argv[2]) << ad::tape_dot(tape, names);
  }
  return all_agree ? 0 : 1;
}
