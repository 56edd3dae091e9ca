// The replay of a fuzz target's corpus, linked in place of libFuzzer in every build but the fuzzing
// one: each file named, or each file of each folder named, goes through LLVMFuzzerTestOneInput once.
// A finding aborts (fuzz_target.hpp) or is reported by the sanitizers, which fails the test; the
// replay prints the file before running it, so the log names the input at fault, and at the end
// how many inputs the reader refused. A seed (seed_*) must be accepted: the replay fails otherwise.
#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "tests/fuzz/fuzz_target.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size);

int main(int argc, char** argv) {
  namespace fs = std::filesystem;
  std::vector<fs::path> inputs;
  for (int i = 1; i < argc; ++i) {
    const fs::path arg(argv[i]);
    if (fs::is_directory(arg)) {
      for (const fs::directory_entry& e : fs::directory_iterator(arg))
        if (e.is_regular_file()) inputs.push_back(e.path());
    } else if (fs::is_regular_file(arg)) {
      inputs.push_back(arg);
    } else {
      std::fprintf(stderr, "%s: no such file or folder\n", argv[i]);
      return 2;
    }
  }
  if (inputs.empty()) {
    std::fprintf(stderr, "usage: %s FILE_OR_FOLDER...  (no input found)\n", argv[0]);
    return 2;
  }
  std::sort(inputs.begin(), inputs.end());
  for (const fs::path& p : inputs) {
    std::fprintf(stderr, "%s\n", p.c_str());
    std::ifstream in(p, std::ios::binary);
    const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    if (!in.good() && !in.eof()) {
      std::fprintf(stderr, "%s: cannot read\n", p.c_str());
      return 2;
    }
    const long refused_before = fuzz::refusals();
    LLVMFuzzerTestOneInput(reinterpret_cast<const std::uint8_t*>(bytes.data()), bytes.size());
    // A seed is a good file: refused, it would leave the checks of accepted inputs unexercised.
    if (p.filename().string().rfind("seed_", 0) == 0 && fuzz::refusals() != refused_before) {
      std::fprintf(stderr, "%s: a seed was refused (MWAE_FUZZ_VERBOSE=1 prints why)\n", p.c_str());
      return 1;
    }
  }
  std::printf("%zu inputs replayed, %ld of them refused (MWAE_FUZZ_VERBOSE=1 prints why)\n", inputs.size(),
              fuzz::refusals());
  return 0;
}
