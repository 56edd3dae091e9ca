#pragma once
// Checks of numeric options that say what the value must be ("--count: must be at least 1, not 0"),
// where CLI11's own read "Value 0 not in range 0.000000 to 1797693134862315708…".

#include <cmath>
#include <cstdlib>
#include <string>

#include <fmt/format.h>
#include <CLI/CLI.hpp>

namespace app {

namespace detail {

template <typename Accept>
CLI::Validator number_check(std::string requirement, Accept accept) {
  return CLI::Validator(
      [requirement, accept](std::string& text) -> std::string {
        char* end = nullptr;
        const double value = std::strtod(text.c_str(), &end);
        if (text.empty() || end != text.c_str() + text.size() || !std::isfinite(value))
          return fmt::format("'{}' is not a finite number", text);
        return accept(value) ? std::string() : fmt::format("must be {}, not {}", requirement, text);
      },
      requirement);
}

}  // namespace detail

inline CLI::Validator at_least(double minimum) {
  return detail::number_check(fmt::format("at least {}", minimum), [minimum](double v) { return v >= minimum; });
}

inline CLI::Validator more_than(double minimum) {
  return detail::number_check(fmt::format("more than {}", minimum), [minimum](double v) { return v > minimum; });
}

}  // namespace app
