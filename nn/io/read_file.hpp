#pragma once
// read_file: the whole of a file's bytes, as every reader of the project takes them in.
//
//   const std::string text = io::read_file("S5/walking_1.txt");
//
// It reads until the end of the file rather than trusting a size asked for beforehand (a stream's
// tellg() is -1 on failure, and a file may grow or shrink while it is read). Every failure throws
// std::runtime_error naming the file and the system's reason: "x.txt: cannot open: No such file or
// directory", "dir: cannot read: Is a directory".

#include <string>

namespace io {

std::string read_file(const std::string& path);

}  // namespace io
