#include "nn/io/text.hpp"

#include <cctype>
#include <charconv>
#include <cmath>
#include <stdexcept>
#include <system_error>

#include <fmt/format.h>

namespace io {

std::vector<Line> lines(std::string_view text) {
  std::vector<Line> out;
  std::size_t begin = 0;
  while (begin < text.size()) {
    std::size_t end = text.find('\n', begin);
    if (end == std::string_view::npos) end = text.size();
    std::string_view line = text.substr(begin, end - begin);
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    out.push_back({line, out.size() + 1});
    begin = end + 1;
  }
  return out;
}

std::vector<std::string_view> split_fields(std::string_view line, char separator) {
  std::vector<std::string_view> out;
  std::size_t begin = 0;
  while (true) {
    const std::size_t end = line.find(separator, begin);
    if (end == std::string_view::npos) {
      out.push_back(line.substr(begin));
      return out;
    }
    out.push_back(line.substr(begin, end - begin));
    begin = end + 1;
  }
}

std::vector<std::string_view> split_words(std::string_view line) {
  std::vector<std::string_view> out;
  std::size_t n = 0;
  while (n < line.size()) {
    while (n < line.size() && std::isspace(static_cast<unsigned char>(line[n]))) ++n;
    const std::size_t begin = n;
    while (n < line.size() && !std::isspace(static_cast<unsigned char>(line[n]))) ++n;
    if (n > begin) out.push_back(line.substr(begin, n - begin));
  }
  return out;
}

std::string_view trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t')) s.remove_suffix(1);
  return s;
}

NumberStatus to_number(std::string_view field, double& x) {
  std::string_view v = trim(field);
  // from_chars takes a '-' but not a '+'; "+-1" stays an error.
  if (!v.empty() && v.front() == '+') {
    v.remove_prefix(1);
    if (!v.empty() && v.front() == '-') return NumberStatus::not_a_number;
  }
  double parsed = 0.0;
  const auto [end, ec] = std::from_chars(v.data(), v.data() + v.size(), parsed);
  if (v.empty() || ec == std::errc::invalid_argument || end != v.data() + v.size()) return NumberStatus::not_a_number;
  if (ec == std::errc::result_out_of_range) return NumberStatus::out_of_range;
  if (!std::isfinite(parsed)) return NumberStatus::not_finite;
  x = parsed;
  return NumberStatus::ok;
}

double parse_number(std::string_view field, const std::string& source, std::size_t line, std::size_t k) {
  double x = 0.0;
  const std::string_view v = trim(field);
  switch (to_number(field, x)) {
    case NumberStatus::ok:
      return x;
    case NumberStatus::not_a_number:
      throw std::runtime_error(fmt::format("{}:{}: value {} '{}' is not a number", source, line, k, v));
    case NumberStatus::out_of_range:
      throw std::runtime_error(fmt::format("{}:{}: value {} '{}' is out of the range of a double", source, line, k, v));
    case NumberStatus::not_finite:
      break;
  }
  throw std::runtime_error(fmt::format("{}:{}: value {} is '{}', not a finite number", source, line, k, v));
}

}  // namespace io
