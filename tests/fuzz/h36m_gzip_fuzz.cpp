// Human3.6M exponential-map text in its gzip form, as read_expmap_file reads a .txt.gz: the bytes
// are inflated (nn/io/gzip_file.hpp), then parsed.
#include <stdexcept>

#include "nn/io/gzip_file.hpp"
#include "tests/fuzz/fuzz_target.hpp"
#include "wae/motion/h36m.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string source = "S5/walking_1.txt.gz";
  try {
    const std::string text = io::gunzip(fuzz::text(data, size), source);
    const wae::Frames frames = wae::parse_expmap_text(text, source);
    fuzz::require(frames.rows() >= 1 && frames.cols() == 99 && frames.allFinite(), "accepted frames are malformed");
  } catch (const std::exception& e) {
    fuzz::refused(e, source);
  }
  return 0;
}
