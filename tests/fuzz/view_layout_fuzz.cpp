// view.json, the viewer's layout of a folder (wae/viewer/viewer_layout.hpp), and its round trip:
// what is accepted is written back and read again unchanged.
#include <optional>
#include <stdexcept>

#include "tests/fuzz/fuzz_target.hpp"
#include "wae/viewer/viewer_layout.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string source = "out/view.json";
  std::optional<wae::ViewerLayout> layout;
  try {
    layout = wae::parse_layout(std::string(fuzz::text(data, size)), source);
  } catch (const std::exception& e) {
    fuzz::refused(e, source);
    return 0;
  }
  const std::string written = wae::layout_json(*layout);  // throwing here is a finding
  fuzz::require(wae::layout_json(wae::parse_layout(written, source)) == written,
                "a layout does not survive its round trip");
  return 0;
}
