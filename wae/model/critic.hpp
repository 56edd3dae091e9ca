#pragma once
// The adversarial critic of Jang & Lee (2020): a small 1-D convolution over time that scores how
// real each stretch of a clip looks, trained against the decoder with least-squares GAN losses
// (Mao et al. 2017). It exists in training only; the commands never read it.
//
// Shapes: B batch, T frames, D dims; clips are time-major [T·B, D] as everywhere in the model.
//
//   dropout p = 0.2 on the clip (training only)
//   conv1: kernel 4, stride 2, padding 1, D → 32, leaky ReLU 0.2      T  → T₁ = ⌊T/2⌋ frames
//   conv2: kernel 4, stride 2, padding 1, 32 → 64, leaky ReLU 0.2     T₁ → T₂ = ⌊T₁/2⌋
//   score: 64 → 1 a frame                                             scores [T₂·B, 1]
//
//   critic:  L_C = mean (C(fake))² + mean (C(real) − 1)²      (fake: the decoded clips, constants)
//   decoder: L_G = mean (C(fake) − 1)²                        (the critic's weights constants)
//
// A convolution is a product once each output frame's window is laid out as one row: window t of
// clip b is [x_{2t−1}, x_{2t}, x_{2t+1}, x_{2t+2}] (zeros outside the clip), so conv1 is a Linear of
// 4·D inputs on [T₁·B, 4·D]. The windows are slices and concatenations, and leaky ReLU with slope
// 0.2 is 0.6·x + 0.4·|x|: the critic is made of ops the tape already verifies.

#include <random>
#include <string>
#include <vector>

#include "autodiff/autodiff.hpp"
#include "nn/distributed/batch_shard.hpp"
#include "nn/linear.hpp"

namespace wae {

// [T·B, C] time-major → [T'·B, kernel·C], row t'·B + b the window of output frame t' of clip b:
// frames stride·t' − padding + k, k = 0 … kernel − 1, each [B, C] side by side, zeros outside.
template <typename T>
ad::Var<T> time_windows(ad::Var<T> x, ad::Index batch, ad::Index kernel, ad::Index stride, ad::Index padding) {
  const ad::Index frames = batch > 0 ? x.rows() / batch : 0;
  if (batch <= 0 || frames * batch != x.rows() || frames + 2 * padding < kernel)
    throw std::invalid_argument(
        fmt::format("time_windows: {} rows are not frames of {} clips with a window of {} "
                    "(padding {})",
                    x.rows(), batch, kernel, padding));
  const ad::Index out_frames = (frames + 2 * padding - kernel) / stride + 1;
  const ad::Var<T> zeros = x.tape().constant(ad::Tensor<T>::Zero(batch, x.cols()));
  std::vector<ad::Var<T>> windows, taps;
  for (ad::Index t = 0; t < out_frames; ++t) {
    taps.clear();
    for (ad::Index k = 0; k < kernel; ++k) {
      const ad::Index f = stride * t - padding + k;
      taps.push_back(f >= 0 && f < frames ? ad::slice_rows(x, f * batch, batch) : zeros);
    }
    windows.push_back(ad::concat_cols(taps));
  }
  return ad::concat_rows(windows);
}

template <typename T>
ad::Var<T> leaky_relu(ad::Var<T> x) {  // slope 0.2 below zero: 0.6·x + 0.4·|x|
  return ad::scale(x, 0.6) + ad::scale(ad::abs(x), 0.4);
}

template <typename T>
class Critic : public nn::Module<T> {
 public:
  static constexpr ad::Index kKernel = 4, kStride = 2, kPadding = 1, kWidth1 = 32, kWidth2 = 64;
  static constexpr double kDropout = 0.2;

  Critic(ad::Index dims, std::mt19937_64& rng)
      : conv1(kKernel * dims, kWidth1, rng), conv2(kKernel * kWidth1, kWidth2, rng), score(kWidth2, 1, rng) {}

  nn::Linear<T> conv1, conv2, score;

  // The fewest frames a clip needs: conv2 must see a whole window.
  static constexpr ad::Index kMinFrames = 4;

  // Y [T·B, D] → scores [T₂·B, 1]. With `masks`, a training pass: dropout on Y drawn from it. In a
  // data-parallel run, Y holds `shard`'s clips of the batch: the mask of the whole batch is drawn,
  // as one process would, and its rows kept (model.hpp's dropout does the same).
  ad::Var<T> forward(ad::Var<T> Y, ad::Index batch, std::mt19937_64* masks = nullptr,
                     const nn::BatchShard& shard = {}) const {
    if (masks && shard.whole()) Y = ad::dropout(Y, kDropout, *masks, true);
    if (masks && !shard.whole()) {
      const ad::Index rows = Y.rows() / shard.count * shard.total;
      Y = ad::dropout(Y, shard.rows_of(ad::dropout_mask<T>(rows, Y.cols(), kDropout, *masks)), kDropout);
    }
    const ad::Var<T> h1 = leaky_relu(conv1.forward(time_windows(Y, batch, kKernel, kStride, kPadding)));
    const ad::Var<T> h2 = leaky_relu(conv2.forward(time_windows(h1, batch, kKernel, kStride, kPadding)));
    return score.forward(h2);
  }

  void collect(const std::string& prefix, nn::ConstNamedParameters<T>& out) const override {
    conv1.collect(prefix + "conv1.", out);
    conv2.collect(prefix + "conv2.", out);
    score.collect(prefix + "score.", out);
  }
};

// mean (s − target)² over the scores s [N, 1]
template <typename T>
ad::Var<T> least_squares(ad::Var<T> scores, double target) {
  return ad::mean(ad::square(ad::add_scalar(scores, -target)));
}

// L_C, fake and real [T·B, D]: what the critic minimizes, its own weights the variables.
template <typename T>
ad::Var<T> critic_loss(const Critic<T>& critic, ad::Var<T> fake, ad::Var<T> real, ad::Index batch,
                       std::mt19937_64* masks = nullptr, const nn::BatchShard& shard = {}) {
  return least_squares(critic.forward(fake, batch, masks, shard), 0) +
         least_squares(critic.forward(real, batch, masks, shard), 1);
}

// L_G, fake [T·B, D]: what the decoder minimizes through the critic.
template <typename T>
ad::Var<T> adversarial_loss(const Critic<T>& critic, ad::Var<T> fake, ad::Index batch, std::mt19937_64* masks = nullptr,
                            const nn::BatchShard& shard = {}) {
  return least_squares(critic.forward(fake, batch, masks, shard), 1);
}

}  // namespace wae
