#pragma once
// The training log, train_log.csv: a header line, then one row a logged step, its first field the
// step number.
//
//   app::TrainLog log(out + "/train_log.csv", "step,loss", std::nullopt);  // a new log: the header
//   log.append("1,0.52");                                                 // one write() a row
//   app::TrainLog resumed(out + "/train_log.csv", "step,loss", 1);          // rows 1..1 kept, then on
//   resumed.kept_column("loss");                                            // {0.52}: the kept rows' losses
//
// The file is opened once and each row appended with one write(), so a row costs the same at step
// 10 as at step 100000 (rewriting the whole log each time was quadratic). Each row is in the
// kernel's hands when append() returns, not fsynced: a crash can lose the last rows or cut one
// short, and a resume drops both, since it continues from a checkpoint no later than them.
// The kept rows' values are handed back (kept_column) so that a resumed run's loss curves start
// where the earlier run's did, without a second reader of the file.

#include <cstddef>
#include <optional>
#include <string>
#include <vector>

namespace app {

class TrainLog {
 public:
  // Without resumed_step: a new log holding the header only (replacing any file at `path`). With
  // it: the existing log's rows up to that step, in their order; later rows and a last line without
  // its newline are dropped, the file rewritten atomically (io::AtomicFile). A missing log starts
  // anew. Throws std::runtime_error naming the file (and line) when the log cannot be written, its
  // header is not `header`, a row's step is not a whole number, a kept row's step does not follow
  // the one before, or a kept row has other than the header's number of cells or a cell neither
  // empty nor a number.
  TrainLog(std::string path, const std::string& header, std::optional<long> resumed_step);
  ~TrainLog();
  TrainLog(const TrainLog&) = delete;
  TrainLog& operator=(const TrainLog&) = delete;

  // Appends `row` and a newline; throws std::runtime_error naming the file on failure.
  void append(const std::string& row);

  // The values in column `name` of the rows kept from the earlier run, in their order (none for a
  // new log); an empty cell (a step without validation) is NaN. Throws std::invalid_argument
  // naming the file and its columns if the header has no column `name`.
  std::vector<double> kept_column(const std::string& name) const;

 private:
  std::string path_;
  std::vector<std::string> columns_;       // the header's names
  std::vector<std::vector<double>> kept_;  // kept_[r][c]: kept row r, column c
  int fd_ = -1;
};

}  // namespace app
