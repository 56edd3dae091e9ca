#include "apps/train_log.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <utility>

#include <fmt/format.h>

#include "nn/io/atomic_file.hpp"

namespace app {

namespace {

std::string read_log(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  if (!in) throw std::runtime_error(fmt::format("{}: cannot read the training log", path));
  return text.str();
}

// The log's header and its complete rows up to `step`.
std::string kept_rows(const std::string& path, const std::string& header, long step) {
  const std::string text = read_log(path);
  std::string kept = header + "\n";
  std::size_t begin = 0;
  for (long line = 1;; ++line) {
    const std::size_t end = text.find('\n', begin);
    if (end == std::string::npos) break;  // nothing left, or a last row a crash cut short
    const std::string row = text.substr(begin, end - begin);
    begin = end + 1;
    if (line == 1) {
      if (row != header)
        throw std::runtime_error(fmt::format("{}:1: the header is not \"{}\"; move the old log away", path, header));
      continue;
    }
    const std::string field = row.substr(0, row.find(','));
    std::size_t used = 0;
    long row_step = -1;
    try {
      row_step = std::stol(field, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used == 0 || used != field.size())
      throw std::runtime_error(fmt::format("{}:{}: the step '{}' is not a number", path, line, field));
    if (row_step <= step) kept += row + "\n";
  }
  return kept;
}

}  // namespace

TrainLog::TrainLog(std::string path, const std::string& header, std::optional<long> resumed_step)
    : path_(std::move(path)) {
  const bool resume = resumed_step && std::filesystem::exists(path_);
  io::write_file_atomically(path_, resume ? kept_rows(path_, header, *resumed_step) : header + "\n");
  fd_ = ::open(path_.c_str(), O_WRONLY | O_APPEND | O_CLOEXEC);
  if (fd_ < 0)
    throw std::runtime_error(fmt::format("{}: cannot open the training log: {}", path_, std::strerror(errno)));
}

TrainLog::~TrainLog() {
  if (fd_ >= 0) ::close(fd_);
}

void TrainLog::append(const std::string& row) {
  const std::string line = row + "\n";
  const char* data = line.data();
  std::size_t left = line.size();
  while (left > 0) {
    const ssize_t n = ::write(fd_, data, left);
    if (n < 0) {
      if (errno == EINTR) continue;
      throw std::runtime_error(fmt::format("{}: cannot append to the training log: {}", path_, std::strerror(errno)));
    }
    data += n;
    left -= static_cast<std::size_t>(n);
  }
}

}  // namespace app
