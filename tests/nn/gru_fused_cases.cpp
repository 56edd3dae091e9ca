// The fused GRU ops (nn/gru_fused.hpp), checked against ceres::Jet forward mode, the full
// Jacobian and finite differences, on tiny shapes: B 2, I 3, H 4 and T 1, 2, 5 frames.
// Inputs are listed x (or X), h (or h0), weight_ih, weight_hh, bias_ih, bias_hh; the weights
// are scaled to ~N(0, 1/4) so that the gates stay off their flat tails.

#include "autodiff/autodiff.hpp"
#include "nn/gru_fused.hpp"
#include "tests/autodiff/op_cases.hpp"

namespace ad_test {
namespace {

constexpr ad::Index B = 2, I = 3, H = 4;

Tensor<double> weight(ad::Index rows, ad::Index cols) { return 0.5 * input(rows, cols); }

// x or X, h0, then the four parameters.
std::vector<Tensor<double>> gru_inputs(ad::Index frames, ad::Index in = I) {
  return {input(frames * B, in), input(B, H), weight(3 * H, in), weight(3 * H, H), weight(1, 3 * H), weight(1, 3 * H)};
}

const bool kCases = register_cases({
    op_case("gru_cell", "one step", gru_inputs(1),
            [](auto&, const auto& p) { return nn::gru_cell(p[0], p[1], p[2], p[3], p[4], p[5]); }),
    op_case("gru_cell", "two steps sharing the weights", gru_inputs(1),
            [](auto&, const auto& p) {
              auto h1 = nn::gru_cell(p[0], p[1], p[2], p[3], p[4], p[5]);
              return nn::gru_cell(p[0], h1, p[2], p[3], p[4], p[5]);
            }),
    op_case("gru_cell", "input used as x and h (I = H)", gru_inputs(1, H),
            [](auto&, const auto& p) { return nn::gru_cell(p[1], p[1], p[2], p[3], p[4], p[5]); }),
    op_case("gru_sequence", "T = 1", gru_inputs(1),
            [](auto&, const auto& p) { return nn::gru_sequence(p[0], p[1], p[2], p[3], p[4], p[5], B); }),
    op_case("gru_sequence", "T = 2", gru_inputs(2),
            [](auto&, const auto& p) { return nn::gru_sequence(p[0], p[1], p[2], p[3], p[4], p[5], B); }),
    op_case("gru_sequence", "T = 5", gru_inputs(5),
            [](auto&, const auto& p) { return nn::gru_sequence(p[0], p[1], p[2], p[3], p[4], p[5], B); }),
    op_case("gru_sequence", "T = 5, the last state only, fed to a cell", gru_inputs(5),
            [](auto&, const auto& p) {
              auto states = nn::gru_sequence(p[0], p[1], p[2], p[3], p[4], p[5], B);
              auto last = ad::slice_rows(states, 4 * B, B);
              return nn::gru_cell(ad::slice_rows(p[0], 0, B), last, p[2], p[3], p[4], p[5]);
            }),
});

}  // namespace
}  // namespace ad_test
