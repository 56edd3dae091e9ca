#pragma once
// Linear: the affine layer y = x Wᵀ + b, with PyTorch's layout and initialization
// (torch.nn.Linear), so that a state_dict moves between the two unchanged.
//
// Shapes: B batch, in input features, out output features.
//   x [B, in]  →  y [B, out];   weight W [out, in];   bias b stored [1, out], torch shape {out}.
//
//   std::mt19937_64 rng(1);
//   nn::Linear<float> readout(64, 54, rng);      // W, b ~ U(−1/√64, 1/√64)
//   ad::Tape<float> tape;
//   readout.place_on(tape);                      // weight, bias: leaves on this tape until its clear()
//   auto y = readout.forward(tape.constant(X));  // X [B, 64] → y [B, 54]
//   ... tape.backward(loss); readout.take_grads();   // weight.grad, bias.grad

#include <cmath>
#include <random>
#include <stdexcept>
#include <string>

#include "autodiff/ops/arithmetic.hpp"
#include "autodiff/ops/matmul.hpp"
#include "nn/init.hpp"
#include "nn/parameter.hpp"

namespace nn {

template <typename T>
class Linear : public Module<T> {
 public:
  // W and b ~ U(−1/√in, 1/√in): torch's kaiming_uniform_(a = √5) for W and its bias rule agree on this bound.
  Linear(Index in, Index out, std::mt19937_64& rng) {
    if (in <= 0 || out <= 0)
      throw std::invalid_argument(fmt::format("Linear: sizes in = {}, out = {} must be positive", in, out));
    const double k = 1.0 / std::sqrt(double(in));
    weight = Parameter<T>(uniform<T>(out, in, k, rng), {out, in}, "weight");
    bias = Parameter<T>(uniform<T>(1, out, k, rng), {out}, "bias");
  }

  Parameter<T> weight;  // W [out, in]
  Parameter<T> bias;    // b [1, out]

  Index in_features() const { return weight.value.cols(); }
  Index out_features() const { return weight.value.rows(); }

  // y = x Wᵀ + b   x [B, in] → y [B, out]; b is broadcast over the batch rows
  ad::Var<T> forward(ad::Var<T> x) const {
    const ad::Var<T> W = weight.var(x.tape()), b = bias.var(x.tape());  // throw unless placed on x's tape
    if (x.cols() != in_features())
      throw std::invalid_argument(fmt::format("Linear({} → {}): input has shape {}, expected [B, {}]", in_features(),
                                              out_features(), ad::shape_str(x.value()), in_features()));
    return ad::matmul_nt(x, W) + b;
  }

  void collect(const std::string& prefix, ConstNamedParameters<T>& out) const override {
    out.emplace_back(prefix + "weight", &weight);
    out.emplace_back(prefix + "bias", &bias);
  }
};

}  // namespace nn
