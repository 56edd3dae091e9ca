// The Jet checks of autodiff/ops/rotation.hpp. expmap_to_rotation is checked in both of its
// branches: closed forms (including θ > π, past where the axis flips) and Taylor series (small
// angles, and an exact zero, as unused joints are).

#include "autodiff/autodiff.hpp"
#include "tests/autodiff/op_cases.hpp"

namespace ad_test {
namespace {

// [rows, 6]: per row, a random axis turned by θ ∈ (π, 2π), then the zero vector.
Tensor<double> large_angle_then_zero(ad::Index rows) {
  const Tensor<double> axes = input(rows, 3), angles = input(rows, 1, Domain::positive);  // U(0.5, 2)
  Tensor<double> x = Tensor<double>::Zero(rows, 6);
  for (ad::Index r = 0; r < rows; ++r) x.row(r).head(3) = axes.row(r).normalized() * (2.6 + 1.6 * angles(r, 0));
  return x;
}

const bool kCases = register_cases({
    op_case("expmap_to_rotation", "θ > π and an exact zero, 4 rows", {large_angle_then_zero(4)},
            [](auto&, const auto& x) { return ad::expmap_to_rotation(x[0]); }),
    op_case("expmap_to_rotation", "three vectors a row", {input(3, 9)},
            [](auto&, const auto& x) { return ad::expmap_to_rotation(x[0]); }),
    op_case("expmap_to_rotation", "small angles (the series)", {Tensor<double>(0.02 * input(3, 6))},
            [](auto&, const auto& x) { return ad::expmap_to_rotation(x[0]); }),
    op_case("rowwise_matmul", "2×3 by 3×4, 3 rows", {input(3, 6), input(3, 12)},
            [](auto&, const auto& x) { return ad::rowwise_matmul(x[0], x[1], 2, 3, 4); }),
    op_case("rowwise_matmul", "1×3 by 3×3 (a point times a rotation)", {input(3, 3), input(3, 9)},
            [](auto&, const auto& x) { return ad::rowwise_matmul(x[0], x[1], 1, 3, 3); }),
    op_case("rowwise_matmul", "input used twice: A·A, 3×3", {input(4, 9)},
            [](auto&, const auto& x) { return ad::rowwise_matmul(x[0], x[0], 3, 3, 3); }),
});

}  // namespace
}  // namespace ad_test
