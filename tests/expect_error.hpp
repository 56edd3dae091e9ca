#pragma once
// expect_error(f, "part") or expect_error(f, {"part", ...}): f must throw, and its message must
// name every part (the file, the line, the tensor or option at fault).

#include <gtest/gtest.h>

#include <exception>
#include <initializer_list>
#include <string>

template <typename F>
void expect_error(F f, std::initializer_list<std::string> parts) {
  try {
    f();
    ADD_FAILURE() << "no exception; expected one mentioning '" << *parts.begin() << "'";
  } catch (const std::exception& e) {
    const std::string what = e.what();
    for (const auto& p : parts) EXPECT_NE(what.find(p), std::string::npos) << "message: " << what << "\nlacks: " << p;
  }
}

template <typename F>
void expect_error(F f, const std::string& part) {
  expect_error(f, {part});
}
