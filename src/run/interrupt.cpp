#include "shoal/run/interrupt.hpp"

namespace shoal {

namespace {
volatile std::sig_atomic_t stop_signal = 0;
extern "C" void request_stop(int signal) { stop_signal = signal; }
}  // namespace

StopOnSignals::StopOnSignals() {
  stop_signal = 0;
  struct sigaction action {};
  action.sa_handler = request_stop;
  sigemptyset(&action.sa_mask);
  sigaction(SIGINT, &action, &old_int_);
  sigaction(SIGTERM, &action, &old_term_);
}

StopOnSignals::~StopOnSignals() {
  sigaction(SIGINT, &old_int_, nullptr);
  sigaction(SIGTERM, &old_term_, nullptr);
}

int StopOnSignals::received() { return stop_signal; }

const char* StopOnSignals::name() {
  return stop_signal == SIGTERM ? "SIGTERM" : stop_signal == SIGINT ? "Ctrl-C" : "no signal";
}

const char* StopOnSignals::signal_name() {
  return stop_signal == SIGTERM ? "SIGTERM" : stop_signal == SIGINT ? "SIGINT" : "no signal";
}

}  // namespace shoal
