// Lines, fields, words and numbers: the pieces every text parser of the project is made of.
#include "nn/io/text.hpp"

#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "tests/expect_error.hpp"

namespace {

using Views = std::vector<std::string_view>;

std::vector<std::string> texts(const std::vector<io::Line>& lines) {
  std::vector<std::string> out;
  for (std::size_t k = 0; k < lines.size(); ++k) {
    EXPECT_EQ(lines[k].number, k + 1);
    out.emplace_back(lines[k].text);
  }
  return out;
}

using Strings = std::vector<std::string>;

TEST(Lines, NumberedFromOneWithoutTheirBreaks) {
  EXPECT_EQ(texts(io::lines("")), Strings{});
  EXPECT_EQ(texts(io::lines("\n")), Strings{""});
  EXPECT_EQ(texts(io::lines("a")), Strings{"a"});
  EXPECT_EQ(texts(io::lines("a\nb\n")), (Strings{"a", "b"}));
  EXPECT_EQ(texts(io::lines("a\nb")), (Strings{"a", "b"}));
  EXPECT_EQ(texts(io::lines("a\r\n\r\nb\r\n")), (Strings{"a", "", "b"}));
  EXPECT_EQ(texts(io::lines("a\n\n")), (Strings{"a", ""}));
  // A lone CR inside a line is a character of it; only the one before "\n" belongs to the break.
  EXPECT_EQ(texts(io::lines("a\rb\r\r\n")), (Strings{"a\rb\r"}));
}

TEST(Fields, EmptyOnesKept) {
  EXPECT_EQ(io::split_fields("", ','), Views{""});
  EXPECT_EQ(io::split_fields("1", ','), Views{"1"});
  EXPECT_EQ(io::split_fields("1,,2", ','), (Views{"1", "", "2"}));
  EXPECT_EQ(io::split_fields(",1,", ','), (Views{"", "1", ""}));
  EXPECT_EQ(io::split_fields("a b;c", ';'), (Views{"a b", "c"}));
}

TEST(Words, BetweenRunsOfWhiteSpace) {
  EXPECT_EQ(io::split_words(""), Views{});
  EXPECT_EQ(io::split_words(" \t "), Views{});
  EXPECT_EQ(io::split_words("  OFFSET\t0  1.5 "), (Views{"OFFSET", "0", "1.5"}));
  EXPECT_EQ(io::trim(" \t x y \t"), "x y");
  EXPECT_EQ(io::trim("   "), "");
}

TEST(Numbers, WhatReadsAsANumber) {
  double x = 7.0;
  EXPECT_EQ(io::to_number(" -1e-3\t", x), io::NumberStatus::ok);
  EXPECT_EQ(x, -1e-3);
  EXPECT_EQ(io::to_number("+2.5", x), io::NumberStatus::ok);
  EXPECT_EQ(x, 2.5);
  EXPECT_EQ(io::to_number("0.1123065", x), io::NumberStatus::ok);
  EXPECT_EQ(x, 0.1123065);  // the nearest double, as strtod reads it
  x = 7.0;
  for (const char* bad : {"", " ", "x", "1.0x", "1 2", "+-1", "--1", "+", "0x10", "1,5"}) {
    EXPECT_EQ(io::to_number(bad, x), io::NumberStatus::not_a_number) << bad;
  }
  for (const char* bad : {"nan", "NaN", "inf", "-inf", "+inf"}) {
    EXPECT_EQ(io::to_number(bad, x), io::NumberStatus::not_finite) << bad;
  }
  EXPECT_EQ(io::to_number("1e999", x), io::NumberStatus::out_of_range);
  EXPECT_EQ(x, 7.0);  // untouched by every failure
}

TEST(Numbers, ErrorsNameTheSourceLineAndValue) {
  EXPECT_EQ(io::parse_number(" 4.5 ", "a.txt", 3, 2), 4.5);
  expect_error([] { io::parse_number("2.00x5", "n.txt", 3, 6); }, {"n.txt:3: value 6 '2.00x5' is not a number"});
  expect_error([] { io::parse_number(" ", "n.txt", 1, 1); }, {"n.txt:1: value 1 '' is not a number"});
  expect_error([] { io::parse_number("1e999", "h.txt", 2, 9); }, {"h.txt:2: value 9 '1e999' is out of the range"});
  expect_error([] { io::parse_number("nan", "f.txt", 5, 4); }, {"f.txt:5: value 4 is 'nan', not a finite number"});
}

}  // namespace
