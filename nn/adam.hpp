#pragma once
// Adam (Kingma & Ba 2015), with torch.optim.Adam's conventions: L2 weight decay added to the
// gradient, ε added to √v̂, one step count for all parameters. With Options::decoupled it is
// AdamW (Loshchilov & Hutter 2019) as torch.optim.AdamW: the decay shrinks θ directly, before the
// Adam step, and never enters the moments, so a parameter with large gradients is not decayed less.
//
//   nn::Adam<float>::Options o;                // lr 1e-3, β (0.9, 0.999), ε 1e-8
//   auto w = nn::Adam<float>::Options::adamw(); // the same, decoupled weight decay 0.01 (torch's AdamW)
//   nn::Adam<float> adam(model.parameters(), o);
//   for (...) {
//     model.zero_grad();
//     ... tape.backward(loss); model.take_grads();
//     adam.step();                             // θ ← θ − lr·m̂/(√v̂ + ε), every parameter
//     // adam.step(nn::clip_factor(nn::grad_norm(params), 5.0)) clips the gradients as it reads them
//   }
//
// step() reads each Parameter's grad and leaves it as it is (zero it yourself, as in torch).
// state() exposes the moments m, v by name ("exp_avg.<param>", "exp_avg_sq.<param>", torch's
// names) for a checkpoint to save and restore, with step_count()/set_step_count().

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "nn/parameter.hpp"

namespace nn {

template <typename T>
class Adam {
 public:
  struct Options {
    double lr = 1e-3, beta1 = 0.9, beta2 = 0.999, eps = 1e-8, weight_decay = 0;
    bool decoupled = false;  // weight_decay as AdamW's θ ← θ − lr·λθ rather than L2 in the gradient

    // torch.optim.AdamW's defaults: Adam's, with decoupled weight decay 0.01
    static Options adamw(double weight_decay = 0.01) {
      Options o;
      o.weight_decay = weight_decay;
      o.decoupled = true;
      return o;
    }
  };

  Adam(NamedParameters<T> params, Options o) : params_(std::move(params)), o_(o) {
    check_options(o_);
    for (auto& [name, p] : params_) {
      if (!p) throw std::invalid_argument(fmt::format("Adam: parameter '{}' is null", name));
      m_.push_back(Tensor<T>::Zero(p->value.rows(), p->value.cols()));
      v_.push_back(Tensor<T>::Zero(p->value.rows(), p->value.cols()));
    }
  }

  // One update of every parameter from its grad times `grad_scale`: clipping's factor
  // (nn/clip.hpp: clip_factor), applied here as g is read rather than in a pass of its own over
  // the gradients; the same bits as scaling them first.
  void step(double grad_scale = 1) {
    check_grad_scale("Adam", grad_scale);
    check_ready();
    ++t_;
    // The bias corrections 1 − βᵗ, in double: they are scalars, and 1 − β₂ᵗ is tiny early on.
    const double bias1 = 1 - std::pow(o_.beta1, double(t_));
    const double bias2 = 1 - std::pow(o_.beta2, double(t_));
    const T beta1(o_.beta1), beta2(o_.beta2), lr(o_.lr), eps(o_.eps);
    const T decay(o_.decoupled ? 0 : o_.weight_decay);               // L2, into the gradient
    const T shrink(o_.decoupled ? 1 - o_.lr * o_.weight_decay : 1);  // decoupled: in double, then rounded, as torch
    const T one_minus_beta1(1 - o_.beta1), one_minus_beta2(1 - o_.beta2);  // in double, then rounded, as torch
    const T bias1_t(bias1), sqrt_bias2(std::sqrt(bias2)), scale(grad_scale);
    // Each line below is an Eigen expression over a chunk of a tensor; g, m_hat and sqrt_v_hat
    // are evaluated entry by entry where they are used, so a step allocates no temporaries. The
    // chunks are independent, and large tensors' chunks share the threads.
    for (size_t k = 0; k < params_.size(); ++k) {
      T* const theta_data = params_[k].second->value.data();
      const T* const grad_data = params_[k].second->grad.data();
      const Index size = params_[k].second->value.size(), chunks = (size + kChunk - 1) / kChunk;
#ifdef _OPENMP
#pragma omp parallel for num_threads(Eigen::nbThreads()) schedule(static) if (chunks > 1)
#endif
      for (Index c = 0; c < chunks; ++c) {
        const Index begin = c * kChunk, n = std::min(kChunk, size - begin);
        auto theta = Chunk(theta_data + begin, n);
        auto m = Chunk(m_[k].data() + begin, n);
        auto v = Chunk(v_[k].data() + begin, n);
        // θ ← θ − lr·λθ = (1 − lr·λ)θ  (AdamW's decoupled decay, before the step; skipped without it)
        if (o_.decoupled && o_.weight_decay != 0) theta *= shrink;  // a pass over θ only when it changes θ
        // g = s·∇θ + λθ  (s: clipping's factor; λ: torch's L2 weight decay, here 0 when decoupled)
        const auto g = scale * ConstChunk(grad_data + begin, n) + decay * theta;
        // m ← β₁m + (1 − β₁)g
        m = beta1 * m + one_minus_beta1 * g;
        // v ← β₂v + (1 − β₂)g²
        v = beta2 * v + one_minus_beta2 * g.square();
        // m̂ = m / (1 − β₁ᵗ)
        const auto m_hat = m / bias1_t;
        // √v̂ = √v / √(1 − β₂ᵗ)   (torch's order: the root before the correction)
        const auto sqrt_v_hat = v.sqrt() / sqrt_bias2;
        // θ ← θ − lr·m̂/(√v̂ + ε)
        theta -= lr * m_hat / (sqrt_v_hat + eps);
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
    if (t < 0) throw std::invalid_argument(fmt::format("Adam: step count {} is negative", t));
    t_ = t;
  }

  // The moments by name, per parameter: "exp_avg.<name>" (m), "exp_avg_sq.<name>" (v). The
  // pointers stay valid for the optimizer's lifetime; a restored tensor must keep its shape.
  std::vector<std::pair<std::string, const Tensor<T>*>> state() const {
    std::vector<std::pair<std::string, const Tensor<T>*>> out;
    for (size_t k = 0; k < params_.size(); ++k) {
      out.emplace_back("exp_avg." + params_[k].first, &m_[k]);
      out.emplace_back("exp_avg_sq." + params_[k].first, &v_[k]);
    }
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
      if (!ok) throw std::invalid_argument(fmt::format("Adam: invalid option {} = {}", option, value));
    };
    require(o.lr >= 0 && std::isfinite(o.lr), "lr", o.lr);
    require(o.beta1 >= 0 && o.beta1 < 1, "beta1", o.beta1);
    require(o.beta2 >= 0 && o.beta2 < 1, "beta2", o.beta2);
    require(o.eps >= 0 && std::isfinite(o.eps), "eps", o.eps);
    require(o.weight_decay >= 0 && std::isfinite(o.weight_decay), "weight_decay", o.weight_decay);
  }

  // Every check before any parameter moves, so that a throw leaves the model and state untouched.
  void check_ready() const {
    for (size_t k = 0; k < params_.size(); ++k) {
      const auto& [name, p] = params_[k];
      check_gradient("Adam", name, *p);
      check_state_shape("Adam", "exp_avg", name, m_[k], *p);
      check_state_shape("Adam", "exp_avg_sq", name, v_[k], *p);
    }
  }

  using Chunk = Eigen::Map<Eigen::Array<T, Eigen::Dynamic, 1>>;
  using ConstChunk = Eigen::Map<const Eigen::Array<T, Eigen::Dynamic, 1>>;
  static constexpr Index kChunk = Index(1) << 16;  // entries a chunk: 256 kB of floats

  NamedParameters<T> params_;
  Options o_;
  std::vector<Tensor<T>> m_, v_;  // the first and second moments, one per parameter
  long t_ = 0;                    // steps taken
};

}  // namespace nn
