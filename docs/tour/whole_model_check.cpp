// docs/tour/whole_model_check.cpp: the whole model's loss, checked against Jets. Reconstruction
// through the self-feeding decoder plus the MMD penalty, as a function of the clip, the prior's
// samples and every parameter.
#include <cstdio>

#include "autodiff/gradcheck.hpp"
#include "autodiff/random.hpp"
#include "wae/model/model.hpp"

int main() {
  wae::ModelConfig config;
  config.dims = 6, config.hidden = 5, config.latent = 3, config.frames = 10;
  config.residual = true;  // as train makes it (config.fused is true by default)
  const ad::Index B = 3, T = config.frames;
  std::mt19937_64 rng(4);
  auto random = [&](ad::Index rows, ad::Index cols) {
    ad::Tensor<double> m(rows, cols);
    for (ad::Index k = 0; k < m.size(); ++k) m.data()[k] = ad::standard_normal(rng);
    return m;
  };
  wae::SequentialWAE<double> reference(config, rng);
  // the clip X, its target (the clip reversed in the model's use; any tensor here), prior samples z
  std::vector<ad::Tensor<double>> inputs = {random(T * B, config.dims), random(T * B, config.dims), random(B, config.latent)};
  for (auto& [name, p] : reference.parameters()) inputs.push_back(p->value);

  auto f = [config, B](auto& tape, const auto& x) {
    using S = typename std::decay_t<decltype(tape)>::Scalar;
    std::mt19937_64 unused(0);
    wae::SequentialWAE<S> model(config, unused);
    std::size_t k = 3;
    for (auto& [name, p] : model.parameters()) p->place_as(x[k++]);
    return wae::wae_loss(model, x[0], x[1], x[2], B, wae::ForwardMode::evaluation()).total;
  };
  ad::GradcheckOptions options;
  options.rounds = 1;                // 4 random directions per input
  options.jacobian_max_entries = 0;  // the adjoint identity only: the full Jacobian is for small ops
  const ad::GradcheckReport r = ad::gradcheck(f, inputs, options);
  std::printf("%zu inputs (%zu parameters), %zu kinds of op; worst jet %.2g, finite difference %.2g: %s\n", inputs.size(),
              reference.parameters().size(), r.ops.size(), r.worst_jet(), r.worst_fd(), r.ok() ? "agree" : "DISAGREE");
  return r.ok() ? 0 : 1;
}
