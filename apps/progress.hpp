#pragma once
// A live progress line for long loops: step, steps/s, ETA and the current losses, redrawn in place on
// a terminal; plain log lines (one per `every` steps) when standard error is not a terminal.

#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <string>

#include <fmt/format.h>

namespace app {

class Progress {
 public:
  Progress(long first, long total, long every)
      : first_(first), total_(total), every_(every), tty_(isatty(fileno(stderr))), start_(clock::now()) {}

  // Called after step `step` (1-based); `status` holds the losses to show.
  void update(long step, const std::string& status) {
    const double elapsed = seconds();
    const double rate = elapsed > 0 ? double(step - first_) / elapsed : 0;
    const double eta = rate > 0 ? double(total_ - step) / rate : 0;
    if (tty_) {
      const int width = 24, filled = int(width * double(step) / double(total_));
      fmt::print(stderr, "\r[{}{}] {}/{}  {:.1f} steps/s  ETA {}  {}\x1b[K", std::string(filled, '#'),
                 std::string(width - filled, ' '), step, total_, rate, duration(eta), status);
      if (step == total_) fmt::print(stderr, "\n");
    } else if (step % every_ == 0 || step == total_) {
      fmt::print(stderr, "step {}/{}  {:.1f} steps/s  ETA {}  {}\n", step, total_, rate, duration(eta), status);
    }
    std::fflush(stderr);
  }
  // Ends the live line before other output.
  void interrupt() {
    if (tty_) fmt::print(stderr, "\n");
  }
  double seconds() const { return std::chrono::duration<double>(clock::now() - start_).count(); }

  static std::string duration(double s) {
    const long t = long(s + 0.5);
    return t >= 3600 ? fmt::format("{}h{:02}m", t / 3600, t / 60 % 60) : fmt::format("{}m{:02}s", t / 60, t % 60);
  }

 private:
  using clock = std::chrono::steady_clock;
  long first_, total_, every_;
  bool tty_;
  clock::time_point start_;
};

}  // namespace app
