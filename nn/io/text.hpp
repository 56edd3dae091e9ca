#pragma once
// Text as the project's parsers read it: lines with their numbers, fields between separators or
// white space, and numbers whose errors say where they stand ("walking_1.txt:3: value 6 'x' is not
// a number").
//
//   for (const io::Line& line : io::lines(text))
//     for (std::string_view field : io::split_fields(line.text, ','))
//       ... io::parse_number(field, path, line.number, k) ...
//
// The views point into the text given: it must outlive them.

#include <cstddef>
#include <string>
#include <string_view>
#include <vector>

namespace io {

// One line: its characters without the line break ("\n" or "\r\n"), and its number, from 1.
struct Line {
  std::string_view text;
  std::size_t number;
};

// The lines of `text`. A final line break does not start another line: "a\nb\n" and "a\nb" both
// have two lines, "" has none and "\n" has one, empty.
std::vector<Line> lines(std::string_view text);

// The fields between separators, empty ones kept: ("1,,2", ',') → {"1", "", "2"}; "" → {""}.
std::vector<std::string_view> split_fields(std::string_view line, char separator);

// The words between runs of white space, none empty: " a  b " → {"a", "b"}; "" → {}.
std::vector<std::string_view> split_words(std::string_view line);

// `s` without its leading and trailing spaces and tabs.
std::string_view trim(std::string_view s);

// How a field reads as a number.
enum class NumberStatus { ok, not_a_number, out_of_range, not_finite };

// A decimal or scientific number with an optional sign ("-1e-3", "+2", " 0.5 "; spaces and tabs
// around it are allowed), read the same whatever the locale. "nan" and "inf" are not_finite,
// "1e999" out_of_range; `x` is set only when the status is ok.
NumberStatus to_number(std::string_view field, double& x);

// Value k (from 1) on line `line` of `source`, which must be a finite number. Throws
// std::runtime_error "<source>:<line>: value <k> '<field>' is not a number" (or "... is out of the
// range of a double", or "... is '<field>', not a finite number").
double parse_number(std::string_view field, const std::string& source, std::size_t line, std::size_t k);

}  // namespace io
