#include "apps/train_log.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <limits>
#include <stdexcept>
#include <utility>

#include <fmt/format.h>

#include "nn/io/atomic_file.hpp"
#include "nn/io/read_file.hpp"
#include "nn/io/text.hpp"

namespace app {

namespace {

// A kept row's cells as numbers, an empty cell as NaN (a step without validation).
std::vector<double> row_values(const std::string& path, const io::Line& row, const std::vector<std::string>& columns) {
  const std::vector<std::string_view> cells = io::split_fields(row.text, ',');
  if (cells.size() != columns.size())
    throw std::runtime_error(
        fmt::format("{}:{}: {} cells, but the header has {} columns", path, row.number, cells.size(), columns.size()));
  std::vector<double> values(cells.size(), std::numeric_limits<double>::quiet_NaN());
  for (std::size_t c = 0; c < cells.size(); ++c)
    if (!cells[c].empty() && io::to_number(cells[c], values[c]) != io::NumberStatus::ok)
      throw std::runtime_error(fmt::format("{}:{}: column {} ('{}') '{}' is not a finite number", path, row.number,
                                           c + 1, columns[c], cells[c]));
  return values;
}

// The log's header and its complete rows up to `step`, their text and their values.
std::string kept_rows(const std::string& path, const std::string& header, long step,
                      const std::vector<std::string>& columns, std::vector<std::vector<double>>& values) {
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
    // (the range test first: a double beyond long's range does not convert to one)
    if (io::to_number(field, row_step) != io::NumberStatus::ok || !(row_step >= 0 && row_step < 1e18) ||
        row_step != double(long(row_step)))
      throw std::runtime_error(
          fmt::format("{}:{}: the step '{}' is not a step number (a whole number from 0)", path, row.number, field));
    if (row_step > double(step)) continue;
    // A log is appended step by step and a resume drops what follows its step, so a step that does
    // not follow the one before was written by something else (found by fuzzing: it was kept).
    if (!values.empty() && row_step <= values.back()[0])
      throw std::runtime_error(fmt::format("{}:{}: step {} follows step {}: the rows are out of order", path,
                                           row.number, field, values.back()[0]));
    values.push_back(row_values(path, row, columns));
    kept += std::string(row.text) + "\n";
  }
  return kept;
}

std::vector<std::string> column_names(const std::string& header) {
  std::vector<std::string> names;
  for (std::string_view name : io::split_fields(header, ',')) names.emplace_back(name);
  return names;
}

}  // namespace

TrainLog::TrainLog(std::string path, const std::string& header, std::optional<long> resumed_step)
    : path_(std::move(path)), columns_(column_names(header)) {
  const bool resume = resumed_step && std::filesystem::exists(path_);
  io::write_file_atomically(path_, resume ? kept_rows(path_, header, *resumed_step, columns_, kept_) : header + "\n");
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

std::vector<double> TrainLog::kept_column(const std::string& name) const {
  for (std::size_t c = 0; c < columns_.size(); ++c)
    if (columns_[c] == name) {
      std::vector<double> column;
      column.reserve(kept_.size());
      for (const std::vector<double>& row : kept_) column.push_back(row[c]);
      return column;
    }
  throw std::invalid_argument(
      fmt::format("{}: no column '{}' in the training log; its columns are {}", path_, name, fmt::join(columns_, ",")));
}

}  // namespace app
