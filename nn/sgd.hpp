#pragma once
// Stochastic gradient descent with optional momentum and L2 weight decay, as torch.optim.SGD
// (dampening 0, not Nesterov).
//
//   nn::SGD<double>::Options o;
//   o.lr = 0.1; o.momentum = 0.9;
//   nn::SGD<double> sgd(model.parameters(), o);
//   ... tape.backward(loss); model.take_grads(); sgd.step(); model.zero_grad();
//
// step() reads each Parameter's grad and leaves it as it is. With momentum, state() exposes the
// buffers by name ("momentum_buffer.<param>", torch's name); without, there is no state.

#include <cmath>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "nn/parameter.hpp"

namespace nn {

template <typename T>
class SGD {
 public:
  struct Options {
    double lr = 0.01;  // torch has no default; this one is only a safe start
    double momentum = 0, weight_decay = 0;
  };

  SGD(NamedParameters<T> params, Options o) : params_(std::move(params)), o_(o) {
    check_options(o_);
    for (auto& [name, p] : params_) {
      if (!p) throw std::invalid_argument(fmt::format("SGD: parameter '{}' is null", name));
      // torch starts the buffer as a copy of the first g; with dampening 0, b = μ·0 + g is that copy.
      if (o_.momentum != 0) b_.push_back(Tensor<T>::Zero(p->value.rows(), p->value.cols()));
    }
  }

  // One update of every parameter from its grad times `grad_scale` (clipping's factor, as in
  // Adam::step).
  void step(double grad_scale = 1) {
    check_grad_scale("SGD", grad_scale);
    check_ready();
    ++t_;
    const T lr(o_.lr), mu(o_.momentum), decay(o_.weight_decay), scale(grad_scale);
    for (size_t k = 0; k < params_.size(); ++k) {
      auto theta = params_[k].second->value.array();
      // g = s·∇θ + λθ  (s: clipping's factor; λ: L2 weight decay)
      const auto g = scale * params_[k].second->grad.array() + decay * theta;
      if (o_.momentum == 0) {
        // θ ← θ − lr·g
        theta -= lr * g;
      } else {
        auto b = b_[k].array();
        // b ← μb + g
        b = mu * b + g;
        // θ ← θ − lr·b
        theta -= lr * b;
      }
    }
  }

  void set_lr(double lr) {
    Options o = o_;
    o.lr = lr;
    check_options(o);
    o_.lr = lr;
  }
  double lr() const { return o_.lr; }
  const Options& options() const { return o_; }
  long step_count() const { return t_; }
  void set_step_count(long t) {
    if (t < 0) throw std::invalid_argument(fmt::format("SGD: step count {} is negative", t));
    t_ = t;
  }

  // "momentum_buffer.<name>" per parameter when momentum ≠ 0; empty otherwise.
  std::vector<std::pair<std::string, const Tensor<T>*>> state() const {
    std::vector<std::pair<std::string, const Tensor<T>*>> out;
    for (size_t k = 0; k < b_.size(); ++k) out.emplace_back("momentum_buffer." + params_[k].first, &b_[k]);
    return out;
  }  // The same tensors, writable (a load restores them).
  std::vector<std::pair<std::string, Tensor<T>*>> state() {
    std::vector<std::pair<std::string, Tensor<T>*>> out;
    for (const auto& [name, t] : std::as_const(*this).state()) out.emplace_back(name, const_cast<Tensor<T>*>(t));
    return out;
  }

 private:
  static void check_options(const Options& o) {
    auto require = [](bool ok, const char* option, double value) {
      if (!ok) throw std::invalid_argument(fmt::format("SGD: invalid option {} = {}", option, value));
    };
    require(o.lr >= 0 && std::isfinite(o.lr), "lr", o.lr);
    require(o.momentum >= 0 && std::isfinite(o.momentum), "momentum", o.momentum);
    require(o.weight_decay >= 0 && std::isfinite(o.weight_decay), "weight_decay", o.weight_decay);
  }

  // Every check before any parameter moves, so that a throw leaves the model and state untouched.
  void check_ready() const {
    for (size_t k = 0; k < params_.size(); ++k) {
      const auto& [name, p] = params_[k];
      check_gradient("SGD", name, *p);
      if (!b_.empty()) check_state_shape("SGD", "momentum buffer", name, b_[k], *p);
    }
  }

  NamedParameters<T> params_;
  Options o_;
  std::vector<Tensor<T>> b_;  // momentum buffers, one per parameter (none without momentum)
  long t_ = 0;
};

}  // namespace nn
