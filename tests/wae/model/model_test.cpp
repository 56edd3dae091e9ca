// The sequential WAE: shapes, parameter names, and the gradient of the whole loss, end to end
// through the self-feeding decoder and the MMD, against Jets.

#include <gtest/gtest.h>

#include <tuple>

#include <array>

#include <functional>
#include <iostream>
#include <random>
#include <set>

#include "autodiff/gradcheck.hpp"
#include "nn/thread_parts.hpp"
#include "tests/eigen_threads.hpp"
#include "wae/model/model.hpp"

namespace {

using M = ad::Tensor<double>;

M gaussian(ad::Index rows, ad::Index cols, std::mt19937_64& rng, double sd = 1) {
  std::normal_distribution<double> normal(0, sd);
  M m(rows, cols);
  for (ad::Index k = 0; k < m.size(); ++k) m.data()[k] = normal(rng);
  return m;
}

wae::ModelConfig tiny(long frames, bool residual, bool fused) {
  wae::ModelConfig c;
  c.dims = 6, c.hidden = 5, c.latent = 3, c.frames = frames, c.residual = residual, c.fused = fused;
  return c;
}

TEST(Model, ParametersCarryPyTorchStyleNames) {
  std::mt19937_64 rng(1);
  wae::SequentialWAE<float> model(tiny(4, false, false), rng);
  std::vector<std::string> names;
  for (auto& [name, p] : model.parameters()) names.push_back(name);
  const std::vector<std::string> expected = {
      "encoder.weight_ih_l0", "encoder.weight_hh_l0", "encoder.bias_ih_l0", "encoder.bias_hh_l0", "to_latent.weight",
      "to_latent.bias",       "from_latent.weight",   "from_latent.bias",   "decoder.weight_ih",  "decoder.weight_hh",
      "decoder.bias_ih",      "decoder.bias_hh",      "readout.weight",     "readout.bias"};
  EXPECT_EQ(names, expected);
  // GRU: 3H(D + H) + 6H twice; Linears: H·Z + Z, Z·H + H, H·D + D
  EXPECT_EQ(model.parameter_count(), 2 * (15 * (6 + 5) + 30) + (5 * 3 + 3) + (3 * 5 + 5) + (5 * 6 + 6));
}

TEST(Model, ShapesOfCodesAndReconstruction) {
  std::mt19937_64 rng(2);
  wae::SequentialWAE<float> model(tiny(7, false, false), rng);
  ad::Tape<float> tape;
  model.place_on(tape);
  const ad::Tensor<float> X = gaussian(7 * 4, 6, rng).cast<float>();
  auto z = model.encode(tape.constant(X), 4);
  EXPECT_EQ(z.rows(), 4);
  EXPECT_EQ(z.cols(), 3);
  auto Y = model.decode(z, 7);
  EXPECT_EQ(Y.rows(), 28);
  EXPECT_EQ(Y.cols(), 6);
}

TEST(Model, RejectsBadConfigurations) {
  std::mt19937_64 rng(3);
  wae::ModelConfig c = tiny(4, false, false);
  c.dims = 7;
  EXPECT_THROW(wae::SequentialWAE<float>(c, rng), std::invalid_argument);
  c = tiny(4, false, false);
  c.hidden = 0;
  EXPECT_THROW(wae::SequentialWAE<float>(c, rng), std::invalid_argument);
}

TEST(Model, ConfigRoundTripsThroughJson) {
  wae::ModelConfig c = tiny(9, true, false);
  c.mmd_weight = 0.25;
  c.velocity_weight = 0.5;
  c.speed_match_weight = 0.25;
  c.accel_match_weight = 0.75;
  c.sample_moments = 1.25;
  c.sample_mmd = 0.375;
  c.sample_covariance = 0.625;
  c.sample_units_from_training = true;
  c.actions = 15;
  c.conditional_mmd = 8;
  c.condition_every_step = true;
  c.linear_decoder = true;
  const wae::ModelConfig back = wae::config_from_json(nlohmann::json::parse(wae::to_json(c).dump()));
  EXPECT_EQ(back.dims, 6);
  EXPECT_EQ(back.frames, 9);
  EXPECT_TRUE(back.residual);
  EXPECT_DOUBLE_EQ(back.mmd_weight, 0.25);
  EXPECT_DOUBLE_EQ(back.velocity_weight, 0.5);
  EXPECT_DOUBLE_EQ(back.speed_match_weight, 0.25);
  EXPECT_DOUBLE_EQ(back.accel_match_weight, 0.75);
  EXPECT_DOUBLE_EQ(back.sample_moments, 1.25);
  EXPECT_DOUBLE_EQ(back.sample_mmd, 0.375);
  EXPECT_DOUBLE_EQ(back.sample_covariance, 0.625);
  EXPECT_TRUE(back.sample_units_from_training);
  EXPECT_EQ(back.actions, 15);
  EXPECT_DOUBLE_EQ(back.conditional_mmd, 8);
  EXPECT_TRUE(back.condition_every_step);
  EXPECT_FALSE(back.linear_encoder);
  EXPECT_TRUE(back.linear_decoder);
  nlohmann::json older = wae::to_json(c);
  older.erase("linear_decoder");  // written before the option: off
  EXPECT_FALSE(wae::config_from_json(older).linear_decoder);
  EXPECT_THROW(wae::config_from_json(nlohmann::json::parse(R"({"dims": 6})")), std::runtime_error);
  // Metadata cannot ask for any size: whole numbers (a float beyond long's range would not
  // convert), at most 2²⁰, and the weights finite and ≥ 0.
  for (const auto& [key, value, message] : std::vector<std::tuple<const char*, nlohmann::json, const char*>>{
           {"hidden", 1e300, "'hidden' has the wrong type"},
           {"hidden", 5.5, "'hidden' has the wrong type"},
           {"frames", 1L << 21, "'frames' = 2097152 is out of range"},
           {"latent", 0, "'latent' = 0 is out of range"},
           {"dropout", 1.0, "'dropout' = 1.000000 is out of range"},
           {"mmd_weight", -1, "'mmd_weight' = -1.000000 is out of range"},
           {"accel_match_weight", -2, "'accel_match_weight' = -2.000000 is out of range"},
           {"actions", -1, "'actions' = -1 is out of range"}}) {
    nlohmann::json j = wae::to_json(c);
    j[key] = value;
    try {
      wae::config_from_json(j);
      ADD_FAILURE() << key << " = " << value.dump() << " was accepted";
    } catch (const std::runtime_error& e) {
      EXPECT_NE(std::string(e.what()).find(message), std::string::npos) << e.what();
    }
  }
}

// The whole loss as a function of the clip, the prior samples and every parameter: checked with
// Jets through the 50-frame self-feeding decoder (its own outputs are its inputs) and the MMD.
// With dropout > 0 it is a training pass whose masks come from a generator seeded inside f, so
// the double and the Jet runs (and the finite differences) see the same, fixed masks.
void check_whole_model(long frames, bool residual, bool fused, double dropout = 0, double velocity_weight = 0,
                       double teacher = 0, double latent_consistency = 0, double speed_match = 0,
                       double accel_match = 0) {
  std::mt19937_64 rng(4);
  wae::ModelConfig config = tiny(frames, residual, fused);
  config.dropout = dropout;
  config.velocity_weight = velocity_weight;
  config.latent_consistency = latent_consistency;
  config.speed_match_weight = speed_match;
  config.accel_match_weight = accel_match;
  const ad::Index B = 3;
  wae::SequentialWAE<double> reference(config, rng);
  std::vector<M> inputs = {gaussian(frames * B, 6, rng), gaussian(frames * B, 6, rng), gaussian(B, 3, rng)};
  for (auto& [name, p] : reference.parameters()) inputs.push_back(p->value);
  auto f = [config, B, teacher](auto& tape, const auto& x) {
    using S = typename std::decay_t<decltype(tape)>::Scalar;
    std::mt19937_64 unused(0);
    wae::SequentialWAE<S> model(config, unused);
    size_t k = 3;
    for (auto& [name, p] : model.parameters()) p->place_as(x[k++]);
    std::mt19937_64 masks(17);
    return wae::wae_loss(model, x[0], x[1], x[2], B, wae::ForwardMode::train(masks, teacher)).total;
  };
  ad::GradcheckOptions options;
  options.rounds = 1;
  options.jacobian_max_entries = 0;  // the adjoint identity per input; the full Jacobian is for tiny ops
  const ad::GradcheckReport r = ad::gradcheck(f, inputs, options);
  EXPECT_TRUE(r.ok()) << r.summary();
  EXPECT_TRUE(r.ops.count("groupwise_norm"));
  EXPECT_EQ(r.ops.count("dropout"), dropout > 0 ? 1u : 0u);
}

TEST(Model, WholeLossGradientAgreesWithJets) { check_whole_model(50, false, false); }
TEST(Model, WholeLossGradientAgreesWithJetsResidual) { check_whole_model(50, true, false); }
TEST(Model, WholeLossGradientAgreesWithJetsFusedResidual) { check_whole_model(50, true, true); }
TEST(Model, WholeLossGradientAgreesWithJetsWithDropout) { check_whole_model(50, false, false, 0.3); }
TEST(Model, WholeLossGradientAgreesWithJetsFusedWithDropout) { check_whole_model(50, true, true, 0.3); }
TEST(Model, WholeLossGradientAgreesWithJetsWithVelocity) { check_whole_model(50, true, false, 0, 2); }
TEST(Model, WholeLossGradientAgreesWithJetsFusedWithVelocity) { check_whole_model(50, true, true, 0, 2); }
TEST(Model, WholeLossGradientAgreesWithJetsWithScheduledSampling) { check_whole_model(50, true, true, 0, 0, 0.5); }
TEST(Model, WholeLossGradientAgreesWithJetsWithLatentConsistency) { check_whole_model(20, true, true, 0, 0, 0, 0.7); }
TEST(Model, WholeLossGradientAgreesWithJetsWithSpeedMatch) { check_whole_model(20, true, true, 0, 0, 0, 0, 3); }
TEST(Model, WholeLossGradientAgreesWithJetsWithAccelMatch) { check_whole_model(20, true, true, 0, 0, 0, 0, 0, 3); }

// A conditional model: the clips' one-hot actions [B, A] into the encoder's every frame and the
// decoders' h_0, also in the consistency term's second encoding (whose clips run in reverse order,
// and so must their labels) and the second decoder. The labels are an input like the others here,
// so that their gradient is checked too (in training they are constants).
// With `every_step`, the decoders' cells also read c at every frame (on the fused path, as each
// clip's own input bias).
// With `linear_path`, the linear map of the whole clip beside the GRUs too, its weights drawn
// (they start at 0 in training, where the check would not see the decoder's side of the path).
void check_conditional_model(bool fused, double conditional_mmd = 0, bool every_step = false,
                             bool linear_path = false) {
  std::mt19937_64 rng(5);
  wae::ModelConfig config = tiny(12, true, fused);
  config.linear_encoder = config.linear_decoder = linear_path;
  config.actions = 4;
  config.conditional_mmd = conditional_mmd;
  config.condition_every_step = every_step;
  config.latent_consistency = 0.7;
  config.dual_decoder = true;
  const ad::Index B = 3;
  wae::SequentialWAE<double> reference(config, rng);
  if (linear_path) {
    reference.latent_to_clip->weight.value = gaussian(12 * 6, 3 + 4, rng, 0.3);
    reference.latent_to_clip->bias.value = gaussian(1, 12 * 6, rng, 0.3);
  }
  M labels = M::Zero(B, 4);
  labels(0, 2) = labels(1, 2) = labels(2, 3) = 1;  // clips 0 and 1 share an action: a pair of the MMD within actions
  std::vector<M> inputs = {gaussian(12 * B, 6, rng), gaussian(12 * B, 6, rng), gaussian(B, 3, rng), labels};
  for (auto& [name, p] : reference.parameters()) inputs.push_back(p->value);
  auto f = [config, B](auto& tape, const auto& x) {
    using S = typename std::decay_t<decltype(tape)>::Scalar;
    std::mt19937_64 unused(0);
    wae::SequentialWAE<S> model(config, unused);
    size_t k = 4;
    for (auto& [name, p] : model.parameters()) p->place_as(x[k++]);
    wae::LossContext<S> context;
    context.labels = x[3];
    return wae::wae_loss(model, x[0], x[1], x[2], B, {}, {}, context).total;
  };
  ad::GradcheckOptions options;
  options.rounds = 1;
  options.jacobian_max_entries = 0;
  const ad::GradcheckReport r = ad::gradcheck(f, inputs, options);
  EXPECT_TRUE(r.ok()) << r.summary();
  EXPECT_TRUE(r.ops.count("concat_cols"));
  if (linear_path) {
    EXPECT_TRUE(r.ops.count("slice_cols"));
  }
  if (conditional_mmd > 0) {  // the check covers the MMD within actions only if a pair counts in it
    ad::Tape<double> tape;
    reference.place_on(tape);
    wae::LossContext<double> context;
    context.labels = tape.constant(labels);
    const auto l = wae::wae_loss(reference, tape.constant(inputs[0]), tape.constant(inputs[1]),
                                 tape.constant(inputs[2]), B, {}, {}, context);
    EXPECT_GT(std::abs(l.action_mmd.value()(0, 0)), 1e-6);
  }
}

TEST(Model, WholeLossGradientAgreesWithJetsConditional) { check_conditional_model(false); }
TEST(Model, WholeLossGradientAgreesWithJetsFusedConditional) { check_conditional_model(true); }
TEST(Model, WholeLossGradientAgreesWithJetsConditionalMmd) { check_conditional_model(true, 2.5); }
TEST(Model, WholeLossGradientAgreesWithJetsConditionEveryStep) { check_conditional_model(false, 0, true); }
TEST(Model, WholeLossGradientAgreesWithJetsFusedConditionEveryStep) { check_conditional_model(true, 2.5, true); }
TEST(Model, WholeLossGradientAgreesWithJetsLinearPath) { check_conditional_model(true, 0, false, true); }
TEST(Model, WholeLossGradientAgreesWithJetsComposedLinearPath) { check_conditional_model(false, 2.5, true, true); }

// The linear path by hand: with the GRUs' parts at 0 (to_latent and a plain decoder's readout), the
// code is W_in·vec(x) + b_in and the decoding W_out·z + b_out laid out as frames; it starts at 0 on
// the decoder's side, and refuses clips of another length than its weights'.
TEST(Model, LinearPathIsALinearMapOfTheWholeClip) {
  std::mt19937_64 rng(8);
  wae::ModelConfig config = tiny(4, false, true);
  config.linear_encoder = config.linear_decoder = true;
  wae::SequentialWAE<double> model(config, rng);
  EXPECT_TRUE(model.latent_to_clip->weight.value.isZero());
  EXPECT_EQ(model.parameter_count(),
            wae::SequentialWAE<double>(tiny(4, false, true), rng).parameter_count() + (24 * 3 + 3) + (3 * 24 + 24));
  model.to_latent.weight.value.setZero();
  model.to_latent.bias.value.setZero();
  model.readout.weight.value.setZero();
  model.readout.bias.value.setZero();
  model.latent_to_clip->weight.value = gaussian(24, 3, rng);
  model.latent_to_clip->bias.value = gaussian(1, 24, rng);
  const ad::Index B = 2;
  const M X = gaussian(4 * B, 6, rng);
  ad::Tape<double> tape;
  model.place_on(tape);
  const ad::Var<double> z = model.encode(tape.constant(X), B);
  const ad::Var<double> Y = model.decode(z, 4);
  const M& W_in = model.clip_to_latent->weight.value;
  const M& W_out = model.latent_to_clip->weight.value;
  for (ad::Index b = 0; b < B; ++b)
    for (ad::Index k = 0; k < 3; ++k) {
      double sum = model.clip_to_latent->bias.value(0, k);
      for (ad::Index t = 0; t < 4; ++t)
        for (ad::Index d = 0; d < 6; ++d) sum += W_in(k, t * 6 + d) * X(t * B + b, d);
      EXPECT_NEAR(z.value()(b, k), sum, 1e-12);
    }
  for (ad::Index t = 0; t < 4; ++t)
    for (ad::Index b = 0; b < B; ++b)
      for (ad::Index d = 0; d < 6; ++d) {
        double sum = model.latent_to_clip->bias.value(0, t * 6 + d);
        for (ad::Index k = 0; k < 3; ++k) sum += W_out(t * 6 + d, k) * z.value()(b, k);
        EXPECT_NEAR(Y.value()(t * B + b, d), sum, 1e-12);
      }
  EXPECT_THROW(model.decode(z, 5), std::invalid_argument);
  EXPECT_THROW(model.encode(tape.constant(gaussian(5 * B, 6, rng)), B), std::invalid_argument);
  std::mt19937_64 masks(1);
  EXPECT_THROW(model.decode(z, 4, wae::ForwardMode::train(masks, 0.5), tape.constant(X)), std::invalid_argument);
  // Each side alone: its own layer and no other.
  config.linear_encoder = false;
  wae::SequentialWAE<double> decoder_side(config, rng);
  EXPECT_FALSE(decoder_side.clip_to_latent);
  EXPECT_TRUE(decoder_side.latent_to_clip);
  config.linear_encoder = true, config.linear_decoder = false;
  EXPECT_FALSE(wae::SequentialWAE<double>(config, rng).latent_to_clip);
}

// The MMD within each action, against the sum written out on four codes of two actions; codes that
// fill the prior as a whole but hold the action (one action's codes shifted one way, the other's
// the other way) pass the plain MMD far better than this one; codes drawn alike for both actions
// pass both; wae_loss adds it with its weight.
TEST(Model, ConditionalMmdIsTheMmdWithinEachAction) {
  std::mt19937_64 rng(9);
  {
    const ad::Index n = 4, Z = 2;
    const M z = gaussian(n, Z, rng), p = gaussian(n, Z, rng);
    M labels = M::Zero(n, 3);
    labels(0, 0) = labels(1, 1) = labels(2, 0) = labels(3, 1) = 1;  // pairs (0, 2) and (1, 3)
    const auto k = [&](const M& a, ad::Index i, const M& b, ad::Index j) {
      double sum = 0;
      for (double scale : wae::mmd_scales())
        sum += 2 * Z * scale / (2 * Z * scale + (a.row(i) - b.row(j)).squaredNorm());
      return sum;
    };
    double expected = 0;  // the ordered pairs (0, 2), (2, 0), (1, 3), (3, 1)
    for (const auto& [i, j] : std::vector<std::pair<ad::Index, ad::Index>>{{0, 2}, {2, 0}, {1, 3}, {3, 1}})
      expected += (k(z, i, z, j) + k(p, i, p, j) - 2 * k(z, i, p, j)) / 4;
    ad::Tape<double> tape;
    EXPECT_NEAR(wae::mmd_within_actions(tape.constant(z), tape.constant(p), labels).value()(0, 0), expected, 1e-12);
    EXPECT_EQ(wae::mmd_within_actions(tape.constant(z), tape.constant(p), M(M::Identity(n, n))).value()(0, 0), 0)
        << "no two clips of one action";
  }
  const ad::Index B = 40, Z = 3;
  M labels = M::Zero(B, 2);
  for (ad::Index b = 0; b < B; ++b) labels(b, b % 2) = 1;
  const M prior = gaussian(B, Z, rng), alike = gaussian(B, Z, rng);
  M apart = alike;
  for (ad::Index b = 0; b < B; ++b)
    apart(b, 0) = (b % 2 ? 1.0 : -1.0) * (1 + std::abs(alike(b, 0)));  // the sign is the action
  ad::Tape<double> tape;
  const auto plain = [&](const M& z) { return wae::mmd(tape.constant(z), tape.constant(prior)).value()(0, 0); };
  const auto within = [&](const M& z) {
    return wae::mmd_within_actions(tape.constant(z), tape.constant(prior), labels).value()(0, 0);
  };
  EXPECT_LT(within(alike), 0.25 * within(apart));
  EXPECT_GT(within(apart) - within(alike), 2 * (plain(apart) - plain(alike)));
  // wae_loss records it and adds it with its weight.
  wae::ModelConfig c = tiny(6, true, true);
  c.actions = 2;
  const M X = gaussian(6 * B, 6, rng);
  double totals[2];
  for (double weight : {0.0, 4.0}) {
    c.conditional_mmd = weight;
    std::mt19937_64 init(3);
    wae::SequentialWAE<double> model(c, init);
    model.place_on(tape);
    const auto l = wae::wae_loss(model, tape.constant(X), tape.constant(X), tape.constant(prior), B, {}, {},
                                 wae::LossContext<double>{nullptr, nullptr, tape.constant(labels), {}});
    totals[weight > 0] = l.total.value()(0, 0);
    if (weight > 0) {
      EXPECT_NEAR(l.action_mmd.value()(0, 0), within(l.z.value()), 1e-12);
      EXPECT_NEAR(totals[1] - totals[0], weight * within(l.z.value()), 1e-10);
    }
  }
  // Without labels, or for a model without the condition, it is refused.
  c.actions = 0;
  wae::SequentialWAE<double> plain_model(c, rng);
  plain_model.place_on(tape);
  EXPECT_THROW(wae::wae_loss(plain_model, tape.constant(X), tape.constant(X), tape.constant(prior), B),
               std::invalid_argument);
}

// The condition reaches both ends: the same clip encodes to another code under another label, the
// same code decodes to another clip; and a conditional model refuses to run without labels of its
// shape, naming what it needs.
TEST(Model, ConditionChangesCodesAndDecodingsAndIsRequired) {
  std::mt19937_64 rng(6);
  wae::ModelConfig c = tiny(5, true, true);
  c.actions = 3;
  wae::SequentialWAE<float> model(c, rng);
  EXPECT_EQ(model.encoder.weight_ih.value.cols(), 6 + 3);
  EXPECT_EQ(model.from_latent.weight.value.cols(), 3 + 3);
  EXPECT_EQ(model.decoder.weight_ih.value.cols(), 6);  // y_{t−1} alone
  c.condition_every_step = true;
  EXPECT_EQ(wae::SequentialWAE<float>(c, rng).decoder.weight_ih.value.cols(), 6 + 3);  // [y_{t−1}, c]
  c.condition_every_step = false;
  ad::Tape<float> tape;
  model.place_on(tape);
  const ad::Var<float> X = tape.constant(gaussian(5 * 2, 6, rng).cast<float>());
  ad::Tensor<float> first = ad::Tensor<float>::Zero(2, 3), second = ad::Tensor<float>::Zero(2, 3);
  first(0, 0) = first(1, 0) = 1;
  second(0, 1) = second(1, 2) = 1;
  const ad::Var<float> a = tape.constant(first), b = tape.constant(second);
  const ad::Tensor<float> za = model.encode(X, 2, {}, a).value(), zb = model.encode(X, 2, {}, b).value();
  EXPECT_GT((za - zb).cwiseAbs().maxCoeff(), 1e-4);
  const ad::Var<float> z = tape.constant(za);
  const ad::Tensor<float> ya = model.decode(model.decoder_input(z, a), 5).value();
  const ad::Tensor<float> yb = model.decode(model.decoder_input(z, b), 5).value();
  EXPECT_GT((ya - yb).cwiseAbs().maxCoeff(), 1e-4);
  for (const auto& call :
       std::vector<std::function<void()>>{[&] { model.encode(X, 2); }, [&] { model.decoder_input(z); },
                                          [&] { model.encode(X, 2, {}, tape.constant(ad::Tensor<float>::Zero(2, 2))); },
                                          [&] { model.decode(z, 5); }}) {
    try {
      call();
      ADD_FAILURE() << "ran without its labels";
    } catch (const std::invalid_argument& e) {
      const std::string what = e.what();
      EXPECT_TRUE(what.find("3 actions") != std::string::npos || what.find("latent 3 + actions 3") != std::string::npos)
          << what;
    }
  }
}

// The consistency term is the mean |E(D(z)) − z| with the decoded clips put back in forward time
// frame by frame here, so that the reversal of rows in wae_loss (which also reverses the clips'
// order) is checked against the plain reading.
// With a condition, each clip is encoded again under its own label.
void expect_consistency_is_l1_of_decoded_codes(long actions) {
  std::mt19937_64 rng(8);
  const ad::Index B = 3, T = 9;
  wae::ModelConfig c = tiny(T, true, true);
  c.latent_consistency = 0.25;
  c.actions = actions;
  wae::SequentialWAE<double> model(c, rng);
  const M X = gaussian(T * B, 6, rng), prior = gaussian(B, 3, rng);
  M one_hots = M::Zero(B, actions);
  for (ad::Index b = 0; b < B && actions > 0; ++b) one_hots(b, b % actions) = 1;
  ad::Tape<double> tape;
  model.place_on(tape);
  const ad::Var<double> labels = actions > 0 ? tape.constant(one_hots) : ad::Var<double>{};
  const auto l = wae::wae_loss(model, tape.constant(X), tape.constant(X), tape.constant(prior), B, {}, {},
                               wae::LossContext<double>{nullptr, nullptr, labels, {}});
  const M Y = model.decode(model.decoder_input(l.z, labels), T).value();  // reversed time
  M forward(T * B, 6);
  for (ad::Index t = 0; t < T; ++t) forward.middleRows(t * B, B) = Y.middleRows((T - 1 - t) * B, B);
  const M again = model.encode(tape.constant(forward), B, {}, labels).value();
  const double expected = (again - l.z.value()).cwiseAbs().mean();
  ASSERT_TRUE(l.consistency.is_live());
  EXPECT_NEAR(l.consistency.value()(0, 0), expected, 1e-12);
  EXPECT_NEAR(l.total.value()(0, 0),
              l.reconstruction.value()(0, 0) + c.mmd_weight * l.mmd.value()(0, 0) + 0.25 * expected, 1e-12);
}

TEST(Model, LatentConsistencyIsTheL1OfTheDecodedClipsCodes) { expect_consistency_is_l1_of_decoded_codes(0); }
TEST(Model, LatentConsistencyEncodesEachClipUnderItsOwnLabel) { expect_consistency_is_l1_of_decoded_codes(3); }

// Scheduled sampling: ε = 0 is the seed's decoder to the bit; ε = 1 feeds the target's previous frame
// at every frame after the first, as a loop written here from the model's own modules shows.
TEST(Model, ScheduledSamplingFeedsTheTargetWithProbabilityEpsilon) {
  std::mt19937_64 rng(6);
  const ad::Index B = 3, T = 8;
  const ad::Tensor<double> target = gaussian(T * B, 6, rng), z = gaussian(B, 3, rng);
  for (bool residual : {false, true}) {
    wae::ModelConfig c = tiny(T, residual, true);
    std::mt19937_64 init(7);
    wae::SequentialWAE<double> model(c, init);
    ad::Tape<double> tape;
    model.place_on(tape);
    std::mt19937_64 masks(8);
    const ad::Tensor<double> own = model.decode(tape.constant(z), T).value();
    EXPECT_EQ(model.decode(tape.constant(z), T, wae::ForwardMode::train(masks, 0), tape.constant(target)).value(), own);
    const ad::Tensor<double> forced =
        model.decode(tape.constant(z), T, wae::ForwardMode::train(masks, 1), tape.constant(target)).value();
    ad::Var<double> h = model.from_latent.forward(tape.constant(z));
    ad::Var<double> input = tape.constant(ad::Tensor<double>::Zero(B, 6));
    for (ad::Index t = 0; t < T; ++t) {
      h = model.decoder.forward(input, h);
      const ad::Tensor<double> y =
          model.readout.forward(h).value() + (residual ? input.value() : ad::Tensor<double>::Zero(B, 6));
      EXPECT_LT((forced.middleRows(t * B, B) - y).cwiseAbs().maxCoeff(), 1e-12)
          << "frame " << t << " residual " << residual;
      input = tape.constant(ad::Tensor<double>(target.middleRows(t * B, B)));
    }
    EXPECT_GT((forced - own).cwiseAbs().maxCoeff(), 1e-3);
    EXPECT_THROW(model.decode(tape.constant(z), T, wae::ForwardMode::train(masks, 0.5)), std::invalid_argument);
    // 0 < ε < 1: every clip's first frame is the code's alone, and then each clip decodes as its own
    // (no target yet) until its first teacher draw, after which it differs; over many clips and
    // frames about ε of the draws are the target's. Counted through the draws themselves.
    std::mt19937_64 draws(9), replay(9);
    const ad::Tensor<double> mixed =
        model.decode(tape.constant(z), T, wae::ForwardMode::train(draws, 0.3), tape.constant(target)).value();
    EXPECT_LT((mixed.topRows(B) - own.topRows(B)).cwiseAbs().maxCoeff(), 1e-12);
    long taught = 0;
    for (ad::Index t = 1; t < T; ++t)
      for (ad::Index b = 0; b < B; ++b) taught += ad::uniform01(replay) < 0.3;
    EXPECT_GT(taught, 0);
    EXPECT_LT(taught, (T - 1) * B);
    EXPECT_EQ(draws(), replay());  // one draw a clip and frame after the first, no more
  }
}

// The velocity term by hand: two clips (B = 2) of three frames, one joint, time-major rows.
TEST(Model, VelocityLossIsTheDistanceOfFrameDifferences) {
  ad::Tape<double> tape;
  ad::Tensor<double> Y(6, 3), X(6, 3);
  Y.setZero();
  X.setZero();
  X(2, 0) = 3, X(2, 1) = 4;  // clip 0 moves by (3, 4, 0) from frame 0 to 1, then back
  X(5, 2) = 2;               // clip 1 moves by (0, 0, 2) from frame 1 to 2
  Y(3, 2) = 1;               // clip 1 of Y moves by (0, 0, 1), then by (0, 0, −1)
  // differences of X − those of Y: clip 0: 5, 5; clip 1: 1, 3; mean over the (T − 1)·B = 4 rows
  const double expected = (5 + 5 + 1 + 3) / 4.0;
  EXPECT_DOUBLE_EQ(wae::velocity_loss(tape.constant(Y), tape.constant(X), 2).value()(0, 0), expected);
  EXPECT_DOUBLE_EQ(wae::velocity_loss(tape.constant(X), tape.constant(X), 2).value()(0, 0), 0.0);
}

// The speed-matching term by hand on the same clips: X's mean speeds are 5 (clip 0) and 1 (clip 1).
// Y's clip 1 makes X's move a frame early: the velocity term counts it twice, this term not at all.
TEST(Model, SpeedMatchLossComparesEachClipsMeanSpeed) {
  ad::Tape<double> tape;
  ad::Tensor<double> Y(6, 3), X(6, 3);
  Y.setZero();
  X.setZero();
  X(2, 0) = 3, X(2, 1) = 4;  // clip 0: speeds 5, 5
  X(5, 2) = 2;               // clip 1: speeds 0, 2
  Y(3, 2) = 2, Y(5, 2) = 2;  // clip 1 of Y: speeds 2, 0; clip 0 of Y stands still
  // |0 − 5| for clip 0 and |1 − 1| for clip 1, over B·J = 2
  EXPECT_DOUBLE_EQ(wae::speed_match_loss(tape.constant(Y), tape.constant(X), 2).value()(0, 0), 2.5);
  EXPECT_DOUBLE_EQ(wae::speed_match_loss(tape.constant(X), tape.constant(X), 2).value()(0, 0), 0.0);
  ad::Tensor<double> Y1 = X;
  Y1.row(5).setZero(), Y1(3, 2) = 2, Y1(5, 2) = 2;  // clip 0 as X, clip 1 as Y: out of phase only
  EXPECT_DOUBLE_EQ(wae::speed_match_loss(tape.constant(Y1), tape.constant(X), 2).value()(0, 0), 0.0);
  EXPECT_GT(wae::velocity_loss(tape.constant(Y1), tape.constant(X), 2).value()(0, 0), 0.0);
}

// The acceleration-matching term by hand: clip 0 of X moves steadily (speeds 1, 1, 1; no
// acceleration), clip 0 of Y wiggles at the same speeds (accelerations 2, 2); clip 1 stands still
// in both. Speed matching sees nothing between them; this term sees |2 − 0| over B·J = 2.
TEST(Model, AccelMatchLossTellsAWiggleFromSteadyMotion) {
  ad::Tape<double> tape;
  ad::Tensor<double> Y = ad::Tensor<double>::Zero(8, 3), X = ad::Tensor<double>::Zero(8, 3);
  for (int t = 0; t < 4; ++t) X(2 * t, 0) = t, Y(2 * t, 0) = t % 2;
  EXPECT_DOUBLE_EQ(wae::speed_match_loss(tape.constant(Y), tape.constant(X), 2).value()(0, 0), 0.0);
  EXPECT_DOUBLE_EQ(wae::accel_match_loss(tape.constant(Y), tape.constant(X), 2).value()(0, 0), 1.0);
  EXPECT_DOUBLE_EQ(wae::accel_match_loss(tape.constant(X), tape.constant(X), 2).value()(0, 0), 0.0);
  // A clip moving with constant acceleration, x_t = t², against one at rest: Δ²x = 2 each frame.
  for (int t = 0; t < 4; ++t) X(2 * t, 0) = t * t;
  EXPECT_DOUBLE_EQ(
      wae::accel_match_loss(tape.constant(ad::Tensor<double>::Zero(8, 3)), tape.constant(X), 2).value()(0, 0), 1.0);
}

// The samples' moment term by hand: two real clips of three frames, each held still (speeds and
// accelerations 0 and spreads √ε), clip 0 at 0 and clip 1 at 2 on dim 0 and at 0 and 1 on dim 1,
// so the clips' poses have stds √2 and √½. Samples that are the real clips shifted by c on dim 0
// are off only in the mean pose of dim 0, by c/√2 stds: L = (c/√2)² / (4·2) = c²/16.
TEST(Model, SampleMomentsLossIsTheSquaredShiftInRealStds) {
  ad::Tape<double> tape;
  ad::Tensor<double> X = ad::Tensor<double>::Zero(6, 2);  // row t·B + b
  for (int t = 0; t < 3; ++t) X(2 * t + 1, 0) = 2, X(2 * t + 1, 1) = 1;
  EXPECT_DOUBLE_EQ(wae::sample_moments_loss(tape.constant(X), tape.constant(X), 2).value()(0, 0), 0.0);
  ad::Tensor<double> S = X;
  S.col(0).array() += 0.6;
  EXPECT_NEAR(wae::sample_moments_loss(tape.constant(S), tape.constant(X), 2).value()(0, 0), 0.36 / 16, 1e-15);
  // The same shift in time order does not matter, one clip's wiggle does: clip 0's dim 1 at
  // 0, 1, 0 has a spread, mean speed 1 and mean |Δ²| 2 where the real clips have none (a floored
  // std).
  S = X;
  S(2, 1) = 1;
  EXPECT_GT(wae::sample_moments_loss(tape.constant(S), tape.constant(X), 2).value()(0, 0), 1e6);
  EXPECT_THROW(wae::sample_moments_loss(tape.constant(X.topRows(4)), tape.constant(X.topRows(4)), 2),
               std::invalid_argument);
}

// The samples' feature MMD by hand, on the still clips of the test above: standardized, the real
// clips' features are ∓a on both pose dims (a = 1/√2) and 0 elsewhere; samples shifted by c on dim 0
// are the same moved by δ = c/√2 along pose dim 0. With n = 2 and F = 8 in mmd()'s estimator:
//   MMD = 2 k(4) − ½ (2 k(δ²) + k((δ − √2)² + 2) + k((δ + √2)² + 2)),  k(d²) = Σ_s C_s / (C_s + d²), C_s = 16 s.
TEST(Model, SampleMmdIsTheMmdOfTheStandardizedFeatures) {
  ad::Tape<double> tape;
  ad::Tensor<double> X = ad::Tensor<double>::Zero(6, 2);
  for (int t = 0; t < 3; ++t) X(2 * t + 1, 0) = 2, X(2 * t + 1, 1) = 1;
  const auto k = [](double d2) {
    double sum = 0;
    for (double s : {0.1, 0.2, 0.5, 1.0, 2.0, 5.0, 10.0}) sum += 16 * s / (16 * s + d2);
    return sum;
  };
  const auto term = [&](const ad::Tensor<double>& S) {
    return wae::moments_mmd_loss(wae::clip_moments(tape.constant(S), 2), wae::clip_moments(tape.constant(X), 2).value())
        .value()(0, 0);
  };
  for (double c : {0.0, 0.6, -1.5}) {
    ad::Tensor<double> S = X;
    S.col(0).array() += c;
    const double d = c / std::sqrt(2.0), r = std::sqrt(2.0);
    EXPECT_NEAR(term(S), 2 * k(4) - 0.5 * (2 * k(d * d) + k((d - r) * (d - r) + 2) + k((d + r) * (d + r) + 2)), 1e-12)
        << "shift " << c;
  }
  // In the real clips' units: the clips' units changed alike for samples and real clips change nothing.
  ad::Tensor<double> S = X;
  S.col(0).array() += 0.6;
  const double before = term(S);
  X *= 30, S *= 30;
  EXPECT_NEAR(term(S), before, 1e-12);
  EXPECT_THROW(wae::moments_mmd_loss(wae::clip_moments(tape.constant(S.topRows(4)), 1),
                                     wae::clip_moments(tape.constant(X), 2).value()),
               std::invalid_argument);
}

// The second-moment term written out for 3 samples and 4 real clips of F = 4 features: each
// feature standardized by the real clips' mean and std, then the unbiased MMD under (x·y / F)².
TEST(Model, SampleCovarianceIsTheSecondMomentsMmdOfTheStandardizedFeatures) {
  ad::Tape<double> tape;
  M real(4, 4), samples(3, 4);
  real << 1, 0, 2, 5, -1, 1, 0, 4, 0, 3, 1, 6, 2, -2, 1, 5;
  samples << 0.5, 1, 2, 4, -2, 0, 1, 7, 1, 2, -1, 5;
  const auto standard = [&](const M& a) {
    M x = a;
    for (int j = 0; j < 4; ++j) {
      const double mean = real.col(j).mean();
      const double sd = std::sqrt((real.col(j).array() - mean).square().sum() / 3);
      x.col(j) = (a.col(j).array() - mean) / sd;
    }
    return x;
  };
  const M x = standard(samples), y = standard(real);
  // The estimator written out, for 3 standardized samples x and 4 real clips y.
  const auto by_hand = [](const M& x, const M& y) {
    const auto k = [](const M& a, int i, const M& b, int j) { return std::pow(a.row(i).dot(b.row(j)) / 4, 2); };
    double xx = 0, yy = 0, xy = 0;
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) xx += i == j ? 0 : k(x, i, x, j);
    for (int i = 0; i < 4; ++i)
      for (int j = 0; j < 4; ++j) yy += i == j ? 0 : k(y, i, y, j);
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 4; ++j) xy += k(x, i, y, j);
    return xx / 6 + yy / 12 - 2 * xy / 12;
  };
  const auto term = [&](const M& s, const M& r) {
    return wae::moments_covariance_loss(tape.constant(s), r).value()(0, 0);
  };
  EXPECT_NEAR(term(samples, real), by_hand(x, y), 1e-12);
  // Units changed alike for samples and real clips change nothing.
  EXPECT_NEAR(term(samples * 30, real * 30), term(samples, real), 1e-12);
  EXPECT_THROW(wae::moments_covariance_loss(tape.constant(samples.topRows(1)), real), std::invalid_argument);
  // Fixed units (config.sample_units_from_training) replace the real clips' own: the same sums.
  wae::FeatureUnits<double> fixed{M(1, 4), M(1, 4)};
  fixed.mean << 1, 0.5, -2, 4;
  fixed.inverse << 0.5, 2, 1, 0.25;
  const auto in_fixed = [&](const M& a) {
    return M(((a.rowwise() - fixed.mean.row(0)).array().rowwise() * fixed.inverse.row(0).array()).matrix());
  };
  EXPECT_NEAR(wae::moments_covariance_loss(tape.constant(samples), real, &fixed).value()(0, 0),
              by_hand(in_fixed(samples), in_fixed(real)), 1e-12);
  const wae::FeatureUnits<double> wrong{M::Zero(1, 8), M::Ones(1, 8)};  // units of 8 features, not 4
  EXPECT_THROW(wae::moments_covariance_loss(tape.constant(samples), real, &wrong), std::invalid_argument);
  EXPECT_THROW(wae::moments_shift_loss(tape.constant(samples), real, &wrong), std::invalid_argument);
}

// Its expectation is ‖M_x − M_y‖²_F / F², with no term in the number of samples: 32 Gaussian
// samples (F = 8) against 512 real clips, whose units are then nearly exact, over 100 batches: ≈ 0
// when the two are alike, ≈ 9/64 when the samples' first feature spreads twice as far
// (M_x − M_y = diag(3, 0, …)). The plain distance of the two batches' covariance matrices would
// add about (tr M² + (tr M)²)/((32 − 1) F²) = 0.036 to both (measured: 0.0356 with the i = j terms
// put back), which the samples could lower by shrinking their spread. Against 32 real clips, the
// batch's own units leave a bias of order 1/32, pinned here until the units are fixed (docs/results.md,
// round 11): alike sets score above 0, and samples 10 % narrower than the real clips score lower
// still (the same draws for both).
TEST(Model, SampleCovarianceEstimatesTheSecondMomentsDistanceWithoutBias) {
  const auto mean_term = [](double first, double all, ad::Index real_clips,
                            const wae::FeatureUnits<double>* units = nullptr) {
    std::mt19937_64 rng(21);
    double sum = 0;
    const int batches = 100;
    for (int b = 0; b < batches; ++b) {
      ad::Tape<double> tape;
      M samples = all * gaussian(32, 8, rng);
      samples.col(0) *= first;
      sum += wae::moments_covariance_loss(tape.constant(samples), gaussian(real_clips, 8, rng), units).value()(0, 0);
    }
    return sum / batches;
  };
  EXPECT_NEAR(mean_term(1, 1, 512), 0, 0.005);
  EXPECT_NEAR(mean_term(2, 1, 512), 9.0 / 64, 0.015);
  const double alike = mean_term(1, 1, 32), narrower = mean_term(1, 0.9, 32);
  EXPECT_GT(alike, 0.005);
  EXPECT_LT(alike, 0.02);
  EXPECT_LT(narrower, alike);
  std::cout << "against 32 real clips: alike " << alike << ", 10 % narrower " << narrower << "\n";
  // In units fixed beforehand (here the exact ones, as the training set's nearly are) the bias is
  // gone: alike sets score ≈ 0, and the narrower samples above them, near their expectation
  // 8 · (1 − 0.81)² / 64 = 0.0045.
  const wae::FeatureUnits<double> exact{M::Zero(1, 8), M::Ones(1, 8)};
  const double alike_fixed = mean_term(1, 1, 32, &exact), narrower_fixed = mean_term(1, 0.9, 32, &exact);
  std::cout << "in fixed units: alike " << alike_fixed << ", 10 % narrower " << narrower_fixed << "\n";
  EXPECT_NEAR(alike_fixed, 0, 0.002);
  EXPECT_NEAR(narrower_fixed, 0.0045, 0.002);
}

// Both samples' terms' gradients with respect to the samples, on moving clips (spreads, speeds and
// accelerations away from 0), against Jets; the real clips are constants of the terms.
TEST(Model, SampleTermsGradientsAgreeWithJets) {
  std::mt19937_64 rng(12);
  const ad::Index B = 3, frames = 5;
  const M X = gaussian(frames * B, 4, rng), start = gaussian(frames * B, 4, rng);
  for (const std::string term : {"moment term", "feature MMD", "second moments"}) {
    auto f = [&](auto& tape, const auto& x) {
      using S = typename std::decay_t<decltype(tape)>::Scalar;
      const auto real = wae::clip_moments(tape.constant(X.template cast<S>()), B).value();
      const auto samples = wae::clip_moments(x[0], B);
      return term == "feature MMD"      ? wae::moments_mmd_loss(samples, real)
             : term == "second moments" ? wae::moments_covariance_loss(samples, real)
                                        : wae::moments_shift_loss(samples, real);
    };
    const ad::GradcheckReport r = ad::gradcheck(f, {start});
    EXPECT_TRUE(r.ok()) << term << ": " << r.summary();
    EXPECT_TRUE(r.ops.count("sqrt"));
    if (term == "feature MMD") {
      EXPECT_TRUE(r.ops.count("pow"));
    }
    if (term == "second moments") {
      EXPECT_TRUE(r.ops.count("matmul_nt"));
    }
  }
}

// A term's weight w (set by `weigh`) adds w times the term (read by `term`) to the total, the term
// is not recorded at w = 0, and the reconstruction does not change.
void check_weight_adds_its_term(double w, const std::function<void(wae::ModelConfig&, double)>& weigh,
                                const std::function<ad::Var<float>(const wae::Losses<float>&)>& term) {
  std::mt19937_64 rng(6);
  const ad::Index B = 4, T = 12;
  const ad::Tensor<float> X = gaussian(T * B, 6, rng).cast<float>(), target = gaussian(T * B, 6, rng).cast<float>(),
                          prior = gaussian(B, 3, rng).cast<float>();
  auto losses = [&](double weight) {
    wae::ModelConfig c = tiny(T, true, true);
    weigh(c, weight);
    std::mt19937_64 init(7);
    wae::SequentialWAE<float> model(c, init);
    ad::Tape<float> tape;
    model.place_on(tape);
    const auto l = wae::wae_loss(model, tape.constant(X), tape.constant(target), tape.constant(prior), B);
    return std::array<float, 3>{l.total.value()(0, 0), l.reconstruction.value()(0, 0),
                                term(l).is_live() ? term(l).value()(0, 0) : -1.0f};
  };
  const auto plain = losses(0), weighted = losses(w);
  EXPECT_EQ(plain[2], -1.0f);
  EXPECT_EQ(weighted[1], plain[1]);
  EXPECT_GT(weighted[2], 0.0f);
  EXPECT_NEAR(weighted[0], plain[0] + float(w) * weighted[2], 1e-5f * weighted[0]);
}

TEST(Model, SpeedMatchWeightAddsItsTermToTheTotal) {
  check_weight_adds_its_term(
      3, [](wae::ModelConfig& c, double w) { c.speed_match_weight = w; },
      [](const wae::Losses<float>& l) { return l.speed_match; });
}

TEST(Model, AccelMatchWeightAddsItsTermToTheTotal) {
  check_weight_adds_its_term(
      2, [](wae::ModelConfig& c, double w) { c.accel_match_weight = w; },
      [](const wae::Losses<float>& l) { return l.accel_match; });
}

TEST(Model, SampleMomentsWeightAddsItsTermToTheTotal) {
  check_weight_adds_its_term(
      1.5, [](wae::ModelConfig& c, double w) { c.sample_moments = w; },
      [](const wae::Losses<float>& l) { return l.sample_moments; });
}

TEST(Model, SampleMmdWeightAddsItsTermToTheTotal) {
  check_weight_adds_its_term(
      2, [](wae::ModelConfig& c, double w) { c.sample_mmd = w; },
      [](const wae::Losses<float>& l) { return l.sample_mmd; });
}

TEST(Model, SampleCovarianceWeightAddsItsTermToTheTotal) {
  check_weight_adds_its_term(
      2, [](wae::ModelConfig& c, double w) { c.sample_covariance = w; },
      [](const wae::Losses<float>& l) { return l.sample_covariance; });
}

// config.sample_units_from_training: the loss needs the units, and its samples' terms use them.
// Given the batch's own real clips' units they are the plain terms to the bit; given others, not.
TEST(Model, FixedSampleUnitsReachTheSamplesTerms) {
  std::mt19937_64 rng(6);
  const ad::Index B = 4, T = 12;
  const ad::Tensor<float> X = gaussian(T * B, 6, rng).cast<float>(), target = gaussian(T * B, 6, rng).cast<float>(),
                          prior = gaussian(B, 3, rng).cast<float>();
  wae::ModelConfig c = tiny(T, true, true);
  c.sample_moments = 1, c.sample_mmd = 1, c.sample_covariance = 1;
  std::mt19937_64 init(7);
  wae::SequentialWAE<float> model(c, init);
  ad::Tape<float> tape;
  model.place_on(tape);
  const auto terms = [&](const wae::FeatureUnits<float>* units) {
    wae::LossContext<float> context;
    context.sample_units = units;
    const auto l =
        wae::wae_loss(model, tape.constant(X), tape.constant(target), tape.constant(prior), B, {}, {}, context);
    return std::array<float, 3>{l.sample_moments.value()(0, 0), l.sample_mmd.value()(0, 0),
                                l.sample_covariance.value()(0, 0)};
  };
  const auto plain = terms(nullptr);
  model.config.sample_units_from_training = true;
  EXPECT_THROW(terms(nullptr), std::invalid_argument);
  const wae::FeatureUnits<float> own = wae::units_of(wae::clip_moments(tape.constant(target), B).value());
  EXPECT_EQ(terms(&own), plain);
  wae::FeatureUnits<float> other = own;  // other stds: every term reads them
  other.inverse *= 2;
  const auto in_other = terms(&other);
  for (int k = 0; k < 3; ++k) EXPECT_NE(in_other[k], plain[k]) << "term " << k;
  // Another mean: the moment term's target and the second moments' centre move; the feature MMD,
  // a function of distances, stays.
  wae::FeatureUnits<float> moved = own;
  moved.mean.array() += 0.5f;
  const auto in_moved = terms(&moved);
  EXPECT_NE(in_moved[0], plain[0]);
  EXPECT_NEAR(in_moved[1], plain[1], 1e-5f * std::abs(plain[1]));  // float rounding of the shifted features
  EXPECT_NE(in_moved[2], plain[2]);
}

TEST(Model, VelocityWeightAddsItsTermToTheTotal) {
  check_weight_adds_its_term(
      2.5, [](wae::ModelConfig& c, double w) { c.velocity_weight = w; },
      [](const wae::Losses<float>& l) { return l.velocity; });
}

// Dropout acts in training only: an evaluation pass, or p = 0, gives the plain loss to the bit;
// a training pass with p > 0 another; and the composed and fused paths see the same masks.
TEST(Model, DropoutActsOnlyInTrainingAndAlikeOnBothPaths) {
  std::mt19937_64 rng(6);
  const ad::Index B = 4, T = 12;
  const ad::Tensor<float> X = gaussian(T * B, 6, rng).cast<float>(), target = gaussian(T * B, 6, rng).cast<float>(),
                          prior = gaussian(B, 3, rng).cast<float>();
  auto loss = [&](double p, bool fused, bool training) {
    wae::ModelConfig c = tiny(T, false, fused);
    c.dropout = p;
    std::mt19937_64 init(7), masks(8);
    wae::SequentialWAE<float> model(c, init);
    ad::Tape<float> tape;
    model.place_on(tape);
    const wae::ForwardMode mode = training ? wae::ForwardMode::train(masks) : wae::ForwardMode::evaluation();
    return wae::wae_loss(model, tape.constant(X), tape.constant(target), tape.constant(prior), B, mode)
        .total.value()(0, 0);
  };
  const float plain = loss(0, true, false);
  EXPECT_EQ(loss(0, true, true), plain);
  EXPECT_EQ(loss(0.5, true, false), plain);
  const float dropped = loss(0.5, true, true);
  EXPECT_NE(dropped, plain);
  EXPECT_NEAR(loss(0.5, false, true), dropped, 1e-5f * std::abs(dropped));
  // A training pass with dropout and no generator is a clear error, not a silent evaluation.
  wae::ModelConfig c = tiny(T, false, true);
  c.dropout = 0.5;
  std::mt19937_64 init(7);
  wae::SequentialWAE<float> model(c, init);
  ad::Tape<float> tape;
  model.place_on(tape);
  EXPECT_THROW(model.encode(tape.constant(X), B, wae::ForwardMode{true, nullptr, 0, {}}), std::invalid_argument);
  c.dropout = 1;
  EXPECT_THROW(wae::SequentialWAE<float>(c, init), std::invalid_argument);
}

TEST(Model, ConfigWithoutDropoutLoadsAsZeroAndRoundTrips) {
  wae::ModelConfig c = tiny(9, false, true);
  nlohmann::json old = wae::to_json(c);
  old.erase("dropout");  // a checkpoint written before dropout existed
  EXPECT_EQ(wae::config_from_json(old).dropout, 0.0);
  c.dropout = 0.25;
  EXPECT_EQ(wae::config_from_json(nlohmann::json::parse(wae::to_json(c).dump())).dropout, 0.25);
  nlohmann::json bad = wae::to_json(c);
  bad["dropout"] = "a lot";
  EXPECT_THROW(wae::config_from_json(bad), std::runtime_error);
}

}  // namespace

namespace {

// The fused GRU ops give the composed reference's loss and gradients to float rounding; with
// `threads` 2 and a batch of 20 the fused ops run their batch in two parts.
// With `actions` > 0 a conditional model whose decoder reads c at every frame.
void expect_fused_equals_composed(bool residual, ad::Index B = 4, int threads = 0, long hidden = 5, long actions = 0) {
  std::mt19937_64 rng(5);
  const ad::Index T = 20;
  EigenThreads guard(threads);
  // A test of the threaded recurrence must run it: at H < 2 · 16 units it runs on one thread.
  if (threads > 1) {
    ASSERT_EQ(nn::detail::recurrence_threads(hidden), threads);
  }
  const M X = gaussian(T * B, 6, rng), target = gaussian(T * B, 6, rng), prior = gaussian(B, 3, rng);
  std::vector<std::vector<ad::Tensor<float>>> grads(2);
  std::vector<float> losses;
  for (bool fused : {false, true}) {
    std::mt19937_64 init(7);
    wae::ModelConfig c = tiny(T, residual, fused);
    c.hidden = hidden;
    c.actions = actions, c.condition_every_step = actions > 0;
    wae::SequentialWAE<float> model(c, init);
    ad::Tape<float> tape;
    model.place_on(tape);
    ad::Tensor<float> one_hots = ad::Tensor<float>::Zero(B, actions);
    for (ad::Index b = 0; b < B && actions > 0; ++b) one_hots(b, b % actions) = 1;
    wae::LossContext<float> context;
    if (actions > 0) context.labels = tape.constant(one_hots);
    auto l = wae::wae_loss(model, tape.constant(X.cast<float>()), tape.constant(target.cast<float>()),
                           tape.constant(prior.cast<float>()), B, {}, {}, context);
    tape.backward(l.total);
    model.zero_grad();
    model.take_grads();
    std::set<std::string> ops;
    for (ad::Index k = 0; k < tape.size(); ++k) ops.insert(tape.node(k).op);
    EXPECT_EQ(ops.count("gru_sequence"), fused ? 1u : 0u);
    EXPECT_EQ(ops.count("gru_decoder"), fused ? 1u : 0u);
    EXPECT_EQ(ops.count("gru_cell"), 0u);
    losses.push_back(l.total.value()(0, 0));
    for (auto& [name, p] : model.parameters()) grads[fused].push_back(p->grad);
  }
  EXPECT_NEAR(losses[0], losses[1], 1e-5f * std::abs(losses[0]));
  for (size_t k = 0; k < grads[0].size(); ++k) {
    const float scale = std::max(1e-3f, grads[0][k].cwiseAbs().maxCoeff());
    EXPECT_LT((grads[0][k] - grads[1][k]).cwiseAbs().maxCoeff() / scale, 1e-4f) << "parameter " << k;
  }
}

// ModelConfig::fused is the one switch: flipped on a built model, every layer follows it at the
// next forward (the GRU encoder as well as the decoder's loop).
TEST(Model, FlippingConfigFusedChangesWhichOpsAreRecorded) {
  std::mt19937_64 rng(6);
  wae::SequentialWAE<float> model(tiny(5, false, true), rng);
  const ad::Tensor<float> X = gaussian(5 * 3, 6, rng).cast<float>();
  ad::Tape<float> tape, unplaced;
  for (const bool fused : {true, false, true}) {
    model.config.fused = fused;
    tape.clear();
    model.place_on(tape);
    model.decode(model.encode(tape.constant(X), 3), 5);
    std::multiset<std::string> ops;
    for (ad::Index k = 0; k < tape.size(); ++k) ops.insert(tape.node(k).op);
    EXPECT_EQ(ops.count("gru_sequence"), fused ? 1u : 0u) << "fused = " << fused;
    EXPECT_EQ(ops.count("gru_decoder"), fused ? 1u : 0u) << "fused = " << fused;
    EXPECT_EQ(ops.count("sigmoid"), fused ? 0u : 2u * 5 * 2) << "fused = " << fused;  // r, z: 5 frames, twice
  }
  // The parameters are placed on `tape`, not on `unplaced`.
  try {
    model.encode(unplaced.constant(X), 3);
    ADD_FAILURE() << "encode on a tape the parameters were not placed on did not throw";
  } catch (const std::logic_error& e) {
    EXPECT_NE(std::string(e.what()).find("'encoder.weight_ih_l0'"), std::string::npos) << e.what();
  }
}

TEST(Model, FusedEqualsComposed) { expect_fused_equals_composed(false); }
TEST(Model, FusedEqualsComposedResidual) { expect_fused_equals_composed(true); }
// Two threads over H = 32 units: B = 20 is cut by units (10 rows a thread are too few), B = 40 by rows.
TEST(Model, FusedEqualsComposedTwoThreadsByUnits) { expect_fused_equals_composed(true, 20, 2, 32); }
TEST(Model, FusedEqualsComposedTwoThreadsByRows) { expect_fused_equals_composed(true, 40, 2, 32); }
TEST(Model, FusedEqualsComposedConditionEveryStep) { expect_fused_equals_composed(true, 4, 0, 5, 3); }
TEST(Model, FusedEqualsComposedConditionEveryStepTwoThreadsByRows) { expect_fused_equals_composed(true, 40, 2, 32, 3); }

}  // namespace
