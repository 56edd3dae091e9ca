// The data-parallel loss (wae_loss with a shard, docs/distributed.md): the ranks' losses, each of
// its clips with the others' codes as constants, add up to the whole batch's loss, and their
// gradients to its gradient. Checked in double, where the only difference is the order of the sums,
// with dropout, scheduled sampling, the velocity, speed- and acceleration-matching terms and the
// samples' moment term and feature MMD on (each rank keeps its rows of the whole batch's masks),
// with shards of unequal size, and with the second decoder and the critic (its dropout drawn
// likewise).

#include <gtest/gtest.h>

#include <random>
#include <vector>

#include "wae/model/model.hpp"

namespace {

using M = ad::Tensor<double>;
using wae::ForwardMode;

M gaussian(ad::Index rows, ad::Index cols, std::mt19937_64& rng) {
  std::normal_distribution<double> normal(0, 1);
  M m(rows, cols);
  for (ad::Index k = 0; k < m.size(); ++k) m.data()[k] = normal(rng);
  return m;
}

struct Result {
  double reconstruction = 0, velocity = 0, mmd = 0, sample_moments = 0, sample_mmd = 0, sample_covariance = 0;
  std::vector<M> grads;  // the model's parameters' gradients, in its order
};

constexpr ad::Index kFrames = 4, kDims = 6;

// The gathers of a run of several ranks, played by one process: each rank's rows of each gather,
// call by call, recorded by a first pass of every rank (in this loss no rank's rows depend on an
// earlier gather's result), then handed back to each rank in rank order.
struct Gathers {
  std::vector<std::vector<M>> rows;  // [rank][call]
  // Rank r's gather: while recording, its rows are kept and zeros of the whole batch's size stand
  // for the result.
  wae::GatherCodes<double> of(int r, nn::BatchShard shard, bool recording) {
    if (rows.size() <= std::size_t(r)) rows.resize(std::size_t(r) + 1);
    return [this, r, shard, recording, call = std::size_t(0)](const M& mine) mutable {
      if (recording) {
        rows[std::size_t(r)].push_back(mine);
        return M(M::Zero(shard.total, mine.cols()));
      }
      M all(shard.total, mine.cols());
      ad::Index at = 0;
      for (std::size_t q = 0; q < rows.size(); ++q) {
        const M& part = q == std::size_t(r) ? mine : rows[q].at(call);  // a rank's own rows are what it computed
        all.middleRows(at, part.rows()) = part;
        at += part.rows();
      }
      ++call;
      return all;
    };
  }
};

// One rank's pass: the loss of `shard`'s clips of (X, target), with `gather` standing for the
// others' rows; every rank's masks come from one generator seeded alike.
Result pass(wae::SequentialWAE<double>& model, const M& X, const M& target, const M& prior, nn::BatchShard shard,
            const wae::GatherCodes<double>& gather, double teacher, wae::Critic<double>* critic, const M& labels) {
  ad::Tape<double> tape;
  model.place_on(tape);
  if (critic) critic->place_on(tape, /*requires_grad=*/false);
  std::mt19937_64 masks(7);
  const ForwardMode mode = ForwardMode::train(masks, teacher, shard);
  const ad::Index clips = shard.whole() ? prior.rows() : shard.count;
  const wae::Losses<double> l =
      wae::wae_loss(model, tape.constant(shard.rows_of(X)), tape.constant(shard.rows_of(target)), tape.constant(prior),
                    clips, mode, gather,
                    {nullptr, critic, labels.cols() > 0 ? tape.constant(shard.rows_of(labels)) : ad::Var<double>{},
                     labels.cols() > 0 ? tape.constant(labels) : ad::Var<double>{}});
  tape.backward(l.total);
  model.zero_grad();
  model.take_grads();
  Result r;
  r.reconstruction = l.reconstruction.value()(0, 0);
  r.velocity = l.velocity.value()(0, 0);
  r.mmd = l.mmd.value()(0, 0);
  r.sample_moments = l.sample_moments.value()(0, 0);
  r.sample_mmd = l.sample_mmd.value()(0, 0);
  r.sample_covariance = l.sample_covariance.value()(0, 0);
  for (auto& [name, p] : model.parameters()) r.grads.push_back(p->grad);
  return r;
}

class ShardedLoss : public ::testing::TestWithParam<std::tuple<int, double, bool, bool, bool>> {};

TEST_P(ShardedLoss, RanksPartsAddUpToTheBatch) {
  const auto [ranks, teacher, fused, with_critic, conditional] = GetParam();
  const ad::Index B = 5;
  wae::ModelConfig c;
  c.dims = kDims, c.hidden = 5, c.latent = 3, c.frames = kFrames, c.residual = true, c.fused = fused;
  c.dropout = 0.3, c.velocity_weight = 0.5, c.speed_match_weight = 0.7, c.accel_match_weight = 0.4;
  c.mmd_weight = 2, c.sample_moments = 0.8, c.sample_mmd = 0.6, c.sample_covariance = 0.9;
  if (with_critic) c.dual_decoder = true, c.adversarial_weight = 0.5, c.adversarial_samples = true;
  if (conditional) c.actions = 2, c.latent_consistency = 0.3, c.conditional_mmd = 3;
  std::mt19937_64 rng(3);
  wae::SequentialWAE<double> model(c, rng);
  wae::Critic<double> critic_weights(kDims, rng);
  wae::Critic<double>* critic = with_critic ? &critic_weights : nullptr;
  const M X = gaussian(kFrames * B, kDims, rng), target = gaussian(kFrames * B, kDims, rng),
          prior = gaussian(B, 3, rng);

  M labels = M::Zero(B, c.actions);  // each rank's clips carry their labels
  for (ad::Index b = 0; b < B && conditional; ++b) labels(b, b % 3 == 0 ? 1 : 0) = 1;
  const Result whole = pass(model, X, target, prior, {}, {}, teacher, critic, labels);
  Gathers gathers;
  for (int r = 0; r < ranks; ++r) {
    const nn::BatchShard s = nn::BatchShard::of(B, r, ranks);
    pass(model, X, target, prior, s, gathers.of(r, s, /*recording=*/true), teacher, critic, labels);
  }
  Result sum;
  for (int r = 0; r < ranks; ++r) {
    const nn::BatchShard s = nn::BatchShard::of(B, r, ranks);
    const Result part = pass(model, X, target, prior, s, gathers.of(r, s, false), teacher, critic, labels);
    sum.reconstruction += part.reconstruction;
    sum.velocity += part.velocity;
    EXPECT_NEAR(part.mmd, whole.mmd, 1e-12) << "rank " << r << ": each rank's MMD is the whole batch's";
    EXPECT_NEAR(part.sample_moments, whole.sample_moments, 1e-12 * whole.sample_moments)
        << "rank " << r << ": each rank's moment term is the whole batch's";
    EXPECT_NEAR(part.sample_mmd, whole.sample_mmd, 1e-12 * std::abs(whole.sample_mmd))
        << "rank " << r << ": each rank's feature MMD is the whole batch's";
    EXPECT_NEAR(part.sample_covariance, whole.sample_covariance, 1e-12 * std::abs(whole.sample_covariance))
        << "rank " << r << ": each rank's second-moment term is the whole batch's";
    if (sum.grads.empty())
      sum.grads = part.grads;
    else
      for (std::size_t k = 0; k < part.grads.size(); ++k) sum.grads[k] += part.grads[k];
  }
  EXPECT_NEAR(sum.reconstruction, whole.reconstruction, 1e-12);
  EXPECT_NEAR(sum.velocity, whole.velocity, 1e-12);
  std::size_t k = 0;
  for (auto& [name, p] : model.parameters()) {
    const double scale = std::max(1.0, whole.grads[k].cwiseAbs().maxCoeff());
    EXPECT_LT((sum.grads[k] - whole.grads[k]).cwiseAbs().maxCoeff(), 1e-12 * scale) << name;
    ++k;
  }
}

// 2 ranks of 3 and 2 clips, 3 of 2, 2 and 1, 5 of one; teacher forcing on the composed decoder;
// both decoders and the critic on reconstructions and samples; conditioned on the clips' actions.
INSTANTIATE_TEST_SUITE_P(
    Ranks, ShardedLoss,
    ::testing::Values(std::make_tuple(2, 0.0, true, false, false), std::make_tuple(3, 0.0, true, false, false),
                      std::make_tuple(5, 0.0, false, false, false), std::make_tuple(2, 0.5, false, false, false),
                      std::make_tuple(3, 0.5, false, false, false), std::make_tuple(2, 0.0, true, true, false),
                      std::make_tuple(3, 0.5, false, true, false), std::make_tuple(2, 0.0, true, true, true),
                      std::make_tuple(3, 0.5, false, false, true)));

TEST(BatchShardMasks, EachRankKeepsItsRowsOfTheWholeBatchsMask) {
  // Dropout on X: rank r's mask is the rows of its clips of the mask one process draws.
  const ad::Index B = 5;
  wae::ModelConfig c;
  c.dims = kDims, c.hidden = 5, c.latent = 3, c.frames = kFrames, c.dropout = 0.5;
  std::mt19937_64 rng(4);
  wae::SequentialWAE<double> model(c, rng);
  const M X = gaussian(kFrames * B, kDims, rng);
  std::mt19937_64 masks(9);
  const M whole = ad::dropout_mask<double>(kFrames * B, kDims, 0.5, masks);
  for (int r = 0; r < 2; ++r) {
    const nn::BatchShard s = nn::BatchShard::of(B, r, 2);
    EXPECT_EQ(s.rows_of(whole).rows(), kFrames * s.count);
    for (ad::Index t = 0; t < kFrames; ++t)
      EXPECT_EQ(s.rows_of(whole).middleRows(t * s.count, s.count), whole.middleRows(t * B + s.begin, s.count));
  }
}

// A shard's loss needs the gather of the other ranks' codes: rank 1 of 2's, for 2 of 4 clips, without it.
TEST(ShardedLossErrors, AShardNeedsTheGather) {
  wae::ModelConfig c;
  c.dims = kDims, c.hidden = 4, c.latent = 2, c.frames = kFrames;
  std::mt19937_64 rng(5);
  wae::SequentialWAE<double> model(c, rng);
  ad::Tape<double> tape;
  model.place_on(tape);
  std::mt19937_64 masks(1);
  const M X = gaussian(kFrames * 2, kDims, rng);
  EXPECT_THROW(wae::wae_loss(model, tape.constant(X), tape.constant(X), tape.constant(gaussian(4, 2, rng)), 2,
                             ForwardMode::train(masks, 0, nn::BatchShard::of(4, 1, 2)), {}),
               std::invalid_argument);
}

}  // namespace
