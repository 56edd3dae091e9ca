// Every autodiff op, checked against ceres::Jet forward mode (and the full Jacobian and finite
// differences) through the shared gradcheck. Cases cover each input, broadcasting, and an input
// used twice.

#include "autodiff/autodiff.hpp"
#include "tests/autodiff/op_cases.hpp"

namespace ad_test {
namespace {

using D = Domain;

const bool kCases = register_cases({
    op_case("add", "same shape", {input(3, 4), input(3, 4)}, [](auto&, const auto& x) { return ad::add(x[0], x[1]); }),
    op_case("add", "row broadcast (bias)", {input(3, 4), input(1, 4)},
            [](auto&, const auto& x) { return x[0] + x[1]; }),
    op_case("add", "column broadcast", {input(3, 4), input(3, 1)}, [](auto&, const auto& x) { return x[0] + x[1]; }),
    op_case("add", "scalar broadcast, left", {input(1, 1), input(3, 4)},
            [](auto&, const auto& x) { return x[0] + x[1]; }),
    op_case("add", "row + column outer broadcast", {input(1, 4), input(3, 1)},
            [](auto&, const auto& x) { return x[0] + x[1]; }),
    op_case("add", "input used twice", {input(3, 4)}, [](auto&, const auto& x) { return x[0] + x[0]; }),
    op_case("sub", "same shape", {input(3, 4), input(3, 4)}, [](auto&, const auto& x) { return x[0] - x[1]; }),
    op_case("sub", "row broadcast", {input(3, 4), input(1, 4)}, [](auto&, const auto& x) { return x[0] - x[1]; }),
    op_case("sub", "column broadcast, left", {input(3, 1), input(3, 4)},
            [](auto&, const auto& x) { return x[0] - x[1]; }),
    op_case("mul", "same shape", {input(3, 4), input(3, 4)}, [](auto&, const auto& x) { return ad::mul(x[0], x[1]); }),
    op_case("mul", "row broadcast", {input(3, 4), input(1, 4)},
            [](auto&, const auto& x) { return ad::mul(x[0], x[1]); }),
    op_case("mul", "column broadcast, left", {input(3, 1), input(3, 4)},
            [](auto&, const auto& x) { return ad::mul(x[0], x[1]); }),
    op_case("mul", "input used twice", {input(3, 4)}, [](auto&, const auto& x) { return ad::mul(x[0], x[0]); }),
    op_case("div", "same shape", {input(3, 4), input(3, 4, D::away_from_zero)},
            [](auto&, const auto& x) { return ad::div(x[0], x[1]); }),
    op_case("div", "row broadcast denominator", {input(3, 4), input(1, 4, D::away_from_zero)},
            [](auto&, const auto& x) { return ad::div(x[0], x[1]); }),
    op_case("div", "scalar numerator", {input(1, 1), input(3, 4, D::away_from_zero)},
            [](auto&, const auto& x) { return ad::div(x[0], x[1]); }),
    op_case("neg", "", {input(3, 4)}, [](auto&, const auto& x) { return -x[0]; }),
    op_case("scale", "", {input(3, 4)}, [](auto&, const auto& x) { return ad::scale(x[0], -1.7); }),
    op_case("add_scalar", "", {input(3, 4)}, [](auto&, const auto& x) { return x[0] + 2.5; }),
    op_case("matmul", "", {input(3, 4), input(4, 2)}, [](auto&, const auto& x) { return ad::matmul(x[0], x[1]); }),
    op_case("matmul", "input used twice", {input(3, 3)}, [](auto&, const auto& x) { return ad::matmul(x[0], x[0]); }),
    op_case("matmul_nt", "", {input(3, 4), input(5, 4)},
            [](auto&, const auto& x) { return ad::matmul_nt(x[0], x[1]); }),
    op_case("matmul_nt", "a·aᵀ", {input(3, 4)}, [](auto&, const auto& x) { return ad::matmul_nt(x[0], x[0]); }),
    op_case("transpose", "", {input(3, 4)}, [](auto&, const auto& x) { return ad::transpose(x[0]); }),
    op_case("sum", "", {input(3, 4)}, [](auto&, const auto& x) { return ad::sum(x[0]); }),
    op_case("sum", "mean", {input(3, 4)}, [](auto&, const auto& x) { return ad::mean(x[0]); }),
    op_case("sum_over_rows", "", {input(3, 4)}, [](auto&, const auto& x) { return ad::sum_over_rows(x[0]); }),
    op_case("sum_over_rows", "mean", {input(3, 4)}, [](auto&, const auto& x) { return ad::mean_over_rows(x[0]); }),
    op_case("sum_over_cols", "", {input(3, 4)}, [](auto&, const auto& x) { return ad::sum_over_cols(x[0]); }),
    op_case("sum_over_cols", "mean", {input(3, 4)}, [](auto&, const auto& x) { return ad::mean_over_cols(x[0]); }),
    op_case("sigmoid", "", {input(3, 4)}, [](auto&, const auto& x) { return ad::sigmoid(x[0]); }),
    op_case("sigmoid", "large arguments", {Tensor<double>(8.0 * input(3, 4))},
            [](auto&, const auto& x) { return ad::sigmoid(x[0]); }),
    op_case("tanh", "", {input(3, 4)}, [](auto&, const auto& x) { return ad::tanh(x[0]); }),
    op_case("relu", "", {input(3, 4, D::away_from_zero)}, [](auto&, const auto& x) { return ad::relu(x[0]); }),
    op_case("abs", "", {input(3, 4, D::away_from_zero)}, [](auto&, const auto& x) { return ad::abs(x[0]); }),
    op_case("exp", "", {input(3, 4)}, [](auto&, const auto& x) { return ad::exp(x[0]); }),
    op_case("log", "", {input(3, 4, D::positive)}, [](auto&, const auto& x) { return ad::log(x[0]); }),
    op_case("sqrt", "", {input(3, 4, D::positive)}, [](auto&, const auto& x) { return ad::sqrt(x[0]); }),
    op_case("square", "", {input(3, 4)}, [](auto&, const auto& x) { return ad::square(x[0]); }),
    op_case("pow", "fractional exponent", {input(3, 4, D::positive)},
            [](auto&, const auto& x) { return ad::pow(x[0], 1.7); }),
    op_case("pow", "reciprocal", {input(3, 4, D::away_from_zero)},
            [](auto&, const auto& x) { return ad::pow(x[0], -1.0); }),
    op_case("pow", "cube of any sign", {input(3, 4)}, [](auto&, const auto& x) { return ad::pow(x[0], 3.0); }),
    op_case("concat_rows", "three inputs", {input(2, 3), input(1, 3), input(3, 3)},
            [](auto&, const auto& x) { return ad::concat_rows(x); }),
    op_case("concat_rows", "input used twice", {input(2, 3)},
            [](auto&, const auto& x) {
              return ad::concat_rows(std::vector{x[0], x[0]});
            }),
    op_case("concat_cols", "three inputs", {input(3, 2), input(3, 1), input(3, 4)},
            [](auto&, const auto& x) { return ad::concat_cols(x); }),
    op_case("slice_rows", "", {input(5, 3)}, [](auto&, const auto& x) { return ad::slice_rows(x[0], 1, 3); }),
    op_case("slice_rows", "two overlapping slices", {input(5, 3)},
            [](auto&, const auto& x) { return ad::mul(ad::slice_rows(x[0], 0, 3), ad::slice_rows(x[0], 2, 3)); }),
    op_case("slice_cols", "", {input(3, 6)}, [](auto&, const auto& x) { return ad::slice_cols(x[0], 2, 3); }),
    op_case("reverse_rows", "", {input(4, 3)}, [](auto&, const auto& x) { return ad::reverse_rows(x[0]); }),
    op_case("softmax_cross_entropy", "", {input(4, 5)},
            [](auto&, const auto& x) {
              return ad::softmax_cross_entropy(x[0], {0, 3, 4, 1});
            }),
    // logits near 1000, where exp overflows in double unless each row's largest is taken out first
    op_case("softmax_cross_entropy", "logits near 1000", {input(3, 4)},
            [](auto&, const auto& x) {
              return ad::softmax_cross_entropy(x[0] + 1000.0, {2, 2, 0});
            }),
    op_case("softmax_cross_entropy", "one class, input used twice", {input(3, 1)},
            [](auto&, const auto& x) {
              return ad::softmax_cross_entropy(x[0] + x[0], {0, 0, 0});
            }),
    op_case("groupwise_norm", "groups of 3", {input(4, 9)},
            [](auto&, const auto& x) { return ad::groupwise_norm(x[0], 3); }),
    op_case("groupwise_norm", "one group", {input(2, 5)},
            [](auto&, const auto& x) { return ad::groupwise_norm(x[0], 5); }),
});

}  // namespace
}  // namespace ad_test
