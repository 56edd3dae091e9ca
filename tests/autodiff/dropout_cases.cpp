// Dropout's Jet checks. The mask is drawn inside f from a generator seeded there, so the double
// run and the Jet run of gradcheck (and every finite-difference evaluation) see the same mask.

#include "autodiff/autodiff.hpp"
#include "tests/autodiff/op_cases.hpp"

namespace ad_test {
namespace {

const bool kCases = register_cases({
    op_case("dropout", "p 0.3, mask from a seed", {input(4, 5)},
            [](auto&, const auto& x) {
              std::mt19937_64 masks(11);
              return ad::dropout(x[0], 0.3, masks, true);
            }),
    op_case("dropout", "explicit mask, p 0.5", {input(3, 4)},
            [](auto&, const auto& x) {
              using S = typename std::decay_t<decltype(x[0].value())>::Scalar;
              std::mt19937_64 masks(12);
              return ad::dropout(x[0], ad::dropout_mask<S>(3, 4, 0.5, masks), 0.5);
            }),
    op_case("dropout", "input used twice, two masks", {input(3, 4)},
            [](auto&, const auto& x) {
              std::mt19937_64 masks(13);
              return ad::mul(ad::dropout(x[0], 0.4, masks, true), ad::dropout(x[0], 0.4, masks, true));
            }),
});

}  // namespace
}  // namespace ad_test
