// Fitting a code through the frozen model: the gradient reaches z alone (none is computed for the
// weights), it agrees with Jets through the whole self-feeding decoder, and Adam on z finds codes
// whose decoding matches the seen part of a clip.

#include <gtest/gtest.h>

#include <random>

#include "autodiff/gradcheck.hpp"
#include "wae/model/code_fit.hpp"

namespace {

using M = ad::Tensor<double>;

M gaussian(ad::Index rows, ad::Index cols, std::mt19937_64& rng, double sd = 1) {
  M m(rows, cols);
  for (ad::Index k = 0; k < m.size(); ++k) m.data()[k] = sd * ad::standard_normal(rng);
  return m;
}

wae::ModelConfig tiny(long frames, bool residual, bool fused) {
  wae::ModelConfig c;
  c.dims = 6, c.hidden = 5, c.latent = 3, c.frames = frames, c.residual = residual, c.fused = fused;
  return c;
}

// Weights w/Σw [T·B, 2] for B clips whose first `seen` frames are seen (of T), in the decoder's
// reversed order (output t is frame T−1−t), joint 1 of frame 0 unseen too.
M prediction_weights(long T, long B, long seen) {
  M w = M::Zero(T * B, 2);
  for (long t = 0; t < T; ++t)
    for (long b = 0; b < B; ++b)
      if (T - 1 - t < seen) w.row(t * B + b).setConstant(1.0);
  for (long b = 0; b < B; ++b) w((T - 1) * B + b, 1) = 0;
  return w / (2.0 * double(seen) - 1.0);
}

// The seen-frame loss as a function of z alone, the weights constants of the tape: the adjoint
// identity against Jets through all 50 frames of the decoder, composed and fused.
void check_code_gradient(bool residual, bool fused) {
  std::mt19937_64 rng(11);
  const long T = 50, B = 3;
  const wae::ModelConfig config = tiny(T, residual, fused);
  wae::SequentialWAE<double> reference(config, rng);
  std::vector<M> weights;
  for (auto& [name, p] : reference.parameters()) weights.push_back(p->value);
  const M target = gaussian(T * B, 6, rng), w = prediction_weights(T, B, 40);
  auto f = [&](auto& tape, const auto& x) {
    using S = typename std::decay_t<decltype(tape)>::Scalar;
    std::mt19937_64 unused(0);
    wae::SequentialWAE<S> model(config, unused);
    size_t k = 0;
    for (auto& [name, p] : model.parameters()) p->place_as(tape.constant(weights[k++].template cast<S>()));
    const auto Y = model.decode(x[0], T);
    return ad::sum(wae::seen_joint_errors(Y, tape.constant(target.cast<S>()), tape.constant(w.cast<S>())));
  };
  ad::GradcheckOptions options;
  options.rounds = 2;
  const ad::GradcheckReport r = ad::gradcheck(f, {gaussian(B, 3, rng)}, options);
  EXPECT_TRUE(r.ok()) << r.summary();
  EXPECT_TRUE(r.ops.count(fused ? "gru_decoder" : "sigmoid")) << "the decoder is on the tape";
}

TEST(CodeFit, GradientWithRespectToTheCodeAgreesWithJets) { check_code_gradient(false, false); }
TEST(CodeFit, GradientWithRespectToTheCodeAgreesWithJetsFusedResidual) { check_code_gradient(true, true); }

// Frozen weights: no parameter's leaf needs a gradient, none is computed (take_grad adds nothing),
// and z's gradient is the one the same loss has with the weights trainable.
TEST(CodeFit, NoGradientIsComputedForTheWeights) {
  std::mt19937_64 rng(12);
  const long T = 8, B = 2;
  wae::SequentialWAE<double> model(tiny(T, true, true), rng);
  const M target = gaussian(T * B, 6, rng), w = prediction_weights(T, B, 5), z0 = gaussian(B, 3, rng);
  auto z_gradient = [&](bool weights_need_grad) {
    ad::Tape<double> tape;
    model.place_on(tape, weights_need_grad);
    const ad::Var<double> z = tape.leaf(z0);
    tape.backward(ad::sum(wae::seen_joint_errors(model.decode(z, T), tape.constant(target), tape.constant(w))));
    for (auto& [name, p] : model.parameters()) {
      EXPECT_EQ(p->var(tape).requires_grad(), weights_need_grad) << name;
      if (!weights_need_grad) {
        EXPECT_EQ(tape.grad_of(p->var(tape).id()), nullptr) << name;
      }
    }
    model.zero_grad();
    model.take_grads();
    for (auto& [name, p] : model.parameters()) {
      if (!weights_need_grad) {
        EXPECT_EQ(p->grad.cwiseAbs().maxCoeff(), 0.0) << name;
      }
    }
    return M(z.grad());
  };
  const M frozen = z_gradient(false), trainable = z_gradient(true);
  EXPECT_GT(frozen.cwiseAbs().maxCoeff(), 0.0);
  EXPECT_LT((frozen - trainable).cwiseAbs().maxCoeff(), 1e-14);
}

// A model made in the test, its statistics unused by fit_codes.
wae::TrainedModel tiny_trained(long T, std::uint64_t seed) {
  wae::TrainedModel m;
  m.config = tiny(T, true, true);
  std::mt19937_64 rng(seed);
  m.model = std::make_unique<wae::SequentialWAE<float>>(m.config, rng);
  return m;
}

std::vector<wae::Frames> first_frames_seen(long n, long T, long seen) {
  wae::Frames mask = wae::Frames::Zero(T, 6);
  mask.topRows(seen).setOnes();
  return std::vector<wae::Frames>(size_t(n), mask);
}

// Clips that the model's own decoder made from known codes, seen for their first 6 of 10 frames:
// from starts away from those codes, Adam on z brings the seen-frame loss far down.
TEST(CodeFit, AdamOnTheCodeMatchesTheSeenFrames) {
  const long T = 10, N = 4, S = 2;
  const wae::TrainedModel m = tiny_trained(T, 13);
  std::mt19937_64 rng(14);
  const std::vector<wae::Frames> clips = m.decode_normalized(wae::prior_samples(N, 3, rng));
  const std::vector<wae::Frames> seen = first_frames_seen(N, T, 6);
  const ad::Tensor<float> starts = wae::prior_samples(N * S, 3, rng);
  wae::CodeFitOptions o;
  o.iterations = 0;
  const wae::CodeFit before = wae::fit_codes(m, clips, seen, starts, o);
  o.iterations = 300;
  const wae::CodeFit after = wae::fit_codes(m, clips, seen, starts, o);
  for (long n = 0; n < N; ++n) {
    EXPECT_LT(after.loss[size_t(n)], 0.1 * before.loss[size_t(n)]) << "clip " << n;
    // The reported loss is the seen-frame distance of the returned code's decoding.
    const wae::Frames y = m.decode_normalized(after.z.row(n))[0];
    double sum = 0;
    for (long t = 0; t < 6; ++t)
      for (long g = 0; g < 2; ++g)
        sum += (y.row(t).segment(3 * g, 3) - clips[size_t(n)].row(t).segment(3 * g, 3)).norm();
    EXPECT_NEAR(after.loss[size_t(n)], sum / 12.0, 1e-5) << "clip " << n;
  }
}

// Each clip's best start wins: with the true code among the starts and no iteration, it is chosen,
// at a loss of (almost) 0; the prior term adds ½·weight·‖z‖².
TEST(CodeFit, TheBestStartOfEachClipWins) {
  const long T = 6, N = 3, S = 3;
  const wae::TrainedModel m = tiny_trained(T, 15);
  std::mt19937_64 rng(16);
  const ad::Tensor<float> truth = wae::prior_samples(N, 3, rng);
  const std::vector<wae::Frames> clips = m.decode_normalized(truth);
  ad::Tensor<float> starts = wae::prior_samples(N * S, 3, rng);
  const int winner[N] = {2, 0, 1};
  for (long n = 0; n < N; ++n) starts.row(n * S + winner[n]) = truth.row(n);
  wae::CodeFitOptions o;
  o.iterations = 0;
  const wae::CodeFit fit = wae::fit_codes(m, clips, first_frames_seen(N, T, 6), starts, o);
  for (long n = 0; n < N; ++n) {
    EXPECT_EQ(fit.start[size_t(n)], winner[n]);
    EXPECT_LT(fit.loss[size_t(n)], 1e-6);
    EXPECT_EQ(fit.z.row(n), truth.row(n));
  }
  o.prior_weight = 0.5;
  const wae::CodeFit with_prior = wae::fit_codes(m, clips, first_frames_seen(N, T, 6), starts, o);
  for (long b = 0; b < N * S; ++b)
    EXPECT_NEAR(with_prior.start_losses[size_t(b)] - fit.start_losses[size_t(b)],
                0.25 * starts.row(b).cast<double>().squaredNorm(), 1e-6);
  for (long n = 0; n < N; ++n) {  // the seen-frame error leaves the prior term out
    const long b = n * S + with_prior.start[size_t(n)];
    EXPECT_NEAR(with_prior.seen_error[size_t(n)], fit.start_losses[size_t(b)], 1e-9);
    EXPECT_NEAR(with_prior.loss[size_t(n)] - with_prior.seen_error[size_t(n)],
                0.25 * starts.row(b).cast<double>().squaredNorm(), 1e-6);
  }
}

// The commands' starts: each clip's encoder code first, then its prior draws, in the generator's order.
TEST(CodeFit, StartsAreTheEncodersCodeThenPriorDraws) {
  const long T = 5, N = 2, S = 3;
  const wae::TrainedModel m = tiny_trained(T, 19);
  std::mt19937_64 rng(20);
  const std::vector<wae::Frames> given = m.decode_normalized(wae::prior_samples(N, 3, rng));
  std::mt19937_64 draws(21), again(21);
  const ad::Tensor<float> starts = wae::encoder_and_prior_starts(m, given, S, draws);
  const ad::Tensor<float> encoded = m.encode(given), prior = wae::prior_samples(N * (S - 1), 3, again);
  ASSERT_EQ(starts.rows(), N * S);
  for (long n = 0; n < N; ++n) {
    EXPECT_EQ(starts.row(n * S), encoded.row(n));
    for (long s = 1; s < S; ++s) EXPECT_EQ(starts.row(n * S + s), prior.row(n * (S - 1) + s - 1));
  }
}

TEST(CodeFit, RefusesMasksThatSplitAJointOrSeeNothing) {
  const long T = 5;
  const wae::TrainedModel m = tiny_trained(T, 17);
  std::mt19937_64 rng(18);
  const std::vector<wae::Frames> clips = m.decode_normalized(wae::prior_samples(2, 3, rng));
  const ad::Tensor<float> starts = wae::prior_samples(2, 3, rng);
  std::vector<wae::Frames> seen = first_frames_seen(2, T, 3);
  seen[1](2, 4) = 0;  // joint 1 of frame 2 half seen
  try {
    wae::fit_codes(m, clips, seen, starts, {});
    FAIL() << "a split joint was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("clip 1, frame 2, joint 1"), std::string::npos) << e.what();
  }
  seen = first_frames_seen(2, T, 3);
  seen[0].setZero();
  EXPECT_THROW(wae::fit_codes(m, clips, seen, starts, {}), std::invalid_argument);
  EXPECT_THROW(wae::fit_codes(m, clips, first_frames_seen(2, T, 3), wae::prior_samples(3, 3, rng), {}),
               std::invalid_argument);  // 3 starts for 2 clips
}

}  // namespace
