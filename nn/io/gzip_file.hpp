#pragma once
// Reading gzip-compressed files whole (the Human3.6M release ships most actions as .txt.gz).
//
//   const std::string text = io::read_gzip_file("S1/eating_1.txt.gz");   // the decompressed bytes
//
// A file of several gzip members (what `cat a.gz b.gz` makes) reads as their texts joined, as zcat
// reads it. A file that is not gzip, is corrupt (a bad header, bad data, a wrong CRC or length),
// is cut short, or has bytes after its last member throws std::runtime_error naming the file and
// what is wrong. This is the only part of nn/io that needs zlib, so it is its own library
// (nn_io_gzip): the rest of the project does not link zlib.

#include <string>
#include <string_view>

namespace io {

// The bytes of `path`, decompressed.
std::string read_gzip_file(const std::string& path);

// `compressed` decompressed; `source` names it in the errors.
std::string gunzip(std::string_view compressed, const std::string& source);

}  // namespace io
