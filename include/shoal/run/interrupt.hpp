#pragma once
/// \brief Ctrl-C (SIGINT) and SIGTERM as a request to stop: while a StopOnSignals lives, the
/// signals only set a flag, which a command checks between its steps to stop cleanly (a run
/// checkpoints, an analysis removes its temporary files) and then exit with stop_status().
#include <csignal>

namespace shoal {

class StopOnSignals {
 public:
  StopOnSignals();   // installs the handlers and clears the flag
  ~StopOnSignals();  // restores the handlers found
  StopOnSignals(const StopOnSignals&) = delete;
  StopOnSignals& operator=(const StopOnSignals&) = delete;

  /// The signal received since construction (SIGINT or SIGTERM), or 0.
  static int received();
  /// The exit status of a command stopped by it: 128 + the signal (130 Ctrl-C, 143 SIGTERM).
  static int stop_status() { return 128 + received(); }
  /// "Ctrl-C" or "SIGTERM", for messages.
  static const char* name();
  /// "SIGINT" or "SIGTERM" (shoal analyze's message names the signal).
  static const char* signal_name();

 private:
  struct sigaction old_int_{}, old_term_{};
};

}  // namespace shoal
