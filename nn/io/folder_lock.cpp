#include "nn/io/folder_lock.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <stdexcept>

#include <fmt/format.h>

#include "nn/io/read_file.hpp"

namespace io {

FolderLock::FolderLock(const std::string& folder, const std::string& holder) {
  const std::string path = (std::filesystem::path(folder) / ".lock").string();
  fd_ = ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (fd_ < 0)
    throw std::runtime_error(
        fmt::format("{}: cannot write into this folder ({}: {})", folder, path, std::strerror(errno)));
  if (::flock(fd_, LOCK_EX | LOCK_NB) != 0) {
    const int error = errno;
    ::close(fd_);
    fd_ = -1;
    if (error != EWOULDBLOCK)
      throw std::runtime_error(fmt::format("{}: cannot lock {}: {}", folder, path, std::strerror(error)));
    std::string other;
    try {
      other = read_file(path);
    } catch (const std::exception&) {}
    while (!other.empty() && (other.back() == '\n' || other.back() == ' ')) other.pop_back();
    throw std::runtime_error(
        fmt::format("{}: another process writes into this folder ({}); give another folder, or "
                    "wait until it ends",
                    folder, other.empty() ? "its lock is " + path : other));
  }
  // Ours now: say who holds it, for a second writer's message (failing to costs only that message).
  const std::string text = fmt::format("{}, pid {}\n", holder, ::getpid());
  if (::ftruncate(fd_, 0) == 0) (void)!::pwrite(fd_, text.data(), text.size(), 0);
}

FolderLock::~FolderLock() {
  if (fd_ >= 0) ::close(fd_);  // closing the last descriptor releases the flock
}

std::vector<std::string> remove_abandoned_temporary_files(const std::string& folder,
                                                          const std::vector<std::string>& names) {
  namespace fs = std::filesystem;
  std::vector<std::string> removed;
  for (const fs::directory_entry& e : fs::directory_iterator(folder)) {
    const std::string file = e.path().filename().string();
    for (const std::string& name : names) {
      // AtomicFile's names: <name>.XXXXXX.tmp, six characters of mkostemps
      const bool temporary = file.size() == name.size() + 11 && file.compare(0, name.size(), name) == 0 &&
                             file[name.size()] == '.' && file.compare(file.size() - 4, 4, ".tmp") == 0;
      std::error_code error;
      if (temporary && e.is_regular_file() && fs::remove(e.path(), error)) removed.push_back(file);
    }
  }
  return removed;
}

}  // namespace io
