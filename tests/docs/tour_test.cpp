// docs/tour.md shows each program of docs/tour/ exactly as it is: every ```cpp block begins with
// the comment "// docs/tour/<name>.cpp" and equals that file, and every file is shown. The programs
// themselves are built and run as the tests tour_<name> (tests/docs/CMakeLists.txt).
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <set>
#include <string>

#include "nn/io/read_file.hpp"

namespace {

namespace fs = std::filesystem;

TEST(Tour, EveryCodeBlockIsAFileOfTheTourAsItIs) {
  const char* source = std::getenv("MWAE_SOURCE_DIR");
  ASSERT_NE(source, nullptr);
  const std::string tour = io::read_file(std::string(source) + "/docs/tour.md");
  std::set<std::string> shown;
  const std::string open = "```cpp\n", close = "\n```\n";
  for (std::size_t at = tour.find(open); at != std::string::npos; at = tour.find(open, at)) {
    const std::size_t begin = at + open.size(), end = tour.find(close, begin);
    ASSERT_NE(end, std::string::npos) << "an unclosed block at byte " << at;
    const std::string block = tour.substr(begin, end - begin + 1);  // with its last newline
    const std::string prefix = "// docs/tour/";
    ASSERT_EQ(block.compare(0, prefix.size(), prefix), 0) << "a block that names no file:\n" << block;
    const std::string name = block.substr(3, block.find_first_of(": \n", 3) - 3);
    const std::string path = std::string(source) + "/" + name;
    ASSERT_TRUE(fs::exists(path)) << name;
    EXPECT_EQ(block, io::read_file(path)) << "docs/tour.md's block differs from " << name;
    shown.insert(name);
    at = end;
  }
  for (const fs::directory_entry& e : fs::directory_iterator(std::string(source) + "/docs/tour")) {
    if (e.path().extension() != ".cpp") continue;
    EXPECT_TRUE(shown.count("docs/tour/" + e.path().filename().string())) << e.path() << " is not in the tour";
  }
}

}  // namespace
