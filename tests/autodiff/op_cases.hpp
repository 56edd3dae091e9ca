#pragma once
// The registry of op checks: every op recorded anywhere in autodiff/, nn/, wae/ or apps/ must have
// at least one case here (OpCoverage in verification_test.cpp scans the sources to prove it). A case is an op name, what
// the case covers, its inputs, and a function generic in the scalar type.

#include <functional>
#include <random>
#include <string>
#include <vector>

#include "autodiff/gradcheck.hpp"

namespace ad_test {

using ad::Tensor;

struct OpCase {
  std::string op;       // the op under test: it must appear on the case's tape
  std::string variant;  // what this case covers (broadcasting, an input used twice, ...)
  std::function<ad::GradcheckReport(const ad::GradcheckOptions&)> check;
};

inline std::vector<OpCase>& op_cases() {
  static std::vector<OpCase> cases;
  return cases;
}

// Called once per file at static initialization: `static const bool kCases = register_cases({...});`
inline bool register_cases(std::vector<OpCase> cases) {
  for (OpCase& c : cases) op_cases().push_back(std::move(c));
  return true;
}

template <typename F>
OpCase op_case(std::string op, std::string variant, std::vector<Tensor<double>> inputs, F f) {
  return {std::move(op), std::move(variant),
          [f, inputs](const ad::GradcheckOptions& o) { return ad::gradcheck(f, inputs, o); }};
}

// Inputs: seeded, so each case sees the same numbers on every run.
inline constexpr unsigned kInputSeed = 20261214;
enum class Domain {
  normal,          // N(0, 1)
  positive,        // U(0.5, 2): for log, sqrt, fractional powers
  away_from_zero,  // ±U(0.2, 1.5): away from the kinks of relu and the poles of division
};

// The generator behind input(); a test that must not depend on the tests before it reseeds it.
inline std::mt19937_64& input_rng() {
  static std::mt19937_64 rng(kInputSeed);
  return rng;
}

inline Tensor<double> input(ad::Index rows, ad::Index cols, Domain domain = Domain::normal) {
  std::mt19937_64& rng = input_rng();
  std::normal_distribution<double> normal;
  std::uniform_real_distribution<double> uniform(0, 1);
  Tensor<double> t(rows, cols);
  for (ad::Index k = 0; k < t.size(); ++k) {
    switch (domain) {
      case Domain::normal:
        t.data()[k] = normal(rng);
        break;
      case Domain::positive:
        t.data()[k] = 0.5 + 1.5 * uniform(rng);
        break;
      case Domain::away_from_zero:
        t.data()[k] = (uniform(rng) < 0.5 ? -1 : 1) * (0.2 + 1.3 * uniform(rng));
        break;
    }
  }
  return t;
}

}  // namespace ad_test
