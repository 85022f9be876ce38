#pragma once
/// \brief One progress line on stderr, which every command's progress display is made of:
/// redrawn in place on a terminal, or a line every few seconds into a log; nothing when quiet.
#include <chrono>
#include <string>

namespace shoal {

class ProgressLine {
 public:
  /// tty_interval: the seconds between redraws on a terminal (a log gets a line every 5 s).
  ProgressLine(bool quiet, double tty_interval);
  ~ProgressLine() { end_line(); }
  ProgressLine(const ProgressLine&) = delete;
  ProgressLine& operator=(const ProgressLine&) = delete;

  /// Seconds since construction.
  double seconds() const;
  /// Whether a line is to be shown now: not quiet, and forced or its interval since the last
  /// line has passed (the first line is always due). A true answer counts as shown.
  bool due(bool force = false);
  /// Makes the next line due (a new phase shows its start).
  void make_due() { shown_ = -1e300; }
  /// Shows text: in place of the open line on a terminal, as a line of its own otherwise.
  void show(const std::string& text);
  /// Ends a line left open on a terminal, before other output.
  void end_line();

 private:
  bool quiet_, tty_, open_line_ = false;
  double interval_;
  double shown_ = -1e300;
  std::chrono::steady_clock::time_point start_ = std::chrono::steady_clock::now();
};

}  // namespace shoal
