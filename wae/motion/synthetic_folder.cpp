#include "wae/motion/synthetic_folder.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <cerrno>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <stdexcept>

#include <fmt/format.h>
#include <fmt/ranges.h>

#include "nn/io/atomic_file.hpp"

namespace wae {

namespace fs = std::filesystem;

namespace {

constexpr const char* kMarker = "done";

// An exclusive flock on `path` for the object's life (created if missing). flock locks belong to
// an open file, so two threads of one program exclude each other as two programs do.
class FileLock {
 public:
  explicit FileLock(const std::string& path) : fd_(::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644)) {
    if (fd_ < 0)
      throw std::runtime_error(fmt::format("{}: cannot create the lock file: {}", path, std::strerror(errno)));
    while (::flock(fd_, LOCK_EX) != 0) {
      if (errno == EINTR) continue;
      const std::string reason = std::strerror(errno);
      ::close(fd_);
      throw std::runtime_error(fmt::format("{}: cannot lock: {}", path, reason));
    }
  }
  ~FileLock() { ::close(fd_); }  // closing releases the lock
  FileLock(const FileLock&) = delete;
  FileLock& operator=(const FileLock&) = delete;

 private:
  int fd_;
};

// The marker's first line, or "" when there is none (or it is not a regular file).
std::string marker_version(const fs::path& marker) {
  std::error_code ec;
  if (!fs::is_regular_file(marker, ec)) return "";
  std::ifstream in(marker);
  std::string line;
  std::getline(in, line);
  return line;
}

std::uint64_t fnv1a(const std::string& text) {
  std::uint64_t h = 0xcbf29ce484222325ULL;
  for (unsigned char c : text) h = (h ^ c) * 0x100000001b3ULL;
  return h;
}

}  // namespace

std::string synthetic_version(const SyntheticOptions& options) {
  SyntheticOptions probe = options;
  probe.walking_seconds = probe.other_seconds = 1.0;
  std::string motions;
  if (!options.subjects.empty())
    for (const std::string& action : options.actions)
      motions += format_expmap_text(synthetic_sequence(probe, options.subjects.front(), action, 1));
  return fmt::format("synthetic v1 seed {} subjects {} actions {} sequences {} seconds {} {} motions {:016x}",
                     options.seed, fmt::join(options.subjects, ","), fmt::join(options.actions, ","), options.sequences,
                     options.walking_seconds, options.other_seconds, fnv1a(motions));
}

std::string generated_folder(const std::string& dir, const std::string& version,
                             const std::function<void(const std::string& dir)>& generate) {
  if (dir.empty()) throw std::invalid_argument("generated_folder: empty folder name");
  const fs::path folder = fs::path(dir).lexically_normal();
  const fs::path parent = folder.has_parent_path() ? folder.parent_path() : fs::path(".");
  std::error_code ec;
  fs::create_directories(parent, ec);
  if (ec) throw std::runtime_error(fmt::format("{}: cannot create the folder: {}", parent.string(), ec.message()));
  const fs::path marker = folder / kMarker;
  const FileLock lock(folder.string() + ".lock");
  if (marker_version(marker) == version) return dir;
  // Old data (another version, or a write a crash or an error cut short): start from nothing, so
  // no file of it stays beside the new ones.
  fs::remove_all(folder, ec);
  if (!ec) fs::create_directories(folder, ec);
  if (ec) throw std::runtime_error(fmt::format("{}: cannot empty the folder: {}", folder.string(), ec.message()));
  generate(folder.string());
  io::write_file_atomically(marker.string(), version + "\n");
  return dir;
}

std::string synthetic_folder(const std::string& dir, const SyntheticOptions& options) {
  return generated_folder(dir, synthetic_version(options),
                          [&](const std::string& folder) { write_synthetic_dataset(folder, options); });
}

}  // namespace wae
