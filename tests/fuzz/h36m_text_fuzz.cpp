// Human3.6M exponential-map text (wae/motion/h36m.hpp): 99 comma-separated numbers a line.
#include <cmath>
#include <stdexcept>

#include "tests/fuzz/fuzz_target.hpp"
#include "wae/motion/h36m.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string source = "S5/walking_1.txt";
  try {
    const wae::Frames frames = wae::parse_expmap_text(fuzz::text(data, size), source);
    fuzz::require(frames.rows() >= 1 && frames.cols() == 99, "accepted frames are not [N >= 1, 99]");
    fuzz::require(frames.allFinite(), "accepted frames hold a NaN or an infinity");
  } catch (const std::exception& e) {
    fuzz::refused(e, source);
  }
  return 0;
}
