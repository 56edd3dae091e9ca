// read_file: the bytes as written, whatever their size, and errors that name the file and the reason.
#include "nn/io/read_file.hpp"

#include <gtest/gtest.h>

#include <string>

#include "tests/expect_error.hpp"
#include "tests/temp_folder.hpp"

namespace {

using ReadFile = TempFolder;

TEST_F(ReadFile, ReturnsTheBytesAsWritten) {
  EXPECT_EQ(io::read_file(write("empty", "")), "");
  const std::string bytes("a\r\nb\0c\n", 7);  // line breaks and a NUL byte kept as they are
  EXPECT_EQ(io::read_file(write("small", bytes)), bytes);
  std::string large(300000, '\0');  // several of the reader's chunks, not a multiple of one
  for (std::size_t k = 0; k < large.size(); ++k) large[k] = static_cast<char>(k * 7 % 251);
  EXPECT_EQ(io::read_file(write("large", large)), large);
}

TEST_F(ReadFile, ReadsFilesWithoutAKnownSize) {
  // /proc files report size 0 and a pipe has none: the reader must read to the end regardless.
  const std::string status = io::read_file("/proc/self/status");
  EXPECT_NE(status.find("Name:"), std::string::npos);
}

TEST_F(ReadFile, ErrorsNameTheFileAndTheReason) {
  const std::string absent = (dir_ / "absent.txt").string();
  expect_error([&] { io::read_file(absent); }, {absent, "cannot open", "No such file or directory"});
  // A folder opens, but it is not a file: its stream's tellg() is -1, a size the old readers trusted.
  expect_error([&] { io::read_file(dir_.string()); }, {dir_.string(), "cannot read", "Is a directory"});
}

}  // namespace
