#pragma once
// Parameters and modules: named, enumerable state, as PyTorch's state_dict.
//
// A Parameter lives outside any tape (it persists across training steps). Each step places it on
// the tape as a leaf (Module::place_on, after tape.clear()), which binds it to that tape until the
// tape's next clear(); a layer's forward() asks for its leaf on its input's tape (Parameter::var),
// which throws, naming the parameter, when it was not placed there since the last clear(). After
// backward, the parameter takes its gradient back (Parameter::take_grad). A Module lists its
// parameters with their full dotted names, e.g. "encoder.weight_ih_l0", so that a model made of
// modules is saved, loaded, counted and optimized as a whole.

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
  std::string name;                 // for errors: its layer's name for it, the full dotted one once placed

  Parameter() = default;
  Parameter(Tensor<T> v, std::vector<std::int64_t> torch_shape, std::string own_name = "")
      : value(std::move(v)),
        grad(Tensor<T>::Zero(value.rows(), value.cols())),
        shape(std::move(torch_shape)),
        name(std::move(own_name)) {}

  // Records this parameter on `tape` as a leaf, and binds it to that tape until the tape's next
  // clear(). With requires_grad false it is a constant there: no op computes a gradient for it
  // (fitting a code through a frozen model needs none for the weights).
  ad::Var<T> place_on(ad::Tape<T>& tape, bool requires_grad = true) {
    leaf_ = tape.leaf(value, requires_grad);
    return leaf_;
  }
  // Binds it to a leaf made elsewhere, of its shape: the checked leaves of a gradcheck.
  void place_as(ad::Var<T> leaf) {
    if (leaf.rows() != value.rows() || leaf.cols() != value.cols())
      throw std::invalid_argument(fmt::format("parameter '{}' has shape {}, the leaf placed as it {}", name,
                                              ad::shape_str(value), ad::shape_str(leaf.value())));
    leaf_ = leaf;
  }

  // Its leaf on `tape`, for a layer's forward(). Throws std::logic_error naming the parameter
  // unless it was placed on `tape` since the tape's last clear().
  ad::Var<T> var(const ad::Tape<T>& tape) const {
    if (!leaf_.is_live_on(tape)) throw not_placed(tape);
    return leaf_;
  }

  // After tape.backward(): grad += d loss / d value (accumulates across calls; zero it per step).
  void take_grad() {
    if (!leaf_.is_live()) throw not_placed_since_clear("take_grad");
    if (leaf_.requires_grad()) grad += leaf_.grad();
  }
  // grad ← this step's gradient: zero_grad() then take_grad() in one pass, for a trainer that
  // starts every step afresh (a frozen parameter's gradient is zero).
  void replace_grad() {
    if (!leaf_.is_live()) throw not_placed_since_clear("replace_grad");
    if (leaf_.requires_grad())
      grad = leaf_.grad();
    else
      grad.setZero(value.rows(), value.cols());
  }
  Index size() const { return value.size(); }

 private:
  std::logic_error not_placed(const ad::Tape<T>& tape) const {
    if (leaf_.id() >= 0 && !leaf_.is_on(tape))
      return std::logic_error(fmt::format(
          "forward: parameter '{}' is placed on another tape than its input's; call place_on(tape) with the "
          "input's tape",
          name));
    return not_placed_since_clear("forward");
  }
  std::logic_error not_placed_since_clear(const char* use) const {
    if (leaf_.id() < 0)
      return std::logic_error(
          fmt::format("{}: parameter '{}' is not on a tape; call place_on(tape) before forward()", use, name));
    return std::logic_error(
        fmt::format("{}: parameter '{}' was placed on the tape before its last clear(); call place_on(tape) after each "
                    "clear()",
                    use, name));
  }

  ad::Var<T> leaf_;  // its leaf on the tape it is placed on
};

// True when no entry is NaN or ±inf. (x − x is 0 for finite x and NaN otherwise: one vectorized
// sum, where Eigen's allFinite() runs entry by entry, ~40× slower on a 3M-entry gradient.)
template <typename T>
bool all_finite(const Tensor<T>& t) {
  using std::isfinite;
  return isfinite((t.array() - t.array()).sum());
}

template <typename T>
using NamedParameters = std::vector<std::pair<std::string, Parameter<T>*>>;
template <typename T>
using ConstNamedParameters = std::vector<std::pair<std::string, const Parameter<T>*>>;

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

// The factor a step multiplies the gradients by: clipping's, in [0, 1], so that a gradient found
// finite stays finite once scaled.
inline void check_grad_scale(const char* who, double scale) {
  if (!(scale >= 0 && scale <= 1))
    throw std::invalid_argument(fmt::format("{}: grad_scale = {} must be in [0, 1]", who, scale));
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

  // Every parameter with its full dotted name, in a fixed order; read-only for a const module
  // (what saving a checkpoint needs).
  ConstNamedParameters<T> parameters() const {
    ConstNamedParameters<T> out;
    collect("", out);
    return out;
  }
  // The same list, writable. Modules list their parameters once, in the const collect(); the
  // parameters belong to this module, which is not const here, so writing through them is allowed.
  NamedParameters<T> parameters() {
    NamedParameters<T> out;
    for (const auto& [name, p] : std::as_const(*this).parameters())
      out.emplace_back(name, const_cast<Parameter<T>*>(p));
    return out;
  }
  Index parameter_count() const {
    Index n = 0;
    for (auto& [name, p] : parameters()) n += p->size();
    return n;
  }
  void zero_grad() {
    for (auto& [name, p] : parameters()) p->grad.setZero(p->value.rows(), p->value.cols());
  }
  // Places every parameter on `tape` as a leaf, binding it there until the tape's next clear();
  // call once per step, after tape.clear() and before forward(). requires_grad false: frozen,
  // every parameter a constant of the tape.
  void place_on(ad::Tape<T>& tape, bool requires_grad = true) {
    for (auto& [name, p] : parameters()) {
      p->name = name;
      p->place_on(tape, requires_grad);
    }
  }
  void take_grads() {
    for (auto& [name, p] : parameters()) p->take_grad();
  }
  // zero_grad() then take_grads(), in one pass over each gradient.
  void replace_grads() {
    for (auto& [name, p] : parameters()) p->replace_grad();
  }

  // Appends this module's parameters, their names prefixed by `prefix` ("" or "encoder.").
  virtual void collect(const std::string& prefix, ConstNamedParameters<T>& out) const = 0;
};

}  // namespace nn
