#pragma once
// read_csv_log(path): a training log read into columns, for the tests to check what was logged.
//
//   const CsvLog log = read_csv_log(out + "/train_log.csv");
//   EXPECT_EQ(log.column("step").back(), 6);
//
// A header of names, then rows of numbers or empty cells (NaN), read with nn/io's functions: its
// errors name the file and line.

#include <limits>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "nn/io/read_file.hpp"
#include "nn/io/text.hpp"

struct CsvLog {
  std::string path;
  std::vector<std::string> columns;
  std::vector<std::vector<double>> values;  // values[c][r]: column c, data row r

  std::size_t rows() const { return values.empty() ? 0 : values.front().size(); }
  const std::vector<double>& column(const std::string& name) const {
    for (std::size_t c = 0; c < columns.size(); ++c)
      if (columns[c] == name) return values[c];
    throw std::invalid_argument(path + ": no column named '" + name + "'");
  }
};

inline CsvLog read_csv_log(const std::string& path) {
  const std::string text = io::read_file(path);
  const std::vector<io::Line> lines = io::lines(text);
  if (lines.empty()) throw std::runtime_error(path + ": empty; expected a header line");
  CsvLog log{path, {}, {}};
  for (std::string_view name : io::split_fields(lines[0].text, ',')) log.columns.emplace_back(name);
  log.values.resize(log.columns.size());
  for (std::size_t l = 1; l < lines.size(); ++l) {
    const std::vector<std::string_view> cells = io::split_fields(lines[l].text, ',');
    if (cells.size() != log.columns.size())
      throw std::runtime_error(path + ":" + std::to_string(lines[l].number) + ": " + std::to_string(cells.size()) +
                               " cells, but the header has " + std::to_string(log.columns.size()));
    for (std::size_t c = 0; c < cells.size(); ++c)
      log.values[c].push_back(cells[c].empty() ? std::numeric_limits<double>::quiet_NaN()
                                               : io::parse_number(cells[c], path, lines[l].number, c + 1));
  }
  return log;
}
