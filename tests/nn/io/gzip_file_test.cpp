// read_gzip_file against files zlib itself wrote: the same text back, and clear errors for files that
// are not gzip, are corrupt or are cut short.
#include "nn/io/gzip_file.hpp"

#include <gtest/gtest.h>

#include <random>
#include <string>

#include "tests/expect_error.hpp"
#include "tests/gzip_bytes.hpp"
#include "tests/temp_folder.hpp"

namespace {

using GzipFile = TempFolder;

// Text of many lines that does not compress to nothing (several of the reader's output chunks).
std::string sample_text() {
  std::string text;
  std::mt19937 rng(5);
  for (int line = 0; line < 4000; ++line) text += std::to_string(rng()) + "," + std::to_string(line) + "\n";
  return text;
}

TEST_F(GzipFile, ReadsWhatZlibWrote) {
  const std::string text = sample_text();
  EXPECT_EQ(io::read_gzip_file(write("a.txt.gz", gzip_bytes(text))), text);
  EXPECT_EQ(io::read_gzip_file(write("empty.gz", gzip_bytes(""))), "");
  // Two members, as `cat a.gz b.gz` makes: read on through both, as zcat does.
  EXPECT_EQ(io::read_gzip_file(write("two.gz", gzip_bytes("a\n") + gzip_bytes("b\n"))), "a\nb\n");
}

TEST_F(GzipFile, BrokenFilesNameTheFile) {
  const std::string gz = gzip_bytes(sample_text());
  const std::string cut = write("cut.txt.gz", gz.substr(0, gz.size() / 2));
  expect_error([&] { io::read_gzip_file(cut); }, {cut, "cut short"});
  // Only the 8-byte trailer (CRC and length) missing: the text is all there, the check is not.
  const std::string no_trailer = write("no_trailer.txt.gz", gz.substr(0, gz.size() - 8));
  expect_error([&] { io::read_gzip_file(no_trailer); }, {no_trailer, "cut short"});
  std::string flipped = gz;
  flipped[gz.size() / 2] = static_cast<char>(flipped[gz.size() / 2] ^ 0x55);
  const std::string corrupt = write("corrupt.txt.gz", flipped);
  expect_error([&] { io::read_gzip_file(corrupt); }, {corrupt, "corrupt"});
  std::string bad_crc = gz;
  bad_crc[gz.size() - 8] = static_cast<char>(bad_crc[gz.size() - 8] ^ 1);
  const std::string crc = write("crc.txt.gz", bad_crc);
  expect_error([&] { io::read_gzip_file(crc); }, {crc, "corrupt", "check"});
  const std::string plain = write("plain.txt.gz", "0,1,2\n");
  expect_error([&] { io::read_gzip_file(plain); }, {plain, "not a gzip file"});
  const std::string empty = write("empty.txt.gz", "");
  expect_error([&] { io::read_gzip_file(empty); }, {empty, "not a gzip file"});
  const std::string trailing = write("trailing.txt.gz", gz + "junk");
  expect_error([&] { io::read_gzip_file(trailing); }, {trailing, "4 bytes after the end"});
  const std::string absent = (dir_ / "absent.txt.gz").string();
  expect_error([&] { io::read_gzip_file(absent); }, {absent, "No such file"});
}

}  // namespace
