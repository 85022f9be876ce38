#include "shoal/core/progress_line.hpp"

#include <unistd.h>

#include <cstdio>

namespace shoal {

ProgressLine::ProgressLine(bool quiet, double tty_interval)
    : quiet_(quiet), tty_(isatty(STDERR_FILENO) != 0), interval_(tty_interval) {}

double ProgressLine::seconds() const {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
}

bool ProgressLine::due(bool force) {
  if (quiet_) return false;
  const double now = seconds();
  if (!force && now - shown_ < (tty_ ? interval_ : 5.0)) return false;
  shown_ = now;
  return true;
}

void ProgressLine::show(const std::string& text) {
  std::fprintf(stderr, "%s%s%s", tty_ ? "\r\033[K" : "", text.c_str(), tty_ ? "" : "\n");
  std::fflush(stderr);
  open_line_ = tty_;
}

void ProgressLine::end_line() {
  if (open_line_) std::fputc('\n', stderr);
  open_line_ = false;
}

}  // namespace shoal
