// The fused self-feeding decoder (nn/gru_decoder.hpp), checked against ceres::Jet forward mode, the
// full Jacobian and finite differences, on tiny shapes: B 2, D 3, H 4 and T 1, 3, 4 frames.
// Inputs are listed h0, weight_ih, weight_hh, bias_ih, bias_hh, weight_out, bias_out; the weights
// are scaled to ~N(0, 1/4) so that the gates stay off their flat tails.

#include "autodiff/autodiff.hpp"
#include "nn/gru_decoder.hpp"
#include "tests/autodiff/op_cases.hpp"

namespace ad_test {
namespace {

constexpr ad::Index B = 2, D = 3, H = 4;

Tensor<double> weight(ad::Index rows, ad::Index cols) { return 0.5 * input(rows, cols); }

std::vector<Tensor<double>> decoder_inputs() {
  return {input(B, H),      weight(3 * H, D), weight(3 * H, H), weight(1, 3 * H),
          weight(1, 3 * H), weight(D, H),     weight(1, D)};
}

// bias_ih [B, 3H]: a constant input of each clip's own (a condition read at every step)
std::vector<Tensor<double>> per_clip_bias_inputs() {
  std::vector<Tensor<double>> p = decoder_inputs();
  p[3] = weight(B, 3 * H);
  return p;
}

template <typename V>
auto decoder(const V& p, ad::Index frames, bool residual) {
  return nn::gru_decoder(p[0], p[1], p[2], p[3], p[4], p[5], p[6], frames, residual);
}

const bool kCases = register_cases({
    op_case("gru_decoder", "T = 1", decoder_inputs(), [](auto&, const auto& p) { return decoder(p, 1, false); }),
    op_case("gru_decoder", "T = 3", decoder_inputs(), [](auto&, const auto& p) { return decoder(p, 3, false); }),
    op_case("gru_decoder", "T = 4, residual", decoder_inputs(),
            [](auto&, const auto& p) { return decoder(p, 4, true); }),
    op_case("gru_decoder", "T = 3, residual, bias_ih of each clip [B, 3H]", per_clip_bias_inputs(),
            [](auto&, const auto& p) { return decoder(p, 3, true); }),
    op_case("gru_decoder", "T = 3, h0 from the decoder's own output", decoder_inputs(),
            [](auto&, const auto& p) {
              auto first = decoder(p, 1, false);  // [B, D] fed through W_out's transpose back to [B, H]
              return decoder(std::vector{ad::matmul(first, p[5]) + p[0], p[1], p[2], p[3], p[4], p[5], p[6]}, 3, true);
            }),
});

}  // namespace
}  // namespace ad_test
