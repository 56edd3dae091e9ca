#pragma once
// Parameters and modules: named, enumerable state, as PyTorch's state_dict.
//
// A Parameter lives outside any tape (it persists across training steps); each step places it
// on the tape as a leaf (Parameter::on) and, after backward, takes its gradient back
// (Parameter::take_grad). A Module lists its parameters with their full dotted names, e.g.
// "encoder.weight_ih_l0", so that a model made of modules is saved, loaded, counted and
// optimized as a whole.

#include <cmath>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "autodiff/tape.hpp"

namespace nn {

using ad::Index;
using ad::Tensor;

template <typename T>
struct Parameter {
  Tensor<T> value;
  Tensor<T> grad;                   // same shape as value; zero until a step fills it
  std::vector<std::int64_t> shape;  // PyTorch's shape: [out] for a bias stored here as [1, out]
  ad::Var<T> var;                   // its leaf on the current tape, set by on()

  Parameter() = default;
  Parameter(Tensor<T> v, std::vector<std::int64_t> torch_shape)
      : value(std::move(v)), grad(Tensor<T>::Zero(value.rows(), value.cols())), shape(std::move(torch_shape)) {}

  // Records this parameter on `tape` as a leaf that needs a gradient.
  ad::Var<T> on(ad::Tape<T>& tape) {
    var = tape.leaf(value, true);
    return var;
  }
  // After tape.backward(): grad += d loss / d value (accumulates across calls; zero it per step).
  void take_grad() {
    if (var.requires_grad()) grad += var.grad();
  }
  Index size() const { return value.size(); }
};

// For a layer's forward(): throws unless `p` has been placed on a tape (Module::place_on).
template <typename T>
void require_placed(const Parameter<T>& p, const char* layer, const char* name) {
  if (p.var.id() < 0)
    throw std::logic_error(fmt::format("{}: parameter '{}' is not on a tape; call place_on(tape) before forward()",
                                       layer, name));
}

// True when no entry is NaN or ±inf. (x − x is 0 for finite x and NaN otherwise: one vectorized
// sum, where Eigen's allFinite() runs entry by entry, ~40× slower on a 3M-entry gradient.)
template <typename T>
bool all_finite(const Tensor<T>& t) {
  using std::isfinite;
  return isfinite((t.array() - t.array()).sum());
}

template <typename T>
using NamedParameters = std::vector<std::pair<std::string, Parameter<T>*>>;

// An optimizer's checks before a step, each throwing with the optimizer's name (`who`), the
// parameter's and the shapes: the gradient has the parameter's shape and is finite, and a state
// tensor (`what`: "exp_avg", "momentum buffer") has its shape.
template <typename T>
void check_gradient(const char* who, const std::string& name, const Parameter<T>& p) {
  if (p.grad.rows() != p.value.rows() || p.grad.cols() != p.value.cols())
    throw std::invalid_argument(fmt::format("{}: gradient of '{}' has shape {}, the parameter {}", who, name,
                                            ad::shape_str(p.grad), ad::shape_str(p.value)));
  if (!all_finite(p.grad))
    throw std::runtime_error(fmt::format("{}: gradient of '{}' is not finite (NaN or inf)", who, name));
}

template <typename T>
void check_state_shape(const char* who, const char* what, const std::string& name, const Tensor<T>& state,
                       const Parameter<T>& p) {
  if (state.rows() != p.value.rows() || state.cols() != p.value.cols())
    throw std::invalid_argument(fmt::format("{}: {} of '{}' has shape {}, the parameter {}", who, what, name,
                                            ad::shape_str(state), ad::shape_str(p.value)));
}

template <typename T>
class Module {
 public:
  virtual ~Module() = default;

  // Every parameter with its full dotted name, in a fixed order.
  NamedParameters<T> parameters() {
    NamedParameters<T> out;
    collect("", out);
    return out;
  }
  Index parameter_count() {
    Index n = 0;
    for (auto& [name, p] : parameters()) n += p->size();
    return n;
  }
  void zero_grad() {
    for (auto& [name, p] : parameters()) p->grad.setZero(p->value.rows(), p->value.cols());
  }
  // Places every parameter on `tape` as a leaf; call once per step before forward().
  void place_on(ad::Tape<T>& tape) {
    for (auto& [name, p] : parameters()) p->on(tape);
  }
  void take_grads() {
    for (auto& [name, p] : parameters()) p->take_grad();
  }

  // Appends this module's parameters, their names prefixed by `prefix` ("" or "encoder.").
  virtual void collect(const std::string& prefix, NamedParameters<T>& out) = 0;
};

}  // namespace nn
