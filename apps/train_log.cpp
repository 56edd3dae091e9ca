#include "apps/train_log.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <stdexcept>
#include <utility>
#include <vector>

#include <fmt/format.h>

#include "nn/io/atomic_file.hpp"
#include "nn/io/read_file.hpp"
#include "nn/io/text.hpp"

namespace app {

namespace {

// The log's header and its complete rows up to `step`.
std::string kept_rows(const std::string& path, const std::string& header, long step) {
  const std::string text = io::read_file(path);
  std::vector<io::Line> rows = io::lines(text);
  // A last row without its newline is one a crash cut short: dropped.
  if (!text.empty() && text.back() != '\n' && !rows.empty()) rows.pop_back();
  std::string kept = header + "\n";
  for (const io::Line& row : rows) {
    if (row.number == 1) {
      if (row.text != header)
        throw std::runtime_error(fmt::format("{}:1: the header is not \"{}\"; move the old log away", path, header));
      continue;
    }
    const std::string_view field = io::split_fields(row.text, ',')[0];
    double row_step = 0;
    if (io::to_number(field, row_step) != io::NumberStatus::ok || row_step != double(long(row_step)))
      throw std::runtime_error(fmt::format("{}:{}: the step '{}' is not a number", path, row.number, field));
    if (row_step <= double(step)) kept += std::string(row.text) + "\n";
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
