#include "wae/model/code_fit.hpp"

#include <limits>
#include <stdexcept>

#include <fmt/format.h>

#include "nn/adam.hpp"

namespace wae {

namespace {

// The reversed, replicated targets [T·B, D] and weights [T·B, J] of the seen-frame loss.
struct SeenTargets {
  ad::Tensor<float> target, weight;
};

SeenTargets seen_targets(const std::vector<Frames>& clips, const std::vector<Frames>& seen, long S, long T, long D) {
  const long N = long(clips.size()), B = N * S, J = D / 3;
  SeenTargets out{ad::Tensor<float>(T * B, D), ad::Tensor<float>::Zero(T * B, J)};
  for (long n = 0; n < N; ++n) {
    if (clips[n].rows() != T || clips[n].cols() != D || seen[n].rows() != T || seen[n].cols() != D)
      throw std::invalid_argument(
          fmt::format("fit_codes: clip {} is [{}, {}] and its mask [{}, {}]; the model takes [{}, {}]", n,
                      clips[n].rows(), clips[n].cols(), seen[n].rows(), seen[n].cols(), T, D));
    double count = 0;
    for (long t = 0; t < T; ++t)
      for (long g = 0; g < J; ++g) {
        const auto joint = seen[n].row(t).segment(3 * g, 3);
        if (!((joint.array() == 1).all() || (joint.array() == 0).all()))
          throw std::invalid_argument(
              fmt::format("fit_codes: clip {}, frame {}, joint {}: the mask must see a joint's three dims or none (it "
                          "has {}, {}, {})",
                          n, t, g, joint(0), joint(1), joint(2)));
        count += joint(0);
      }
    if (count == 0) throw std::invalid_argument(fmt::format("fit_codes: clip {} has nothing seen", n));
    for (long s = 0; s < S; ++s)
      for (long t = 0; t < T; ++t) {
        const long row = t * B + n * S + s;
        out.target.row(row) = clips[n].row(T - 1 - t).cast<float>();
        for (long g = 0; g < J; ++g) out.weight(row, g) = float(seen[n](T - 1 - t, 3 * g) / count);
      }
  }
  return out;
}

}  // namespace

ad::Tensor<float> encoder_and_prior_starts(const TrainedModel& m, const std::vector<Frames>& given, long S,
                                           std::mt19937_64& rng, const ad::Tensor<float>& labels) {
  if (S < 1) throw std::invalid_argument(fmt::format("encoder_and_prior_starts: {} starts a clip; at least 1", S));
  const long N = long(given.size()), Z = m.config.latent;
  const ad::Tensor<float> encoded = m.encode(given, labels);
  const ad::Tensor<float> drawn = prior_samples(N * (S - 1), Z, rng);
  ad::Tensor<float> starts(N * S, Z);
  for (long n = 0; n < N; ++n) {
    starts.row(n * S) = encoded.row(n);
    for (long s = 1; s < S; ++s) starts.row(n * S + s) = drawn.row(n * (S - 1) + s - 1);
  }
  return starts;
}

CodeFit fit_codes(const TrainedModel& m, const std::vector<Frames>& clips, const std::vector<Frames>& seen,
                  const ad::Tensor<float>& starts, const CodeFitOptions& o, const ad::Tensor<float>& labels) {
  const long N = long(clips.size()), T = m.config.frames, D = m.config.dims, Z = m.config.latent;
  if (N == 0 || seen.size() != clips.size())
    throw std::invalid_argument(fmt::format("fit_codes: {} clips and {} masks", clips.size(), seen.size()));
  if (starts.cols() != Z || starts.rows() == 0 || starts.rows() % N != 0)
    throw std::invalid_argument(fmt::format("fit_codes: starts {} must be [S·{}, {}] (S starts for each of {} clips)",
                                            ad::shape_str(starts), N, Z, N));
  if (o.iterations < 0 || !(o.lr > 0) || !(o.prior_weight >= 0))
    throw std::invalid_argument(fmt::format("fit_codes: iterations {} must be ≥ 0, lr {} > 0, prior weight {} ≥ 0",
                                            o.iterations, o.lr, o.prior_weight));
  const long S = starts.rows() / N, B = N * S;
  const SeenTargets seen_t = seen_targets(clips, seen, S, T, D);
  if (m.conditional() && (labels.rows() != N || labels.cols() != m.config.actions))
    throw std::invalid_argument(
        fmt::format("fit_codes: the model is conditioned on the action; labels [{}, {}] given, "
                    "[{}, {}] needed",
                    labels.rows(), labels.cols(), N, m.config.actions));
  ad::Tensor<float> start_labels(B, m.config.actions);  // each clip's, for each of its starts
  for (long b = 0; b < B && m.conditional(); ++b) start_labels.row(b) = labels.row(b / S);

  nn::Parameter<float> z(starts, {B, Z}, "z");
  nn::Adam<float>::Options adam_options;
  adam_options.lr = o.lr;
  nn::Adam<float> adam({{"z", &z}}, adam_options);
  ad::Tape<float> tape;
  // One pass: the objective, and (when `step`) its gradient with respect to z alone.
  auto pass = [&](bool step) {
    tape.clear();
    m.model->place_on(tape, /*requires_grad=*/false);
    const ad::Var<float> zv = z.place_on(tape, step);
    const ad::Var<float> Y = m.model->decode(
        m.model->decoder_input(zv, m.conditional() ? tape.constant(start_labels) : ad::Var<float>{}), T);
    const ad::Var<float> per_joint = seen_joint_errors(Y, tape.constant(seen_t.target), tape.constant(seen_t.weight));
    if (!step) return per_joint;
    ad::Var<float> loss = ad::sum(per_joint);
    if (o.prior_weight > 0) loss = loss + ad::scale(ad::sum(ad::square(zv)), 0.5 * o.prior_weight);
    tape.backward(loss);
    z.grad.setZero();
    z.take_grad();
    adam.step();
    return per_joint;
  };
  for (int it = 0; it < o.iterations; ++it) pass(true);

  CodeFit fit;
  std::vector<double> seen_part(size_t(B), 0.0);
  {
    const ad::Tensor<float> per_joint = pass(false).value();  // [T·B, J]
    for (long t = 0; t < T; ++t)
      for (long b = 0; b < B; ++b) seen_part[size_t(b)] += per_joint.row(t * B + b).cast<double>().sum();
  }
  fit.start_losses = seen_part;
  for (long b = 0; b < B; ++b)
    fit.start_losses[size_t(b)] += 0.5 * o.prior_weight * z.value.row(b).cast<double>().squaredNorm();
  fit.z.resize(N, Z);
  for (long n = 0; n < N; ++n) {
    long best = 0;
    for (long s = 1; s < S; ++s)
      if (fit.start_losses[size_t(n * S + s)] < fit.start_losses[size_t(n * S + best)]) best = s;
    fit.z.row(n) = z.value.row(n * S + best);
    fit.start.push_back(int(best));
    fit.loss.push_back(fit.start_losses[size_t(n * S + best)]);
    fit.seen_error.push_back(seen_part[size_t(n * S + best)]);
  }
  return fit;
}

}  // namespace wae
