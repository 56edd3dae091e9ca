#pragma once
// What every fuzz target holds a parser to. Given any bytes, a reader of outside files either
// returns a well-formed result or throws a std::exception whose message names the input (the file,
// or the source it was given). Anything else is a finding: a sanitizer report, a crash, a hang, an
// exception of another kind, or a message that does not say which file is at fault. The target
// reports the last two by aborting, so that libFuzzer (and the replay, fuzz_replay.cpp) stop there.
//
// Each target is a file <name>_fuzz.cpp defining LLVMFuzzerTestOneInput; tests/fuzz/CMakeLists.txt
// links it to libFuzzer (the fuzzing build, bench/fuzz.sh) or to the replay of its corpus (every
// other build, as a test).

#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <string>
#include <string_view>

namespace fuzz {

inline std::string_view text(const std::uint8_t* data, std::size_t size) {
  return {reinterpret_cast<const char*>(data), size};
}

// Aborts, printing `what`, unless `condition` holds: a property of an accepted input that failed.
inline void require(bool condition, const char* what) {
  if (condition) return;
  std::fprintf(stderr, "fuzz target: %s\n", what);
  std::abort();
}

// How many refusals so far (the replay reports them, and fails when a seed is refused).
inline long& refusals() {
  static long count = 0;
  return count;
}

// The refusal `e` of the input named `source`: aborts unless its message names it.
inline void refused(const std::exception& e, const std::string& source) {
  ++refusals();
  if (std::getenv("MWAE_FUZZ_VERBOSE")) std::fprintf(stderr, "  refused: %s\n", e.what());
  if (std::string_view(e.what()).find(source) != std::string_view::npos) return;
  std::fprintf(stderr, "fuzz target: an error that does not name \"%s\": %s\n", source.c_str(), e.what());
  std::abort();
}

// A file of this process that holds the input, for readers that take a path: one per process and
// name, rewritten for each input, removed at exit. `name` ends as the reader expects
// ("last.safetensors"); the folder is private to the process, so parallel runs do not meet.
class ScratchFile {
 public:
  explicit ScratchFile(const std::string& name) {
    std::string folder = std::string(std::getenv("TMPDIR") ? std::getenv("TMPDIR") : "/tmp") + "/mwae_fuzz_XXXXXX";
    require(::mkdtemp(folder.data()) != nullptr, "cannot make a scratch folder");
    folder_ = folder;
    path_ = folder + "/" + name;
  }
  ~ScratchFile() {
    std::error_code ignored;  // a folder left in /tmp is no finding
    std::filesystem::remove_all(folder_, ignored);
  }
  ScratchFile(const ScratchFile&) = delete;
  ScratchFile& operator=(const ScratchFile&) = delete;

  const std::string& folder() const { return folder_; }
  // Writes `bytes` as the file's whole content and returns its path.
  const std::string& write(std::string_view bytes) const {
    std::FILE* f = std::fopen(path_.c_str(), "wb");
    require(f != nullptr, "cannot write the scratch file");
    require(std::fwrite(bytes.data(), 1, bytes.size(), f) == bytes.size(), "cannot write the scratch file");
    require(std::fclose(f) == 0, "cannot write the scratch file");
    return path_;
  }

 private:
  std::string folder_, path_;
};

}  // namespace fuzz
