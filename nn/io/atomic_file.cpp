#include "nn/io/atomic_file.hpp"

#include <fcntl.h>
#include <signal.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <stdexcept>
#include <utility>

#include <fmt/format.h>

namespace io {

namespace {

constexpr std::size_t kBufferSize = std::size_t(1) << 20;  // large writes go straight through

std::string system_reason() { return std::strerror(errno); }

// Whether this commit of `path` is the one MWAE_KILL_DURING_WRITE=NAME:N names (the header).
bool kill_requested(const std::string& path) {
  static const char* const spec = std::getenv("MWAE_KILL_DURING_WRITE");
  if (!spec) return false;
  const std::string text = spec;
  const auto colon = text.rfind(':');
  const std::string name = text.substr(0, colon);
  if (colon == std::string::npos || path.size() < name.size() ||
      path.compare(path.size() - name.size(), name.size(), name) != 0)
    return false;
  static long seen = 0;
  return ++seen == std::atol(text.c_str() + colon + 1);
}

// The directory holding `path`, whose entry rename() changes.
std::string directory_of(const std::string& path) {
  const auto slash = path.find_last_of('/');
  if (slash == std::string::npos) return ".";
  if (slash == 0) return "/";
  return path.substr(0, slash);
}

}  // namespace

AtomicFile::AtomicFile(std::string path) : path_(std::move(path)) {
  if (path_.empty()) throw std::invalid_argument("AtomicFile: empty file name");
  // mkostemps replaces the six X's with a name no other file in the directory has and creates it
  // exclusively, so two writers of one path never share a temporary file. It sits next to `path`
  // because rename() replaces a name in one step only within one file system.
  const std::string suffix = ".tmp";
  std::string name = path_ + ".XXXXXX" + suffix;
  fd_ = ::mkostemps(name.data(), static_cast<int>(suffix.size()), O_CLOEXEC);
  if (fd_ < 0)
    throw std::runtime_error(fmt::format("{}: cannot create the temporary file {}: {}", path_, name, system_reason()));
  tmp_path_ = std::move(name);
  // mkostemps makes the file private (0600); the finished file is readable as an open() would make it.
  if (::fchmod(fd_, 0644) != 0) fail(fmt::format("cannot set the mode of {}: {}", tmp_path_, system_reason()));
  buffer_.reserve(kBufferSize);
}

AtomicFile::~AtomicFile() {
  if (!done_) discard();
}

void AtomicFile::write(const void* data, std::size_t size) {
  if (done_) throw std::logic_error(fmt::format("{}: write after commit or after a failed write", path_));
  const char* bytes = static_cast<const char*>(data);
  if (buffer_.size() + size > kBufferSize) flush_buffer();
  if (size >= kBufferSize)
    write_fully(bytes, size);
  else
    buffer_.insert(buffer_.end(), bytes, bytes + size);
}

void AtomicFile::commit() {
  if (done_) throw std::logic_error(fmt::format("{}: commit after commit or after a failed write", path_));
  if (kill_requested(path_)) {
    write_fully(buffer_.data(), buffer_.size() / 2);
    ::kill(::getpid(), SIGKILL);
  }
  flush_buffer();
  // The data must be on disk before the name points at it, or a crash could leave an empty file.
  if (::fsync(fd_) != 0) fail(fmt::format("cannot flush {} to disk: {}", tmp_path_, system_reason()));
  const int fd = fd_;
  fd_ = -1;
  if (::close(fd) != 0) fail(fmt::format("cannot close {}: {}", tmp_path_, system_reason()));
  if (std::rename(tmp_path_.c_str(), path_.c_str()) != 0)
    fail(fmt::format("cannot rename {} to {}: {}", tmp_path_, path_, system_reason()));
  done_ = true;
  // Makes the rename itself durable. The file is already complete under its name, so a failure
  // here (some file systems refuse to fsync a directory) is not an error.
  const int dir = ::open(directory_of(path_).c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (dir >= 0) {
    (void)::fsync(dir);
    ::close(dir);
  }
}

void AtomicFile::flush_buffer() {
  if (buffer_.empty()) return;
  write_fully(buffer_.data(), buffer_.size());
  buffer_.clear();
}

void AtomicFile::write_fully(const char* data, std::size_t size) {
  while (size > 0) {
    const ssize_t n = ::write(fd_, data, size);
    if (n < 0) {
      if (errno == EINTR) continue;
      fail(fmt::format("cannot write {}: {}", tmp_path_, system_reason()));
    }
    data += n;
    size -= static_cast<std::size_t>(n);
  }
}

void AtomicFile::fail(const std::string& what) {
  const std::string message = fmt::format("{}: {}; the file was left unchanged", path_, what);
  discard();
  throw std::runtime_error(message);
}

void AtomicFile::discard() noexcept {
  done_ = true;
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
  ::unlink(tmp_path_.c_str());
}

void write_file_atomically(const std::string& path, std::string_view contents) {
  AtomicFile out(path);
  out.write(contents);
  out.commit();
}

}  // namespace io
