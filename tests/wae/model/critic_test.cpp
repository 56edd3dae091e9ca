// The adversarial critic (wae/model/critic.hpp): its windows laid out as written, leaky ReLU's two
// slopes, the least-squares losses against hand-computed values, and its gradients, alone and in
// the whole loss with both decoders, against Jets.

#include <gtest/gtest.h>

#include <random>
#include <vector>

#include "autodiff/gradcheck.hpp"
#include "wae/model/critic.hpp"
#include "wae/model/model.hpp"

namespace {

using M = ad::Tensor<double>;

M gaussian(ad::Index rows, ad::Index cols, std::mt19937_64& rng) {
  std::normal_distribution<double> normal(0, 1);
  M m(rows, cols);
  for (ad::Index k = 0; k < m.size(); ++k) m.data()[k] = normal(rng);
  return m;
}

// Row t'·B + b, columns k·C … k·C + C − 1: frame 2t' − 1 + k of clip b, zeros outside the clip.
TEST(Critic, TimeWindowsLayEachWindowOutInARow) {
  const ad::Index T = 5, B = 2, C = 3;
  M X(T * B, C);
  for (ad::Index r = 0; r < X.rows(); ++r)
    for (ad::Index c = 0; c < C; ++c) X(r, c) = 100 * double(r) + double(c) + 1;  // no entry is 0
  ad::Tape<double> tape;
  const M W = wae::time_windows(tape.constant(X), B, 4, 2, 1).value();
  ASSERT_EQ(W.rows(), 2 * B);  // (5 + 2 − 4) / 2 + 1 = 2 windows
  ASSERT_EQ(W.cols(), 4 * C);
  for (ad::Index t = 0; t < 2; ++t)
    for (ad::Index b = 0; b < B; ++b)
      for (ad::Index k = 0; k < 4; ++k)
        for (ad::Index c = 0; c < C; ++c) {
          const ad::Index f = 2 * t - 1 + k;
          const double expected = f >= 0 && f < T ? X(f * B + b, c) : 0;
          EXPECT_EQ(W(t * B + b, k * C + c), expected) << "window " << t << " clip " << b << " tap " << k;
        }
  EXPECT_THROW(wae::time_windows(tape.constant(X), 3, 4, 2, 1), std::invalid_argument);  // 10 rows, 3 clips
}

TEST(Critic, LeakyReluKeepsPositivesAndScalesNegativesByOneFifth) {
  ad::Tape<double> tape;
  M x(1, 4);
  x << -2, -0.5, 0, 3;
  M expected(1, 4);
  expected << -0.4, -0.1, 0, 3;
  EXPECT_LT((wae::leaky_relu(tape.constant(x)).value() - expected).cwiseAbs().maxCoeff(), 1e-15);
}

// A critic whose last layer says c everywhere: L_C = c² + (c − 1)², L_G = (c − 1)².
TEST(Critic, LeastSquaresLossesOfAConstantScore) {
  std::mt19937_64 rng(1);
  wae::Critic<double> critic(6, rng);
  critic.score.weight.value.setZero();
  critic.score.bias.value.setConstant(0.3);
  ad::Tape<double> tape;
  critic.place_on(tape);
  const ad::Index T = 8, B = 3;
  const ad::Var<double> fake = tape.constant(gaussian(T * B, 6, rng)), real = tape.constant(gaussian(T * B, 6, rng));
  const ad::Var<double> scores = critic.forward(fake, B);
  EXPECT_EQ(scores.rows(), 2 * B);  // 8 → 4 → 2 frames
  EXPECT_NEAR(wae::critic_loss(critic, fake, real, B).value()(0, 0), 0.09 + 0.49, 1e-15);
  EXPECT_NEAR(wae::adversarial_loss(critic, fake, B).value()(0, 0), 0.49, 1e-15);
}

// The critic's loss as a function of the clips and its weights, with dropout drawn from a generator
// seeded inside f so that every run sees the same masks.
TEST(Critic, GradientAgreesWithJets) {
  std::mt19937_64 rng(2);
  const ad::Index T = 9, B = 2, D = 6;
  wae::Critic<double> reference(D, rng);
  std::vector<M> inputs = {gaussian(T * B, D, rng), gaussian(T * B, D, rng)};
  for (auto& [name, p] : reference.parameters()) inputs.push_back(p->value);
  auto f = [&](auto& tape, const auto& x) {
    using S = typename std::decay_t<decltype(tape)>::Scalar;
    std::mt19937_64 unused(0);
    wae::Critic<S> critic(D, unused);
    size_t k = 2;
    for (auto& [name, p] : critic.parameters()) p->place_as(x[k++]);
    std::mt19937_64 masks(5);
    return wae::critic_loss(critic, x[0], x[1], B, &masks) + wae::adversarial_loss(critic, x[0], B, &masks);
  };
  ad::GradcheckOptions options;
  options.rounds = 1;
  options.jacobian_max_entries = 0;
  const ad::GradcheckReport r = ad::gradcheck(f, inputs, options);
  EXPECT_TRUE(r.ok()) << r.summary();
  EXPECT_TRUE(r.ops.count("abs"));
  EXPECT_TRUE(r.ops.count("dropout"));
}

wae::ModelConfig tiny(long frames, bool residual) {
  wae::ModelConfig c;
  c.dims = 6, c.hidden = 5, c.latent = 3, c.frames = frames, c.residual = residual;
  return c;
}

// The anchor's whole loss, both decoders and the critic's term, through every parameter (the
// critic's too, which the trainer holds constant here) against Jets.
TEST(Critic, WholeLossWithBothDecodersAndTheCriticAgreesWithJets) {
  std::mt19937_64 rng(3);
  wae::ModelConfig config = tiny(12, true);
  config.dual_decoder = true;
  config.adversarial_weight = 0.5;
  config.latent_consistency = 0.3;
  config.adversarial_samples = true;
  const ad::Index B = 3;
  wae::SequentialWAE<double> reference(config, rng);
  wae::Critic<double> reference_critic(config.dims, rng);
  std::vector<M> inputs = {gaussian(12 * B, 6, rng), gaussian(12 * B, 6, rng), gaussian(B, 3, rng)};
  for (auto& [name, p] : reference.parameters()) inputs.push_back(p->value);
  for (auto& [name, p] : reference_critic.parameters()) inputs.push_back(p->value);
  auto f = [config, B](auto& tape, const auto& x) {
    using S = typename std::decay_t<decltype(tape)>::Scalar;
    std::mt19937_64 unused(0);
    wae::SequentialWAE<S> model(config, unused);
    wae::Critic<S> critic(config.dims, unused);
    size_t k = 3;
    for (auto& [name, p] : model.parameters()) p->place_as(x[k++]);
    for (auto& [name, p] : critic.parameters()) p->place_as(x[k++]);
    std::mt19937_64 masks(17);
    return wae::wae_loss(model, x[0], x[1], x[2], B, wae::ForwardMode::train(masks), {}, {nullptr, &critic, {}, {}})
        .total;
  };
  ad::GradcheckOptions options;
  options.rounds = 1;
  options.jacobian_max_entries = 0;
  const ad::GradcheckReport r = ad::gradcheck(f, inputs, options);
  EXPECT_TRUE(r.ok()) << r.summary();
}

// With adversarial_samples the critic's term of the prior draws' decodings joins the loss.
TEST(Critic, TheSamplesTermJudgesThePriorDrawsDecodings) {
  std::mt19937_64 rng(5);
  const ad::Index B = 3, T = 8;
  wae::ModelConfig config = tiny(T, true);
  config.adversarial_weight = 0.5;
  wae::SequentialWAE<double> model(config, rng);
  wae::Critic<double> critic(config.dims, rng);
  const M X = gaussian(T * B, 6, rng), prior = gaussian(B, 3, rng);
  ad::Tape<double> tape;
  model.place_on(tape);
  critic.place_on(tape);
  const auto plain = wae::wae_loss(model, tape.constant(X), tape.constant(X), tape.constant(prior), B, {}, {},
                                   {nullptr, &critic, {}, {}});
  config.adversarial_samples = true;
  model.config = config;
  const auto l = wae::wae_loss(model, tape.constant(X), tape.constant(X), tape.constant(prior), B, {}, {},
                               {nullptr, &critic, {}, {}});
  const ad::Var<double> decoded = model.decode(tape.constant(prior), T);
  ASSERT_TRUE(l.sampled.is_live());
  EXPECT_EQ(l.sampled.value(), decoded.value());
  const double term = wae::adversarial_loss(critic, decoded, B).value()(0, 0);
  EXPECT_NEAR(l.adversarial_samples.value()(0, 0), term, 1e-15);
  EXPECT_NEAR(l.total.value()(0, 0), plain.total.value()(0, 0) + 0.5 * term, 1e-12);
  EXPECT_FALSE(plain.sampled.is_live());
}

// The second decoder is the other form: with a residual first decoder, it decodes as a model
// without the residual form whose only decoder has its weights.
TEST(DualDecoder, TheSecondDecoderIsTheOtherFormAndJoinsTheLoss) {
  std::mt19937_64 rng(4);
  const ad::Index B = 3, T = 7;
  wae::ModelConfig dual = tiny(T, true);
  dual.dual_decoder = true;
  wae::SequentialWAE<double> model(dual, rng);
  wae::SequentialWAE<double> plain(tiny(T, false), rng);
  plain.encoder = model.encoder, plain.to_latent = model.to_latent;
  plain.from_latent = model.second->from_latent, plain.decoder = model.second->decoder,
  plain.readout = model.second->readout;
  bool named = false;
  for (const auto& [name, p] : model.parameters()) named = named || name == "second.decoder.weight_ih";
  EXPECT_TRUE(named);

  const M X = gaussian(T * B, 6, rng), target = gaussian(T * B, 6, rng), prior = gaussian(B, 3, rng);
  ad::Tape<double> tape;
  model.place_on(tape);
  plain.place_on(tape);
  const auto l = wae::wae_loss(model, tape.constant(X), tape.constant(target), tape.constant(prior), B);
  const auto p = wae::wae_loss(plain, tape.constant(X), tape.constant(target), tape.constant(prior), B);
  ASSERT_TRUE(l.second_decoded.is_live());
  EXPECT_LT((l.second_decoded.value() - p.decoded.value()).cwiseAbs().maxCoeff(), 1e-14);
  EXPECT_GT((l.decoded.value() - p.decoded.value()).cwiseAbs().maxCoeff(), 1e-3);  // the first is residual
  EXPECT_NEAR(l.second_reconstruction.value()(0, 0), p.reconstruction.value()(0, 0), 1e-14);
  EXPECT_NEAR(l.total.value()(0, 0),
              l.reconstruction.value()(0, 0) + dual.mmd_weight * l.mmd.value()(0, 0) + p.reconstruction.value()(0, 0),
              1e-12);
  EXPECT_THROW(plain.decode_second(p.z, T), std::logic_error);
}

}  // namespace
