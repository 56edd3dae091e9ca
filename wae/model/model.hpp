#pragma once
// The sequential Wasserstein autoencoder for motion (docs/model.md).
//
// Shapes: B batch, T frames, D dims, H hidden, Z latent. Clips are time-major: X [T·B, D], rows
// t·B … t·B + B − 1 are frame t of every clip.
//
//   encoder:  h_t = GRU(x_t, h_{t−1}), h_0 = 0;           z = Linear_{H→Z}(h_T)          z [B, Z]
//   decoder:  h_0 = Linear_{Z→H}(z), y_0 = 0;
//             h_t = GRUCell(y_{t−1}, h_{t−1}),  y_t = Linear_{H→D}(h_t) (+ y_{t−1} if residual)
//             its own output is its next input, in training as in sampling       Y [T·B, D]
//             (with scheduled sampling, ForwardMode::teacher, training sometimes feeds x'_{t−1})
//   target:   the clip reversed, y_t ≈ x_{T+1−t}
//   loss:     mean over B, T and the D/3 joints of ‖y_t,g − x_{T+1−t},g‖₂  +  λ·MMD(z, z̃),  z̃ ~ N(0, I)
//             (+ β · the same distance between frame-to-frame differences, with config.velocity_weight β)
//             (+ config.position_weight · the distance of the joints' positions, position_loss.hpp)
//             (+ config.latent_consistency · mean |E(D(z)) − z|: the decoded clip encodes back to its code)
//             (+ config.adversarial_weight · the critic's LSGAN term, critic.hpp; with
//              config.adversarial_samples also of the first decoder's decodings of the prior draws)
//   dual:     with config.dual_decoder, a second decoder of the other form (residual when the first
//             is not), with its own h_0 layer, GRU cell and readout, decodes the same z; the loss
//             adds its own terms above (all but the MMD). decode() is the first's: the commands'.
//   linear:   with config.linear_encoder, z += W_in·vec(x) + b_in; with config.linear_decoder, each
//             decoder's Y += unvec(W_out·z + b_out); vec(x) [B, T·D] is a clip's frames side by side
//             (nn/sequence.hpp). W_out starts at 0, so the decoder starts as the one without it; with
//             both sides and the GRUs' parts at 0 the model is a linear autoencoder, whose best is PCA
//             of the clips with Z components
//   dropout:  in training, with p = config.dropout, on x (every entry) and on the decoder's h_0
//   condition: with config.actions = A > 0, c [B, A] the one-hot of each clip's action: the encoder
//             reads [x_t, c] at every frame, and the decoders' h_0 = Linear_{Z+A→H}([z, c]), so that
//             z need not hold the action and a draw of the prior decodes to the action asked for;
//             with config.condition_every_step the decoders' cells read [y_{t−1}, c] at every frame too;
//             with config.conditional_mmd = w > 0 the loss adds w · the MMD within each action
//             (mmd.hpp mmd_within_actions), 0 only when every action's codes are distributed as the
//             prior: z then cannot hold the action, and the decoder must take it from c
//
//   std::mt19937_64 rng(1);
//   wae::SequentialWAE<float> model(config, rng);
//   ad::Tape<float> tape;
//   model.place_on(tape);
//   auto losses = wae::wae_loss(model, tape.constant(X), tape.constant(target), tape.constant(prior), B);
//   tape.backward(losses.total);
//   model.take_grads();

#include <algorithm>
#include <array>
#include <functional>
#include <optional>
#include <random>
#include <stdexcept>
#include <vector>

#include "autodiff/autodiff.hpp"
#include "autodiff/random.hpp"
#include "nn/distributed/batch_shard.hpp"
#include "nn/gru.hpp"
#include "nn/gru_decoder.hpp"
#include "nn/linear.hpp"
#include "nn/sequence.hpp"
#include "wae/model/config.hpp"
#include "wae/model/critic.hpp"
#include "wae/model/mmd.hpp"
#include "wae/model/position_loss.hpp"

namespace wae {

// Whether a forward pass trains (dropout on, its masks drawn from `masks`) or evaluates (no
// dropout: the default). Passed explicitly, so that every call site says which one it is.
// In training, `teacher` is scheduled sampling's ε (Bengio et al. 2015): at each frame after the
// first, each clip's decoder input is the target's previous frame with probability ε, else its own
// previous output (the seed's decoder: ε = 0). The choices are drawn from `masks` too.
// In a data-parallel run the pass holds `shard`, one rank's clips of the batch: it draws the masks
// of the whole batch, as one process would, and keeps its clips' rows, so that a run's masks do not
// depend on how many processes share it.
struct ForwardMode {
  bool training = false;
  std::mt19937_64* masks = nullptr;
  double teacher = 0;
  nn::BatchShard shard;  // the default: the whole batch

  static ForwardMode evaluation() { return {}; }
  static ForwardMode train(std::mt19937_64& masks, double teacher = 0, nn::BatchShard shard = {}) {
    return {true, &masks, teacher, shard};
  }
};

template <typename T>
class SequentialWAE : public nn::Module<T> {
 public:
  SequentialWAE(const ModelConfig& c, std::mt19937_64& rng)
      : config(checked(c)),
        encoder(c.dims + c.actions, c.hidden, rng),
        to_latent(c.hidden, c.latent, rng),
        from_latent(c.latent + c.actions, c.hidden, rng),
        decoder(decoder_inputs(c), c.hidden, rng),
        readout(c.hidden, c.dims, rng) {
    if (c.dual_decoder) second.emplace(c, rng);
    if (c.linear_encoder) clip_to_latent.emplace(c.frames * c.dims, c.latent, rng);
    if (c.linear_decoder) {
      latent_to_clip.emplace(c.latent + c.actions, c.frames * c.dims, rng);
      latent_to_clip->weight.value.setZero();
      latent_to_clip->bias.value.setZero();
    }
  }

  ModelConfig config;         // read at every forward: config.fused is the one switch of the fused ops
  nn::GRU<T> encoder;         // "encoder.weight_ih_l0", …
  nn::Linear<T> to_latent;    // h_T → z
  nn::Linear<T> from_latent;  // z → the decoder's h_0
  nn::GRUCell<T> decoder;     // "decoder.weight_ih", …: its input [y_{t−1}] or [y_{t−1}, c]
  nn::Linear<T> readout;      // h_t → y_t

  // The second decoder of config.dual_decoder: "second.from_latent.weight", …; its form is
  // residual when the first's is not.
  struct SecondDecoder {
    SecondDecoder(const ModelConfig& c, std::mt19937_64& rng)
        : from_latent(c.latent + c.actions, c.hidden, rng),
          decoder(decoder_inputs(c), c.hidden, rng),
          readout(c.hidden, c.dims, rng) {}
    nn::Linear<T> from_latent;
    nn::GRUCell<T> decoder;
    nn::Linear<T> readout;
  };
  std::optional<SecondDecoder> second;
  // The linear maps of config.linear_encoder, "clip_to_latent.weight" [Z, T·D], and of
  // config.linear_decoder, "latent_to_clip.weight" [T·D, Z (+ A)] (the decoders' input: a conditional
  // model's reads c too), shared by both decoders.
  std::optional<nn::Linear<T>> clip_to_latent, latent_to_clip;

  // X [T·B, D] (and, for a conditional model, the clips' actions c [B, A]) → z [B, Z]
  ad::Var<T> encode(ad::Var<T> X, ad::Index batch, ForwardMode mode = {}, ad::Var<T> labels = {}) const {
    auto h0 = X.tape().constant(ad::Tensor<T>::Zero(batch, config.hidden));
    const ad::Var<T> seen = drop(X, mode);  // the condition is not dropped: it is given, not observed
    ad::Var<T> input = seen;
    if (config.actions > 0) {
      check_labels(labels, batch, "encode");
      input = ad::concat_cols(std::vector<ad::Var<T>>{
          input, ad::concat_rows(std::vector<ad::Var<T>>(static_cast<size_t>(X.rows() / batch), labels))});
    }
    const ad::Var<T> z = to_latent.forward(
        (config.fused ? nn::gru_sequence(encoder, input, h0, batch) : encoder.forward(input, h0, batch)).last);
    if (!clip_to_latent) return z;
    check_linear_frames(X.rows() / batch, "encode");
    return z + clip_to_latent->forward(nn::sequences_as_rows(seen, batch));
  }

  // What the decoders start from: z [B, Z], and for a conditional model [z, c] [B, Z + A].
  ad::Var<T> decoder_input(ad::Var<T> z, ad::Var<T> labels = {}) const {
    if (config.actions == 0) return z;
    check_labels(labels, z.rows(), "decode");
    return ad::concat_cols(std::vector<ad::Var<T>>{z, labels});
  }

  // decoder_input(z, c) [B, Z (+ A)] → Y [T·B, D], the clip in reverse time order. A training pass with mode.teacher > 0
  // needs `target` [T·B, D] (what the decoder is trained to output) and runs the composed loop: the
  // fused op has no teacher input.
  ad::Var<T> decode(ad::Var<T> z, ad::Index frames, ForwardMode mode = {}, ad::Var<T> target = {}) const {
    return with_linear_decoder(decode_with(from_latent, decoder, readout, config.residual, z, frames, mode, target), z,
                               frames, mode);
  }
  // The same through the second decoder (config.dual_decoder), of the other form.
  ad::Var<T> decode_second(ad::Var<T> z, ad::Index frames, ForwardMode mode = {}, ad::Var<T> target = {}) const {
    if (!second) throw std::logic_error("model: decode_second needs config.dual_decoder");
    return with_linear_decoder(
        decode_with(second->from_latent, second->decoder, second->readout, !config.residual, z, frames, mode, target),
        z, frames, mode);
  }

  void collect(const std::string& prefix, nn::ConstNamedParameters<T>& out) const override {
    encoder.collect(prefix + "encoder.", out);
    to_latent.collect(prefix + "to_latent.", out);
    from_latent.collect(prefix + "from_latent.", out);
    decoder.collect(prefix + "decoder.", out);
    readout.collect(prefix + "readout.", out);
    if (second) {
      second->from_latent.collect(prefix + "second.from_latent.", out);
      second->decoder.collect(prefix + "second.decoder.", out);
      second->readout.collect(prefix + "second.readout.", out);
    }
    if (clip_to_latent) clip_to_latent->collect(prefix + "clip_to_latent.", out);
    if (latent_to_clip) latent_to_clip->collect(prefix + "latent_to_clip.", out);
  }

 private:
  ad::Var<T> decode_with(const nn::Linear<T>& h0_layer, const nn::GRUCell<T>& cell, const nn::Linear<T>& out,
                         bool residual, ad::Var<T> z, ad::Index frames, const ForwardMode& mode,
                         ad::Var<T> target) const {
    const ad::Index B = z.rows();
    if (z.cols() != config.latent + config.actions)
      throw std::invalid_argument(fmt::format("model: the decoder takes [B, {}] (latent {} + actions {}), given {}",
                                              config.latent + config.actions, config.latent, config.actions,
                                              ad::shape_str(z.value())));
    ad::Var<T> h = drop(h0_layer.forward(z), mode);
    const bool teacher = mode.training && mode.teacher > 0;
    if (teacher && (!mode.masks || !target.is_live()))
      throw std::invalid_argument("model: scheduled sampling needs the masks' generator and the target");
    const bool every_step = config.actions > 0 && config.condition_every_step;
    const ad::Var<T> c = every_step ? ad::slice_cols(z, config.latent, config.actions) : ad::Var<T>{};
    if (config.fused && !teacher) {  // one tape node for the whole loop below (nn/gru_decoder.hpp): the same numbers
      const ad::Tape<T>& tape = z.tape();
      ad::Var<T> w_ih = cell.weight_ih.var(tape), b_ih = cell.bias_ih.var(tape);
      if (every_step) {  // [y, c] W_ihᵀ + b_ih = y W_yᵀ + (c W_cᵀ + b_ih): c's part is each clip's own bias
        b_ih = ad::matmul_nt(c, ad::slice_cols(w_ih, config.dims, config.actions)) + b_ih;
        w_ih = ad::slice_cols(w_ih, 0, config.dims);
      }
      return nn::gru_decoder(h, w_ih, cell.weight_hh.var(tape), b_ih, cell.bias_hh.var(tape), out.weight.var(tape),
                             out.bias.var(tape), frames, residual);
    }
    ad::Var<T> y = z.tape().constant(ad::Tensor<T>::Zero(B, config.dims));
    std::vector<ad::Var<T>> ys;
    ys.reserve(static_cast<size_t>(frames));
    for (ad::Index t = 0; t < frames; ++t) {
      // input = y + m ⊙ (target_{t−1} − y), m ∈ {0, 1} a clip: the target's frame where m = 1
      if (teacher && t > 0)
        y = y + ad::mul(teacher_mask(z.tape(), B, mode), ad::slice_rows(target, (t - 1) * B, B) - y);
      h = cell.forward(every_step ? ad::concat_cols(std::vector<ad::Var<T>>{y, c}) : y, h);
      y = residual ? out.forward(h) + y : out.forward(h);
      ys.push_back(y);
    }
    return ad::concat_rows(ys);
  }

  // A decoder's Y [T·B, D] with the linear map's clip added, from the same decoder input. The GRU
  // reads back its own part of each frame, not the sum: scheduled sampling, which would feed it
  // whole target frames, is refused with it.
  ad::Var<T> with_linear_decoder(ad::Var<T> Y, ad::Var<T> z, ad::Index frames, const ForwardMode& mode) const {
    if (!latent_to_clip) return Y;
    check_linear_frames(frames, "decode");
    if (mode.training && mode.teacher > 0)
      throw std::invalid_argument(
          "model: scheduled sampling would feed whole target frames to a decoder that reads back only its GRU's "
          "part of them (config.linear_decoder): not both");
    return Y + nn::rows_as_sequences(latent_to_clip->forward(z), config.dims);
  }
  // The linear maps' weights are of config.frames frames.
  void check_linear_frames(ad::Index frames, const char* what) const {
    if (frames != config.frames)
      throw std::invalid_argument(
          fmt::format("model: {} of {} frames, but the linear map's weights are of {}", what, frames, config.frames));
  }

  // The decoders' cell input: y_{t−1}, and c beside it with config.condition_every_step.
  static ad::Index decoder_inputs(const ModelConfig& c) { return c.dims + (c.condition_every_step ? c.actions : 0); }

  // Where dropout goes: where each recurrence takes its input as one tensor. On the clip X, every
  // joint angle of every frame, before the encoder: it must then infer the motion from partial
  // poses (a denoising autoencoder's task) rather than key on exact values of the training people.
  // On the decoder's h_0 = from_latent(z): the decoder cannot lean on a few units of the code's
  // projection. The decoder's per-frame inputs are its own outputs, fed back inside the fused
  // recurrence (nn/gru_decoder.hpp); dropping them would need a mask per frame inside that op, and
  // would corrupt the very outputs it is trained to continue from, so they are left alone. Both
  // places are one op on a whole tensor outside the fused ops, so fused and composed paths see the
  // same masks, and the masks are drawn in a fixed order (X's, then h_0's, then scheduled sampling's).
  // x is time-major (the clips, [T·B, D]) or one row a clip (h_0, [B, H]): either way its rows are
  // whole frames of the shard's clips.
  ad::Var<T> drop(ad::Var<T> x, const ForwardMode& mode) const {
    if (!mode.training || config.dropout == 0) return x;
    if (!mode.masks) throw std::invalid_argument("model: a training pass with dropout needs the masks' generator");
    const nn::BatchShard& s = mode.shard;
    if (s.whole()) return ad::dropout(x, config.dropout, *mode.masks, true);
    const ad::Index rows = x.rows() / s.count * s.total;  // the whole batch's
    return ad::dropout(x, s.rows_of(ad::dropout_mask<T>(rows, x.cols(), config.dropout, *mode.masks)), config.dropout);
  }

  void check_labels(const ad::Var<T>& labels, ad::Index batch, const char* what) const {
    if (!labels.is_live() || labels.rows() != batch || labels.cols() != config.actions)
      throw std::invalid_argument(fmt::format(
          "model: {} of a model conditioned on {} actions needs their one-hots [{}, {}], "
          "given {}",
          what, config.actions, batch, config.actions, labels.is_live() ? ad::shape_str(labels.value()) : "none"));
  }

  // [B, 1] of 0 and 1, one draw a clip of the whole batch: 1 with probability mode.teacher.
  static ad::Var<T> teacher_mask(ad::Tape<T>& tape, ad::Index B, const ForwardMode& mode) {
    const ad::Index all = mode.shard.whole() ? B : mode.shard.total;
    ad::Tensor<T> m(all, 1);
    for (ad::Index b = 0; b < all; ++b) m(b, 0) = ad::uniform01(*mode.masks) < mode.teacher ? T(1) : T(0);
    return tape.constant(mode.shard.rows_of(m));
  }

  static const ModelConfig& checked(const ModelConfig& c) {
    if (c.dims <= 0 || c.dims % 3 != 0)
      throw std::invalid_argument(
          fmt::format("model: dims = {} must be a positive multiple of 3 (joint triples)", c.dims));
    if (c.hidden <= 0 || c.latent <= 0 || c.frames <= 0)
      throw std::invalid_argument(
          fmt::format("model: hidden = {}, latent = {}, frames = {} must be positive", c.hidden, c.latent, c.frames));
    if (c.actions < 0) throw std::invalid_argument(fmt::format("model: actions = {} must be ≥ 0", c.actions));
    if (!(c.dropout >= 0 && c.dropout < 1))
      throw std::invalid_argument(fmt::format("model: dropout = {} must be in [0, 1)", c.dropout));
    return c;
  }
};

// The mean per-joint Euclidean distance  Y, target [T·B, D] → [1, 1]
template <typename T>
ad::Var<T> reconstruction_loss(ad::Var<T> Y, ad::Var<T> target) {
  return ad::mean(ad::groupwise_norm(Y - target, 3));
}

// The same distance between the clips' frame-to-frame differences, Y, target [T·B, D] (time-major,
// B clips) → [1, 1]: (1/((T−1)·B·J)) Σ_{t,b,g} ‖(y_{t+1} − y_t) − (x_{t+1} − x_t)‖ over joints g.
// A still pose at the clip's average loses little reconstruction but all of this, so it asks for
// motion; measured, it did not give it (docs/results.md, round 2: an uncertain velocity is best
// guessed as none under this distance too).
template <typename T>
ad::Var<T> velocity_loss(ad::Var<T> Y, ad::Var<T> target, ad::Index batch) {
  return ad::mean(ad::groupwise_norm(nn::time_differences(Y, batch, 1) - nn::time_differences(target, batch, 1), 3));
}

// How far each clip's amount of motion of order k is from its target's, Y, target [T·B, D]
// (time-major, B clips) → [1, 1]: (1/(B·J)) Σ_{b,g} |a_b,g(Y) − a_b,g(target)|, with
// a_b,g = (1/(T−k)) Σ_t ‖(Δᵏy_t)_g‖ the clip's mean speed (k = 1) or acceleration (k = 2) of joint g.
template <typename T>
ad::Var<T> motion_amount_match_loss(ad::Var<T> Y, ad::Var<T> target, ad::Index batch, int order) {
  const auto amount = [&](ad::Var<T> x) {
    return nn::mean_over_time(ad::groupwise_norm(nn::time_differences(x, batch, order), 3), batch);
  };
  return ad::mean(ad::abs(amount(Y) - amount(target)));
}

// The speed-matching term, k = 1. The distances above are minimized by the mean of what the code
// leaves uncertain, and a mean of motions out of phase moves less than any of them; this term does
// not care when a joint moves, only how much, so uncertainty about the phase no longer pays for
// stillness.
template <typename T>
ad::Var<T> speed_match_loss(ad::Var<T> Y, ad::Var<T> target, ad::Index batch) {
  return motion_amount_match_loss(Y, target, batch, 1);
}

// The acceleration-matching term, k = 2. Speed matching alone is paid as well by a frame-to-frame
// wiggle of the right amplitude as by the real motion (measured: at the full budget the
// reconstructions moved at 0.85 of the real speed with 1.44 of its acceleration). A wiggle at
// frequency f of amplitude a has speed ∝ a·f and acceleration ∝ a·f², so matching both amounts asks
// for the real frequencies too.
template <typename T>
ad::Var<T> accel_match_loss(ad::Var<T> Y, ad::Var<T> target, ad::Index batch) {
  return motion_amount_match_loss(Y, target, batch, 2);
}

// Each clip's features for the prior samples' moment term, [T·B, D] (time-major, B clips, T ≥ 3)
// → [B, 4D]: per dim its mean, std, mean |Δ| and mean |Δ²| over the clip's frames (its pose,
// spread, speed and acceleration: evaluate's clip features, in the model's normalized units).
template <typename T>
ad::Var<T> clip_moments(ad::Var<T> x, ad::Index batch) {
  return ad::concat_cols<T>({nn::mean_over_time(x, batch), nn::std_over_time(x, batch, 1e-6),
                             nn::mean_over_time(ad::abs(nn::time_differences(x, batch, 1)), batch),
                             nn::mean_over_time(ad::abs(nn::time_differences(x, batch, 2)), batch)});
}

// The units in which the prior samples' terms compare clip features (clip_moments) with the real
// clips': per feature j a mean μ_j and 1/σ_j, each [1, 4D].
template <typename T>
struct FeatureUnits {
  ad::Tensor<T> mean, inverse;
  // (r − μ)/σ, row by row: constants [M, 4D], and the samples' features on the tape.
  ad::Tensor<T> standardize(const ad::Tensor<T>& r) const {
    return ((r.rowwise() - mean.row(0)).array().rowwise() * inverse.row(0).array()).matrix();
  }
  ad::Var<T> standardize(ad::Var<T> s) const {
    ad::Tape<T>& tape = s.tape();
    return ad::mul(s - tape.constant(mean), tape.constant(inverse));
  }
};

// The units of clips' features `real` [M, 4D] (M ≥ 2): their mean, and σ_j their std floored at a
// tenth of its kind's median over the D dims, so that a dim that barely moves is not divided by ~0.
template <typename T>
FeatureUnits<T> units_of(const ad::Tensor<T>& real) {
  const ad::Index F = real.cols(), D = F / 4;
  if (D < 1 || F % 4 != 0 || real.rows() < 2)
    throw std::invalid_argument(
        fmt::format("units_of: clip features {}: need [M ≥ 2, 4D] with D ≥ 1", ad::shape_str(real)));
  FeatureUnits<T> u{real.colwise().mean(), ad::Tensor<T>(1, F)};
  const ad::Tensor<T> sigma =
      ((real.rowwise() - u.mean.row(0)).array().square().colwise().sum() / T(double(real.rows() - 1))).sqrt().matrix();
  for (ad::Index k = 0; k < 4; ++k) {
    std::vector<T> sorted(sigma.data() + k * D, sigma.data() + (k + 1) * D);
    std::nth_element(sorted.begin(), sorted.begin() + long(D / 2), sorted.end());
    const T floor = T(0.1) * sorted[std::size_t(D / 2)] + T(1e-12);
    u.inverse.middleCols(k * D, D) = sigma.middleCols(k * D, D).cwiseMax(floor).cwiseInverse();
  }
  return u;
}

// The units a samples' term of op compares `s` [N, 4D] with `real` [M, 4D] in: `fixed` when given
// (config.sample_units_from_training: the training set's, the same at every step), else the real
// clips' own. Checks the shapes.
template <typename T>
FeatureUnits<T> feature_units(const char* op, const ad::Var<T>& s, const ad::Tensor<T>& real,
                              const FeatureUnits<T>* fixed) {
  const ad::Index F = real.cols();
  if (s.cols() != F || F < 4 || F % 4 != 0 || s.rows() < 1 || real.rows() < 2 ||
      (fixed && (fixed->mean.rows() != 1 || fixed->mean.cols() != F || fixed->inverse.rows() != 1 ||
                 fixed->inverse.cols() != F)))
    throw std::invalid_argument(
        fmt::format("{}: sample features {} against real {}{}: [N ≥ 1, 4D] and [M ≥ 2, 4D] with D ≥ 1, units [1, 4D]",
                    op, ad::shape_str(s.value()), ad::shape_str(real),
                    fixed ? fmt::format(" in units {}", ad::shape_str(fixed->mean)) : std::string()));
  return fixed ? *fixed : units_of(real);
}

// The prior samples' moment term: s [N, 4D] the decoded prior draws' features, m_j the mean over
// the clips, in the units above:
//   L = (1/(4D)) Σ_j ((m_j(s) − μ_j) / σ_j)².
// The critic judges one clip at a time; this asks the samples, as a set, to sit where the real
// clips do, feature by feature, in the units that evaluate's feature offsets report (measured on
// the recipe's samples: head and neck accelerating 2.7–3.1 real stds above the training clips';
// with the first three kinds matched, spreads were among the five furthest off).
template <typename T>
ad::Var<T> moments_shift_loss(ad::Var<T> s, const ad::Tensor<T>& real, const FeatureUnits<T>* units = nullptr) {
  const FeatureUnits<T> u = feature_units("moments_shift_loss", s, real, units);
  const ad::Var<T> shift = u.standardize(ad::mean_over_rows(s));
  return ad::scale(ad::sum(ad::square(shift)), 1.0 / double(real.cols()));
}

// The prior samples' feature MMD: mmd() (multi-scale IMQ, 4D in Z's place: standardized features
// lie ~√(2·4D) apart, as codes of N(0, I_Z) lie √(2Z)) between the samples' features s [N, 4D] and
// the real clips' [N, 4D], both in the units above. The shift term matches the features' means
// only; a set of samples that all sit near the real mean pays it nothing (with it, samples' diversity
// fell to 0.80–0.86 of real and their features' Fréchet distance stayed at 2.0–2.2× the reference).
// This is 0 (in expectation) only when the two sets are alike in distribution, covariances and
// spread included: its k(s_i, s_j) sum pushes samples apart.
template <typename T>
ad::Var<T> moments_mmd_loss(ad::Var<T> s, const ad::Tensor<T>& real, const FeatureUnits<T>* units = nullptr) {
  const FeatureUnits<T> u = feature_units("moments_mmd_loss", s, real, units);
  if (s.rows() != real.rows())
    throw std::invalid_argument(
        fmt::format("moments_mmd_loss: {} samples' features against {} real clips' (same n)", s.rows(), real.rows()));
  return mmd(u.standardize(s), s.tape().constant(u.standardize(real)));
}

// The prior samples' second-moment term: with x = (s − μ)/σ and y = (r − μ)/σ the samples' and
// the real clips' features in the units above, the unbiased MMD estimate under the kernel
// k(x, y) = (x·y / F)², F = 4D:
//   L = 1/(n(n−1)) Σ_{i≠j} k(x_i, x_j) + 1/(m(m−1)) Σ_{i≠j} k(y_i, y_j) − 2/(nm) Σ_{i,j} k(x_i, y_j)
// whose expectation is ‖M_x − M_y‖²_F / F², M = E[x xᵀ] the features' second moments about the real
// mean (E (x·x')² = ‖E x xᵀ‖²_F for independent x, x'). The feature MMD above made the samples'
// total spread the real clips' but not its directions (round 10: the Fréchet distance's shape part
// 12.8 → 18.7, its spread part 2.2 → 0.0); this asks for the F × F covariances themselves. The
// plain ‖Ĉ_x − Ĉ_y‖²_F of 32 clips' covariances would not do: its noise, (tr Σ)²/n in
// expectation, pays the samples to shrink their variances. (The units, the batch's own real clips',
// still leave a bias of order 1/m towards narrower samples: tests/wae/model/model_test.cpp pins both.)
template <typename T>
ad::Var<T> moments_covariance_loss(ad::Var<T> s, const ad::Tensor<T>& real, const FeatureUnits<T>* units = nullptr) {
  const FeatureUnits<T> u = feature_units("moments_covariance_loss", s, real, units);
  if (s.rows() < 2)
    throw std::invalid_argument(fmt::format("moments_covariance_loss: {} samples' features: need 2 or more", s.rows()));
  ad::Tape<T>& tape = s.tape();
  const double n = double(s.rows()), m = double(real.rows()), F = double(real.cols());
  const ad::Tensor<T> y = u.standardize(real);
  const ad::Var<T> x = u.standardize(s);
  const auto off_diagonal = [](ad::Index k) { return ad::Tensor<T>::Ones(k, k) - ad::Tensor<T>::Identity(k, k); };
  const ad::Tensor<T> k_yy = (y * y.transpose() / T(F)).array().square().matrix();
  const T real_term = k_yy.cwiseProduct(off_diagonal(real.rows())).sum() / T(m * (m - 1));
  const ad::Var<T> k_xx = ad::square(ad::scale(ad::matmul_nt(x, x), 1.0 / F));
  const ad::Var<T> k_xy = ad::square(ad::scale(ad::matmul_nt(x, tape.constant(y)), 1.0 / F));
  return ad::scale(ad::sum(ad::mul(k_xx, tape.constant(off_diagonal(s.rows())))), 1.0 / (n * (n - 1))) -
         ad::scale(ad::sum(k_xy), 2.0 / (n * m)) + tape.constant(ad::Tensor<T>::Constant(1, 1, real_term));
}

// The moment term of decoded prior draws S against real clips X, both [T·B, D] of one process's
// whole batch: moments_shift_loss of their clip_moments.
template <typename T>
ad::Var<T> sample_moments_loss(ad::Var<T> S, ad::Var<T> X, ad::Index batch) {
  if (batch < 2 || X.cols() < 1 || X.rows() != S.rows() || X.cols() != S.cols() || X.rows() % batch != 0 ||
      X.rows() < 3 * batch)
    throw std::invalid_argument(fmt::format(
        "sample_moments_loss: samples {} and clips {} must be the same [T·B, D] with B = {} ≥ 2, T ≥ 3, D ≥ 1",
        ad::shape_str(S.value()), ad::shape_str(X.value()), batch));
  return moments_shift_loss(clip_moments(S, batch), clip_moments(X, batch).value());
}

// Every rank's rows [total, C] in rank order, given this rank's [count, C] (nn::Communicator::gather):
// the codes, and with any of the samples' feature terms (config.sample_moments, sample_mmd,
// sample_covariance) the clips' features.
template <typename T>
using GatherCodes = std::function<ad::Tensor<T>(const ad::Tensor<T>&)>;

// [others' rows before; z; others' rows after]: the batch's codes (or features) [total, C], of which
// this rank's z [count, C] alone carries gradients.
template <typename T>
ad::Var<T> all_codes(ad::Var<T> z, const nn::BatchShard& shard, const GatherCodes<T>& gather) {
  const ad::Tensor<T> all = gather(z.value());
  if (all.rows() != shard.total || all.cols() != z.cols())
    throw std::invalid_argument(fmt::format("wae_loss: the gathered rows are {}, expected [{}, {}]", ad::shape_str(all),
                                            shard.total, z.cols()));
  ad::Tape<T>& tape = z.tape();
  std::vector<ad::Var<T>> parts;
  const ad::Index after = shard.total - shard.begin - shard.count;
  if (shard.begin > 0) parts.push_back(tape.constant(all.topRows(shard.begin)));
  parts.push_back(z);
  if (after > 0) parts.push_back(tape.constant(all.bottomRows(after)));
  return ad::concat_rows(parts);
}

template <typename T>
struct Losses {
  ad::Var<T> reconstruction, mmd, total;  // each [1, 1]
  ad::Var<T> action_mmd;                  // the MMD within each action [1, 1], with config.conditional_mmd
  // The terms below are the first decoder's, each recorded only when its weight is > 0 (position:
  // when a PositionLoss is given; adversarial: when a critic is).
  ad::Var<T> velocity, speed_match, accel_match, position, consistency, adversarial;  // [1, 1]
  ad::Var<T> second_reconstruction;    // the second decoder's reconstruction, with config.dual_decoder
  ad::Var<T> second;                   // the second decoder's weighted terms, all of them, in total
  ad::Var<T> z;                        // the codes [B, Z]
  ad::Var<T> decoded, second_decoded;  // Y [T·B, D] of each decoder (what the critic is trained on)
  ad::Var<T> sampled;                  // the prior draws decoded [T·B, D], with adversarial_samples or a sample term
  ad::Var<T> adversarial_samples;      // the critic's term of those, [1, 1]
  ad::Var<T> sample_moments;           // their moment term (moments_shift_loss), [1, 1]
  ad::Var<T> sample_mmd;               // their features' MMD (moments_mmd_loss), [1, 1]
  ad::Var<T> sample_covariance;        // their features' second-moment term (moments_covariance_loss), [1, 1]
};

// What some terms need besides the model: the joint-position term's constants when
// config.position_weight > 0, the critic when config.adversarial_weight > 0 (its weights placed
// on the tape, as constants: this loss trains the decoders, not it), the clips' actions when
// config.actions > 0.
template <typename T>
struct LossContext {
  const PositionLoss<T>* positions = nullptr;
  const Critic<T>* critic = nullptr;
  ad::Var<T> labels;  // a conditional model's: the clips' actions [B, A] (this rank's clips, as X)
  // With config.conditional_mmd in a data-parallel run: the whole batch's labels [total, A], in
  // rank order (the MMD is of the whole batch's codes). Unset: `labels`.
  ad::Var<T> batch_labels;
  // With config.sample_units_from_training: the units of the samples' terms, from the training set
  // (Trainer::sample_units). Unset: each batch's real clips' own.
  const FeatureUnits<T>* sample_units = nullptr;
};

// X, target [T·B, D]; prior [B, Z] fresh samples of N(0, I); mode: training (dropout) or evaluation
//
// In a data-parallel run, X and target hold one rank's clips, mode.shard says which, prior holds the
// whole batch's samples, and `gather` brings the other ranks' codes (and, with a samples' feature
// term, their clips' features). The rank's loss is then its part of the batch's: its
// distances weighted by count/total, so that the parts of the means add up to the batch's means,
// and the MMD of all the codes, in which only its own codes are variables. The MMD couples the clips of a batch, so the
// ranks cannot each take the MMD of their own codes; with the others' as constants, the gradients of
// the ranks' losses add up to the batch's gradient. The samples' terms are taken the same way.
template <typename T>
Losses<T> wae_loss(const SequentialWAE<T>& model, ad::Var<T> X, ad::Var<T> target, ad::Var<T> prior, ad::Index batch,
                   ForwardMode mode = {}, const GatherCodes<T>& gather = {}, const LossContext<T>& context = {}) {
  if (X.rows() != target.rows() || X.cols() != target.cols())
    throw std::invalid_argument(
        fmt::format("wae_loss: clip {} and target {} differ", ad::shape_str(X.value()), ad::shape_str(target.value())));
  const nn::BatchShard& shard = mode.shard;
  if (!shard.whole() && (shard.count != batch || !gather))
    throw std::invalid_argument(
        fmt::format("wae_loss: a shard of {} clips needs a batch of as many and the gather of "
                    "the other ranks' codes (batch {})",
                    shard.count, batch));
  const ModelConfig& c = model.config;
  if (c.position_weight > 0 && !context.positions)
    throw std::invalid_argument("wae_loss: config.position_weight > 0 needs the PositionLoss");
  if (c.adversarial_weight > 0 && !context.critic)
    throw std::invalid_argument("wae_loss: config.adversarial_weight > 0 needs the critic");
  if (c.sample_units_from_training && !context.sample_units)
    throw std::invalid_argument("wae_loss: config.sample_units_from_training needs the training set's feature units");
  // This rank's part of a mean over the batch's clips.
  const auto part = [&](ad::Var<T> mean) {
    return shard.whole() ? mean : ad::scale(mean, double(shard.count) / double(shard.total));
  };
  // Every term of one decoder's output Y, into `l` (its fields), and their weighted sum.
  const auto decoder_terms = [&](ad::Var<T> Y, Losses<T>& l) {
    l.reconstruction = part(reconstruction_loss(Y, target));
    ad::Var<T> sum = l.reconstruction;
    const auto add = [&](ad::Var<T>& term, ad::Var<T> value, double weight) {
      term = part(value);
      sum = sum + ad::scale(term, weight);
    };
    if (c.velocity_weight > 0 && X.rows() > batch) add(l.velocity, velocity_loss(Y, target, batch), c.velocity_weight);
    if (c.speed_match_weight > 0 && X.rows() > batch)
      add(l.speed_match, speed_match_loss(Y, target, batch), c.speed_match_weight);
    if (c.accel_match_weight > 0 && X.rows() > 2 * batch)
      add(l.accel_match, accel_match_loss(Y, target, batch), c.accel_match_weight);
    if (c.position_weight > 0) add(l.position, (*context.positions)(Y, target), c.position_weight);
    if (c.latent_consistency > 0) {
      // Y runs backwards in time; reversing its rows runs it forwards with the clips in reverse order,
      // so their codes come out in reverse order too: E(reverse(Y)) against reverse(z).
      const ad::Var<T> again =
          model.encode(ad::reverse_rows(Y), batch, {}, c.actions > 0 ? ad::reverse_rows(context.labels) : ad::Var<T>{});
      add(l.consistency, ad::mean(ad::abs(again - ad::reverse_rows(l.z))), c.latent_consistency);
    }
    if (c.adversarial_weight > 0)
      add(l.adversarial, adversarial_loss(*context.critic, Y, batch, mode.training ? mode.masks : nullptr, shard),
          c.adversarial_weight);
    return sum;
  };
  Losses<T> l;
  l.z = model.encode(X, batch, mode, context.labels);
  const ad::Index frames = X.rows() / batch;
  const ad::Var<T> code = model.decoder_input(l.z, context.labels);
  l.decoded = model.decode(code, frames, mode, target);
  const ad::Var<T> codes = shard.whole() ? l.z : all_codes(l.z, shard, gather);
  l.mmd = mmd(codes, prior);
  l.total = decoder_terms(l.decoded, l) + ad::scale(l.mmd, c.mmd_weight);
  if (c.conditional_mmd > 0) {
    if (c.actions == 0) throw std::invalid_argument("wae_loss: config.conditional_mmd > 0 needs a conditional model");
    const ad::Var<T> labels = context.batch_labels.is_live() ? context.batch_labels : context.labels;
    if (!labels.is_live() || labels.rows() != codes.rows())
      throw std::invalid_argument(
          fmt::format("wae_loss: config.conditional_mmd needs the labels of all {} codes", codes.rows()));
    l.action_mmd = mmd_within_actions(codes, prior, labels.value());
    l.total = l.total + ad::scale(l.action_mmd, c.conditional_mmd);
  }
  if (c.dual_decoder) {
    Losses<T> other;
    other.z = l.z;
    l.second_decoded = model.decode_second(code, frames, mode, target);
    l.second = decoder_terms(l.second_decoded, other);
    l.second_reconstruction = other.reconstruction;
    l.total = l.total + l.second;
  }
  const bool critic_samples = c.adversarial_weight > 0 && c.adversarial_samples;
  const bool sample_features = c.sample_moments > 0 || c.sample_mmd > 0 || c.sample_covariance > 0;
  if (critic_samples || sample_features) {
    // This rank's clips' draws: the prior holds the whole batch's.
    const ad::Var<T> draws = shard.whole() ? prior : X.tape().constant(shard.rows_of(prior.value()));
    l.sampled = model.decode(model.decoder_input(draws, context.labels), frames);  // of the batch's actions
  }
  if (sample_features) {
    // Neither a squared difference of batch means nor an MMD is a sum over the ranks' clips: like
    // the codes' MMD, each rank takes the whole batch's terms, the others' features as constants.
    ad::Var<T> samples = clip_moments(l.sampled, batch);
    ad::Tensor<T> real = clip_moments(target, batch).value();
    if (!shard.whole()) samples = all_codes(samples, shard, gather), real = gather(real);
    if (c.sample_moments > 0) {
      l.sample_moments = moments_shift_loss(samples, real, context.sample_units);
      l.total = l.total + ad::scale(l.sample_moments, c.sample_moments);
    }
    if (c.sample_mmd > 0) {
      l.sample_mmd = moments_mmd_loss(samples, real, context.sample_units);
      l.total = l.total + ad::scale(l.sample_mmd, c.sample_mmd);
    }
    if (c.sample_covariance > 0) {
      l.sample_covariance = moments_covariance_loss(samples, real, context.sample_units);
      l.total = l.total + ad::scale(l.sample_covariance, c.sample_covariance);
    }
  }
  if (critic_samples) {
    l.adversarial_samples =
        part(adversarial_loss(*context.critic, l.sampled, batch, mode.training ? mode.masks : nullptr, shard));
    l.total = l.total + ad::scale(l.adversarial_samples, c.adversarial_weight);
  }
  return l;
}

}  // namespace wae
